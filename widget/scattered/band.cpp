// The data band (scattered.h, applyDataBand): a wrapper that keeps an oriented fit where there
// are data and clamps it smoothly to "outside" beyond a band of K point spacings.
//
// Closeness to the data is measured by a smooth, density-independent ratio. Every point i gets
// a radius R_i = K h s_i / (kFullAt s) (h = median nearest-neighbour spacing, s_i = distance to
// its 8th neighbour, s = the median of s_i, the ratio s_i / s clamped to [0.5, 3]; so the band
// follows the local spacing of the scan, also across scan lines). With the Wendland C2 weights
// phi_i(x) = phi(|x - p_i| / R_i), psi(x) = sum_i phi_i(x) and psi_i = psi(p_i):
//
//     rho(x) = (sum_i phi_i(x))^2 / sum_i phi_i(x) psi_i,
//
// the density around x relative to the density the nearby points themselves see: about 1 on a
// sheet, whatever its sampling density. At distance d from a flat sheet, rho = I(d/R) / I(0)
// with I(u) = integral_u^1 phi(s) s ds: 0.54 at d = 0.3 R, 0.17 at 0.5 R, 0.02 at 0.7 R, 0 at R.
// The field keeps f / slope (slope = the fit's median gradient length at the points, so that
// F reads like a distance near the data whatever the method's scale) where rho >= kKeepRho
// (d <= 0.4 R), is the constant c = K h beyond rho <= kClampRho (d >= 0.7 R = K h), and in
// between F = c + s(t) (f / slope - c) with the C1 smoothstep s. rho is C2 where psi > 0, so F is as smooth as f. A round hole of radius a in a
// sheet has rho = I(a / R) / I(0) at its centre: holes up to 0.4 R (0.57 of the band) keep the
// fit and close as the method closes them, holes wider than the band stay open.
#include "scattered/scattered.h"

#include "core/parallel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace polyiso {

namespace {

constexpr double kKeepRho = 0.33;  // rho above: the fit unchanged (d <= 0.4 R on a flat sheet)
constexpr double kClampRho = 0.02; // rho below: clamped to outside (d >= 0.7 R)
constexpr double kFullAt = 0.7;    // the clamp is complete at this fraction of R
constexpr int kSpacingNeighbour = 8;

double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

} // namespace

double medianSpacing(const std::vector<glm::dvec3>& points)
{
    if (points.size() < 2)
        return 0.0;
    const PointIndex index(points);
    std::vector<double> nn(points.size());
    parallelFor(std::int64_t(points.size()), [&](std::int64_t b, std::int64_t e) {
        std::uint32_t idx[2];
        double d2[2];
        for (std::int64_t i = b; i < e; ++i) {
            const std::size_t m = index.knn(points[std::size_t(i)], 2, idx, d2);
            nn[std::size_t(i)] = m > 1 ? std::sqrt(d2[1]) : 0.0;
        }
    }, nullptr, "", 256);
    return median(nn);
}

