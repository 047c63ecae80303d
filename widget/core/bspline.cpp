#include "core/bspline.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace polyiso {

namespace {

// Thomas factors of the (N+2)x(N+2) collocation matrix of one axis: rows are the face s=0,
// the N cell centres, and the face s=N.
struct Tridiagonal {
    std::vector<double> lower, upperPrime, invDenom;

    explicit Tridiagonal(int n)
    {
        const int m = n + 2;
        std::vector<double> a(static_cast<std::size_t>(m)), b(static_cast<std::size_t>(m)), c(static_cast<std::size_t>(m));
        a[0] = 0.0, b[0] = 0.5, c[0] = 0.5;
        for (int r = 1; r <= n; ++r)
            a[std::size_t(r)] = 0.125, b[std::size_t(r)] = 0.75, c[std::size_t(r)] = 0.125;
        a[std::size_t(m - 1)] = 0.5, b[std::size_t(m - 1)] = 0.5, c[std::size_t(m - 1)] = 0.0;
        lower = a;
        upperPrime.resize(std::size_t(m));
        invDenom.resize(std::size_t(m));
        double prevC = 0.0;
        for (int r = 0; r < m; ++r) {
            const double denom = b[std::size_t(r)] - a[std::size_t(r)] * prevC;
            invDenom[std::size_t(r)] = 1.0 / denom;
            upperPrime[std::size_t(r)] = c[std::size_t(r)] / denom;
            prevC = upperPrime[std::size_t(r)];
        }
    }

    void solve(double* x, int m) const
    {
        double prev = 0.0;
        for (int r = 0; r < m; ++r) {
            prev = (x[r] - lower[std::size_t(r)] * prev) * invDenom[std::size_t(r)];
            x[r] = prev;
        }
        for (int r = m - 2; r >= 0; --r)
            x[r] -= upperPrime[std::size_t(r)] * x[r + 1];
    }
};

// Calls fn(line pointer base offset) for every line along `axis` of an e-sized array.
template <class Fn>
void forEachLine(const glm::ivec3& e, int axis, Interrupter* intr, const char* stage, Fn&& fn)
{
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    const std::size_t strides[3] = {1, std::size_t(e.x), std::size_t(e.x) * std::size_t(e.y)};
    const std::int64_t lines = std::int64_t(e[a1]) * e[a2];
    parallelFor(
        lines,
        [&](std::int64_t b, std::int64_t en) {
            for (std::int64_t l = b; l < en; ++l) {
                const std::size_t i1 = std::size_t(l % e[a1]), i2 = std::size_t(l / e[a1]);
                fn(i1 * strides[a1] + i2 * strides[a2], strides[axis]);
            }
        },
        intr, stage, 16);
}

} // namespace

void solveCollocation(std::vector<double>& ext, const glm::ivec3& dims, Interrupter* intr)
{
    const glm::ivec3 e = dims + 2;
    if (ext.size() != std::size_t(e.x) * e.y * e.z)
        throw InputError("collocation samples do not match the grid");
    static const char* stages[3] = {"prefilter x", "prefilter y", "prefilter z"};
    for (int axis = 0; axis < 3; ++axis) {
        const Tridiagonal tri(dims[axis]);
        const int m = e[axis];
        forEachLine(e, axis, intr, stages[axis], [&](std::size_t base, std::size_t stride) {
            std::vector<double> line(static_cast<std::size_t>(m));
            for (int i = 0; i < m; ++i)
                line[std::size_t(i)] = ext[base + std::size_t(i) * stride];
            tri.solve(line.data(), m);
            for (int i = 0; i < m; ++i)
                ext[base + std::size_t(i) * stride] = line[std::size_t(i)];
        });
    }
}

std::vector<double> extendByExtrapolation(const SampledField& samples)
{
    const glm::ivec3 d = samples.grid.dims;
    const glm::ivec3 e = d + 2;
    std::vector<double> ext(std::size_t(e.x) * e.y * e.z, 0.0);
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i)
                ext[std::size_t(i + 1) + std::size_t(e.x) * (std::size_t(j + 1) + std::size_t(e.y) * (k + 1))] = samples.at(i, j, k);
    for (int axis = 0; axis < 3; ++axis) {
        const int n = d[axis];
        forEachLine(e, axis, nullptr, "", [&](std::size_t base, std::size_t stride) {
            double* p = ext.data() + base;
            auto at = [&](int idx) -> double& { return p[std::size_t(idx) * stride]; };
            // Face value from the nearest samples: exact for quadratics when n >= 3.
            if (n >= 3) {
                at(0) = (15.0 * at(1) - 10.0 * at(2) + 3.0 * at(3)) / 8.0;
                at(n + 1) = (15.0 * at(n) - 10.0 * at(n - 1) + 3.0 * at(n - 2)) / 8.0;
            } else if (n == 2) {
                at(0) = 1.5 * at(1) - 0.5 * at(2);
                at(3) = 1.5 * at(2) - 0.5 * at(1);
            } else {
                at(0) = at(1);
                at(2) = at(1);
            }
        });
    }
    return ext;
}

