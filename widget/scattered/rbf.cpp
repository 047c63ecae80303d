// Radial basis function interpolants: the global polyharmonic (thin-plate) spline and the
// compactly supported Wendland C2 RBF.
#include "scattered/interpolants.h"

#include "core/parallel.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace polyiso {

namespace {

double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void checkCancel(Interrupter* intr)
{
    if (intr && intr->cancelled())
        throw BuildCancelled();
}

} // namespace

glm::dvec3 ScatteredSource::gradient(const glm::dvec3& p) const
{
    const double h = 1e-6 * std::max(domain().diagonal(), 1e-300);
    glm::dvec3 g;
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 e(0.0);
        e[a] = h;
        g[a] = (value(p + e) - value(p - e)) / (2.0 * h);
    }
    return g;
}

// ---------------------------------------------------------------------------------------------
// Thin-plate (polyharmonic r^3) spline

ThinPlateRbf::ThinPlateRbf(std::vector<glm::dvec3> points, const std::vector<double>& values, Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = points.size();
    if (n != values.size())
        throw InputError("thin-plate spline: point and value counts differ");
    if (n < 4)
        throw InputError("thin-plate spline: needs at least 4 points, got " + std::to_string(n));
    if (n > kMaxPoints)
        throw InputError("thin-plate spline: " + std::to_string(n) + " constraints is more than the dense solve allows ("
                         + std::to_string(kMaxPoints) + "); use the Wendland RBF, MLS or partition of unity");
    // Normalise coordinates to about [-1, 1]: r^3 is homogeneous, this only helps the conditioning.
    glm::dvec3 lo = points[0], hi = points[0];
    for (const auto& p : points) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    m_center = 0.5 * (lo + hi);
    const double ext = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    if (!(ext > 0.0))
        throw InputError("thin-plate spline: all points coincide");
    m_scale = 2.0 / ext;
    for (auto& p : points)
        p = (p - m_center) * m_scale;

    // The polynomial block must have full rank (points not coplanar), else the system is singular.
    Eigen::MatrixXd P(n, 4);
    for (std::size_t i = 0; i < n; ++i)
        P.row(Eigen::Index(i)) << 1.0, points[i].x, points[i].y, points[i].z;
    {
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(P);
        const auto s = svd.singularValues();
        if (!(s(3) > 1e-9 * s(0)))
            throw InputError("thin-plate spline: the points are coplanar (or collinear), so the linear polynomial part is "
                             "undetermined");
    }
    checkCancel(intr);
    const Eigen::Index N = Eigen::Index(n) + 4;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N, N);
    parallelFor(
        std::int64_t(n),
        [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i)
                for (std::size_t j = 0; j < n; ++j) {
                    const double r = glm::length(points[std::size_t(i)] - points[j]);
                    M(Eigen::Index(i), Eigen::Index(j)) = r * r * r;
                }
        },
        intr, "rbf matrix", 16);
    M.block(0, Eigen::Index(n), Eigen::Index(n), 4) = P;
    M.block(Eigen::Index(n), 0, 4, Eigen::Index(n)) = P.transpose();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N);
    for (std::size_t i = 0; i < n; ++i)
        rhs(Eigen::Index(i)) = values[i];
    checkCancel(intr);
    // The dense LU (a few seconds at kMaxPoints) is the one step that cannot be interrupted.
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
    Eigen::VectorXd sol = lu.solve(rhs);
    // One step of iterative refinement makes the data residual reach rounding level.
    sol += lu.solve(rhs - M * sol);
    checkCancel(intr);
    const double resid = (M * sol - rhs).lpNorm<Eigen::Infinity>();
    const double scale = std::max(rhs.lpNorm<Eigen::Infinity>(), 1e-300);
    if (!sol.allFinite() || !(resid <= 1e-6 * scale))
        throw InputError("thin-plate spline: the interpolation system is singular or too ill-conditioned (relative "
                         "residual " + std::to_string(resid / scale) + ")");
    m_weights.assign(sol.data(), sol.data() + n);
    for (int a = 0; a < 4; ++a)
        m_poly[std::size_t(a)] = sol(Eigen::Index(n) + a);
    m_points = std::move(points);
    m_stats.constraints = n;
    m_stats.bytes = std::int64_t(n) * std::int64_t(sizeof(glm::dvec3) + sizeof(double));
    m_stats.fitMs = msSince(t0);
    std::ostringstream d;
    d << "thin-plate r^3 + linear, " << n << " centres, relative residual " << resid / scale;
    m_stats.detail = d.str();
    if (intr)
        intr->progress("rbf solve", 1.0);
}

