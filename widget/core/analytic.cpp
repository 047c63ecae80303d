#include "core/analytic.h"

#include <cmath>
#include <sstream>

namespace polyiso {

namespace {

constexpr double kPi = 3.14159265358979323846;

double sphere(const glm::dvec3& p) { return glm::dot(p, p); }

double torus(const glm::dvec3& p)
{
    const double q = std::sqrt(p.x * p.x + p.y * p.y) - 0.6;
    return q * q + p.z * p.z;
}

double tangle(const glm::dvec3& p)
{
    auto t = [](double v) { return v * v * v * v - 5.0 * v * v; };
    return t(p.x) + t(p.y) + t(p.z) + 11.8;
}

double marschnerLobb(const glm::dvec3& p)
{
    const double fM = 6.0, alpha = 0.25;
    const double r = std::sqrt(p.x * p.x + p.y * p.y);
    const double rho = std::cos(2.0 * kPi * fM * std::cos(kPi * r / 2.0));
    return (1.0 - std::sin(kPi * p.z / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha));
}

double hydrogen(const glm::dvec3& p)
{
    // psi_3d_z2 ~ (2z^2 - x^2 - y^2) e^{-r/3}; its maximum |psi| is on the z axis at |z| = 6
    // with value 72 e^{-2}, so the density below peaks at exactly 1.
    const double r = glm::length(p);
    const double psi = (2.0 * p.z * p.z - p.x * p.x - p.y * p.y) * std::exp(-r / 3.0);
    const double psiMax = 72.0 * std::exp(-2.0);
    const double v = psi / psiMax;
    return v * v;
}

double thinShell(const glm::dvec3& p)
{
    const double q = glm::length(p) - 0.6;
    return q * q;
}

struct Entry {
    const char* name;
    FunctionSource::Fn fn;
    double half;
    double iso;
};

const Entry kEntries[] = {
    {"sphere", sphere, 1.0, 0.36},
    {"torus", torus, 1.0, 0.0625},
    {"tangle", tangle, 3.0, 0.0},
    {"marschner-lobb", marschnerLobb, 1.0, 0.5},
    {"hydrogen", hydrogen, 24.0, 0.02},
    {"thin-shell", thinShell, 1.0, 1e-4},
};

} // namespace

std::vector<std::string> analyticNames()
{
    std::vector<std::string> names;
    for (const Entry& e : kEntries)
        names.emplace_back(e.name);
    return names;
}

std::unique_ptr<FunctionSource> makeAnalytic(const std::string& name)
{
    for (const Entry& e : kEntries)
        if (name == e.name)
            return std::make_unique<FunctionSource>(e.name, e.fn, Box3{glm::dvec3(-e.half), glm::dvec3(e.half)}, e.iso);
    std::ostringstream os;
    os << "unknown analytic field '" << name << "' (known:";
    for (const Entry& e : kEntries)
        os << ' ' << e.name;
    os << ')';
    throw InputError(os.str());
}

} // namespace polyiso
