// Rays, ray/box intersection and a 3D DDA over the cells of a grid (grid space).
#pragma once

#include <glm/glm.hpp>

#include "core/types.h"

namespace polyiso {

struct Ray {
    glm::dvec3 origin{0.0};
    glm::dvec3 dir{0.0, 0.0, -1.0}; ///< need not be normalised; t is in units of |dir|
    glm::dvec3 at(double t) const { return origin + t * dir; }
};

/// Slab test. On a hit, [tEnter, tExit] is the parameter range inside the (closed) box,
/// clipped to [tMin, tMax]. Direction components that are exactly zero are handled (the ray
/// is inside the slab or misses). Returns false for a miss or an empty range.
bool intersectBox(const Ray& ray, const Box3& box, double tMin, double tMax, double& tEnter, double& tExit);

/// One step of the DDA: the cell and the ray parameter range inside it.
struct CellSpan {
    glm::ivec3 cell{0};
    double tIn = 0.0;
    double tOut = 0.0;
};

/// Amanatides–Woo traversal of the cells [0,dims) crossed by a grid-space ray on [t0, t1]
/// (t0/t1 normally from intersectBox on the grid box). Visits cells in order; a ray exactly on
/// a cell face is assigned to the cell above (floor convention); ties step x before y before z,
/// producing zero-length spans that callers may skip. Never loops more than the sum of dims
/// plus 3 steps.
class CellDDA {
public:
    CellDDA(const Ray& rayGS, const glm::ivec3& dims, double t0, double t1);
    /// Fills the next span; false when the traversal is done.
    bool next(CellSpan& span);

private:
    glm::ivec3 m_dims;
    glm::ivec3 m_cell{0};
    glm::ivec3 m_step{0};
    glm::dvec3 m_tMax{0.0};
    glm::dvec3 m_tDelta{0.0};
    glm::dvec3 m_origin{0.0};
    glm::dvec3 m_dir{0.0};
    double m_t = 0.0;
    double m_t1 = 0.0;
    int m_budget = 0;
    bool m_done = false;
};

} // namespace polyiso
