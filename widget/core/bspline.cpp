#include "core/bspline.h"

#include "core/memory.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace polyiso {

namespace {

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

CollocationSolver::CollocationSolver(int w0, int w1, int n)
{
    const int m = w1 - w0;
    m_lower.resize(std::size_t(m));
    m_upperPrime.resize(std::size_t(m));
    m_invDenom.resize(std::size_t(m));
    double prevC = 0.0;
    for (int i = 0; i < m; ++i) {
        const int r = w0 + i;
        double a = 0.125, b = 0.75, c = 0.125;
        if (r == 0) {
            a = 0.0, b = 0.5, c = 0.5;
        } else if (r == n + 1) {
            a = 0.5, b = 0.5, c = 0.0;
        } else {
            if (i == 0)
                a = 0.0, b += 0.125;
            if (i == m - 1)
                c = 0.0, b += 0.125;
        }
        const double denom = b - a * prevC;
        m_lower[std::size_t(i)] = a;
        m_invDenom[std::size_t(i)] = 1.0 / denom;
        m_upperPrime[std::size_t(i)] = c / denom;
        prevC = m_upperPrime[std::size_t(i)];
    }
}

void CollocationSolver::solve(double* x, std::size_t stride, double* tmp) const
{
    const int m = rows();
    for (int i = 0; i < m; ++i)
        tmp[i] = x[std::size_t(i) * stride];
    double prev = 0.0;
    for (int i = 0; i < m; ++i) {
        prev = (tmp[i] - m_lower[std::size_t(i)] * prev) * m_invDenom[std::size_t(i)];
        tmp[i] = prev;
    }
    for (int i = m - 2; i >= 0; --i)
        tmp[i] -= m_upperPrime[std::size_t(i)] * tmp[i + 1];
    for (int i = 0; i < m; ++i)
        x[std::size_t(i) * stride] = tmp[i];
}

void solveCollocation(std::vector<double>& ext, const glm::ivec3& dims, Interrupter* intr)
{
    const glm::ivec3 e = dims + 2;
    if (ext.size() != std::size_t(e.x) * e.y * e.z)
        throw InputError("collocation samples do not match the grid");
    static const char* stages[3] = {"prefilter x", "prefilter y", "prefilter z"};
    for (int axis = 0; axis < 3; ++axis) {
        const CollocationSolver solver(0, e[axis], dims[axis]);
        forEachLine(e, axis, intr, stages[axis], [&](std::size_t base, std::size_t stride) {
            std::vector<double> tmp(static_cast<std::size_t>(e[axis]));
            solver.solve(ext.data() + base, stride, tmp.data());
        });
    }
}

std::vector<double> extendByExtrapolation(const SampledField& samples)
{
    const glm::ivec3 d = samples.grid.dims;
    const glm::ivec3 e = d + 2;
    std::vector<double> ext;
    reserveHuge(ext, std::size_t(e.x) * e.y * e.z);
    ext.assign(std::size_t(e.x) * e.y * e.z, 0.0);
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i)
                ext[std::size_t(i + 1) + std::size_t(e.x) * (std::size_t(j + 1) + std::size_t(e.y) * (k + 1))] = samples.at(i, j, k);
    for (int axis = 0; axis < 3; ++axis) {
        const int n = d[axis];
        forEachLine(e, axis, nullptr, "", [&](std::size_t base, std::size_t stride) {
            double* p = ext.data() + base;
            extrapolateLineFaces([&](int idx) -> double& { return p[std::size_t(idx) * stride]; }, n, true, true);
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
    std::vector<float> f;
    reserveHuge(f, m_c.size());
    f.resize(m_c.size());
    std::transform(m_c.begin(), m_c.end(), f.begin(), [](double v) { return float(v); });
    return f;
}

glm::dvec2 CoefficientGrid::coefficientRange() const
{
    if (m_c.empty())
        return {0.0, 0.0};
    // In parallel over blocks (a 256^3 grid holds 17 M coefficients); min and max are exact, so
    // the result does not depend on the split.
    constexpr std::int64_t kBlock = std::int64_t(1) << 18;
    const std::int64_t n = std::int64_t(m_c.size()), blocks = (n + kBlock - 1) / kBlock;
    std::vector<glm::dvec2> part(static_cast<std::size_t>(blocks));
    parallelFor(blocks, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t k = b; k < e; ++k) {
            const auto first = m_c.begin() + k * kBlock, last = m_c.begin() + std::min(n, (k + 1) * kBlock);
            const auto mm = std::minmax_element(first, last);
            part[std::size_t(k)] = {*mm.first, *mm.second};
        }
    });
    glm::dvec2 r = part[0];
    for (const glm::dvec2& p : part)
        r = {std::min(r.x, p.x), std::max(r.y, p.y)};
    return r;
}

glm::ivec3 CoefficientGrid::cellOfGS(const glm::dvec3& sGS, glm::dvec3& local) const { return cellOfGridPoint(m_grid.dims, sGS, local); }

glm::ivec3 cellOfGridPoint(const glm::ivec3& d, const glm::dvec3& sGS, glm::dvec3& local)
{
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
    std::vector<double> ext;
    if (samples.extendedValues.empty()) {
        ext = extendByExtrapolation(samples);
    } else {
        reserveHuge(ext, samples.extendedValues.size());
        ext.assign(samples.extendedValues.begin(), samples.extendedValues.end());
    }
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
