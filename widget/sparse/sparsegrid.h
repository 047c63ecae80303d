// Sparse bricked coefficient grids: the coefficient grid split into bricks of B^3
// cells, each stored with the one-coefficient apron its cells need ((B+2)^3 coefficients), and
// only the bricks that the scene's range of interest needs are kept.
//
// A brick is *stored* iff it is not constant and either its Bernstein bounds [min, max] (the
// exact double-precision hull of g over the brick's cells, valid for every isovalue) intersect
// the range of interest, or a visible slice plane crosses the brick's world box. A brick whose
// control points are all equal is *constant*: g is exactly that value on the whole brick, so
// only the value is kept. Every other brick is *empty*: g never enters the range there, so no
// isosurface of an isovalue in the range can cross it and it is not stored at all.
//
// Inside stored bricks evaluation reads the same 27 double coefficients as the dense grid, so
// values and gradients are bit-identical to CoefficientGrid::evalGS / gradGS.
//
// Layout (mirrored by the GPU atlas): bricks are indexed b = bx + Bx (by + By bz), x fastest;
// brick (bx,by,bz) covers cells [bx B, min(bx B + B, N)) per axis and holds the stored
// coefficients (dense indices) [bx B, bx B + B + 2) per axis; slot-local index li + (B+2)(lj +
// (B+2) lk). Edge bricks are padded by repeating the last coefficient (never read by a cell).
#pragma once

#include "core/bspline.h"
#include "core/tracer.h"
#include "core/types.h"
#include "sparse/gpulayout.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace polyiso {

/// A plane n . x = offset in world space (a visible slice); the bricks it crosses are kept.
struct SlicePlaneWS {
    glm::dvec3 normalWS{0.0, 0.0, 1.0};
    double offset = 0.0;
};

/// What the scene needs: the isovalues in use, widened to a user-set isovalue range so that the
/// isovalue can move freely inside it without re-bricking, and the visible slices.
struct RangeOfInterest {
    std::vector<double> isovalues;   ///< opaque and transparent isovalues in use
    glm::dvec2 isoRange{0.0, -1.0};  ///< user range [lo, hi]; ignored when lo > hi (empty)
    std::vector<SlicePlaneWS> slices;

    /// The value interval [lo, hi] that kept bricks must be able to reach: the hull of the
    /// isovalues and isoRange. Returns lo > hi when neither is set.
    glm::dvec2 valueRange() const;
    /// True if `iso` lies inside valueRange() (the isovalue can be drawn without re-bricking).
    bool covers(double iso) const;
};

struct SparseOptions {
    int brickCells = 8;           ///< cells per brick edge, in [1, 64]
    /// GPU bytes (SparseGrid::gpuBytes(): float atlas, cell ranges, slot table, pyramid) the
    /// sparse grid may take; 0 = no limit. build() throws InputError with the numbers when
    /// the kept bricks exceed it.
    std::int64_t memoryBudget = 0;
};

/// How one brick is represented.
enum class BrickKind : std::int8_t {
    Empty,    ///< not stored: g stays outside the range of interest on the brick
    Constant, ///< not stored: g is exactly constantValue() on the brick
    Stored    ///< (B+2)^3 coefficients in the atlas
};

class SparseGrid {
public:
    /// Slot value in indirection() for an empty brick.
    static constexpr std::int32_t kEmptySlot = -1;
    /// Slot value in indirection() for a constant brick.
    static constexpr std::int32_t kConstantSlot = -2;

    SparseGrid() = default;

    /// Everything a SparseGrid holds, for builders that brick without a dense grid
    /// (buildSparse). fromParts() checks that the sizes agree and throws InputError otherwise.
    struct Parts {
        GridSpec grid;
        int brickCells = 8;
        glm::dvec2 valueRange{0.0, -1.0};
        std::vector<glm::dvec2> bounds;      ///< per brick (x fastest)
        std::vector<BrickKind> kinds;        ///< per brick
        std::vector<std::int64_t> slotBricks; ///< per slot: its brick (distinct, each kinds[] == Stored)
        std::vector<double> atlas;           ///< slotEdge()^3 per slot
    };
    static SparseGrid fromParts(Parts parts);

    /// Splits `dense` into bricks and keeps those that `roi` needs. Parallel; stage "bricks".
    /// Throws InputError when the options are invalid or the budget is exceeded.
    static SparseGrid build(const CoefficientGrid& dense, const RangeOfInterest& roi, const SparseOptions& opt = {},
                            Interrupter* intr = nullptr);

    const GridSpec& grid() const { return m_grid; }
    glm::ivec3 dims() const { return m_grid.dims; }
    int brickCells() const { return m_brick; }
    /// Coefficients per brick edge in the atlas (brickCells + 2).
    int slotEdge() const { return m_brick + 2; }
    /// Bricks per axis.
    glm::ivec3 brickDims() const { return m_brickDims; }
    std::int64_t brickCount() const { return std::int64_t(m_brickDims.x) * m_brickDims.y * m_brickDims.z; }
    std::int64_t storedCount() const { return std::int64_t(m_slotBrick.size()); }
    std::int64_t constantCount() const { return m_constantCount; }
    /// The value interval the grid was bricked for (RangeOfInterest::valueRange()).
    glm::dvec2 valueRange() const { return m_valueRange; }
    /// True if `iso` can be drawn from this grid; false means re-brick with a new range.
    bool covers(double iso) const { return m_valueRange.x <= iso && iso <= m_valueRange.y; }
    /// True if the axis-aligned slice at world position `positionWS` along `axis` (0/1/2 = x/y/z)
    /// crosses only stored or constant bricks: it can be drawn from this grid. The same closed-box
    /// test that keeps the bricks of a slice in the range of interest.
    bool coversSlice(int axis, double positionWS) const;

