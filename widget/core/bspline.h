// Uniform quadratic B-spline coefficient grids: the prefilter that makes the spline interpolate
// the samples, and exact evaluation (value, analytic gradient, Bernstein bounds, monomials) in
// local cell coordinates. Every function that the shaders implement has its CPU twin here.
//
// With N cells per axis the spline is g(s) = sum_k c_k B(s - k - 1/2), k = -1..N, so each axis
// has N+2 coefficients; coefficient k is stored at index k+1 (x fastest). In cell j (local
// u = s - j in [0,1]) the 1D weights are w0 = (1-u)^2/2, w1 = -u^2 + u + 1/2, w2 = u^2/2 on
// c_{j-1}, c_j, c_{j+1} -- i.e. on stored indices j, j+1, j+2.
//
// Boundary rule (documented in README "How it works"): per axis the N+2 coefficients solve N
// interpolation conditions at the cell centres plus one condition on each boundary face,
// g(face) = f(face). For sources defined outside the domain (analytic) the face values are
// exact; for volumes they come from quadratic extrapolation of the three nearest samples
// (linear for 2 samples, constant for 1). Either way quadratic polynomials are reproduced
// exactly on the whole domain. The three axes are solved separably (tensor-product collocation).
#pragma once

#include "core/field.h"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace polyiso {

/// 1D quadratic B-spline weights at local coordinate u (on c_{j-1}, c_j, c_{j+1}).
template <class T>
inline void bsplineWeights(T u, T w[3])
{
    w[0] = T(0.5) * (T(1) - u) * (T(1) - u);
    w[1] = -u * u + u + T(0.5);
    w[2] = T(0.5) * u * u;
}
/// Derivatives of bsplineWeights with respect to u.
template <class T>
inline void bsplineWeightDerivs(T u, T d[3])
{
    d[0] = u - T(1);
    d[1] = T(1) - T(2) * u;
    d[2] = u;
}

/// Spline value in one cell from its 27 coefficients c[a + 3b + 9c'] (x fastest), local u.
template <class T, class V>
inline T evalCell27(const T c[27], const V& u)
{
    T wx[3], wy[3], wz[3];
    bsplineWeights<T>(T(u.x), wx);
    bsplineWeights<T>(T(u.y), wy);
    bsplineWeights<T>(T(u.z), wz);
    T sum = T(0);
    for (int k = 0; k < 3; ++k) {
        T sy = T(0);
        for (int j = 0; j < 3; ++j) {
            const T* row = c + 3 * j + 9 * k;
            sy += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2]);
        }
        sum += wz[k] * sy;
    }
    return sum;
}

/// Gradient with respect to local (= grid) coordinates in one cell.
template <class T>
inline glm::tvec3<T> gradCell27(const T c[27], const glm::tvec3<T>& u)
{
    T wx[3], wy[3], wz[3], dx[3], dy[3], dz[3];
    bsplineWeights<T>(u.x, wx);
    bsplineWeights<T>(u.y, wy);
    bsplineWeights<T>(u.z, wz);
    bsplineWeightDerivs<T>(u.x, dx);
    bsplineWeightDerivs<T>(u.y, dy);
    bsplineWeightDerivs<T>(u.z, dz);
    glm::tvec3<T> g(T(0));
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                const T v = c[i + 3 * j + 9 * k];
                g.x += dx[i] * wy[j] * wz[k] * v;
                g.y += wx[i] * dy[j] * wz[k] * v;
                g.z += wx[i] * wy[j] * dz[k] * v;
            }
    return g;
}

/// The 27 Bezier (Bernstein) control points of the cell, from its 27 B-spline coefficients.
/// Per axis: b0 = (c_{j-1}+c_j)/2, b1 = c_j, b2 = (c_j+c_{j+1})/2.
template <class T>
inline void cellBernstein27(const T c[27], T b[27])
{
    T t1[27], t2[27];
    auto conv = [](const T* in, T* out, int stride, int s1, int s2) {
        for (int q = 0; q < 3; ++q)
            for (int p = 0; p < 3; ++p) {
                const int base = p * s1 + q * s2;
                const T c0 = in[base], c1 = in[base + stride], c2 = in[base + 2 * stride];
                out[base] = T(0.5) * (c0 + c1);
                out[base + stride] = c1;
                out[base + 2 * stride] = T(0.5) * (c1 + c2);
            }
    };
    conv(c, t1, 1, 3, 9);
    conv(t1, t2, 3, 1, 9);
    conv(t2, b, 9, 1, 3);
}

