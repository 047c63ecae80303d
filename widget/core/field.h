// Field descriptions: a source of values anywhere (FieldSource), a regular grid over a box
// (GridSpec), and a sampled volume at cell centres (SampledField).
//
// Coordinate spaces: WS = world, GS = grid, where a point p has grid coordinates
// s = dims * (p - box.lo) / box.extent() per axis; cell j covers s in [j, j+1) and its centre
// (the sample position) is s = j + 1/2.
#pragma once

#include "core/types.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace polyiso {

/// A regular grid of cells over a world-space box (anisotropic dims and extents are normal).
struct GridSpec {
    glm::ivec3 dims{1};  ///< cells per axis, each in [1, kMaxCellsPerAxis]
    Box3 box;            ///< world-space domain; cells tile it exactly

    std::int64_t cellCount() const { return std::int64_t(dims.x) * dims.y * dims.z; }
    glm::dvec3 cellSizeWS() const { return box.extent() / glm::dvec3(dims); }
    glm::dvec3 worldToGrid(const glm::dvec3& pWS) const { return (pWS - box.lo) / cellSizeWS(); }
    glm::dvec3 gridToWorld(const glm::dvec3& sGS) const { return box.lo + sGS * cellSizeWS(); }
    /// World position of the centre of cell (i,j,k).
    glm::dvec3 cellCenterWS(int i, int j, int k) const { return gridToWorld(glm::dvec3(i, j, k) + 0.5); }

    /// Throws InputError unless dims and box are usable (at most `maxCells` cells in all:
    /// kMaxTotalCells for dense grids, kMaxSparseCells for sparse ones).
    void validate(std::int64_t maxCells = kMaxTotalCells) const;

    /// Grid over `box` with `cellsLongest` cells along its longest axis and, on the other axes,
    /// the cell count that keeps cells nearest to cubic (at least 1).
    static GridSpec fromLongestAxis(const Box3& box, int cellsLongest, std::int64_t maxCells = kMaxTotalCells);
};

/// A scalar field that can be evaluated anywhere in (and, if definedOutside(), around) its
/// domain. value() must be thread-safe: the core calls it from several threads at once.
class FieldSource {
public:
    virtual ~FieldSource() = default;
    /// Field value at a world-space point.
    virtual double value(const glm::dvec3& pWS) const = 0;
    /// Natural domain of the field (world space).
    virtual Box3 domain() const = 0;
    /// True if value() is meaningful on and slightly outside the domain box (analytic fields).
    /// The prefilter then uses exact values on the boundary faces; otherwise it extrapolates.
    virtual bool definedOutside() const { return false; }
    /// Suggested isovalue for this field.
    virtual double defaultIsovalue() const { return 0.0; }
    /// Short human-readable description ("analytic:sphere", a file name ...).
    virtual std::string description() const { return {}; }
};

/// A volume of samples at the cell centres of `grid` (x fastest, then y, then z).
/// This is what file readers produce and what the prefilter consumes.
struct SampledField {
    GridSpec grid;
    std::vector<float> values;
    /// Value at the boundary faces is known exactly (sampled from an analytic source): then
    /// `extendedValues` holds the extended (dims+2)^3 collocation samples, see bspline.h.
    std::vector<double> extendedValues;
    std::string description;

    float at(int i, int j, int k) const
    {
        return values[std::size_t(i) + std::size_t(grid.dims.x) * (std::size_t(j) + std::size_t(grid.dims.y) * std::size_t(k))];
    }
    /// Minimum and maximum of the samples (finite values only).
    glm::dvec2 valueRange() const;
    /// Throws InputError if the sample count does not match the grid or a value is not finite.
    void validate() const;
};

/// Replace NaN/Inf samples by the value of the nearest finite sample along the x line (then y,
/// then z if a whole line is non-finite; 0 if all are). Returns how many were replaced.
/// Policy used by every reader: a volume never reaches the prefilter with a non-finite value.
std::int64_t replaceNonFinite(SampledField& field);

/// Samples `source` on `grid`. If the source is definedOutside(), the extended collocation
/// samples (centres plus boundary faces) are filled too, so the spline matches the field
/// exactly on the domain faces. Parallel; progress stage "sampling".
SampledField sampleSource(const FieldSource& source, const GridSpec& grid, Interrupter* intr = nullptr);

/// A volume read on demand, block by block, at its native samples (the cell centres of grid()):
/// for volumes that are sparse in their file (OpenVDB trees), so that a sparse build never holds
/// the whole box. Implementations guarantee finite values and are thread-safe.
class BlockVolume {
public:
    virtual ~BlockVolume() = default;
    /// The sample grid (cell centres are the voxels).
    virtual GridSpec grid() const = 0;
    /// Samples of cells [lo, hi) (within the grid, lo < hi), x fastest, into `out`
    /// ((hi - lo).x * (hi - lo).y * (hi - lo).z floats).
    virtual void readBlock(const glm::ivec3& lo, const glm::ivec3& hi, float* out) const = 0;
    /// If every sample of cells [lo, hi) is known, without reading them, to equal one value,
    /// that value (e.g. a region no leaf of a VDB tree touches). Conservative: may return
    /// nothing for a uniform region, never a value for a region that is not uniform.
    virtual std::optional<float> uniformValue(const glm::ivec3& lo, const glm::ivec3& hi) const = 0;
    /// Where the volume's own 8^3 blocks start (an OpenVDB leaf, say): cells whose index is
    /// congruent to blockPhase() modulo 8 on every axis. Reads and uniformValue() queries aligned
    /// to them touch the fewest blocks.
    virtual glm::ivec3 blockPhase() const { return glm::ivec3(0); }
    /// Minimum and maximum of all samples.
    virtual glm::dvec2 valueRange() const = 0;
    /// `bins` equal bins over valueRange() of all samples (the counts sum to grid().cellCount()).
    virtual std::vector<std::int64_t> histogram(int bins) const = 0;
    virtual std::string description() const { return {}; }
};

/// Reads a whole BlockVolume into a SampledField (the dense path). Parallel; stage "reading".
SampledField readAllBlocks(const BlockVolume& blocks, Interrupter* intr = nullptr);

/// What a grid build starts from: an analytic/procedural source that can be sampled anywhere,
/// a volume of samples at its native resolution, or a volume read block by block. Exactly one
/// is set.
struct FieldInput {
    std::shared_ptr<const FieldSource> source;
    std::shared_ptr<const SampledField> volume;
    std::shared_ptr<const BlockVolume> blocks;
    /// Suggested isovalue (source->defaultIsovalue() or a reader's guess for volumes).
    double defaultIsovalue = 0.0;
    std::string description;

    /// True for volumes (in memory or block by block): they have a native resolution.
    bool isVolume() const { return volume || blocks; }
    /// The native sample grid of a volume (isVolume() must hold).
    GridSpec nativeGrid() const { return volume ? volume->grid : blocks->grid(); }
    Box3 domain() const { return isVolume() ? nativeGrid().box : source->domain(); }
};

/// Value histogram with `bins` equal bins over [range.x, range.y].
std::vector<std::int64_t> histogram(const std::vector<float>& values, glm::dvec2 range, int bins);

} // namespace polyiso
