// Resolution from an error target: instead of asking for N, choose the smallest N
// (cells along the longest axis) whose estimated relative field error meets a tolerance.
#pragma once

#include "core/build.h"
#include "core/types.h"

#include <utility>
#include <vector>

namespace polyiso {

struct ResolutionChoice {
    int cellsLongest = 0;        ///< the chosen N
    glm::ivec3 dims{0};          ///< its cells per axis (GridSpec::fromLongestAxis)
    double estimatedError = 0.0; ///< estimate at the chosen N (see estimateFieldError)
    /// Every N tried with its estimate, in the order tried.
    std::vector<std::pair<int, double>> tried;
};

/// Relative field error of the N-cell spline, estimated against the 2N-cell one: max over
/// `points` uniform random points (seeded) of |g_N - g_2N| / (max g_2N - min g_2N). For a
/// C1 quadratic spline (error O(h^3)) this is about 7/8 of the true error at N.
double estimateFieldError(const CoefficientGrid& coarse, const CoefficientGrid& fine, int points, unsigned seed);

/// Smallest N in [nMin, nMax] whose estimate is <= target: doubles N from nMin until the
/// estimate meets the target, then bisects the last bracket three times (N is the smallest
/// passing value found, within 1/8 of the bracket). Builds grids up to 2N. Throws InputError
/// for a target that is not in (0, 1), bad limits, or when even nMax does not meet it (the
/// message names the best estimate); BuildCancelled.
ResolutionChoice chooseResolution(const FieldInput& input, double target, int nMin = 8, int nMax = 512, int points = 20000,
                                  unsigned seed = 1, Interrupter* intr = nullptr);

} // namespace polyiso
