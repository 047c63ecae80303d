// What the ray caster puts on the GPU, computed without GL: the one memory model (bytes per
// texture, used by the Renderer's budget checks, SparseGrid::gpuBytes, the sparse builders and
// PolyIsoWidget::estimatedGpuBytes), the sparse brick atlas layout, and the texel arrays of the
// sparse upload (atlas coefficients in float or half, per-cell Bernstein ranges rounded outward
// to half with their sub-brick mip levels, the per-brick slot table and the bounds pyramid).
// gl::Renderer only allocates textures of these sizes and uploads these arrays.
#pragma once

#include "core/bounds.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace polyiso {

class SparseGrid;

/// GPU bytes a grid may take when no budget is set (gl::Renderer, PolyIsoWidget): 4 GiB.
inline constexpr std::int64_t kDefaultGpuBudget = std::int64_t(4) << 30;

namespace gpu {

// Bytes per texel of each texture the renderer holds.
inline constexpr int kCoefficientBytes = 4;      ///< R32F coefficient (dense texture or atlas)
inline constexpr int kHalfCoefficientBytes = 2;  ///< R16F coefficient (half-float atlas)
inline constexpr int kDenseCellRangeBytes = 8;   ///< RG32F Bernstein range per cell (dense, Exact)
inline constexpr int kSparseCellRangeBytes = 4;  ///< RG16F Bernstein range per cell (sparse slotsPerAxis)
inline constexpr int kPyramidTexelBytes = 8;     ///< RG32F (min, max) per pyramid brick
inline constexpr int kBrickSlotBytes = 8;        ///< RG32F (slot, constant) per sparse brick
inline constexpr int kPaperMonomialBytes = 27 * 4; ///< PaperMarch: 27 floats per cell
inline constexpr int kFramebufferPixelBytes = 4 + 4 + 4; ///< RGBA8 colour, R32F hit t, D32F depth
/// Cells per edge of the dense pyramid's level-0 bricks (BoundsPyramid::build's default).
inline constexpr int kDenseBaseBrick = 2;
/// Sub-brick mip levels of the sparse cell ranges at most: 2^3 and 4^3 cells (the dense
/// pyramid's first two levels), which the traversal skips inside a stored brick.
inline constexpr int kMaxSubBrickLevels = 2;

/// Pyramid texels (bricks over all levels) for a level 0 of `level0Dims` bricks.
std::int64_t pyramidTexels(const glm::ivec3& level0Dims);

/// The dense grid as the renderer holds it: (N+2)^3 R32F coefficients, the RG32F per-cell
/// ranges (Exact), the pyramid over bricks of kDenseBaseBrick cells, the PaperMarch monomials.
struct DenseGpuBytes {
    std::int64_t coefficients = 0;
    std::int64_t cellBounds = 0;
    std::int64_t pyramid = 0;
    std::int64_t paperMonomials = 0;
    /// Exact mode's textures (everything but the PaperMarch monomials).
    std::int64_t exact() const { return coefficients + cellBounds + pyramid; }
    std::int64_t total() const { return exact() + paperMonomials; }
};
DenseGpuBytes denseGpuBytes(const glm::ivec3& cellDims, int baseBrick = kDenseBaseBrick);
/// The (N+2)^3 R32F coefficient texture of a grid of `cellDims` cells.
std::int64_t denseCoefficientBytes(const glm::ivec3& cellDims);
/// PaperMarch's 27 floats per cell.
std::int64_t paperMonomialBytes(const glm::ivec3& cellDims);

/// Sub-brick mip levels of the cell ranges of a stored brick of B^3 cells: halvings while B
/// stays divisible, at most kMaxSubBrickLevels.
int subBrickLevels(int brickCells);
/// RG16F cell-range bytes per stored brick: B^3 cells plus the sub-brick levels.
std::int64_t cellRangeBytesPerSlot(int brickCells);
/// Atlas coefficients and cell ranges of one stored brick ((B+2)^3 coefficients).
std::int64_t sparseSlotBytes(int brickCells, bool halfFloat = false);
/// What a sparse grid holds per brick, stored or not: the slot table and the bounds pyramid
/// whose level 0 is the bricks.
std::int64_t sparseBrickTableBytes(const glm::ivec3& brickDims);
/// A sparse grid of `slotsPerAxis` atlas slotsPerAxis (stored bricks, or the whole atlas layout with its
/// padding) in bricks of B^3 cells, `brickDims` bricks per axis.
struct SparseGpuBytes {
    std::int64_t atlas = 0;
    std::int64_t cellBounds = 0;
    std::int64_t pyramid = 0;
    std::int64_t brickSlots = 0;
    std::int64_t total() const { return atlas + cellBounds + pyramid + brickSlots; }
};
SparseGpuBytes sparseGpuBytes(std::int64_t slotCount, int brickCells, const glm::ivec3& brickDims, bool halfFloat = false);

/// Stored bricks laid out in a 3D texture close to a cube, each axis within max3DTextureSize
/// texels. Slot s sits at (s % slotsPerAxis.x, (s / slotsPerAxis.x) % slotsPerAxis.y, s / (slotsPerAxis.x slotsPerAxis.y)).
struct AtlasLayout {
    glm::ivec3 slotsPerAxis{1};  ///< slotsPerAxis per axis
    int slotEdge = 0;     ///< coefficients per slot edge (B + 2)
    bool fits = false;    ///< false: the stored bricks do not fit the texture size limit
    std::int64_t slotCount() const { return std::int64_t(slotsPerAxis.x) * slotsPerAxis.y * slotsPerAxis.z; }
    glm::ivec3 texels() const { return slotsPerAxis * slotEdge; }
    glm::ivec3 slotOrigin(std::int64_t s) const
    {
        return glm::ivec3(int(s % slotsPerAxis.x), int((s / slotsPerAxis.x) % slotsPerAxis.y), int(s / (std::int64_t(slotsPerAxis.x) * slotsPerAxis.y)));
    }
};
AtlasLayout atlasLayout(std::int64_t storedBricks, int slotEdge, int max3DTextureSize);

// IEEE half floats (bit patterns, as GL_HALF_FLOAT uploads them).
inline constexpr std::uint16_t kHalfPosInf = 0x7c00;
inline constexpr std::uint16_t kHalfNegInf = 0xfc00;
/// Nearest half (round to nearest, glm::packHalf1x16 of the float).
std::uint16_t toHalf(double v);
double halfValue(std::uint16_t h);
/// Largest half <= v / smallest half >= v (infinities at the ends; NaN stays NaN).
std::uint16_t halfBelow(double v);
std::uint16_t halfAbove(double v);

/// Level 0 of the sparse bounds pyramid: one range per brick, x fastest. Stored bricks get
/// their bounds widened by halfError (the half atlas' error bound, 0 for float) and rounded
/// outward to float, constant bricks their exact value rounded outward, empty bricks the
/// empty range (FLT_MAX, -FLT_MAX) so that the traversal skips them. Coarser levels merge 2x2x2.
BoundsPyramid sparsePyramid(const SparseGrid& grid, double halfError);
/// Per brick (x fastest) the RG32F texel of the slot table: (slot, 0) for a stored brick,
/// (-2, value) for a constant one, (-1, NaN) for an empty one.
std::vector<glm::vec2> brickSlotTexels(const SparseGrid& grid);

/// The pyramid's levels back to back, as the shader's buffer texture and uniforms read them.
struct PyramidTexels {
    std::vector<glm::vec2> texels;
    std::vector<glm::ivec3> levelDims;
    std::vector<int> levelOffset; ///< first texel of each level
    std::vector<int> levelBrick;  ///< cells per brick edge of each level
};
PyramidTexels flattenPyramid(const BoundsPyramid& pyramid);

/// The atlas texels of a sparse grid in `layout` and, computed from the coefficients as
/// uploaded (float or half), each stored cell's Bernstein range rounded outward to half, so that
/// the one-fetch cell test stays exact; cells outside the grid (edge bricks, unused slotsPerAxis) get
/// the empty range (+inf, -inf). cellRanges[l] is mip level l (B / 2^l cells per slot edge):
/// min of the mins, max of the maxes of level l - 1 (exact on half values).
struct SparseAtlasTexels {
    bool halfFloat = false;
    std::vector<float> atlasFloat;         ///< layout.texels() R32F texels (halfFloat false)
    std::vector<std::uint16_t> atlasHalf;  ///< R16F texels (halfFloat true)
    std::vector<std::vector<std::uint16_t>> cellRanges; ///< RG16F, levels 0..subBrickLevels(B)
    std::vector<glm::ivec3> cellRangeDims; ///< texels per axis of each level
};
SparseAtlasTexels sparseAtlasTexels(const SparseGrid& grid, const AtlasLayout& layout, bool halfFloat);

} // namespace gpu
} // namespace polyiso
