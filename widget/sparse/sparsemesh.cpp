#include "sparse/sparsemesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace polyiso {

void SparseMeshField::coefficientPlane(int sk, int i0, int i1, int j0, int j1, double* out) const
{
    // Stored index s lies in the apron of brick s / B and, when s % B < 2, of the brick before.
    const int B = m_grid.brickCells();
    const glm::ivec3 bd = m_grid.brickDims();
    const int edge = m_grid.slotEdge();
    const auto& slots = m_grid.indirection();
    const auto& atlas = m_grid.atlas();
    auto candidates = [&](int s, int n, int c[2]) {
        c[0] = std::min(s / B, n - 1);
        c[1] = s - (c[0] - 1) * B < B + 2 && c[0] > 0 ? c[0] - 1 : -1;
    };
    int bz[2];
    candidates(sk, bd.z, bz);
    for (int j = j0; j < j1; ++j) {
        int by[2];
        candidates(j, bd.y, by);
        for (int i = i0; i < i1; ++i, ++out) {
            int bx[2];
            candidates(i, bd.x, bx);
            double v = 0.0;
            for (int combo = 0; combo < 8; ++combo) {
                const int x = bx[combo & 1], y = by[(combo >> 1) & 1], z = bz[(combo >> 2) & 1];
                if (x < 0 || y < 0 || z < 0)
                    continue;
                const std::int32_t slot = slots[std::size_t(m_grid.brickIndex({x, y, z}))];
                if (slot < 0)
                    continue;
                const std::size_t li = std::size_t(i - x * B) + std::size_t(edge) * (std::size_t(j - y * B) + std::size_t(edge) * std::size_t(sk - z * B));
                v = atlas[std::size_t(slot) * std::size_t(edge) * edge * edge + li];
                break;
            }
            *out = v;
        }
    }
}

bool SparseMeshField::touchesStored(const glm::dvec3& s) const
{
    const glm::ivec3 dims = m_grid.dims();
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        const double sa = std::clamp(s[a], 0.0, double(dims[a]));
        hi[a] = std::clamp(int(std::floor(sa)), 0, dims[a] - 1);
        lo[a] = sa == double(hi[a]) && hi[a] > 0 ? hi[a] - 1 : hi[a];
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
            for (int x = lo[0]; x <= hi[0]; ++x)
                if (m_grid.kind(m_grid.brickOfCell({x, y, z})) == BrickKind::Stored)
                    return true;
    return false;
}

double SparseMeshField::substitute(const glm::dvec3& s, double iso) const
{
    glm::dvec3 u;
    const glm::ivec3 brick = m_grid.brickOfCell(cellOfGridPoint(m_grid.dims(), s, u));
    const glm::dvec2 b = m_grid.brickBounds(brick);
    if (m_grid.kind(brick) == BrickKind::Constant)
        return b.x;
    return b.y < iso ? b.y : b.x; // an empty brick is wholly on one side
}

glm::dvec2 SparseMeshField::valueBound() const
{
    glm::dvec2 r(std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity());
    const glm::ivec3 bd = m_grid.brickDims();
    for (int z = 0; z < bd.z; ++z)
        for (int y = 0; y < bd.y; ++y)
            for (int x = 0; x < bd.x; ++x) {
                const glm::dvec2 b = m_grid.brickBounds({x, y, z});
                r.x = std::min(r.x, b.x);
                r.y = std::max(r.y, b.y);
            }
    return r;
}

MeshResult extractMesh(const SparseGrid& grid, const MeshOptions& opt, Interrupter* intr)
{
    if (!grid.covers(opt.isovalue)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "isovalue %.6g is outside the range [%.6g, %.6g] the sparse grid was bricked for",
                      opt.isovalue, grid.valueRange().x, grid.valueRange().y);
        throw InputError(buf);
    }
    return extractMesh(SparseMeshField(grid), opt, intr);
}

} // namespace polyiso
