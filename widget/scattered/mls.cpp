// Moving least squares over the k nearest neighbours.
#include "scattered/interpolants.h"

#include <Eigen/Dense>

#include <chrono>
#include <cmath>
#include <sstream>

namespace polyiso {

namespace {

constexpr int kMaxMlsK = 256;

// Weighted least-squares fit of a polynomial of `terms` terms (1, 4 or 10) in local coordinates
// y; returns the constant term (the value at y = 0), or false if the system is rank deficient.
template <int Terms>
bool fitAtOrigin(const glm::dvec3* y, const double* f, const double* w, std::size_t m, double& out)
{
    using Mat = Eigen::Matrix<double, Terms, Terms>;
    using Vec = Eigen::Matrix<double, Terms, 1>;
    Mat A = Mat::Zero();
    Vec b = Vec::Zero();
    for (std::size_t i = 0; i < m; ++i) {
        if (w[i] <= 0.0)
            continue;
        Vec v;
        v(0) = 1.0;
        if constexpr (Terms >= 4) {
            v(1) = y[i].x;
            v(2) = y[i].y;
            v(3) = y[i].z;
        }
        if constexpr (Terms >= 10) {
            v(4) = y[i].x * y[i].x;
            v(5) = y[i].y * y[i].y;
            v(6) = y[i].z * y[i].z;
            v(7) = y[i].x * y[i].y;
            v(8) = y[i].x * y[i].z;
            v(9) = y[i].y * y[i].z;
        }
        A.noalias() += w[i] * v * v.transpose();
        b.noalias() += (w[i] * f[i]) * v;
    }
    Eigen::FullPivLU<Mat> lu(A);
    lu.setThreshold(1e-10);
    if (lu.rank() < Terms)
        return false;
    const Vec x = lu.solve(b);
    if (!std::isfinite(x(0)))
        return false;
    out = x(0);
    return true;
}

} // namespace

MlsSource::MlsSource(std::vector<glm::dvec3> points, std::vector<double> values, const Options& opt, Interrupter* intr)
    : m_points(std::move(points)), m_values(std::move(values)), m_opt(opt)
{
    if (m_points.size() != m_values.size())
        throw InputError("MLS: point and value counts differ");
    init(intr);
}

MlsSource::MlsSource(std::vector<glm::dvec3> points, std::vector<glm::dvec3> normals, const Options& opt,
                     Interrupter* intr)
    : m_points(std::move(points)), m_normals(std::move(normals)), m_opt(opt)
{
    if (m_points.size() != m_normals.size())
        throw InputError("MLS: point and normal counts differ");
    m_opt.basis = Basis::Linear;
    init(intr);
}

void MlsSource::init(Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    const Options& opt = m_opt;
    const bool oriented = !m_normals.empty();
    m_k = opt.k > 0 ? opt.k : (oriented ? 30 : opt.basis == Basis::Linear ? 20 : 40);
    m_k = std::min(m_k, kMaxMlsK);
    const int need = oriented ? 1 : opt.basis == Basis::Linear ? 4 : 10;
    if (m_k < need)
        throw InputError("MLS: k = " + std::to_string(m_k) + " is too small for the " + (need == 4 ? "linear" : "quadratic")
                         + " basis (at least " + std::to_string(need) + ")");
    if (m_points.size() < std::size_t(need) + 1 && !oriented)
        throw InputError("MLS: needs at least " + std::to_string(need + 1) + " points, got " + std::to_string(m_points.size()));
    if (intr && intr->cancelled())
        throw BuildCancelled();
    m_index = std::make_unique<PointIndex>(m_points);
    m_stats.constraints = m_points.size();
    m_stats.bytes = std::int64_t(m_points.size()) * std::int64_t(sizeof(glm::dvec3) + sizeof(double))
        + std::int64_t(m_normals.size() * sizeof(glm::dvec3)) + m_index->bytes();
    m_stats.fitMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::ostringstream d;
    d << (oriented && opt.robust ? "robust " : "") << "MLS " << (oriented ? "of tangent planes" : opt.basis == Basis::Linear ? "linear basis" : "quadratic basis") << ", "
      << (opt.weight == Weight::Wendland ? "Wendland" : "Gaussian") << " weights, k = " << m_k << ", "
      << m_points.size() << " points";
    m_stats.detail = d.str();
    if (intr)
        intr->progress("fitting", 1.0);
}

double MlsSource::value(const glm::dvec3& p) const
{
    // k + 1 neighbours: the radius is the distance to the last one, whose weight is zero, so a
    // neighbour enters or leaves the set with weight zero and the field stays continuous.
    const std::size_t want = std::min<std::size_t>(std::size_t(m_k) + 1, m_points.size());
    std::uint32_t idx[kMaxMlsK + 1];
    double d2[kMaxMlsK + 1];
    const std::size_t m = m_index->knn(p, want, idx, d2);
    const double h = std::sqrt(d2[m - 1]);
    if (!(h > 0.0))
        return m_normals.empty() ? m_values[idx[0]] : 0.0;
    if (!m_normals.empty()) {
        double wBase[kMaxMlsK + 1];
        glm::dvec3 dwBase[kMaxMlsK + 1];
        double fx[kMaxMlsK + 1];
        double sw = 0.0, swf = 0.0;
        for (std::size_t i = 0; i < m; ++i) {
            const glm::dvec3 px = p - m_points[idx[i]];
            const double r = std::sqrt(d2[i]) / h;
            const double w = m_opt.weight == Weight::Wendland ? WendlandRbf::phi(r)
                                                              : std::max(0.0, std::exp(-9.0 * r * r) - std::exp(-9.0));
            wBase[i] = w;
            fx[i] = glm::dot(m_normals[idx[i]], px);
            // d/dx of the weight (Wendland: -20 (1 - r)^3 (x - p) / h^2; Gaussian: -18 e^(-9 r^2) (x - p) / h^2)
            const double om = 1.0 - r;
            dwBase[i] = (m_opt.weight == Weight::Wendland ? (r < 1.0 ? -20.0 * om * om * om : 0.0)
                                                           : (r < 1.0 ? -18.0 * std::exp(-9.0 * r * r) : 0.0))
                / (h * h) * px;
            sw += w;
            swf += w * fx[i];
        }
        if (!(sw > 0.0))
            return glm::dot(m_normals[idx[0]], p - m_points[idx[0]]);
        double f = swf / sw;
        if (!m_opt.robust)
            return f;
        // RIMLS (Oztireli et al. 2009, Algorithm 1): iteratively reweighted by the residuals and
        // by the normals' agreement with the current gradient. The first estimate uses the flat
        // weight 1 - r^8 (C1, zero at r = 1; nearly the plain mean of the k neighbours): with the
        // peaked Wendland weight a single point near x (an outlier off the surface) would set it
        // alone, and the reweighting would then lock onto that point's plane instead of dropping it.
        const double sigmaR = m_opt.sigmaR * h, sigmaN = m_opt.sigmaN;
        glm::dvec3 grad(0.0);
        {
            double s0 = 0.0, sf0 = 0.0;
            glm::dvec3 sgw(0.0), sgf(0.0), sn(0.0);
            for (std::size_t i = 0; i < m; ++i) {
                const double r2 = d2[i] / (h * h);
                if (r2 >= 1.0)
                    continue;
                const double r6 = r2 * r2 * r2;
                const double w = 1.0 - r6 * r2;
                const glm::dvec3 dw = (-8.0 * r6 / (h * h)) * (p - m_points[idx[i]]);
                s0 += w;
                sf0 += w * fx[i];
                sgw += dw;
                sgf += dw * fx[i];
                sn += w * m_normals[idx[i]];
            }
            if (s0 > 0.0) {
                f = sf0 / s0;
                grad = (sgf - f * sgw + sn) / s0;
            }
        }
        for (int it = 1; it < m_opt.iterations; ++it) {
            double sW = 0.0, sF = 0.0;
            glm::dvec3 sGw(0.0), sGF(0.0), sN(0.0);
            for (std::size_t i = 0; i < m; ++i) {
                const double er = (fx[i] - f) / sigmaR;
                const glm::dvec3 dn = m_normals[idx[i]] - grad;
                const double alpha = std::exp(-er * er - glm::dot(dn, dn) / (sigmaN * sigmaN));
                const double w = alpha * wBase[i];
                sW += w;
                sF += w * fx[i];
                sGw += alpha * dwBase[i];
                sGF += alpha * dwBase[i] * fx[i];
                sN += w * m_normals[idx[i]];
            }
            if (!(sW > 1e-12 * sw))
                break;
            const double fNew = sF / sW;
            grad = (sGF - fNew * sGw + sN) / sW;
            const bool converged = std::abs(fNew - f) < 1e-4 * h;
            f = fNew;
            if (converged)
                break;
        }
        return f;
    }
    glm::dvec3 y[kMaxMlsK + 1];
    double f[kMaxMlsK + 1], w[kMaxMlsK + 1];
    for (std::size_t i = 0; i < m; ++i) {
        y[i] = (m_points[idx[i]] - p) / h;
        f[i] = m_values[idx[i]];
        const double r = std::sqrt(d2[i]) / h;
        if (m_opt.weight == Weight::Wendland)
            w[i] = WendlandRbf::phi(r);
        else // Gaussian with sigma = h/3, shifted to reach zero at r = 1
            w[i] = std::max(0.0, std::exp(-9.0 * r * r) - std::exp(-9.0));
    }
    double v = 0.0;
    if (m_opt.basis == Basis::Quadratic && fitAtOrigin<10>(y, f, w, m, v))
        return v;
    if (fitAtOrigin<4>(y, f, w, m, v))
        return v;
    // Degenerate neighbourhood (all neighbours on a plane or line): weighted mean.
    double sw = 0.0, swf = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
        sw += w[i];
        swf += w[i] * f[i];
    }
    return sw > 0.0 ? swf / sw : m_values[idx[0]];
}

} // namespace polyiso