double ThinPlateRbf::value(const glm::dvec3& pWS) const
{
    const glm::dvec3 p = (pWS - m_center) * m_scale;
    double s = m_poly[0] + m_poly[1] * p.x + m_poly[2] * p.y + m_poly[3] * p.z;
    const std::size_t n = m_points.size();
    for (std::size_t j = 0; j < n; ++j) {
        const glm::dvec3 d = p - m_points[j];
        const double r = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        s += m_weights[j] * r * r * r;
    }
    return s;
}

glm::dvec3 ThinPlateRbf::gradient(const glm::dvec3& pWS) const
{
    const glm::dvec3 p = (pWS - m_center) * m_scale;
    glm::dvec3 g(m_poly[1], m_poly[2], m_poly[3]);
    for (std::size_t j = 0; j < m_points.size(); ++j) {
        const glm::dvec3 d = p - m_points[j];
        g += m_weights[j] * 3.0 * glm::length(d) * d; // grad r^3 = 3 r (x - x_j)
    }
    return g * m_scale;
}

// ---------------------------------------------------------------------------------------------
// Linear trend

LinearTrend LinearTrend::fit(const std::vector<glm::dvec3>& points, const std::vector<double>& values)
{
    LinearTrend t;
    if (points.empty())
        return t;
    glm::dvec3 c(0.0);
    for (const auto& p : points)
        c += p;
    c /= double(points.size());
    t.center = c;
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    Eigen::Vector4d b = Eigen::Vector4d::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) {
        const glm::dvec3 d = points[i] - c;
        const Eigen::Vector4d v(1.0, d.x, d.y, d.z);
        A += v * v.transpose();
        b += v * values[i];
    }
    // Minimum-norm solution: for coplanar points the out-of-plane slope is left at zero.
    Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix4d> cod(A);
    cod.setThreshold(1e-12);
    const Eigen::Vector4d x = cod.solve(b);
    if (x.allFinite()) {
        t.a0 = x(0);
        t.a = glm::dvec3(x(1), x(2), x(3));
    }
    return t;
}

// ---------------------------------------------------------------------------------------------
// Wendland C2 compactly supported RBF, multilevel (Floater & Iske 1996)

