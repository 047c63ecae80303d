// Multi-level partition of unity over an adaptive octree (after Ohtake et al., "Multi-level
// partition of unity implicits", 2003).
//
// Every octree cell gets a local least-squares polynomial fitted to the constraints inside its
// support ball (radius = supportFactor x cell diagonal, Wendland-weighted). A cell whose fit
// has a weighted RMS error above the tolerance (MPU uses the maximum; the RMS keeps noisy
// data from driving every cell to the depth limit) is split into 8, as long as its ball holds at
// least 2 x minPoints constraints and the depth limit allows; otherwise it is a leaf. A ball
// with fewer than minPoints constraints grows to the minPoints-th nearest one and then gets a
// linear fit (a quadratic extrapolated from far-away data makes spurious surfaces), and its blend
// weight drops with the share of its points that it had to fetch from afar, so fits that saw
// data win wherever they reach. For oriented points every fit also matches MPU's auxiliary
// points (cell centre and corners, valued by the signed distance to the nearest tangent planes
// where those agree), which keeps a local quadric from closing into a spurious zero set inside a
// cell without data. The field is the weighted blend of the leaf fits: f = sum c_i w_i q_i /
// sum c_i w_i (c_i the leaf's confidence). Every point of the
// root cube lies inside its own leaf's ball (ball radius 0.75 x diagonal > half diagonal), so
// the blend is defined everywhere in the domain; it is C1 (C2 weights, polynomial fits).
#include "scattered/interpolants.h"

#include "core/parallel.h"

#include <Eigen/Dense>

#include <chrono>
#include <cmath>
#include <sstream>

