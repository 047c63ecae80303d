#include "scattered_shapes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

namespace polyiso::fidelity {

namespace {

// R = Rz * Ry * Rx, angles in degrees.
glm::dmat3 rotation(double ax, double ay, double az)
{
    const double a = glm::radians(ax), b = glm::radians(ay), c = glm::radians(az);
    const glm::dmat3 rx(1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a));
    const glm::dmat3 ry(std::cos(b), 0, -std::sin(b), 0, 1, 0, std::sin(b), 0, std::cos(b));
    const glm::dmat3 rz(std::cos(c), std::sin(c), 0, -std::sin(c), std::cos(c), 0, 0, 0, 1);
    return rz * ry * rx;
}

double signedVolume6(const Mesh& m)
{
    double s = 0.0;
    for (const auto& f : m.t)
        s += glm::dot(m.v[f[0]], glm::cross(m.v[f[1]], m.v[f[2]]));
    return s;
}

// Closed meshes wind outwards here: a negative signed volume flips every triangle.
void windOutwards(Mesh& m)
{
    if (signedVolume6(m) < 0.0)
        for (auto& f : m.t)
            std::swap(f[1], f[2]);
}

// A star-shaped solid: the cube-sphere grid (6 faces of n x n quads sharing their edge vertices),
// each vertex moved to rho(d) d along its direction d, then rotated.
Mesh starMesh(const std::function<double(const glm::dvec3&)>& rho, int n, const glm::dmat3& rot)
{
    Mesh m;
    std::map<std::array<int, 3>, std::uint32_t> index;
    auto vertex = [&](std::array<int, 3> c) {
        const auto it = index.find(c);
        if (it != index.end())
            return it->second;
        const glm::dvec3 d = glm::normalize(glm::dvec3(c[0], c[1], c[2]) * (2.0 / n) - 1.0);
        m.v.push_back(rot * (rho(d) * d));
        const auto id = std::uint32_t(m.v.size() - 1);
        index.emplace(c, id);
        return id;
    };
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side)
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    std::array<std::uint32_t, 4> q;
                    const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
                    for (int k = 0; k < 4; ++k) {
                        std::array<int, 3> c;
                        c[a] = side * n;
                        c[(a + 1) % 3] = i + di[k];
                        c[(a + 2) % 3] = j + dj[k];
                        q[k] = vertex(c);
                    }
                    // (e_{a+1}, e_{a+2}) winds about +e_a: outwards on the max face.
                    if (side == 1) {
                        m.t.push_back({q[0], q[1], q[2]});
                        m.t.push_back({q[0], q[2], q[3]});
                    } else {
                        m.t.push_back({q[0], q[2], q[1]});
                        m.t.push_back({q[0], q[3], q[2]});
                    }
                }
    windOutwards(m);
    return m;
}

// A tube of radius r around the closed curve c(t), t in [0, 2 pi), whose tangent is never
// parallel to z: the frame N = T x z / |T x z|, B = T x N closes up with the curve.
Mesh tubeMesh(const std::function<glm::dvec3(double)>& c, double r, int nu, int nv, const glm::dmat3& rot)
{
    Mesh m;
    const double dt = 1e-5;
    for (int i = 0; i < nu; ++i) {
        const double t = 2.0 * M_PI * i / nu;
        const glm::dvec3 p = c(t);
        const glm::dvec3 tan = glm::normalize(c(t + dt) - c(t - dt));
        const glm::dvec3 nrm = glm::normalize(glm::cross(tan, glm::dvec3(0, 0, 1)));
        const glm::dvec3 bin = glm::cross(tan, nrm);
        for (int j = 0; j < nv; ++j) {
            const double th = 2.0 * M_PI * j / nv;
            m.v.push_back(rot * (p + r * (std::cos(th) * nrm + std::sin(th) * bin)));
        }
    }
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const auto id = [&](int a, int b) { return std::uint32_t(((a + nu) % nu) * nv + (b + nv) % nv); };
            m.t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    windOutwards(m);
    return m;
}

double superquadricRadius(const glm::dvec3& d, const glm::dvec3& half, double p)
{
    double s = 0.0;
    for (int a = 0; a < 3; ++a)
        s += std::pow(std::abs(d[a] / half[a]), p);
    return std::pow(s, -1.0 / p);
}


} // namespace