/// Local monomial coefficients m[a + 3b + 9c] with g(u,v,w) = sum m u^a v^b w^c on [0,1]^3:
/// the paper's per-cell form, but in local coordinates (no cancellation as N grows).
template <class T>
inline void cellMonomials27(const T c[27], T m[27])
{
    // Row r = power of u, column = coefficient index: w0 = 1/2 - u + u^2/2, w1 = 1/2 + u - u^2,
    // w2 = u^2/2.
    static const T M[3][3] = {{T(0.5), T(0.5), T(0)}, {T(-1), T(1), T(0)}, {T(0.5), T(-1), T(0.5)}};
    T t1[27], t2[27];
    auto apply = [](const T* in, T* out, int stride, int s1, int s2) {
        for (int q = 0; q < 3; ++q)
            for (int p = 0; p < 3; ++p) {
                const int base = p * s1 + q * s2;
                for (int r = 0; r < 3; ++r)
                    out[base + r * stride] = M[r][0] * in[base] + M[r][1] * in[base + stride] + M[r][2] * in[base + 2 * stride];
            }
    };
    apply(c, t1, 1, 3, 9);
    apply(t1, t2, 3, 1, 9);
    apply(t2, m, 9, 1, 3);
}

/// Horner evaluation of a 3x3x3 monomial form at (x,y,z).
template <class T>
inline T evalMonomials27(const T m[27], T x, T y, T z)
{
    T sum = T(0);
    for (int c = 2; c >= 0; --c) {
        T sy = T(0);
        for (int b = 2; b >= 0; --b) {
            const T* r = m + 3 * b + 9 * c;
            sy = sy * y + ((r[2] * x + r[1]) * x + r[0]);
        }
        sum = sum * z + sy;
    }
    return sum;
}

/// Convert local monomials of cell j (per axis) to monomials in global normalised coordinates
/// X = (j + u)/N per axis (the form a naive port of the paper uses). Kept for the numerical
/// hard-case test that shows its loss of digits at large N; never used for rendering.
void localToGlobalMonomials(const double local[27], const glm::ivec3& cell, const glm::ivec3& dims, double global[27]);

/// The coefficient grid of a quadratic B-spline over `grid` (dims+2 coefficients per axis).
class CoefficientGrid {
public:
    CoefficientGrid() = default;

    const GridSpec& grid() const { return m_grid; }
    glm::ivec3 dims() const { return m_grid.dims; }
    /// Coefficients per axis (dims + 2).
    glm::ivec3 coeffDims() const { return m_grid.dims + 2; }
    const std::vector<double>& coefficients() const { return m_c; }
    std::vector<double>& coefficients() { return m_c; }
    /// Coefficient c_{i,j,k} with i,j,k in [-1, N] (stored at i+1 ...).
    double coeff(int i, int j, int k) const { return m_c[index(i + 1, j + 1, k + 1)]; }
    std::size_t index(int si, int sj, int sk) const
    {
        const glm::ivec3 cd = coeffDims();
        return std::size_t(si) + std::size_t(cd.x) * (std::size_t(sj) + std::size_t(cd.y) * std::size_t(sk));
    }
    /// Gathers the 27 coefficients of cell (i,j,k), i in [0, N-1], x fastest.
    void cellCoefficients(const glm::ivec3& cell, double c[27]) const;
    /// Float copy for GPU upload (same layout).
    std::vector<float> toFloat() const;
    /// Bytes of the float coefficient texture ((N+2)^3 * 4).
    std::int64_t floatBytes() const { return std::int64_t(m_c.size()) * 4; }
    /// Minimum and maximum coefficient (a bound of g over the whole domain).
    glm::dvec2 coefficientRange() const;

