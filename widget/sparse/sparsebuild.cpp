#include "sparse/sparsebuild.h"

#include <chrono>

namespace polyiso {

BuiltSparse buildSparse(const FieldInput& input, const BuildOptions& opt, const RangeOfInterest& roi,
                        const SparseOptions& sopt, const SparseBuildOptions& bopt, Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    BuiltSparse out;
    const BuiltGrid dense = buildGrid(input, opt, intr);
    out.grid = std::make_shared<const SparseGrid>(SparseGrid::build(*dense.grid, roi, sopt, intr));
    out.sampleRange = dense.sampleRange;
    out.histogram = dense.histogram;
    (void)bopt;
    out.buildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace polyiso
