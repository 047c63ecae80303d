// The data band (scattered.h, applyDataBand): a wrapper that keeps an oriented fit where there
// are data and clamps it smoothly to "outside" beyond a band of K point spacings.
//
// Closeness to the data is measured by a smooth, density-independent ratio. Every point i gets
// a radius R_i = K h s_i / (kFullAt s) (h = median nearest-neighbour spacing, s_i = distance to
// its 8th neighbour, s = the median of s_i, the ratio s_i / s clamped to [0.67, 1.5]; so the band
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
// fit and close as the method closes them.
//
// What "outside" means beyond the band: a closed scan's interior is inside. On cells of half a
// band, the cells within the band of a point are "surface"; a flood fill from the domain's faces
// through the other cells reaches everything outside, also through holes wider than about two
// bands; cells it cannot reach are enclosed. The target t is +c outside, -c enclosed and the
// side of the 4 nearest tangent planes near the data, box-blurred once and interpolated
// trilinearly; F = t + s (f - t).
// So an open scan stays open (its back is closed by a thin shell about a band behind it), and a
// closed one is solid, with no inner shell that a coarse spline grid could not resolve.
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
// Local spacing relative to the median, clamped: every query gathers the points within the
// largest radius, so wider clamps cost time quadratically (and let a few isolated points spread).
constexpr double kMinRel = 0.67, kMaxRel = 2.5;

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