void localToGlobalMonomials(const double local[27], const glm::ivec3& cell, const glm::ivec3& dims, double global[27])
{
    double t1[27], t2[27];
    auto apply = [](const double* in, double* out, int stride, int s1, int s2, double j, double n) {
        for (int q = 0; q < 3; ++q)
            for (int p = 0; p < 3; ++p) {
                const int b = p * s1 + q * s2;
                const double m0 = in[b], m1 = in[b + stride], m2 = in[b + 2 * stride];
                // u = n X - j:  m0 + m1 u + m2 u^2 expanded in powers of X.
                out[b] = m0 - m1 * j + m2 * j * j;
                out[b + stride] = m1 * n - 2.0 * m2 * n * j;
                out[b + 2 * stride] = m2 * n * n;
            }
    };
    apply(local, t1, 1, 3, 9, cell.x, dims.x);
    apply(t1, t2, 3, 1, 9, cell.y, dims.y);
    apply(t2, global, 9, 1, 3, cell.z, dims.z);
}

void CoefficientGrid::cellCoefficients(const glm::ivec3& cell, double c[27]) const
{
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) {
            const std::size_t row = index(cell.x, cell.y + j, cell.z + k);
            for (int i = 0; i < 3; ++i)
                c[i + 3 * j + 9 * k] = m_c[row + std::size_t(i)];
        }
}

std::vector<float> CoefficientGrid::toFloat() const
{
    std::vector<float> f(m_c.size());
    std::transform(m_c.begin(), m_c.end(), f.begin(), [](double v) { return float(v); });
    return f;
}

glm::dvec2 CoefficientGrid::coefficientRange() const
{
    if (m_c.empty())
        return {0.0, 0.0};
    const auto mm = std::minmax_element(m_c.begin(), m_c.end());
    return {*mm.first, *mm.second};
}

glm::ivec3 CoefficientGrid::cellOfGS(const glm::dvec3& sGS, glm::dvec3& local) const
{
    const glm::ivec3 d = m_grid.dims;
    glm::ivec3 cell;
    for (int a = 0; a < 3; ++a) {
        const double s = std::clamp(sGS[a], 0.0, double(d[a]));
        cell[a] = std::clamp(int(std::floor(s)), 0, d[a] - 1);
        local[a] = s - cell[a];
    }
    return cell;
}

double CoefficientGrid::evalGS(const glm::dvec3& sGS) const
{
    glm::dvec3 u;
    const glm::ivec3 cell = cellOfGS(sGS, u);
    double c[27];
    cellCoefficients(cell, c);
    return evalCell27(c, u);
}

glm::dvec3 CoefficientGrid::gradGS(const glm::dvec3& sGS) const
{
    glm::dvec3 u;
    const glm::ivec3 cell = cellOfGS(sGS, u);
    double c[27];
    cellCoefficients(cell, c);
    return gradCell27<double>(c, u);
}

glm::dvec2 CoefficientGrid::cellBounds(const glm::ivec3& cell) const
{
    double c[27], b[27];
    cellCoefficients(cell, c);
    cellBernstein27(c, b);
    const auto mm = std::minmax_element(b, b + 27);
    return {*mm.first, *mm.second};
}

CoefficientGrid CoefficientGrid::fromSamples(const SampledField& samples, Interrupter* intr)
{
    samples.validate();
    std::vector<double> ext = samples.extendedValues.empty() ? extendByExtrapolation(samples) : samples.extendedValues;
    solveCollocation(ext, samples.grid.dims, intr);
    CoefficientGrid g;
    g.m_grid = samples.grid;
    g.m_c = std::move(ext);
    return g;
}

CoefficientGrid CoefficientGrid::fromCoefficients(const GridSpec& grid, std::vector<double> coeffs)
{
    grid.validate();
    const glm::ivec3 e = grid.dims + 2;
    if (coeffs.size() != std::size_t(e.x) * e.y * e.z) {
        std::ostringstream os;
        os << "coefficient grid needs " << std::size_t(e.x) * e.y * e.z << " values, got " << coeffs.size();
        throw InputError(os.str());
    }
    for (double v : coeffs)
        if (!std::isfinite(v))
            throw InputError("coefficient grid contains non-finite values");
    CoefficientGrid g;
    g.m_grid = grid;
    g.m_c = std::move(coeffs);
    return g;
}

} // namespace polyiso
