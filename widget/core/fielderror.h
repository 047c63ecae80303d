// The paper's field error (Table 1): how far the spline g is from the exact field f.
#pragma once

#include "core/bspline.h"
#include "core/field.h"

#include <cstdint>

namespace polyiso {

struct FieldError {
    double maxRel = 0.0;   ///< max |f - g| / (max f - min f)
    double meanRel = 0.0;  ///< mean of the same
    double range = 0.0;    ///< max f - min f over the points (1 is used when it is 0)
    std::int64_t points = 0;
};

/// Evaluates f and g at `count` uniform random points of g's domain (std::mt19937_64 seeded
/// with `seed`, so runs repeat exactly). Parallel.
FieldError measureFieldError(const FieldSource& f, const CoefficientGrid& g, std::int64_t count, unsigned seed);

} // namespace polyiso
