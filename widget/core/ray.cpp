#include "core/ray.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polyiso {

bool intersectBox(const Ray& ray, const Box3& box, double tMin, double tMax, double& tEnter, double& tExit)
{
    double t0 = tMin, t1 = tMax;
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin[a], d = ray.dir[a];
        if (d == 0.0) {
            if (o < box.lo[a] || o > box.hi[a])
                return false;
            continue;
        }
        double ta = (box.lo[a] - o) / d;
        double tb = (box.hi[a] - o) / d;
        if (ta > tb)
            std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1)
            return false;
    }
    if (!(t0 <= t1) || !std::isfinite(t0))
        return false;
    tEnter = t0;
    tExit = t1;
    return true;
}

CellDDA::CellDDA(const Ray& rayGS, const glm::ivec3& dims, double t0, double t1)
    : m_dims(dims), m_origin(rayGS.origin), m_dir(rayGS.dir), m_t(t0), m_t1(t1)
{
    m_budget = dims.x + dims.y + dims.z + 3;
    if (!(t0 <= t1) || !std::isfinite(t0) || !std::isfinite(t1)) {
        m_done = true;
        return;
    }
    // Locate the first cell at the entry point; clamp onto the grid because the
    // entry point may lie a rounding error outside it.
    const glm::dvec3 p = rayGS.at(t0);
    const double inf = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        const double d = rayGS.dir[a];
        int c = int(std::floor(p[a]));
        // On a face with the ray leaving towards lower cells, the cell below is the one crossed.
        if (d < 0.0 && double(c) == p[a])
            c -= 1;
        c = std::clamp(c, 0, dims[a] - 1);
        m_cell[a] = c;
        if (d > 0.0) {
            m_step[a] = 1;
            m_tDelta[a] = 1.0 / d;
            m_tMax[a] = (double(c + 1) - rayGS.origin[a]) / d;
        } else if (d < 0.0) {
            m_step[a] = -1;
            m_tDelta[a] = -1.0 / d;
            m_tMax[a] = (double(c) - rayGS.origin[a]) / d;
        } else {
            m_step[a] = 0;
            m_tDelta[a] = inf;
            m_tMax[a] = inf;
        }
    }
}

bool CellDDA::next(CellSpan& span)
{
    if (m_done || m_budget-- <= 0)
        return false;
    int axis = 0;
    if (m_tMax.y < m_tMax[axis])
        axis = 1;
    if (m_tMax.z < m_tMax[axis])
        axis = 2;
    const double tOut = std::min(m_tMax[axis], m_t1);
    span.cell = m_cell;
    span.tIn = m_t;
    span.tOut = std::max(tOut, m_t);
    m_t = span.tOut;
    if (m_tMax[axis] >= m_t1) {
        m_done = true;
        return true;
    }
    m_cell[axis] += m_step[axis];
    // Recompute from the cell index rather than accumulating tDelta: no drift on long rays.
    const int boundary = m_step[axis] > 0 ? m_cell[axis] + 1 : m_cell[axis];
    m_tMax[axis] = (double(boundary) - m_origin[axis]) / m_dir[axis];
    if (m_cell[axis] < 0 || m_cell[axis] >= m_dims[axis])
        m_done = true;
    return true;
}

} // namespace polyiso
