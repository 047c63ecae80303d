// The spline along a ray segment inside one cell is a univariate polynomial of degree <= 6.
// We build it directly in Bernstein form on the segment, isolate the first root by sign changes
// of the control polygon and de Casteljau subdivision, then polish it (safeguarded regula falsi).
#pragma once

#include <glm/glm.hpp>

namespace polyiso {

inline constexpr int kRayPolyDegree = 6;

/// Bernstein coefficients b[0..6] on tau in [0,1] of g(u(tau)) where the cell-local
/// coordinate runs linearly from uIn (tau = 0) to uOut (tau = 1); c = the cell's 27 coefficients.
void rayCellBernstein(const double c[27], const glm::dvec3& uIn, const glm::dvec3& uOut, double b[7]);

/// Evaluate a degree-n Bernstein polynomial at tau (de Casteljau).
double evalBernstein(const double* b, int n, double tau);

/// Options for the root finder.
struct RootOptions {
    int maxDepth = 48;          ///< subdivision depth limit (interval width 2^-depth)
    double tolerance = 1e-13;   ///< polishing stops when the bracket is this narrow (tau units)
    int maxPolish = 80;         ///< polishing iterations at most
    /// Relative to the largest |coefficient|: control points this close to zero count as
    /// touching it (a few ulps of double; float callers use a larger value).
    double zeroTolerance = 1e-14;
};

/// First tau in [0,1] with p(tau) = 0, where p has Bernstein coefficients b[0..n] (n <= 6).
/// Finds every sign change, including roots that lie close to a double root and dips over a
/// tiny fraction of the interval. A root of even multiplicity (tangency) is found when the
/// subdivision reaches maxDepth with the hull still within zeroTolerance of zero. A polynomial that is
/// identically zero returns 0. Returns a negative value when there is no root.
double firstRootBernstein(const double* b, int n, const RootOptions& opt = {});

} // namespace polyiso
