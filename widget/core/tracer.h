// The CPU reference tracer: double precision, multithreaded, cell-by-cell exact root finding.
// It is the oracle for every rendered frame; slow is fine, correct is the point.
#pragma once

#include "core/bounds.h"
#include "core/bspline.h"
#include "core/camera.h"
#include "core/ray.h"
#include "core/roots.h"

#include <glm/glm.hpp>

#include <algorithm>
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

/// The cell walk of the reference tracer over any coefficient store: first crossing of g = iso
/// along `rayWS` within `spec`'s box and [tMin, tMax]. `fetch(cell, c)` fills the cell's 27
/// coefficients and returns false to skip the cell (bounds that exclude iso, a cell not stored);
/// cells whose Bernstein bounds exclude iso are skipped, the rest get firstRootBernstein.
template <class Fetch>
std::optional<Hit> traceFirstHitCells(const GridSpec& spec, const Ray& rayWS, double iso, double tMin, double tMax,
                                      const RootOptions& opt, Fetch&& fetch)
{
    double t0, t1;
    if (!intersectBox(rayWS, spec.box, tMin, tMax, t0, t1))
        return std::nullopt;
    const glm::dvec3 h = spec.cellSizeWS();
    Ray rayGS{spec.worldToGrid(rayWS.origin), rayWS.dir / h};
    CellDDA dda(rayGS, spec.dims, t0, t1);
    CellSpan span;
    double c[27], bern[27], poly[7];
    while (dda.next(span)) {
        if (!(span.tOut > span.tIn) || !fetch(span.cell, c))
            continue;
        cellBernstein27(c, bern);
        const auto mm = std::minmax_element(bern, bern + 27);
        if (iso < *mm.first || iso > *mm.second)
            continue;
        const glm::dvec3 cell(span.cell);
        const glm::dvec3 uIn = rayGS.at(span.tIn) - cell;
        const glm::dvec3 uOut = rayGS.at(span.tOut) - cell;
        rayCellBernstein(c, uIn, uOut, poly);
        for (double& v : poly)
            v -= iso;
        const double tau = firstRootBernstein(poly, kRayPolyDegree, opt);
        if (tau < 0.0)
            continue;
        Hit hit;
        hit.t = span.tIn + tau * (span.tOut - span.tIn);
        hit.positionWS = rayWS.at(hit.t);
        const glm::dvec3 u = uIn + tau * (uOut - uIn);
        hit.value = evalCell27(c, u);
        hit.gradientWS = gradCell27<double>(c, u) / h;
        const double len = glm::length(hit.gradientWS);
        hit.normalWS = len > 0.0 ? hit.gradientWS / len : -glm::normalize(rayWS.dir);
        return hit;
    }
    return std::nullopt;
}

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