    /// Cell containing a grid-space point (clamped to the grid) and the local coordinates.
    glm::ivec3 cellOfGS(const glm::dvec3& sGS, glm::dvec3& local) const;
    /// Spline value at a grid-space point (clamped into the domain).
    double evalGS(const glm::dvec3& sGS) const;
    /// Gradient of g with respect to grid coordinates.
    glm::dvec3 gradGS(const glm::dvec3& sGS) const;
    double evalWS(const glm::dvec3& pWS) const { return evalGS(m_grid.worldToGrid(pWS)); }
    /// World-space gradient (chain rule through the anisotropic grid scale).
    glm::dvec3 gradWS(const glm::dvec3& pWS) const { return gradGS(m_grid.worldToGrid(pWS)) / m_grid.cellSizeWS(); }
    /// Bernstein bounds [min, max] of g over cell (i,j,k).
    glm::dvec2 cellBounds(const glm::ivec3& cell) const;

    /// Build from a sampled volume (prefilter). Parallel; stages "prefilter x/y/z".
    static CoefficientGrid fromSamples(const SampledField& samples, Interrupter* intr = nullptr);
    /// Build directly from coefficients (tests, readers of stored grids). Sizes must match.
    static CoefficientGrid fromCoefficients(const GridSpec& grid, std::vector<double> coeffs);

private:
    GridSpec m_grid;
    std::vector<double> m_c;
};

/// Cell of a grid-space point of a grid with `dims` cells, the point clamped into the domain
/// (faces belong to the last cell), and its local coordinates in [0, 1]^3.
glm::ivec3 cellOfGridPoint(const glm::ivec3& dims, const glm::dvec3& sGS, glm::dvec3& local);

/// Grid coordinate of collocation row r on an axis of n cells: row 0 is the face s = 0, row r
/// the centre of cell r - 1, row n + 1 the face s = n.
inline double collocationCoord(int r, int n) { return r == 0 ? 0.0 : r == n + 1 ? double(n) : r - 0.5; }

/// Thomas factors of the collocation rows [w0, w1) of one axis of n cells: the face rows
/// g = f (1/2, 1/2), the centre rows (1/8, 6/8, 1/8). A window that stops short of a face ends
/// in a row that takes the coefficient beyond it as equal to the last one inside (6/8 + 1/8);
/// the error that makes decays by 3 - 2 sqrt 2 per row. The whole axis, [0, n + 2), is the
/// dense solve.
class CollocationSolver {
public:
    CollocationSolver(int w0, int w1, int n);
    int rows() const { return int(m_lower.size()); }
    /// Solves rows() values x[0], x[stride], ... in place; `tmp` holds rows() doubles.
    void solve(double* x, std::size_t stride, double* tmp) const;

private:
    std::vector<double> m_lower, m_upperPrime, m_invDenom;
};

/// Face values of one line of collocation samples along an axis of n cells (`p(r)` is row r):
/// quadratic extrapolation of the three nearest centre samples to row 0 (`low`) and row n + 1
/// (`high`), linear for n = 2, constant for n = 1 (both faces then). Exact for quadratics.
template <class P>
void extrapolateLineFaces(P&& p, int n, bool low, bool high)
{
    if (n >= 3) {
        if (low)
            p(0) = (15.0 * p(1) - 10.0 * p(2) + 3.0 * p(3)) / 8.0;
        if (high)
            p(n + 1) = (15.0 * p(n) - 10.0 * p(n - 1) + 3.0 * p(n - 2)) / 8.0;
    } else if (n == 2) {
        p(0) = 1.5 * p(1) - 0.5 * p(2);
        p(3) = 1.5 * p(2) - 0.5 * p(1);
    } else {
        p(0) = p(1);
        p(2) = p(1);
    }
}

/// Solve the tensor-product collocation in place: `ext` holds (dims+2)^3 samples at the
/// collocation points {0, 1/2, 3/2, ..., N-1/2, N} per axis (faces included) and becomes the
/// coefficients. Exposed for tests.
void solveCollocation(std::vector<double>& ext, const glm::ivec3& dims, Interrupter* intr = nullptr);

/// Extend centre samples to collocation samples by per-axis quadratic extrapolation to the
/// faces (see the boundary rule above).
std::vector<double> extendByExtrapolation(const SampledField& samples);

} // namespace polyiso
