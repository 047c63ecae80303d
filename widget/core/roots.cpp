#include "core/roots.h"

#include "core/bspline.h"

#include <algorithm>
#include <cmath>

namespace polyiso {

namespace {

// Degree-2 Bernstein coefficients on tau in [0,1] of the three B-spline weights along
// u(tau) = a + b tau: q0 = w(a), q2 = w(a+b), q1 = w(a) + b w'(a) / 2.
void axisWeightsBernstein(double a, double b, double q[3][3])
{
    double w0[3], w1[3], d0[3];
    bsplineWeights(a, w0);
    bsplineWeights(a + b, w1);
    bsplineWeightDerivs(a, d0);
    for (int k = 0; k < 3; ++k) {
        q[k][0] = w0[k];
        q[k][1] = w0[k] + 0.5 * b * d0[k];
        q[k][2] = w1[k];
    }
}

// Splits Bernstein coefficients at tau = 1/2 (de Casteljau): left and right halves.
void subdivideHalf(const double* b, int n, double* left, double* right)
{
    double tmp[kRayPolyDegree + 1];
    std::copy(b, b + n + 1, tmp);
    left[0] = tmp[0];
    right[n] = tmp[n];
    for (int r = 1; r <= n; ++r) {
        for (int i = 0; i <= n - r; ++i)
            tmp[i] = 0.5 * (tmp[i] + tmp[i + 1]);
        left[r] = tmp[0];
        right[n - r] = tmp[n - r];
    }
}

int signVariations(const double* b, int n)
{
    int changes = 0;
    double prev = 0.0;
    for (int i = 0; i <= n; ++i) {
        if (b[i] == 0.0)
            continue;
        if (prev != 0.0 && (b[i] > 0.0) != (prev > 0.0))
            ++changes;
        prev = b[i];
    }
    return changes;
}

void evalWithDerivative(const double* b, int n, double x, double& p, double& dp)
{
    double tmp[kRayPolyDegree + 1];
    std::copy(b, b + n + 1, tmp);
    for (int r = 1; r < n; ++r)
        for (int i = 0; i <= n - r; ++i)
            tmp[i] = (1.0 - x) * tmp[i] + x * tmp[i + 1];
    // tmp[0], tmp[1] are the degree-1 control points: derivative is n (tmp1 - tmp0).
    if (n == 0) {
        p = tmp[0];
        dp = 0.0;
        return;
    }
    dp = double(n) * (tmp[1] - tmp[0]);
    p = (1.0 - x) * tmp[0] + x * tmp[1];
}

// One simple root in (0,1) with p(0), p(1) of opposite signs: safeguarded Newton.
double polishSimpleRoot(const double* b, int n, double tol, int maxIter)
{
    double a = 0.0, c = 1.0;
    double pa = b[0];
    double x = b[0] / (b[0] - b[n]); // regula falsi start (chord of the end values)
    if (!(x > 0.0 && x < 1.0))
        x = 0.5;
    for (int it = 0; it < maxIter; ++it) {
        double p, dp;
        evalWithDerivative(b, n, x, p, dp);
        if (p == 0.0)
            return x;
        if ((p > 0.0) == (pa > 0.0)) {
            a = x;
            pa = p;
        } else {
            c = x;
        }
        if (c - a <= tol)
            break;
        double xn = dp != 0.0 ? x - p / dp : 0.5 * (a + c);
        if (!(xn > a && xn < c))
            xn = 0.5 * (a + c);
        if (std::abs(xn - x) <= 0.25 * tol) {
            x = xn;
            break;
        }
        x = xn;
    }
    return std::clamp(x, a, c);
}

} // namespace

void rayCellBernstein(const double c[27], const glm::dvec3& uIn, const glm::dvec3& uOut, double b[7])
{
    double px[3][3], py[3][3], pz[3][3];
    axisWeightsBernstein(uIn.x, uOut.x - uIn.x, px);
    axisWeightsBernstein(uIn.y, uOut.y - uIn.y, py);
    axisWeightsBernstein(uIn.z, uOut.z - uIn.z, pz);
    // Degree-2 x degree-2 product weights C(2,i)C(2,j)/C(4,i+j) and degree-4 x degree-2.
    static const double c22[3][3] = {{1.0, 0.5, 1.0 / 6.0}, {0.5, 4.0 / 6.0, 0.5}, {1.0 / 6.0, 0.5, 1.0}};
    static const double binom4[5] = {1, 4, 6, 4, 1};
    static const double binom2[3] = {1, 2, 1};
    static const double binom6[7] = {1, 6, 15, 20, 15, 6, 1};
    std::fill(b, b + 7, 0.0);
    for (int k = 0; k < 3; ++k) {
        double r[5] = {0, 0, 0, 0, 0}; // degree 4: sum_j Q_jk * Py_j
        for (int j = 0; j < 3; ++j) {
            const double* row = c + 3 * j + 9 * k;
            double q[3];
            for (int m = 0; m < 3; ++m)
                q[m] = row[0] * px[0][m] + row[1] * px[1][m] + row[2] * px[2][m];
            for (int i1 = 0; i1 < 3; ++i1)
                for (int i2 = 0; i2 < 3; ++i2)
                    r[i1 + i2] += c22[i1][i2] * q[i1] * py[j][i2];
        }
        for (int i1 = 0; i1 < 5; ++i1)
            for (int i2 = 0; i2 < 3; ++i2)
                b[i1 + i2] += binom4[i1] * binom2[i2] / binom6[i1 + i2] * r[i1] * pz[k][i2];
    }
}

double evalBernstein(const double* b, int n, double tau)
{
    double tmp[kRayPolyDegree + 1];
    std::copy(b, b + n + 1, tmp);
    for (int r = 1; r <= n; ++r)
        for (int i = 0; i <= n - r; ++i)
            tmp[i] = (1.0 - tau) * tmp[i] + tau * tmp[i + 1];
    return tmp[0];
}

double firstRootBernstein(const double* b, int n, const RootOptions& opt)
{
    struct Item {
        double lo, hi;
        int depth;
        double c[kRayPolyDegree + 1];
    };
    // Depth-first, left half first: the first interval that resolves holds the first root.
    Item stack[2 * 64 + 2];
    int top = 0;
    Item& root = stack[top++];
    root.lo = 0.0, root.hi = 1.0, root.depth = 0;
    std::copy(b, b + n + 1, root.c);
    const int maxDepth = std::clamp(opt.maxDepth, 1, 60);
    // Coefficients within rounding noise of zero count as zero, so that an exact tangency is
    // reported as a contact (deterministically) instead of depending on the last bit.
    double scale = 0.0;
    for (int i = 0; i <= n; ++i)
        scale = std::max(scale, std::abs(b[i]));
    const double noise = opt.zeroTolerance * scale;
    while (top > 0) {
        const Item it = stack[--top];
        const double* c = it.c;
        double mn = c[0], mx = c[0];
        for (int i = 1; i <= n; ++i) {
            mn = std::min(mn, c[i]);
            mx = std::max(mx, c[i]);
        }
        if (mn > noise || mx < -noise || !(mn == mn) || !(mx == mx))
            continue; // no root here (or non-finite input: treated as no root)
        if (c[0] == 0.0)
            return it.lo;
        const int changes = signVariations(c, n);
        if (c[n] == 0.0 && changes == 0)
            return it.hi;
        if (changes == 1 && (c[0] > 0.0) != (c[n] > 0.0)) {
            const double w = it.hi - it.lo;
            const double x = polishSimpleRoot(c, n, opt.tolerance / std::max(w, 1e-300), opt.maxPolish);
            return it.lo + x * w;
        }
        if (it.depth >= maxDepth)
            return it.lo; // tangency resolved to 2^-maxDepth: report the contact point
        Item left, right;
        left.lo = it.lo;
        left.hi = right.lo = 0.5 * (it.lo + it.hi);
        right.hi = it.hi;
        left.depth = right.depth = it.depth + 1;
        subdivideHalf(c, n, left.c, right.c);
        stack[top++] = right;
        stack[top++] = left;
    }
    return -1.0;
}

} // namespace polyiso