namespace {

// Median distance to the k-th neighbour over (up to) 4000 evenly spread sample points.
double medianKthDistance(const std::vector<glm::dvec3>& pts, const PointIndex& index, int neighbours)
{
    const std::size_t n = pts.size();
    const std::size_t k = std::min<std::size_t>(std::size_t(std::max(neighbours, 1)) + 1, n);
    const std::size_t samples = std::min<std::size_t>(n, 4000);
    std::vector<double> dk(samples);
    std::vector<std::uint32_t> idx(k);
    std::vector<double> d2(k);
    for (std::size_t s = 0; s < samples; ++s) {
        const std::size_t m = index.knn(pts[s * n / samples], k, idx.data(), d2.data());
        dk[s] = std::sqrt(d2[m - 1]);
    }
    std::nth_element(dk.begin(), dk.begin() + std::ptrdiff_t(samples / 2), dk.end());
    return dk[samples / 2];
}

// Estimates the matrix size from a sample before anything is assembled: a support radius that
// is too large for the point count must be an error, not an exhausted memory.
void checkMatrixSize(const std::vector<glm::dvec3>& pts, const PointIndex& index, double h)
{
    const std::size_t n = pts.size();
    std::vector<PointIndex::Match> near;
    const std::size_t samples = std::min<std::size_t>(n, 256);
    double total = 0.0;
    for (std::size_t s = 0; s < samples; ++s) {
        index.radius(pts[s * n / samples], h, near);
        total += double(near.size());
    }
    const double perRow = total / double(samples);
    if (perRow * double(n) > 4e8)
        throw InputError("Wendland RBF: support radius " + std::to_string(h) + " puts about "
                         + std::to_string(std::llround(perRow)) + " points in each support (" + std::to_string(n)
                         + " points): the sparse matrix would not fit; choose a smaller radius");
}

struct LevelSolve {
    std::vector<double> coeffs;
    int iterations = 0;
    double residual = 0.0;
    double perRow = 0.0;
    bool direct = false;
};

// Solves A c = rhs with A_ij = phi(|x_i - x_j| / h): sparse LDLT for small systems, otherwise
// conjugate gradients preconditioned by Eigen's incomplete Cholesky (measured: 66 instead of
// 918 iterations at 50k points), written out rather than Eigen's solver so that every
// iteration can check cancellation and the matrix product runs on all workers.
LevelSolve solveLevel(const std::vector<glm::dvec3>& pts, const PointIndex& index, double h, const std::vector<double>& rhs,
                      double tol, std::size_t directLimit, Interrupter* intr, const std::string& stage)
{
    const std::size_t n = pts.size();
    checkMatrixSize(pts, index, h);
    std::vector<std::vector<PointIndex::Match>> rows(n);
    const std::string matrixStage = stage + " matrix", solveStage = stage + " solve";
    parallelFor(
        std::int64_t(n),
        [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i) {
                auto& r = rows[std::size_t(i)];
                index.radius(pts[std::size_t(i)], h, r);
                std::sort(r.begin(), r.end());
                for (auto& m : r)
                    m.second = WendlandRbf::phi(std::sqrt(m.second) / h);
            }
        },
        intr, matrixStage.c_str(), 256);
    std::int64_t nnz = 0;
    for (const auto& r : rows)
        nnz += std::int64_t(r.size());
    if (nnz > std::int64_t(std::numeric_limits<int>::max()))
        throw InputError("Wendland RBF: the support radius gives too many matrix entries (" + std::to_string(nnz)
                         + "); choose a smaller one");
    using SpMat = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
    SpMat A{Eigen::Index(n), Eigen::Index(n)};
    A.resizeNonZeros(Eigen::Index(nnz));
    {
        int* outer = A.outerIndexPtr();
        int* inner = A.innerIndexPtr();
        double* val = A.valuePtr();
        std::int64_t o = 0;
        for (std::size_t i = 0; i < n; ++i) {
            outer[i] = int(o);
            for (const auto& m : rows[i]) {
                inner[o] = int(m.first);
                val[o] = m.second;
                ++o;
            }
            std::vector<PointIndex::Match>().swap(rows[i]);
        }
        outer[n] = int(o);
    }
    checkCancel(intr);
    LevelSolve out;
    out.perRow = double(nnz) / double(n);
    Eigen::Map<const Eigen::VectorXd> b(rhs.data(), Eigen::Index(n));
    Eigen::VectorXd x;
    if (n <= directLimit) {
        const Eigen::SparseMatrix<double> Ac = A; // column-major copy for the factorisation
        Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Ac);
        if (ldlt.info() != Eigen::Success)
            throw InputError("Wendland RBF: the interpolation matrix is singular (duplicated points?)");
        x = ldlt.solve(b);
        x += ldlt.solve(b - A * x); // one refinement step
        out.direct = true;
    } else {
        const Eigen::VectorXd invDiag = A.diagonal().cwiseInverse();
        // Incomplete Cholesky (Eigen, zero fill beyond the pattern, AMD ordering) cuts the
        // iterations several times over Jacobi; Jacobi is the fallback if it fails.
        const Eigen::SparseMatrix<double> Ac = A;
        Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>> ic;
        ic.compute(Ac);
        const bool useIc = ic.info() == Eigen::Success;
        auto precond = [&](const Eigen::VectorXd& in) -> Eigen::VectorXd {
            if (useIc)
                return ic.solve(in);
            return invDiag.cwiseProduct(in);
        };
        x = Eigen::VectorXd::Zero(Eigen::Index(n));
        Eigen::VectorXd r = b;
        Eigen::VectorXd z = precond(r);
        Eigen::VectorXd p = z;
        Eigen::VectorXd q = Eigen::VectorXd::Zero(Eigen::Index(n));
        double rz = r.dot(z);
        const double bnorm = b.norm();
        const int maxIter = int(std::min<std::size_t>(20000, 10 * n + 100));
        const double logGoal = std::log(tol);
        auto spmv = [&](const Eigen::VectorXd& in, Eigen::VectorXd& res) {
            parallelFor(
                std::int64_t(n),
                [&](std::int64_t bb, std::int64_t ee) {
                    for (std::int64_t i = bb; i < ee; ++i) {
                        double s = 0.0;
                        for (SpMat::InnerIterator it(A, Eigen::Index(i)); it; ++it)
                            s += it.value() * in(it.index());
                        res(Eigen::Index(i)) = s;
                    }
                },
                nullptr, "", 4096);
        };
        int it = 0;
        double reported = 0.0;
        double rel = bnorm > 0.0 ? 1.0 : 0.0;
        while (rel > tol) {
            if (it >= maxIter)
                throw InputError("Wendland RBF: conjugate gradients did not converge (relative residual "
                                 + std::to_string(rel) + " after " + std::to_string(it)
                                 + " iterations); try a smaller support radius");
            checkCancel(intr);
            spmv(p, q);
            const double alpha = rz / p.dot(q);
            x += alpha * p;
            r -= alpha * q;
            z = precond(r);
            const double rzNew = r.dot(z);
            p = z + (rzNew / rz) * p;
            rz = rzNew;
            ++it;
            rel = r.norm() / bnorm;
            if (intr && (it % 8) == 0) {
                // CG residuals are not monotone: report the best fraction reached so far.
                reported = std::max(reported, std::clamp(std::log(std::max(rel, 1e-300)) / logGoal, 0.0, 1.0));
                intr->progress(solveStage.c_str(), reported);
            }
        }
        out.iterations = it;
    }
    if (!x.allFinite())
        throw InputError("Wendland RBF: the solve produced non-finite coefficients (singular matrix)");
    out.residual = (A * x - b).lpNorm<Eigen::Infinity>() / std::max(b.lpNorm<Eigen::Infinity>(), 1e-300);
    out.coeffs.assign(x.data(), x.data() + n);
    if (intr)
        intr->progress(solveStage.c_str(), 1.0);
    return out;
}

} // namespace

