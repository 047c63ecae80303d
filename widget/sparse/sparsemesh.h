// Meshing a sparse bricked grid: the stored bricks give the same coefficients as the
// dense grid, so the mesh is the dense grid's; empty and constant bricks only say which side of
// the isovalue they are on.
#pragma once

#include "core/mesher.h"
#include "sparse/sparsegrid.h"

namespace polyiso {

class SparseMeshField : public MeshField {
public:
    explicit SparseMeshField(const SparseGrid& grid) : m_grid(grid) {}
    const GridSpec& grid() const override { return m_grid.grid(); }
    void coefficientPlane(int sk, int i0, int i1, int j0, int j1, double* out) const override;
    bool cellCoefficients(const glm::ivec3& cell, double c[27]) const override { return m_grid.cellCoefficients(cell, c); }
    bool complete() const override { return m_grid.storedCount() == m_grid.brickCount(); }
    double substitute(const glm::dvec3& sGS, double iso) const override;
    bool touchesStored(const glm::dvec3& sGS) const override;
    glm::dvec2 valueBound() const override;

private:
    const SparseGrid& m_grid;
};

/// The isosurface of a sparse grid; throws InputError when the grid was not bricked for the
/// isovalue (SparseGrid::covers), besides extractMesh's own errors.
MeshResult extractMesh(const SparseGrid& grid, const MeshOptions& opt, Interrupter* intr = nullptr);

} // namespace polyiso
