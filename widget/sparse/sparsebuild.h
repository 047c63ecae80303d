// Building a sparse grid without the dense one: the domain is cut into tiles of T^3
// cells; each tile is sampled with a margin of M samples on every side, prefiltered on its own
// (the collocation solve of bspline.h restricted to the window), bricked, and only the bricks
// the range of interest needs are kept. Host memory is one window per thread plus the kept
// bricks, never the (N+2)^3 coefficient grid, so grids whose dense form would not fit build.
//
// Why a window is enough: the inverse of the collocation matrix decays geometrically, by
// |z| = 3 - 2 sqrt(2) ~ 0.1716 per sample, so a coefficient depends on samples M away only with
// weight ~|z|^M. The window's artificial ends (rows that assume the coefficient beyond equals
// the last one) perturb the tile's coefficients by at most ~3 |z|^M max|c|: 2e-9 relative for
// M = 12, below float precision. At the true domain faces the window uses the real boundary
// rule (exact face values for analytic sources, quadratic extrapolation for volumes), so tiles
// on the faces match the dense grid to the same tolerance.
//
// Tiles whose whole window the input reports as uniform (BlockVolume::uniformValue, e.g. a VDB
// region no leaf touches) are not sampled: their bricks are constant.
#pragma once

#include "core/build.h"
#include "sparse/sparsegrid.h"

#include <memory>

namespace polyiso {

/// Margin (samples) of a tile's prefilter window; see above.
inline constexpr int kSparseTileMargin = 12;

struct SparseBuildOptions {
    /// Tile edge in cells, at most 256 (rounded up to a multiple of the brick); 0 = automatic (64).
    int tileCells = 0;
    /// How to build: Auto uses the dense grid when the input is an in-memory volume or source
    /// whose dense build fits in `denseLimitBytes` (then bricks it with SparseGrid::build,
    /// exactly), and tiles otherwise; BlockVolume inputs always use tiles. Tiled forces tiles.
    enum class Method { Auto, Dense, Tiled } method = Method::Auto;
    std::int64_t denseLimitBytes = 512LL << 20;
};

struct BuiltSparse {
    std::shared_ptr<const SparseGrid> grid;
    glm::dvec2 sampleRange{0.0};          ///< min/max of the samples the spline interpolates
    /// kHistogramBins equal bins over sampleRange. Exact for volumes; for sources built by tiles
    /// it is rebinned from 2^14 finer bins over a lattice's range widened by half on each side,
    /// so a sample may land one bin off when it lies within 1/8192 of that range of a bin edge.
    std::vector<std::int64_t> histogram;
    bool tiled = false;                   ///< built by tiles (false: dense grid, then bricked)
    bool rebrick = false;                 ///< made by rebrickSparse from a previous grid
    std::int64_t tilesSampled = 0;        ///< tiles sampled and prefiltered
    std::int64_t tilesUniform = 0;        ///< tiles the input reported uniform (not sampled)
    double buildMs = 0.0;
};

/// Builds the sparse grid of `input` at the resolution `opt` asks for (volumes: native when
/// cellsLongest is 0; other resolutions resample through the native spline, as buildGrid does)
/// for the range of interest `roi`. sopt.memoryBudget is checked while bricks are kept: the
/// build stops with an InputError naming the numbers as soon as it is exceeded. Throws
/// InputError, BuildCancelled.
BuiltSparse buildSparse(const FieldInput& input, const BuildOptions& opt, const RangeOfInterest& roi,
                        const SparseOptions& sopt = {}, const SparseBuildOptions& bopt = {}, Interrupter* intr = nullptr);

/// Re-bricks `previous` (built by buildSparse or rebrickSparse from the same `input` and
/// `opt`) for a new range of interest without building it again: the brick bounds found before
/// (valid for every isovalue) decide which bricks are needed now; bricks kept before are copied,
/// and only the tiles holding bricks that are needed now but were not kept are sampled and
/// prefiltered again. Narrowing the range samples nothing. sampleRange and histogram are
/// previous's. Falls back to buildSparse when `previous` does not match the grid `opt` asks for
/// or the input is a volume resampled to another resolution. Throws as buildSparse.
BuiltSparse rebrickSparse(const FieldInput& input, const BuildOptions& opt, const BuiltSparse& previous, const RangeOfInterest& roi,
                          const SparseOptions& sopt = {}, const SparseBuildOptions& bopt = {}, Interrupter* intr = nullptr);

} // namespace polyiso