    /// Linear brick index of brick (bx,by,bz).
    std::int64_t brickIndex(const glm::ivec3& b) const
    {
        return b.x + std::int64_t(m_brickDims.x) * (b.y + std::int64_t(m_brickDims.y) * b.z);
    }
    BrickKind kind(const glm::ivec3& brick) const;
    /// Exact Bernstein bounds [min, max] of g over the brick's cells (every brick, stored or not).
    glm::dvec2 brickBounds(const glm::ivec3& brick) const { return m_bounds[std::size_t(brickIndex(brick))]; }
    /// Value of a constant brick (its bounds' min = max).
    double constantValue(const glm::ivec3& brick) const { return brickBounds(brick).x; }
    /// Per brick: atlas slot (>= 0), kEmptySlot or kConstantSlot. x fastest.
    const std::vector<std::int32_t>& indirection() const { return m_slot; }
    /// Per slot: the linear brick index it holds.
    const std::vector<std::int64_t>& slotBricks() const { return m_slotBrick; }
    /// The stored coefficients, slotEdge()^3 doubles per slot, slot after slot.
    const std::vector<double>& atlas() const { return m_atlas; }

    /// Brick containing a cell.
    glm::ivec3 brickOfCell(const glm::ivec3& cell) const { return cell / m_brick; }
    /// Gathers the 27 coefficients of a cell of a stored brick (same order as the dense grid).
    /// Returns false when the cell's brick is not stored.
    bool cellCoefficients(const glm::ivec3& cell, double c[27]) const;
    /// Spline value at a grid-space point (clamped into the domain, as the dense grid does):
    /// identical to the dense grid in stored bricks, the exact constant in constant bricks,
    /// NaN in empty bricks (the field is there but outside the range of interest).
    double evalGS(const glm::dvec3& sGS) const;
    /// Gradient with respect to grid coordinates (zero in constant bricks, NaN in empty ones).
    glm::dvec3 gradGS(const glm::dvec3& sGS) const;
    double evalWS(const glm::dvec3& pWS) const { return evalGS(m_grid.worldToGrid(pWS)); }

    /// GPU bytes of the sparse grid as the Exact renderer holds it (gpu::sparseGpuBytes): the
    /// float atlas and cell ranges (gpu::sparseSlotBytes() per stored brick), the slot table and
    /// the pyramid; the atlas layout's unused slots (a few, gpu::atlasLayout) left out.
    std::int64_t gpuBytes() const;
    /// The same with the atlas in half precision (Renderer's SparseUpload::halfFloat).
    std::int64_t gpuBytesHalf() const;
    /// The float atlas alone (the coefficients).
    std::int64_t coefficientBytes() const { return std::int64_t(m_atlas.size()) * 4; }
    /// Largest |c - half(c)| over the stored coefficients (IEEE half, round to nearest). Since
    /// the B-spline weights are non-negative and sum to 1, it bounds |g - g_half| everywhere in
    /// the stored bricks. Infinity if a coefficient overflows half (|c| > 65504).
    double halfFloatError() const;
    /// GPU bytes of the dense grid as the Exact renderer holds it (gpu::denseGpuBytes().exact()):
    /// the (N+2)^3 R32F coefficients, an RG32F range per cell and the pyramid.
    std::int64_t denseGpuBytes() const;
    /// The dense (N+2)^3 R32F coefficient texture alone.
    std::int64_t denseCoefficientBytes() const;
    /// The atlas in float, slot after slot (what the GPU atlas holds).
    std::vector<float> atlasFloat() const;

private:
    GridSpec m_grid;
    int m_brick = 8;
    glm::ivec3 m_brickDims{0};
    glm::dvec2 m_valueRange{0.0, -1.0};
    std::int64_t m_constantCount = 0;
    std::vector<glm::dvec2> m_bounds;
    std::vector<std::int32_t> m_slot;
    std::vector<std::int64_t> m_slotBrick;
    std::vector<double> m_atlas;
};

/// First crossing of g = iso along a world ray through the stored bricks of `grid` (the
/// reference tracer's cell walk, reading the stored coefficients, which equal the dense ones).
/// Empty bricks cannot hold a covered isovalue; constant bricks have no defined normal and are
/// skipped. For picking on a sparse grid.
std::optional<Hit> traceFirstHit(const SparseGrid& grid, const Ray& rayWS, double iso);

/// Throws InputError for a brick size outside [1, 64] cells or a slice of `roi` with a zero or
/// non-finite normal or offset.
void validateSparseRequest(const RangeOfInterest& roi, int brickCells);

/// True if the plane crosses (or touches) the world box [lo, hi]: the rule by which a visible
/// slice keeps a brick.
bool sliceCrossesBox(const SlicePlaneWS& plane, const glm::dvec3& lo, const glm::dvec3& hi);

/// Exact Bernstein bounds of g over cells [c0, c1) of a dense grid (double precision).
glm::dvec2 cellRangeBounds(const CoefficientGrid& dense, const glm::ivec3& c0, const glm::ivec3& c1);

} // namespace polyiso
