// Building a coefficient grid from any FieldInput: sampling (or resampling), prefilter, bounds.
// This is the Qt-free function that the widget's background worker and the tools call.
#pragma once

#include "core/bounds.h"
#include "core/bspline.h"
#include "core/field.h"

#include <memory>

namespace polyiso {

/// A spline as a FieldSource: lets a volume be resampled to another resolution through its own
/// C1 spline (native-resolution spline first, then sampled at the new cell centres).
class SplineSource : public FieldSource {
public:
    explicit SplineSource(std::shared_ptr<const CoefficientGrid> grid) : m_grid(std::move(grid)) {}
    double value(const glm::dvec3& p) const override { return m_grid->evalWS(p); }
    Box3 domain() const override { return m_grid->grid().box; }
    /// The spline is exact on the closed domain, faces included (evaluation clamps into it).
    bool definedOutside() const override { return true; }

private:
    std::shared_ptr<const CoefficientGrid> m_grid;
};

struct BuildOptions {
    /// Cells along the longest axis; 0 = the volume's native resolution (required > 0 for
    /// sources that are not volumes).
    int cellsLongest = 0;
    int brickCells = 2; ///< base brick of the bounds pyramid
};

/// Bins of BuiltGrid::histogram.
inline constexpr int kHistogramBins = 128;

struct BuiltGrid {
    std::shared_ptr<const CoefficientGrid> grid;
    std::shared_ptr<const BoundsPyramid> pyramid;
    glm::dvec2 sampleRange{0.0}; ///< min/max of the samples the spline interpolates
    std::vector<std::int64_t> histogram; ///< kHistogramBins equal bins of the samples over sampleRange
    double sampleMs = 0.0;
    double prefilterMs = 0.0;
    double boundsMs = 0.0;
};

/// Peak host memory (bytes) that buildGrid needs for a grid of `dims` cells: the double
/// collocation/coefficient array, the float samples and the bounds. Tools check it first.
std::int64_t estimateBuildBytes(const glm::ivec3& dims);

/// Samples, prefilters and bounds `input`. Throws InputError, BuildCancelled.
BuiltGrid buildGrid(const FieldInput& input, const BuildOptions& opt, Interrupter* intr = nullptr);

} // namespace polyiso
