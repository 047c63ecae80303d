// Built-in analytic fields with known answers (exact field, so errors can be measured).
#pragma once

#include "core/field.h"

#include <memory>
#include <string>
#include <vector>

namespace polyiso {

/// A field given by a thread-safe function, its domain and default isovalue.
class FunctionSource : public FieldSource {
public:
    using Fn = double (*)(const glm::dvec3&);
    FunctionSource(std::string name, Fn fn, Box3 box, double iso) : m_name(std::move(name)), m_fn(fn), m_box(box), m_iso(iso) {}
    double value(const glm::dvec3& p) const override { return m_fn(p); }
    Box3 domain() const override { return m_box; }
    bool definedOutside() const override { return true; }
    double defaultIsovalue() const override { return m_iso; }
    std::string description() const override { return "analytic:" + m_name; }

private:
    std::string m_name;
    Fn m_fn;
    Box3 m_box;
    double m_iso;
};

/// Names accepted by makeAnalytic (without the "analytic:" prefix):
///  sphere          x^2+y^2+z^2 on [-1,1]^3, iso 0.36 (radius 0.6)
///  torus           (sqrt(x^2+y^2)-0.6)^2 + z^2 on [-1,1]^3, iso 0.0625 (tube radius 0.25)
///  tangle          x^4-5x^2+y^4-5y^2+z^4-5z^2+11.8 on [-3,3]^3, iso 0
///  marschner-lobb  Marschner–Lobb signal, f_M = 6, alpha = 0.25, on [-1,1]^3, iso 0.5
///  hydrogen        hydrogen-like 3d_z2 density |psi|^2, psi ~ (2z^2-x^2-y^2) e^(-r/3) (Bohr
///                  units), scaled so that max = 1, on [-24,24]^3, iso 0.02
///  thin-shell      (|p|-0.6)^2 on [-1,1]^3, iso 1e-4 (a shell 0.02 thick)
std::vector<std::string> analyticNames();
/// Throws InputError naming the unknown field and listing the known ones.
std::unique_ptr<FunctionSource> makeAnalytic(const std::string& name);

} // namespace polyiso
