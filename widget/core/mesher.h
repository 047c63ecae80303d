// Isosurface meshes that lie on the spline: marching cubes on a lattice of points
// aligned with the spline's cells, every vertex the exact root of g = iso on its lattice edge.
//
// Along a lattice edge the other two grid coordinates are fixed, so g restricted to the edge is
// one quadratic (an edge never straddles a spline cell: the lattice holds every cell face, k
// points per cell edge, plus the region's faces). Its three B-spline coefficients come from the
// separable collapse of the cell's 27 coefficients; a safeguarded Newton iteration on the
// bracket [u_a, u_b] (bisection whenever a step leaves it) finds the root, so every vertex is on
// g = iso to rounding, and its normal is the analytic gradient there.
//
// Topology: each cube is triangulated from the boundary of its inside region on the cube faces
// (the loops of face segments, fan-triangulated), which makes the mesh manifold and closed
// wherever the surface stays inside the region, open along the region (domain or clip) faces.
// A face whose diagonal corners are inside (the ambiguous case) is decided by the spline's value
// at the face centre, the same for both cubes that share it. Triangles are oriented with their
// normals (and the vertex normals) pointing out of the inside. What the corners cannot see is
// checked against the exact spline: an edge whose quadratic crosses twice between equal corner
// signs, a face or cube whose Bernstein control net straddles iso with equal corner signs and a
// point of the other sign inside (found by subdivision). Such cubes are the ones where the mesh
// and the exact surface disagree in topology; by default the lattice is refined (k = 1, 2, 4)
// until there are none, so thin shells and narrow necks that the ray caster shows stay
// connected, and the cubes left are reported.
#pragma once

#include "core/bspline.h"
#include "core/types.h"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace polyiso {

/// The coefficient store a mesh is extracted from (dense grid, sparse bricks). Thread-safe reads.
class MeshField {
public:
    virtual ~MeshField() = default;
    virtual const GridSpec& grid() const = 0;
    /// Stored coefficients [i0, i1) x [j0, j1) of plane sk (stored indices, 0 .. dims + 1) into
    /// `out`, x fastest. Coefficients that no stored cell uses may be any finite value.
    virtual void coefficientPlane(int sk, int i0, int i1, int j0, int j1, double* out) const = 0;
    /// Plane sk as stored (x fastest from stored index 0, rows `rowStride` apart), or null when
    /// the store has no such array (then the mesher copies planes with coefficientPlane).
    virtual const double* storedPlane(int sk, std::size_t& rowStride) const
    {
        (void)sk;
        rowStride = 0;
        return nullptr;
    }
    /// The 27 coefficients of a cell; false when the cell is not stored.
    virtual bool cellCoefficients(const glm::ivec3& cell, double c[27]) const = 0;
    /// True when every cell is stored (then substitute() is never called).
    virtual bool complete() const = 0;
    /// For a grid point that no stored cell touches: a value on the same side of `iso` as g
    /// there (g's own value is not stored).
    virtual double substitute(const glm::dvec3& sGS, double iso) const = 0;
    /// Touches a stored cell (its value comes from stored coefficients)?
    virtual bool touchesStored(const glm::dvec3& sGS) const = 0;
    /// A bound [min, max] of g over the domain.
    virtual glm::dvec2 valueBound() const = 0;
};

/// The dense coefficient grid as a MeshField.
class DenseMeshField : public MeshField {
public:
    explicit DenseMeshField(const CoefficientGrid& grid) : m_grid(grid) {}
    const GridSpec& grid() const override { return m_grid.grid(); }
    void coefficientPlane(int sk, int i0, int i1, int j0, int j1, double* out) const override;
    const double* storedPlane(int sk, std::size_t& rowStride) const override;
    bool cellCoefficients(const glm::ivec3& cell, double c[27]) const override;
    bool complete() const override { return true; }
    double substitute(const glm::dvec3&, double iso) const override { return iso; }
    bool touchesStored(const glm::dvec3&) const override { return true; }
    glm::dvec2 valueBound() const override { return m_grid.coefficientRange(); }

private:
    const CoefficientGrid& m_grid;
};

