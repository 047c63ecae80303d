// Heat maps and summaries of the per-pixel work counters of an Exact frame
// (FrameParams::debugCounters, Renderer::readbackCounters).
#pragma once

#include "gl/renderer.h"

#include <array>
#include <cstdint>
#include <vector>

namespace polyiso::gl {

/// Counter channels of WorkCounters::perPixel.
enum class WorkCounter { CellsVisited = 0, PolynomialsBuilt = 1, RootIterations = 2, PyramidTests = 3 };

/// RGBA8 image (row 0 = top) of one counter: viridis from 0 to `maxValue` (clamped); pixels whose
/// count is 0 are black. maxValue <= 0: the frame's largest count.
std::vector<std::uint8_t> counterHeatmap(const WorkCounters& c, WorkCounter which, double maxValue = 0.0);

/// Totals of a counting frame. The rasteriser runs pixels in groups that wait for their slowest
/// pixel (llvmpipe: 4x4 blocks of 8-wide SIMD), so blockMaxSum (per block of `block` x `block`
/// pixels: the largest count times the block's pixel count) is the work the group pays; its ratio
/// to sum is the cost of divergence.
struct WorkSummary {
    std::int64_t pixels = 0;
    std::array<double, 4> sum{};
    std::array<double, 4> max{};
    std::array<double, 4> blockMaxSum{};
};
WorkSummary summarizeCounters(const WorkCounters& c, int block = 4);

} // namespace polyiso::gl
