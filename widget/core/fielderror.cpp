#include "core/fielderror.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace polyiso {

FieldError measureFieldError(const FieldSource& f, const CoefficientGrid& g, std::int64_t count, unsigned seed)
{
    FieldError r;
    if (count <= 0)
        return r;
    const Box3 box = g.grid().box;
    std::vector<glm::dvec3> pts(static_cast<std::size_t>(count));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (auto& p : pts)
        p = box.lo + glm::dvec3(u01(rng), u01(rng), u01(rng)) * box.extent();
    std::vector<double> fv(pts.size()), err(pts.size());
    parallelFor(count, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) {
            const std::size_t k = std::size_t(i);
            fv[k] = f.value(pts[k]);
            err[k] = std::abs(fv[k] - g.evalWS(pts[k]));
        }
    });
    const auto mm = std::minmax_element(fv.begin(), fv.end());
    r.range = *mm.second - *mm.first;
    r.points = count;
    const double denom = r.range > 0.0 ? r.range : 1.0;
    double sum = 0.0;
    for (double e : err) {
        r.maxRel = std::max(r.maxRel, e / denom);
        sum += e / denom;
    }
    r.meanRel = sum / double(count);
    return r;
}

} // namespace polyiso