WendlandRbf::WendlandRbf(std::vector<glm::dvec3> points, std::vector<double> values, const Options& opt,
                         Interrupter* intr)
    : m_base(opt.base)
{
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = points.size();
    if (n != values.size())
        throw InputError("Wendland RBF: point and value counts differ");
    if (n < 1)
        throw InputError("Wendland RBF: no points");
    if (n > std::size_t(std::numeric_limits<int>::max() / 2))
        throw InputError("Wendland RBF: too many points");
    const double tol = opt.tolerance > 0 ? opt.tolerance : 1e-12;

    // Nested levels: a fixed pseudo-random order, level l uses the first n_l points, each level
    // 8 times fewer than the next (so its support is about twice as wide), the finest all.
    int levels = opt.levels;
    if (levels <= 0) {
        levels = 1;
        for (std::size_t m = n / 8; m >= 250 && levels < 6; m /= 8)
            ++levels;
    }
    levels = std::clamp(levels, 1, 8);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
        order[i] = i;
    {
        std::uint64_t state = 0x9E3779B97F4A7C15ull;
        for (std::size_t i = n; i > 1; --i) { // Fisher-Yates with splitmix64
            state += 0x9E3779B97F4A7C15ull;
            std::uint64_t z = state;
            z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
            z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
            z ^= z >> 31;
            std::swap(order[i - 1], order[std::size_t(z % i)]);
        }
    }
    std::vector<std::size_t> sizes(static_cast<std::size_t>(levels), 0);
    sizes.back() = n;
    for (int l = levels - 2; l >= 0; --l)
        sizes[std::size_t(l)] = std::max<std::size_t>(1, sizes[std::size_t(l) + 1] / 8);

    if (opt.supportRadius > 0.0) { // the finest level has the largest matrix: check it first
        const PointIndex all(points);
        checkMatrixSize(points, all, opt.supportRadius);
    }
    if (!m_base)
        m_trend = LinearTrend::fit(points, values);
    std::vector<double> residual(n);
    parallelFor(
        std::int64_t(n),
        [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i)
                residual[std::size_t(i)] = values[std::size_t(i)] - baseValue(points[std::size_t(i)]);
        },
        intr, "rbf residuals", 256);

    std::ostringstream d;
    d << "Wendland C2, " << n << " centres, " << levels << (levels == 1 ? " level" : " levels");
    for (int l = 0; l < levels; ++l) {
        auto lev = std::make_unique<Level>();
        const std::size_t m = sizes[std::size_t(l)];
        lev->points.resize(m);
        std::vector<double> rhs(m);
        for (std::size_t i = 0; i < m; ++i) {
            lev->points[i] = points[order[i]];
            rhs[i] = residual[order[i]];
        }
        lev->index = std::make_unique<PointIndex>(lev->points);
        if (opt.supportRadius > 0.0)
            lev->h = opt.supportRadius * std::pow(2.0, double(levels - 1 - l));
        else
            lev->h = medianKthDistance(lev->points, *lev->index, opt.neighbours);
        if (!(lev->h > 0.0))
            throw InputError("Wendland RBF: cannot choose a support radius (the points coincide); give one explicitly");
        const std::string stage = levels == 1 ? std::string("rbf")
                                              : "rbf level " + std::to_string(l + 1) + "/" + std::to_string(levels);
        const LevelSolve s = solveLevel(lev->points, *lev->index, lev->h, rhs, tol, opt.directLimit, intr, stage);
        lev->coeffs = s.coeffs;
        m_iterations += s.iterations;
        d << (l == 0 ? ": " : "; ") << m << " points, support " << lev->h << ", " << s.perRow << " per row, "
          << (s.direct ? std::string("LDLT") : "CG " + std::to_string(s.iterations) + " it") << ", residual " << s.residual;
        const Level& L = *lev;
        m_levels.push_back(std::move(lev));
        if (l + 1 < levels) { // what the coarser levels leave for the finer ones
            parallelFor(
                std::int64_t(n),
                [&](std::int64_t b, std::int64_t e) {
                    std::vector<PointIndex::Match> near;
                    for (std::int64_t i = b; i < e; ++i)
                        residual[std::size_t(i)] -= levelValue(L, points[std::size_t(i)], near);
                },
                intr, ("rbf level " + std::to_string(l + 1) + " residuals").c_str(), 256);
        }
    }
    m_stats.constraints = n;
    m_stats.bytes = 0;
    for (const auto& l : m_levels)
        m_stats.bytes += std::int64_t(l->points.size()) * std::int64_t(sizeof(glm::dvec3) + sizeof(double)) + l->index->bytes();
    m_stats.fitMs = msSince(t0);
    m_stats.detail = d.str();
}