std::vector<Shape> shapes()
{
    std::vector<Shape> s;
    s.push_back({"torus", "tune", "torus R 0.6, r 0.25", [](int q) {
                     return tubeMesh([](double t) { return glm::dvec3(0.6 * std::cos(t), 0.6 * std::sin(t), 0.0); }, 0.25,
                                     720 / q, 240 / q, rotation(35, 20, 0));
                 }});
    s.push_back({"rounded-box", "tune", "superquadric |x/a|^6 + |y/b|^6 + |z/c|^6 = 1, half extents 0.75 x 0.5 x 0.45",
                 [](int q) {
                     return starMesh([](const glm::dvec3& d) { return superquadricRadius(d, {0.75, 0.5, 0.45}, 6.0); }, 160 / q,
                                     rotation(25, -30, 10));
                 }});
    s.push_back({"peanut", "tune", "two lobes along z, rho = 0.7 (0.55 + 0.45 cos^2 theta)", [](int q) {
                     return starMesh([](const glm::dvec3& d) { return 0.7 * (0.55 + 0.45 * d.z * d.z); }, 140 / q,
                                     rotation(60, 15, 0));
                 }});
    s.push_back({"trefoil", "judge", "trefoil knot tube, r 0.1 around 0.25 (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t)",
                 [](int q) {
                     return tubeMesh(
                         [](double t) {
                             return 0.25 * glm::dvec3(std::sin(t) + 2 * std::sin(2 * t), std::cos(t) - 2 * std::cos(2 * t), -std::sin(3 * t));
                         },
                         0.1, 1600 / q, 64 / q, rotation(20, 10, 0));
                 }});
    s.push_back({"sharp-box", "judge", "superquadric exponent 10 (sharp-ish edges), half extents 0.8 x 0.45 x 0.6",
                 [](int q) {
                     return starMesh([](const glm::dvec3& d) { return superquadricRadius(d, {0.8, 0.45, 0.6}, 10.0); }, 200 / q,
                                     rotation(-20, 35, 25));
                 }});
    s.push_back({"bumpy-lobes", "judge", "two unequal lobes along x with six ridges around the axis",
                 [](int q) {
                     return starMesh(
                         [](const glm::dvec3& d) {
                             return 0.75 * (0.5 + 0.5 * d.x * d.x + 0.15 * d.x) * (1.0 + 0.06 * std::sin(6.0 * std::atan2(d.y, d.z)));
                         },
                         160 / q, rotation(10, 50, -15));
                 }});
    return s;
}

// Area-weighted points on the mesh with face normals (mesh_points.py's sampler).
void sampleMesh(const Mesh& m, std::size_t n, std::uint64_t seed, std::vector<glm::dvec3>& pos, std::vector<glm::dvec3>* nrm)
{
    std::vector<double> cum(m.t.size());
    double total = 0.0;
    for (std::size_t i = 0; i < m.t.size(); ++i) {
        const auto& f = m.t[i];
        total += glm::length(glm::cross(m.v[f[1]] - m.v[f[0]], m.v[f[2]] - m.v[f[0]]));
        cum[i] = total;
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    pos.resize(n);
    if (nrm)
        nrm->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double r = u01(rng) * total;
        const std::size_t i = std::min<std::size_t>(std::size_t(std::upper_bound(cum.begin(), cum.end(), r) - cum.begin()), cum.size() - 1);
        const auto& f = m.t[i];
        double u = u01(rng), v = u01(rng);
        if (u + v > 1.0) {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        const glm::dvec3 e1 = m.v[f[1]] - m.v[f[0]], e2 = m.v[f[2]] - m.v[f[0]];
        pos[k] = m.v[f[0]] + u * e1 + v * e2;
        if (nrm)
            (*nrm)[k] = glm::normalize(glm::cross(e1, e2));
    }
}

Box3 boundsOf(const std::vector<glm::dvec3>& p)
{
    Box3 b{p[0], p[0]};
    for (const auto& q : p) {
        b.lo = glm::min(b.lo, q);
        b.hi = glm::max(b.hi, q);
    }
    return b;
}

} // namespace polyiso::fidelity
