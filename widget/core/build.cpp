#include "core/build.h"

#include <algorithm>
#include <chrono>

namespace polyiso {

namespace {
double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

std::int64_t estimateBuildBytes(const glm::ivec3& dims)
{
    const std::int64_t cells = std::int64_t(dims.x) * dims.y * dims.z;
    const std::int64_t coeffs = std::int64_t(dims.x + 2) * (dims.y + 2) * (dims.z + 2);
    // extended samples (double) + coefficients (double, moved from them) + float samples
    // + float upload copy + pyramid (< 1/8 of cells).
    return coeffs * 8 + cells * 4 + coeffs * 4 + cells;
}

BuiltGrid buildGrid(const FieldInput& input, const BuildOptions& opt, Interrupter* intr)
{
    using clock = std::chrono::steady_clock;
    BuiltGrid out;
    SampledField resampled;
    const SampledField* samples = nullptr;
    auto t0 = clock::now();
    SampledField read;
    std::shared_ptr<const SampledField> volume = input.volume;
    if (input.blocks && !input.volume) {
        read = readAllBlocks(*input.blocks, intr);
        volume = std::shared_ptr<const SampledField>(&read, [](const SampledField*) {});
    }
    if (volume) {
        const glm::ivec3 nd = volume->grid.dims;
        const int nativeLongest = std::max(nd.x, std::max(nd.y, nd.z));
        if (opt.cellsLongest <= 0 || opt.cellsLongest == nativeLongest) {
            samples = volume.get();
        } else {
            // Resample through the volume's own spline: C1 and exact at its samples.
            auto native = std::make_shared<const CoefficientGrid>(CoefficientGrid::fromSamples(*volume, intr));
            const SplineSource spline(native);
            resampled = sampleSource(spline, GridSpec::fromLongestAxis(volume->grid.box, opt.cellsLongest), intr);
            samples = &resampled;
        }
    } else if (input.source) {
        if (opt.cellsLongest <= 0)
            throw InputError("a grid resolution is needed for " + input.source->description());
        resampled = sampleSource(*input.source, GridSpec::fromLongestAxis(input.source->domain(), opt.cellsLongest), intr);
        samples = &resampled;
    } else {
        throw InputError("no field to build");
    }
    out.sampleMs = msSince(t0);
    out.sampleRange = samples->valueRange();
    out.histogram = histogram(samples->values, out.sampleRange, kHistogramBins);
    t0 = clock::now();
    auto grid = std::make_shared<CoefficientGrid>(CoefficientGrid::fromSamples(*samples, intr));
    out.prefilterMs = msSince(t0);
    t0 = clock::now();
    out.pyramid = std::make_shared<const BoundsPyramid>(BoundsPyramid::build(*grid, opt.brickCells, intr));
    out.boundsMs = msSince(t0);
    out.grid = std::move(grid);
    return out;
}

} // namespace polyiso