double WendlandRbf::levelValue(const Level& l, const glm::dvec3& p, std::vector<PointIndex::Match>& near)
{
    l.index->radius(p, l.h, near);
    const double inv = 1.0 / l.h;
    double s = 0.0;
    for (const auto& m : near)
        s += l.coeffs[m.first] * phi(std::sqrt(m.second) * inv);
    return s;
}

double WendlandRbf::value(const glm::dvec3& p) const
{
    thread_local std::vector<PointIndex::Match> near;
    double s = baseValue(p);
    for (const auto& l : m_levels)
        s += levelValue(*l, p, near);
    return s;
}

glm::dvec3 WendlandRbf::gradient(const glm::dvec3& p) const
{
    if (m_base)
        return ScatteredSource::gradient(p);
    thread_local std::vector<PointIndex::Match> near;
    glm::dvec3 g = m_trend.a;
    for (const auto& l : m_levels) {
        l->index->radius(p, l->h, near);
        const double inv = 1.0 / l->h;
        for (const auto& m : near) {
            const double r = std::sqrt(m.second) * inv;
            if (r >= 1.0)
                continue;
            const double om = 1.0 - r;
            // d/dx phi(|x - x_j| / h) = -20 (1 - r)^3 (x - x_j) / h^2
            g += l->coeffs[m.first] * (-20.0 * om * om * om * inv * inv) * (p - l->points[m.first]);
        }
    }
    return g;
}

} // namespace polyiso