BandedSource::BandedSource(std::shared_ptr<const ScatteredSource> fit, std::vector<glm::dvec3> points, double band,
                           Interrupter* intr)
    : m_fit(std::move(fit)), m_points(std::move(points))
{
    const auto t0 = std::chrono::steady_clock::now();
    if (!m_fit)
        throw InputError("data band: no fit to clamp");
    if (m_points.size() < 2)
        throw InputError("data band: needs at least 2 points");
    m_band = band > 0.0 ? band : kDefaultBand;
    const std::size_t n = m_points.size();
    m_index = std::make_unique<PointIndex>(m_points);
    std::vector<double> nn(n), s(n);
    const std::size_t kk = std::min<std::size_t>(kSpacingNeighbour + 1, n);
    parallelFor(std::int64_t(n), [&](std::int64_t b, std::int64_t e) {
        std::uint32_t idx[kSpacingNeighbour + 1];
        double d2[kSpacingNeighbour + 1];
        for (std::int64_t i = b; i < e; ++i) {
            const std::size_t m = m_index->knn(m_points[std::size_t(i)], kk, idx, d2);
            nn[std::size_t(i)] = m > 1 ? std::sqrt(d2[1]) : 0.0;
            s[std::size_t(i)] = std::sqrt(d2[m - 1]);
        }
    }, intr, "data band", 256);
    m_spacing = median(nn);
    const double sMed = median(s);
    if (!(m_spacing > 0.0) || !(sMed > 0.0))
        throw InputError("data band: the points have no spacing (all duplicates?)");
    m_radii.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double rel = std::clamp(s[i] / sMed, 0.5, 3.0);
        m_radii[i] = m_band * m_spacing * rel / kFullAt;
    }
    m_maxRadius = *std::max_element(m_radii.begin(), m_radii.end());
    m_outside = m_band * m_spacing;
    // psi at every data point.
    m_psi.resize(n);
    parallelFor(std::int64_t(n), [&](std::int64_t b, std::int64_t e) {
        std::vector<PointIndex::Match> near;
        for (std::int64_t i = b; i < e; ++i) {
            const glm::dvec3& p = m_points[std::size_t(i)];
            m_index->radius(p, m_maxRadius, near);
            double psi = 0.0;
            for (const auto& m : near)
                psi += WendlandRbf::phi(std::sqrt(m.second) / m_radii[m.first]);
            m_psi[std::size_t(i)] = psi;
        }
    }, intr, "data band", 64);
    // The fit's own slope at the data (median |grad f| by central differences over up to 512
    // points): F uses f / slope, so that every method reads like a distance near the points and
    // the clamp's constant is in proportion (a shallow fit next to a steep clamp would let the
    // spline's ringing move its zero set).
    {
        const std::size_t m = std::min<std::size_t>(n, 512);
        std::vector<double> g(m);
        const double e = 0.5 * m_spacing;
        parallelFor(std::int64_t(m), [&](std::int64_t b, std::int64_t en) {
            for (std::int64_t k = b; k < en; ++k) {
                const glm::dvec3& p = m_points[std::size_t(k) * n / m];
                glm::dvec3 d;
                for (int a = 0; a < 3; ++a) {
                    glm::dvec3 o(0.0);
                    o[a] = e;
                    d[a] = (m_fit->value(p + o) - m_fit->value(p - o)) / (2.0 * e);
                }
                g[std::size_t(k)] = glm::length(d);
            }
        }, intr, "data band", 16);
        const double slope = median(g);
        m_scale = std::isfinite(slope) && slope > 0.0 ? 1.0 / slope : 1.0;
    }
    m_stats = m_fit->stats();
    m_stats.bytes += std::int64_t(n) * std::int64_t(sizeof(glm::dvec3) + 2 * sizeof(double)) + m_index->bytes();
    m_stats.fitMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    setDomain(m_fit->domain());
    setDefaultIsovalue(m_fit->defaultIsovalue());
    setDescription(m_fit->description());
}

double BandedSource::keep(const glm::dvec3& p) const
{
    std::uint32_t j = 0;
    double d2 = 0.0;
    m_index->knn(p, 1, &j, &d2);
    if (d2 >= m_maxRadius * m_maxRadius)
        return 0.0;
    thread_local std::vector<PointIndex::Match> near;
    m_index->radius(p, m_maxRadius, near);
    double sw = 0.0, swp = 0.0;
    for (const auto& m : near) {
        const double w = WendlandRbf::phi(std::sqrt(m.second) / m_radii[m.first]);
        sw += w;
        swp += w * m_psi[m.first];
    }
    if (!(swp > 0.0))
        return 0.0;
    const double rho = sw * sw / swp;
    const double t = std::clamp((rho - kClampRho) / (kKeepRho - kClampRho), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

double BandedSource::value(const glm::dvec3& p) const
{
    const double k = keep(p);
    if (k <= 0.0)
        return m_outside;
    const double f = m_scale * m_fit->value(p);
    return m_outside + k * (f - m_outside);
}

std::shared_ptr<ScatteredSource> applyDataBand(std::shared_ptr<const ScatteredSource> fit,
                                               const std::vector<glm::dvec3>& points, double band, Interrupter* intr)
{
    auto banded = std::make_shared<BandedSource>(std::move(fit), points, band, intr);
    std::ostringstream d;
    d << banded->stats().detail << ", data band " << banded->band() << " spacings (h = " << banded->spacing() << ")";
    banded->setDetail(d.str());
    return banded;
}

} // namespace polyiso