/// Which side of the isosurface is "inside": the triangles and normals face away from it.
enum class MeshInside {
    Auto,  ///< the side that does not touch most of the region's boundary (the outside does)
    Below, ///< g < iso is inside (normals along grad g): a distance-like field, x^2+y^2+z^2
    Above  ///< g > iso is inside (normals along -grad g): densities, CT
};

struct MeshOptions {
    double isovalue = 0.0;
    /// Mesh only this world box (intersected with the domain); the mesh is cut at its faces.
    std::optional<Box3> regionWS;
    MeshInside inside = MeshInside::Auto;
    /// Lattice steps per cell edge, in [1, 8]; 0 = automatic: 1, then 2 and 4 while cubes disagree
    /// with the exact surface in topology, each step kept only if it cuts their number by 4 or
    /// more (it does for thin shells; a surface tangent to a cell face stays tangent to the
    /// lattice) and the lattice stays under maxAutoLatticePoints.
    int refine = 0;
    std::int64_t maxAutoLatticePoints = std::int64_t(1) << 26;
    /// > 0: after extraction, split every edge whose chord strays from the surface by more than
    /// this (world units) with a vertex on the surface, halving each edge at most chordDepth
    /// times (refineChords, meshrefine.h): the mesh's distance to the surface falls where it is
    /// curved, with vertices only there. 0 = off.
    double chordTolerance = 0.0;
    int chordDepth = 6;
};

/// An indexed triangle mesh in world space (floats, as written to files).
struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;      ///< unit, pointing out of the inside
    std::vector<std::uint32_t> indices;  ///< 3 per triangle, counter-clockwise seen from outside
    std::size_t vertexCount() const { return positions.size(); }
    std::size_t triangleCount() const { return indices.size() / 3; }
};

/// What chord refinement (MeshOptions::chordTolerance, meshrefine.h) did.
struct ChordRefineReport {
    std::int64_t splitEdges = 0;   ///< edges (and pieces of edges) given a vertex on the surface
    std::int64_t keptEdges = 0;    ///< over the tolerance, but no root near the midpoint: kept whole
    std::int64_t limitedEdges = 0; ///< over the tolerance after chordDepth halvings
    /// No edge was left over the tolerance by the depth limit.
    bool converged() const { return limitedEdges == 0; }
    double maxResidual = 0.0;      ///< max |g(v) - iso| at the new (float) vertex positions (to first order in their rounding)
};

struct MeshReport {
    int refine = 1;              ///< lattice steps per cell edge used
    bool insideAbove = false;    ///< the inside side used (Auto resolved)
    double maxResidual = 0.0;    ///< max |g(v) - iso| at the (float) vertex positions
    /// Lattice cubes where the mesh and the exact surface disagree in topology (hidden double
    /// crossings on an edge, hidden curves on a face, hidden components in a cube).
    std::int64_t topologyCubes = 0;
    /// Cubes whose control net straddles iso but where subdivision found no point of the other
    /// sign before its depth limit (neither proven nor ruled out; not counted above).
    std::int64_t unresolvedCubes = 0;
    std::vector<glm::ivec3> topologyCells; ///< spline cells of the first 256 such cubes
    std::int64_t topologyCubesAtRefine1 = -1; ///< with refine = 0: the count at k = 1
    ChordRefineReport chords;                 ///< with chordTolerance > 0
    double ms = 0.0;
};

struct MeshResult {
    Mesh mesh;
    MeshReport report;
};

/// Extracts the isosurface g = opt.isovalue. Parallel over slabs; progress stage "mesh".
/// Throws InputError (isovalue outside the field's range, empty surface, bad options, a region
/// outside the domain, more than 2^32 - 1 vertices) and BuildCancelled.
MeshResult extractMesh(const MeshField& field, const MeshOptions& opt, Interrupter* intr = nullptr);
inline MeshResult extractMesh(const CoefficientGrid& grid, const MeshOptions& opt, Interrupter* intr = nullptr)
{
    return extractMesh(DenseMeshField(grid), opt, intr);
}

} // namespace polyiso