BandedSource::BandedSource(std::shared_ptr<const ScatteredSource> fit, std::vector<glm::dvec3> points,
                           std::vector<glm::dvec3> normals, double band, Interrupter* intr)
    : m_fit(std::move(fit)), m_points(std::move(points)), m_normals(std::move(normals))
{
    const auto t0 = std::chrono::steady_clock::now();
    if (!m_fit)
        throw InputError("data band: no fit to clamp");
    if (m_points.size() < 2)
        throw InputError("data band: needs at least 2 points");
    if (m_normals.size() != m_points.size())
        throw InputError("data band: needs one normal per point (oriented points)");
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
    m_band = band;
    if (!(m_band > 0.0)) {
        const Box3 dom = m_fit->domain();
        m_band = std::max(kDefaultBand, dom.valid() ? kMinBandOfDiagonal * dom.diagonal() / m_spacing : 0.0);
    }
    // A band of many spacings (dense data) would gather (band / spacing)^2 points per query: the
    // closeness measure is density-independent, so it uses every stride-th point instead, about
    // kDefaultBand of their own spacings per band (the radii in world units stay the same).
    const std::size_t stride = std::size_t(std::max(1.0, std::floor((m_band / kDefaultBand) * (m_band / kDefaultBand))));
    double sRef = sMed;
    if (stride > 1 && n / stride >= 16) {
        std::vector<glm::dvec3> sp, sn;
        for (std::size_t i = 0; i < n; i += stride) {
            sp.push_back(m_points[i]);
            sn.push_back(m_normals[i]);
        }
        m_points.swap(sp);
        m_normals.swap(sn);
        m_index = std::make_unique<PointIndex>(m_points);
        s.assign(m_points.size(), 0.0);
        const std::size_t ks = std::min<std::size_t>(kSpacingNeighbour + 1, m_points.size());
        parallelFor(std::int64_t(m_points.size()), [&](std::int64_t b, std::int64_t e) {
            std::uint32_t idx[kSpacingNeighbour + 1];
            double d2[kSpacingNeighbour + 1];
            for (std::int64_t i = b; i < e; ++i) {
                const std::size_t m = m_index->knn(m_points[std::size_t(i)], ks, idx, d2);
                s[std::size_t(i)] = std::sqrt(d2[m - 1]);
            }
        }, intr, "data band", 256);
        sRef = median(s);
    }
    const std::size_t nb = m_points.size();
    m_radii.resize(nb);
    for (std::size_t i = 0; i < nb; ++i) {
        const double rel = std::clamp(s[i] / sRef, kMinRel, kMaxRel);
        m_radii[i] = m_band * m_spacing * rel / kFullAt;
    }
    m_maxRadius = *std::max_element(m_radii.begin(), m_radii.end());
    m_outside = m_band * m_spacing;
    // psi at every data point.
    m_psi.resize(nb);
    parallelFor(std::int64_t(nb), [&](std::int64_t b, std::int64_t e) {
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
        const std::size_t m = std::min<std::size_t>(nb, 512);
        std::vector<double> g(m);
        const double e = 0.5 * m_spacing;
        parallelFor(std::int64_t(m), [&](std::int64_t b, std::int64_t en) {
            for (std::int64_t k = b; k < en; ++k) {
                const glm::dvec3& p = m_points[std::size_t(k) * nb / m];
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
    buildSides(intr);
    m_stats = m_fit->stats();
    m_stats.bytes += std::int64_t(nb) * std::int64_t(2 * sizeof(glm::dvec3) + 2 * sizeof(double)) + m_index->bytes()
        + std::int64_t(m_side.size());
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

void BandedSource::buildSides(Interrupter* intr)
{
    // Cells of half the band (at most 256 along the longest axis of the domain), one extra
    // layer around it so the flood fill can start on every face.
    Box3 dom = m_fit->domain();
    if (!dom.valid()) { // a fit without a domain yet: the points' box padded by two bands
        dom.lo = dom.hi = m_points[0];
        for (const glm::dvec3& p : m_points) {
            dom.lo = glm::min(dom.lo, p);
            dom.hi = glm::max(dom.hi, p);
        }
        dom.lo -= glm::dvec3(2.0 * m_outside);
        dom.hi += glm::dvec3(2.0 * m_outside);
    }
    const glm::dvec3 ext = dom.extent();
    const double longest = std::max({ext.x, ext.y, ext.z});
    m_cell = std::max(0.5 * m_outside, longest / 254.0);
    m_gridLo = dom.lo - glm::dvec3(m_cell);
    for (int a = 0; a < 3; ++a)
        m_dims[a] = std::max(3, int(std::ceil(ext[a] / m_cell)) + 2);
    const std::size_t nx = std::size_t(m_dims.x), ny = std::size_t(m_dims.y), nz = std::size_t(m_dims.z);
    const std::size_t cells = nx * ny * nz;
    auto id = [&](int i, int j, int k) { return std::size_t(i) + nx * (std::size_t(j) + ny * std::size_t(k)); };
    // 1: within the band of a point ("surface"), 0: not yet reached, 2: outside (reached).
    std::vector<std::uint8_t> state(cells, 0);
    const int r = int(std::ceil(m_outside / m_cell));
    const double reach2 = (m_outside + 0.5 * m_cell) * (m_outside + 0.5 * m_cell);
    for (const glm::dvec3& p : m_points) {
        const glm::ivec3 c = glm::ivec3(glm::floor((p - m_gridLo) / m_cell));
        for (int dk = -r; dk <= r; ++dk)
            for (int dj = -r; dj <= r; ++dj)
                for (int di = -r; di <= r; ++di) {
                    const glm::ivec3 q = c + glm::ivec3(di, dj, dk);
                    if (glm::any(glm::lessThan(q, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(q, m_dims)))
                        continue;
                    const glm::dvec3 d = m_gridLo + (glm::dvec3(q) + 0.5) * m_cell - p;
                    if (glm::dot(d, d) <= reach2)
                        state[id(q.x, q.y, q.z)] = 1;
                }
    }
    if (intr && intr->cancelled())
        throw BuildCancelled();
    // Flood fill from the faces through cells away from the data (a stack of cell coordinates).
    std::vector<glm::ivec3> stack;
    for (int k = 0; k < m_dims.z; ++k)
        for (int j = 0; j < m_dims.y; ++j)
            for (int i = 0; i < m_dims.x; ++i)
                if ((i == 0 || j == 0 || k == 0 || i == m_dims.x - 1 || j == m_dims.y - 1 || k == m_dims.z - 1)
                    && state[id(i, j, k)] == 0) {
                    state[id(i, j, k)] = 2;
                    stack.emplace_back(i, j, k);
                }
    while (!stack.empty()) {
        const glm::ivec3 c = stack.back();
        stack.pop_back();
        for (int a = 0; a < 3; ++a)
            for (int step = -1; step <= 1; step += 2) {
                glm::ivec3 q = c;
                q[a] += step;
                if (q[a] < 0 || q[a] >= m_dims[a])
                    continue;
                std::uint8_t& st = state[id(q.x, q.y, q.z)];
                if (st == 0) {
                    st = 2;
                    stack.push_back(q);
                }
            }
    }
    // Sides: outside +1, enclosed -1, near the data the side of the nearest points' tangent
    // planes (cheap; the fit itself would cost a full evaluation per cell).
    std::vector<float> side(cells);
    parallelFor(std::int64_t(cells), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t c = b; c < e; ++c) {
            const std::uint8_t st = state[std::size_t(c)];
            if (st == 2) {
                side[std::size_t(c)] = 1.0f;
            } else if (st == 0) {
                side[std::size_t(c)] = -1.0f;
            } else {
                const std::size_t cc = std::size_t(c);
                const glm::dvec3 centre = m_gridLo + (glm::dvec3(double(cc % nx), double((cc / nx) % ny), double(cc / (nx * ny))) + 0.5) * m_cell;
                side[cc] = nearSide(centre) < 0.0 ? -1.0f : 1.0f;
            }
        }
    }, intr, "data band", 4096);
    // One 3x3x3 box blur (three separable passes), so that the target changes over cells, not
    // at a cell face.
    std::vector<float> next(cells);
    for (int axis = 0; axis < 3; ++axis) {
        const std::size_t stride = axis == 0 ? 1 : axis == 1 ? nx : nx * ny;
        const int len = m_dims[axis];
        parallelFor(m_dims.z, [&](std::int64_t kb, std::int64_t ke) {
            for (int k = int(kb); k < int(ke); ++k)
                for (int j = 0; j < m_dims.y; ++j)
                    for (int i = 0; i < m_dims.x; ++i) {
                        const int pos = axis == 0 ? i : axis == 1 ? j : k;
                        const std::size_t cc = id(i, j, k);
                        float sum = side[cc];
                        int cnt = 1;
                        if (pos > 0) {
                            sum += side[cc - stride];
                            ++cnt;
                        }
                        if (pos + 1 < len) {
                            sum += side[cc + stride];
                            ++cnt;
                        }
                        next[cc] = sum / float(cnt);
                    }
        }, intr, "data band", 1);
        side.swap(next);
    }
    m_side.resize(cells);
    for (std::size_t c = 0; c < cells; ++c)
        m_side[c] = std::int8_t(std::lround(127.0f * side[c]));
    m_enclosed = std::size_t(std::count(state.begin(), state.end(), std::uint8_t(0)));
}

double BandedSource::nearSide(const glm::dvec3& p) const
{
    // Mean signed distance to the tangent planes of the 4 nearest points.
    std::uint32_t idx[4];
    double d2[4];
    const std::size_t m = m_index->knn(p, 4, idx, d2);
    double s = 0.0;
    for (std::size_t a = 0; a < m; ++a)
        s += glm::dot(m_normals[idx[a]], p - m_points[idx[a]]);
    return s;
}

double BandedSource::target(const glm::dvec3& p) const
{
    // Trilinear interpolation of the blurred sides between cell centres.
    const glm::dvec3 s = (p - m_gridLo) / m_cell - 0.5;
    glm::ivec3 i0;
    glm::dvec3 t;
    for (int a = 0; a < 3; ++a) {
        const double c = std::clamp(s[a], 0.0, double(m_dims[a] - 1) - 1e-9);
        i0[a] = std::min(int(c), m_dims[a] - 2);
        t[a] = c - i0[a];
    }
    const std::size_t nx = std::size_t(m_dims.x), ny = std::size_t(m_dims.y);
    double v = 0.0;
    for (int c = 0; c < 8; ++c) {
        const int a = i0.x + (c & 1), b = i0.y + ((c >> 1) & 1), d = i0.z + ((c >> 2) & 1);
        const double w = ((c & 1) ? t.x : 1.0 - t.x) * (((c >> 1) & 1) ? t.y : 1.0 - t.y) * (((c >> 2) & 1) ? t.z : 1.0 - t.z);
        v += w * double(m_side[std::size_t(a) + nx * (std::size_t(b) + ny * std::size_t(d))]);
    }
    return m_outside * v / 127.0;
}

double BandedSource::value(const glm::dvec3& p) const
{
    const double k = keep(p);
    const double t = target(p);
    if (k <= 0.0)
        return t;
    const double f = m_scale * m_fit->value(p);
    return t + k * (f - t);
}

std::shared_ptr<ScatteredSource> applyDataBand(std::shared_ptr<const ScatteredSource> fit,
                                               const std::vector<glm::dvec3>& points,
                                               const std::vector<glm::dvec3>& normals, double band, Interrupter* intr)
{
    auto banded = std::make_shared<BandedSource>(std::move(fit), points, normals, band, intr);
    std::ostringstream d;
    d << banded->stats().detail << ", data band " << banded->band() << " spacings (h = " << banded->spacing() << ")";
    banded->setDetail(d.str());
    return banded;
}

} // namespace polyiso
