// The CPU reference tracer: double precision, multithreaded, cell-by-cell exact root finding.
// It is the oracle for every rendered frame; slow is fine, correct is the point.
#pragma once

#include "core/bounds.h"
#include "core/bspline.h"
#include "core/camera.h"
#include "core/roots.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace polyiso {

struct Hit {
    double t = 0.0;          ///< ray parameter (world distance for unit rays)
    glm::dvec3 positionWS{0.0};
    glm::dvec3 normalWS{0.0}; ///< unit gradient direction (points towards larger values)
    double value = 0.0;      ///< g at the hit
    glm::dvec3 gradientWS{0.0};
};

/// First crossing of g = iso along `rayWS` within the grid's box and [tMin, tMax]. Uses the
/// bounds pyramid (if given) and per-cell Bernstein bounds to skip, and firstRootBernstein in
/// each remaining cell. A ray that starts on the isosurface hits at its start.
std::optional<Hit> traceFirstHit(const CoefficientGrid& grid, const BoundsPyramid* pyramid, const Ray& rayWS,
                                 double iso, double tMin = 0.0,
                                 double tMax = std::numeric_limits<double>::infinity(),
                                 const RootOptions& opt = {});

/// Blinn–Phong shading parameters (two-sided; the light is given in view space).
struct Shading {
    glm::dvec3 surfaceColor{0.85, 0.55, 0.25};
    glm::dvec3 backgroundColor{0.08, 0.09, 0.11};
    glm::dvec3 lightDirView{-0.4, 0.5, 1.0}; ///< towards the light, view space (x right, y up, z back)
    double ambient = 0.15;
    double diffuse = 0.75;
    double specular = 0.35;
    double shininess = 40.0;
};

/// Shade one hit as seen along `viewDirWS` (the ray direction) with the camera's frame.
glm::dvec3 shadeBlinnPhong(const Shading& s, const Camera& cam, const glm::dvec3& normalWS, const glm::dvec3& viewDirWS);

struct RenderImage {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;   ///< row 0 = top
    std::vector<float> depth;         ///< hit distance, +inf where no hit; row 0 = top
    std::int64_t hitCount() const;
};

/// Renders the first isosurface hit of every pixel. Parallel over rows; progress "reference".
RenderImage renderReference(const CoefficientGrid& grid, const BoundsPyramid* pyramid, const Camera& cam, int width,
                            int height, double iso, const Shading& shading = {}, Interrupter* intr = nullptr);

} // namespace polyiso