namespace polyiso {

namespace {

inline void quadBasis(const glm::dvec3& y, double v[10])
{
    v[0] = 1.0;
    v[1] = y.x;
    v[2] = y.y;
    v[3] = y.z;
    v[4] = y.x * y.x;
    v[5] = y.y * y.y;
    v[6] = y.z * y.z;
    v[7] = y.x * y.y;
    v[8] = y.x * y.z;
    v[9] = y.y * y.z;
}

inline double evalQuad(const std::array<double, 10>& q, const glm::dvec3& y)
{
    return q[0] + q[1] * y.x + q[2] * y.y + q[3] * y.z + q[4] * y.x * y.x + q[5] * y.y * y.y + q[6] * y.z * y.z
        + q[7] * y.x * y.y + q[8] * y.x * y.z + q[9] * y.y * y.z;
}

inline glm::dvec3 gradQuad(const std::array<double, 10>& q, const glm::dvec3& y)
{
    return {q[1] + 2.0 * q[4] * y.x + q[7] * y.y + q[8] * y.z, q[2] + 2.0 * q[5] * y.y + q[7] * y.x + q[9] * y.z,
            q[3] + 2.0 * q[6] * y.z + q[8] * y.x + q[9] * y.y};
}

// MPU's auxiliary point: a value the local fit must also match where the cell has no data.
struct Aux {
    glm::dvec3 p;
    double value;
    double weight;
};

template <int Terms>
bool solveFit(const std::vector<glm::dvec3>& pts, const std::vector<double>& vals,
              const std::vector<PointIndex::Match>& near, const std::vector<Aux>& aux, const glm::dvec3& c, double R,
              std::array<double, 10>& q)
{
    using Mat = Eigen::Matrix<double, Terms, Terms>;
    using Vec = Eigen::Matrix<double, Terms, 1>;
    Mat A = Mat::Zero();
    Vec b = Vec::Zero();
    double v[10];
    for (const auto& m : near) {
        const double w = WendlandRbf::phi(std::sqrt(m.second) / R);
        if (w <= 0.0)
            continue;
        quadBasis((pts[m.first] - c) / R, v);
        const Eigen::Map<const Vec> vv(v);
        A.noalias() += w * vv * vv.transpose();
        b.noalias() += (w * vals[m.first]) * vv;
    }
    for (const Aux& a : aux) {
        quadBasis((a.p - c) / R, v);
        const Eigen::Map<const Vec> vv(v);
        A.noalias() += a.weight * vv * vv.transpose();
        b.noalias() += (a.weight * a.value) * vv;
    }
    Eigen::FullPivLU<Mat> lu(A);
    lu.setThreshold(1e-9);
    if (lu.rank() < Terms)
        return false;
    const Vec x = lu.solve(b);
    if (!x.allFinite())
        return false;
    q.fill(0.0);
    for (int i = 0; i < Terms; ++i)
        q[std::size_t(i)] = x(i);
    return true;
}

} // namespace

void PartitionOfUnity::fitNode(Node& node, const PointIndex& index, const PointIndex* surface,
                               std::vector<PointIndex::Match>& near, bool& subdivide) const
{
    const double R0 = m_opt.supportFactor * 2.0 * std::sqrt(3.0) * node.half;
    index.radius(node.center, R0, near);
    const std::size_t count0 = near.size();
    const std::size_t minPts = std::size_t(m_opt.minPoints);
    double R = R0;
    if (count0 < minPts) {
        // Grow the ball to the minPoints-th nearest constraint (a little beyond, so it has weight).
        const std::size_t k = std::min(minPts, index.size());
        std::vector<std::uint32_t> idx(k);
        std::vector<double> d2(k);
        const std::size_t m = index.knn(node.center, k, idx.data(), d2.data());
        R = std::max(R0, std::sqrt(d2[m - 1]) * 1.05);
        index.radius(node.center, R, near);
    }
    node.radius = R;
    // Blend weight: a leaf fitted from data in its own ball has full weight; one whose ball
    // had to grow extrapolates, so it yields to those (squared share of its points, at least
    // 1e-3), and the field far from the data follows the nearest fits that saw data.
    node.weight = count0 >= minPts ? 1.0 : std::max(1e-3, double(count0) * double(count0) / double(minPts * minPts));
    // Oriented points: MPU's auxiliary points at the cell's centre and corners, valued by the
    // signed distance to the tangent planes of their 6 nearest surface points where all 6 agree
    // in sign (a point between sheets gets none).
    std::vector<Aux> aux;
    if (surface) {
        double sw = 0.0;
        for (const auto& m : near)
            sw += WendlandRbf::phi(std::sqrt(m.second) / R);
        const double auxWeight = std::max(sw, 1.0) / 27.0;
        std::uint32_t idx[6];
        double d2[6];
        for (int c = 0; c < 9; ++c) {
            const glm::dvec3 q = c == 8 ? node.center
                                        : node.center + node.half * glm::dvec3((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
            const std::size_t k = surface->knn(q, 6, idx, d2);
            double sum = 0.0;
            int pos = 0, neg = 0;
            for (std::size_t a = 0; a < k; ++a) {
                const double d = glm::dot((*m_opt.normals)[idx[a]], q - (*m_opt.surfacePoints)[idx[a]]);
                sum += d;
                (d > 0.0 ? pos : neg) += 1;
            }
            if (k == 0 || (pos > 0 && neg > 0))
                continue;
            const double w = WendlandRbf::phi(glm::length(q - node.center) / R);
            if (w > 0.0)
                aux.push_back({q, sum / double(k), auxWeight * w});
        }
    }
    // Fit the data alone first; only a fit that disagrees in sign with an auxiliary point (a
    // zero set the data do not support, between the data and that point) is fitted again with
    // the auxiliary points. A fit the data determine well (one quadric for a sphere) stays.
    auto signOk = [&] {
        for (const Aux& a : aux)
            if (evalQuad(node.q, (a.p - node.center) / R) * a.value < 0.0)
                return false;
        return true;
    };
    static const std::vector<Aux> none;
    node.degree = count0 >= minPts ? 2 : 1;
    bool ok = false;
    for (const std::vector<Aux>* extra : {&none, static_cast<const std::vector<Aux>*>(&aux)}) {
        if (extra == &aux && (ok && signOk()))
            break;
        node.degree = count0 >= minPts ? 2 : 1;
        ok = node.degree == 2 && solveFit<10>(m_points, m_values, near, *extra, node.center, R, node.q);
        if (!ok) {
            node.degree = 1;
            ok = solveFit<4>(m_points, m_values, near, *extra, node.center, R, node.q);
        }
        if (aux.empty())
            break;
    }
    if (!ok) {
        // Degenerate neighbourhood: weighted mean.
        node.degree = 0;
        double sw = 0.0, swf = 0.0;
        for (const auto& m : near) {
            const double w = WendlandRbf::phi(std::sqrt(m.second) / R);
            sw += w;
            swf += w * m_values[m.first];
        }
        node.q.fill(0.0);
        node.q[0] = sw > 0.0 ? swf / sw : 0.0;
    }
    // Weighted RMS error: robust to noise, unlike the maximum (which a single outlier sets).
    double sw = 0.0, swe = 0.0;
    for (const auto& m : near) {
        const double w = WendlandRbf::phi(std::sqrt(m.second) / R);
        const double e = evalQuad(node.q, (m_points[m.first] - node.center) / R) - m_values[m.first];
        sw += w;
        swe += w * e * e;
    }
    const double err = sw > 0.0 ? std::sqrt(swe / sw) : 0.0;
    subdivide = err > m_opt.tolerance && count0 >= 2 * minPts;
}

PartitionOfUnity::PartitionOfUnity(std::vector<glm::dvec3> points, std::vector<double> values, const Box3& box,
                                   const Options& opt, Interrupter* intr)
    : m_points(std::move(points)), m_values(std::move(values)), m_opt(opt)
{
    const auto t0 = std::chrono::steady_clock::now();
    if (m_points.size() != m_values.size())
        throw InputError("partition of unity: point and value counts differ");
    if (m_opt.minPoints <= 0)
        m_opt.minPoints = 30;
    m_opt.minPoints = std::max(m_opt.minPoints, 10);
    if (m_points.size() < 4)
        throw InputError("partition of unity: needs at least 4 points, got " + std::to_string(m_points.size()));
    if (!(m_opt.supportFactor > 0.5))
        throw InputError("partition of unity: support factor must exceed 0.5 (cells must be covered)");
    if (!(m_opt.tolerance > 0.0)) {
        double lo = m_values[0], hi = m_values[0];
        for (double v : m_values) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        m_opt.tolerance = 1e-3 * std::max(hi - lo, 1e-300);
    }
    m_opt.maxDepth = std::clamp(m_opt.maxDepth, 0, 20);
    const PointIndex index(m_points);
    if ((m_opt.normals == nullptr) != (m_opt.surfacePoints == nullptr)
        || (m_opt.normals && m_opt.normals->size() != m_opt.surfacePoints->size()))
        throw InputError("partition of unity: surface points and normals must be given together, one normal per point");
    std::unique_ptr<PointIndex> surface;
    if (m_opt.surfacePoints && !m_opt.surfacePoints->empty())
        surface = std::make_unique<PointIndex>(*m_opt.surfacePoints);

    Node root;
    root.center = box.center();
    root.half = 0.5 * 1.01 * std::max({box.extent().x, box.extent().y, box.extent().z});
    if (!(root.half > 0.0))
        throw InputError("partition of unity: the domain box is empty");
    m_nodes.push_back(root);
    std::vector<std::int32_t> level{0};
    for (int depth = 0; !level.empty(); ++depth) {
        std::vector<char> split(level.size(), 0);
        parallelFor(
            std::int64_t(level.size()),
            [&](std::int64_t b, std::int64_t e) {
                std::vector<PointIndex::Match> near;
                for (std::int64_t i = b; i < e; ++i) {
                    bool s = false;
                    fitNode(m_nodes[std::size_t(level[std::size_t(i)])], index, surface.get(), near, s);
                    split[std::size_t(i)] = s && depth < m_opt.maxDepth;
                }
            },
            intr, "partition of unity", 4);
        m_depth = depth;
        std::vector<std::int32_t> next;
        for (std::size_t i = 0; i < level.size(); ++i) {
            if (!split[i])
                continue;
            const std::int32_t parent = level[i];
            const std::int32_t first = std::int32_t(m_nodes.size());
            m_nodes[std::size_t(parent)].firstChild = first;
            const glm::dvec3 c = m_nodes[std::size_t(parent)].center;
            const double h = 0.5 * m_nodes[std::size_t(parent)].half;
            for (int o = 0; o < 8; ++o) {
                Node child;
                child.half = h;
                child.center = c + glm::dvec3((o & 1) ? h : -h, (o & 2) ? h : -h, (o & 4) ? h : -h);
                m_nodes.push_back(child);
                next.push_back(first + o);
            }
        }
        if (m_nodes.size() > (std::size_t(1) << 30))
            throw InputError("partition of unity: octree too large; raise the tolerance");
        level.swap(next);
    }
    // Reach boxes, bottom-up (children always follow their parent).
    m_leafCount = 0;
    for (std::size_t i = m_nodes.size(); i-- > 0;) {
        Node& n = m_nodes[i];
        if (n.firstChild < 0) {
            n.reachLo = n.center - glm::dvec3(n.radius);
            n.reachHi = n.center + glm::dvec3(n.radius);
            ++m_leafCount;
        } else {
            n.reachLo = glm::dvec3(std::numeric_limits<double>::infinity());
            n.reachHi = -n.reachLo;
            for (int o = 0; o < 8; ++o) {
                const Node& ch = m_nodes[std::size_t(n.firstChild + o)];
                n.reachLo = glm::min(n.reachLo, ch.reachLo);
                n.reachHi = glm::max(n.reachHi, ch.reachHi);
            }
        }
    }
    m_opt.surfacePoints = m_opt.normals = nullptr; // read during the fit only
    m_stats.constraints = m_points.size();
    m_stats.bytes = std::int64_t(m_nodes.size() * sizeof(Node))
        + std::int64_t(m_points.size()) * std::int64_t(sizeof(glm::dvec3) + sizeof(double));
    m_stats.fitMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::ostringstream d;
    d << "partition of unity, " << m_points.size() << " constraints, " << m_leafCount << " leaves, depth " << m_depth
      << ", tolerance " << m_opt.tolerance << ", min points " << m_opt.minPoints;
    m_stats.detail = d.str();
}

void PartitionOfUnity::evaluate(const glm::dvec3& p, double& sumW, double& sumWF, glm::dvec3* gW, glm::dvec3* gWF) const
{
    sumW = sumWF = 0.0;
    if (gW) {
        *gW = glm::dvec3(0.0);
        *gWF = glm::dvec3(0.0);
    }
    std::int32_t stack[8 * 24];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& n = m_nodes[std::size_t(stack[--top])];
        if (p.x < n.reachLo.x || p.y < n.reachLo.y || p.z < n.reachLo.z || p.x > n.reachHi.x || p.y > n.reachHi.y
            || p.z > n.reachHi.z)
            continue;
        if (n.firstChild >= 0) {
            for (int o = 0; o < 8; ++o)
                stack[top++] = n.firstChild + o;
            continue;
        }
        const glm::dvec3 d = p - n.center;
        const double dist = glm::length(d);
        const double r = dist / n.radius;
        if (r >= 1.0)
            continue;
        const double w = n.weight * WendlandRbf::phi(r);
        const glm::dvec3 y = d / n.radius;
        const double f = evalQuad(n.q, y);
        sumW += w;
        sumWF += w * f;
        if (gW) {
            const double om = 1.0 - r;
            const glm::dvec3 dw = (-20.0 * n.weight * om * om * om / (n.radius * n.radius)) * d;
            *gW += dw;
            *gWF += dw * f + w * gradQuad(n.q, y) / n.radius;
        }
    }
}

double PartitionOfUnity::value(const glm::dvec3& p) const
{
    double sw, swf;
    evaluate(p, sw, swf, nullptr, nullptr);
    if (sw > 0.0)
        return swf / sw;
    // Outside every support (beyond the domain): extrapolate the root's fit.
    const Node& root = m_nodes[0];
    return evalQuad(root.q, (p - root.center) / root.radius);
}

glm::dvec3 PartitionOfUnity::gradient(const glm::dvec3& p) const
{
    double sw, swf;
    glm::dvec3 gw, gwf;
    evaluate(p, sw, swf, &gw, &gwf);
    if (sw > 0.0)
        return (gwf - (swf / sw) * gw) / sw;
    const Node& root = m_nodes[0];
    return gradQuad(root.q, (p - root.center) / root.radius) / root.radius;
}

} // namespace polyiso
