#include "sparse/resolution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>

namespace polyiso {

double estimateFieldError(const CoefficientGrid& coarse, const CoefficientGrid& fine, int points, unsigned seed)
{
    const Box3 box = fine.grid().box;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, worst = 0.0;
    for (int i = 0; i < std::max(1, points); ++i) {
        const glm::dvec3 p = box.lo + glm::dvec3(u01(rng), u01(rng), u01(rng)) * box.extent();
        const double f = fine.evalWS(p);
        lo = std::min(lo, f);
        hi = std::max(hi, f);
        worst = std::max(worst, std::abs(coarse.evalWS(p) - f));
    }
    const double range = hi - lo;
    return worst / (range > 0.0 ? range : 1.0);
}

ResolutionChoice chooseResolution(const FieldInput& input, double target, int nMin, int nMax, int points, unsigned seed,
                                  Interrupter* intr)
{
    if (!(target > 0.0 && target < 1.0))
        throw InputError("error target must be in (0, 1) (a relative field error), not " + std::to_string(target));
    if (nMin < 1 || nMax < nMin || 2 * std::int64_t(nMax) > kMaxCellsPerAxis)
        throw InputError("error target: bad resolution limits [" + std::to_string(nMin) + ", " + std::to_string(nMax) + "]");
    std::map<int, std::shared_ptr<const CoefficientGrid>> grids;
    auto gridAt = [&](int n) {
        auto it = grids.find(n);
        if (it != grids.end())
            return it->second;
        BuildOptions opt;
        opt.cellsLongest = n;
        return grids[n] = buildGrid(input, opt, intr).grid;
    };
    ResolutionChoice r;
    auto estimate = [&](int n) {
        const double e = estimateFieldError(*gridAt(n), *gridAt(2 * n), points, seed);
        r.tried.emplace_back(n, e);
        // The coarse grids below n are no longer needed once n is tried upward.
        return e;
    };
    int lo = 0, hi = nMin; // lo fails (0 = none tried), hi is being tested
    double eHi = estimate(hi);
    while (eHi > target) {
        if (hi >= nMax) {
            std::ostringstream s;
            s << "error target " << target << " is not met at N = " << hi << " (estimated error " << eHi
              << "); raise the limit or the target";
            throw InputError(s.str());
        }
        grids.erase(lo);
        lo = hi;
        hi = std::min(nMax, hi * 2);
        eHi = estimate(hi);
    }
    double best = eHi;
    if (lo > 0) {
        const int width = hi - lo;
        while (hi - lo > std::max(1, width / 8)) {
            const int mid = lo + (hi - lo) / 2;
            const double e = estimate(mid);
            if (e <= target)
                hi = mid, best = e;
            else
                lo = mid;
        }
    }
    r.cellsLongest = hi;
    r.estimatedError = best;
    r.dims = GridSpec::fromLongestAxis(input.domain(), hi).dims;
    return r;
}

} // namespace polyiso
