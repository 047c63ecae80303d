// Chord refinement (see meshrefine.h) in one sweep, parallel and deterministic (fixed chunks):
//  1. every triangle side's sagitta estimate, from its end points in vertex order (so both
//     triangles at a mesh edge compute the same number); the candidates (estimate over a quarter
//     of the tolerance), sorted by their end points, pair up into the edges to look at (a side without a partner lies on the
//     mesh's boundary, a domain or clip face, and keeps its chord there);
//  2. per such edge, its subdivision: halved while it strays by more than the tolerance
//     (overTolerance: the estimate, checked at the midpoint) and the depth allows, every new point the root of g = iso near the piece's midpoint, kept in order
//     with its dyadic position along the edge;
//  3. per triangle, the recursive split by the templates of its split sides: a side is a piece of
//     a mesh edge (split where step 2 put a point) or an edge the templates made inside the
//     triangle (decided the same way, once, and shared by the two children that border it);
//  4. the new vertices appended after the old ones (edge points, then the triangles' inner
//     points, chunk by chunk) and the triangles in their order.
// A side's decision depends on that side alone, so both triangles at a mesh edge split it alike.
#include "core/meshrefine.h"

#include "core/memory.h"
#include "core/mesherimpl.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace polyiso {

namespace {

using meshimpl::gatherCell;

constexpr std::uint32_t kNone = 0xFFFFFFFFu;
constexpr std::uint32_t kLocal = 0x80000000u; // a triangle chunk's own vertex (resolved in step 4)

/// Value and world gradient of g at world points, keeping the last cell's coefficients.
class Evaluator {
public:
    Evaluator(const MeshField& field) : m_field(field), m_spec(field.grid()), m_h(field.grid().cellSizeWS())
    {
        // A complete store with contiguous planes (the dense grid) is read in place.
        std::size_t rs0 = 0, rs1 = 0;
        const double* p0 = field.complete() ? field.storedPlane(0, rs0) : nullptr;
        const double* p1 = p0 ? field.storedPlane(1, rs1) : nullptr;
        if (p1 && rs0 == rs1 && p1 > p0) {
            m_plane0 = p0;
            m_rowStride = std::ptrdiff_t(rs0);
            m_planeStride = p1 - p0;
        }
    }
    bool at(const glm::dvec3& pWS, double& v, glm::dvec3& gWS)
    {
        const glm::dvec3 s = m_spec.worldToGrid(pWS);
        if (!(s.x >= 0.0 && s.y >= 0.0 && s.z >= 0.0 && s.x <= m_spec.dims.x && s.y <= m_spec.dims.y && s.z <= m_spec.dims.z))
            return false; // outside the domain
        glm::dvec3 u;
        const double* rows[9]; // coefficient rows (x fastest), 3 j per k
        if (m_plane0) {
            glm::ivec3 cell;
            for (int a = 0; a < 3; ++a)
                cell[a] = std::clamp(int(std::floor(s[a])), 0, m_spec.dims[a] - 1);
            u = s - glm::dvec3(cell);
            const double* base = m_plane0 + cell.z * m_planeStride + cell.y * m_rowStride + cell.x;
            for (int k = 0; k < 3; ++k)
                for (int j = 0; j < 3; ++j)
                    rows[3 * k + j] = base + k * m_planeStride + j * m_rowStride;
        } else {
            u = s - glm::dvec3(m_cell);
            if (!m_have || u.x < 0.0 || u.y < 0.0 || u.z < 0.0 || u.x > 1.0 || u.y > 1.0 || u.z > 1.0) {
                m_have = gatherCell(m_field, s, m_c, m_cell, u);
                if (!m_have)
                    return false;
            }
            for (int r = 0; r < 9; ++r)
                rows[r] = m_c + 3 * r;
        }
        // Separable: collapse x (weights and derivative weights), then y, then z.
        double wx[3], wy[3], wz[3], dx[3], dy[3], dz[3];
        bsplineWeights<double>(u.x, wx);
        bsplineWeights<double>(u.y, wy);
        bsplineWeights<double>(u.z, wz);
        bsplineWeightDerivs<double>(u.x, dx);
        bsplineWeightDerivs<double>(u.y, dy);
        bsplineWeightDerivs<double>(u.z, dz);
        double val = 0.0, gx = 0.0, gy = 0.0, gz = 0.0;
        for (int k = 0; k < 3; ++k) {
            double a = 0.0, b = 0.0, c = 0.0;
            for (int j = 0; j < 3; ++j) {
                const double* r = rows[3 * k + j];
                const double x0 = wx[0] * r[0] + wx[1] * r[1] + wx[2] * r[2];
                const double x1 = dx[0] * r[0] + dx[1] * r[1] + dx[2] * r[2];
                a += wy[j] * x0;
                b += wy[j] * x1;
                c += dy[j] * x0;
            }
            val += wz[k] * a;
            gx += wz[k] * b;
            gy += wz[k] * c;
            gz += dz[k] * a;
        }
        v = val;
        gWS = glm::dvec3(gx, gy, gz) / m_h;
        return true;
    }

private:
    const MeshField& m_field;
    const GridSpec& m_spec;
    glm::dvec3 m_h;
    const double* m_plane0 = nullptr; // in-place reads: stored coefficient (0, 0, 0), its strides
    std::ptrdiff_t m_rowStride = 0, m_planeStride = 0;
    double m_c[27];                   // otherwise the last gathered cell
    glm::ivec3 m_cell{0};
    bool m_have = false;
};

/// tan(theta / 4) for the angle theta between unit vectors with cosine c (no trigonometry:
/// cos and sin of theta / 2 from c).
inline double tanQuarter(double c)
{
    c = std::clamp(c, -1.0, 1.0);
    return std::sqrt(0.5 * (1.0 - c)) / (1.0 + std::sqrt(0.5 * (1.0 + c)));
}

/// The chord deviation of an edge p0-p1 between unit normals n0, n1 on a circular arc.
inline double sagitta(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& n0, const glm::vec3& n1)
{
    return 0.5 * double(glm::length(p1 - p0)) * tanQuarter(double(glm::dot(n0, n1)));
}



/// g and its gradient at an edge's midpoint, when already evaluated there.
struct MidSample {
    bool have = false;
    double v = 0.0;
    glm::dvec3 g{0.0};
};

/// Projects the midpoint of p0-p1 (unit normals n0, n1 pointing out of the inside) onto g = iso
/// along the mean normal: safeguarded Newton, g changing along the direction as the normals say
/// at every step, at most half the chord away and at most 4x the larger of the tolerance and the
/// chord's estimated deviation (a root farther off belongs to geometry the chord does not see).
/// False where no such root is found, and for an edge the templates made inside a triangle
/// (`inner`) across a crease (end normals more than 90 degrees apart) unless the new normal lies
/// within 90 degrees of both: splitting such diagonals onto another fold of the surface folded
/// triangles where the field outruns the grid (Marschner-Lobb 96^3 at 0.02 cells, triangles
/// facing more than 120 degrees from a vertex normal: 1496 unrefined, 10852 with every crease
/// split, 3964 with this rule, 2552 with no inner edge split across a crease; at 256^3 and
/// 0.06 cells 28 with this rule or with every split, where refusing all inner crease splits left
/// 448 and 30 % fewer split edges).
bool projectMidpoint(Evaluator& ev, double iso, double orient, double hMin, double tol, bool inner, const Box3& region,
                     const glm::vec3& p0f, const glm::vec3& p1f, const glm::vec3& n0, const glm::vec3& n1, MidSample at0, glm::vec3& pOut,
                     glm::vec3& nOut, double& residual)
{
    const bool crease = !(glm::dot(n0, n1) > 0.0);
    const glm::dvec3 p0(p0f), p1(p1f);
    const glm::dvec3 mid = 0.5 * (p0 + p1);
    double t = 0.0, v = 0.0;
    glm::dvec3 g;
    glm::dvec3 d = glm::dvec3(n0) + glm::dvec3(n1);
    const double dl = glm::length(d);
    if (!(dl > 1e-3))
        return false; // normals nearly opposite: no direction to search along
    d /= dl;
    const double reach = std::min(0.5 * glm::length(p1 - p0), 4.0 * std::max(tol, sagitta(p0f, p1f, n0, n1)));
    bool found = false;
    double step = 0.0;
    for (int it = 0; it < 12 && !found; ++it) {
        if (it == 0 && at0.have) {
            v = at0.v;
            g = at0.g;
        } else if (!ev.at(mid + t * d, v, g)) {
            return false;
        }
        const double slope = glm::dot(g, d);
        if (!(orient * slope > 0.0))
            return false;
        step = -(v - iso) / slope;
        t += step;
        if (!(std::abs(t) <= reach))
            return false;
        // Converged: the error after this step is ~ curvature x step^2, below 1e-10 of a cell
        // and far below a float's spacing.
        found = std::abs(step) <= 1e-5 * hMin;
    }
    if (!found)
        return false;
    pOut = glm::vec3(mid + t * d);
    if (glm::any(glm::lessThan(glm::dvec3(pOut), region.lo)) || glm::any(glm::greaterThan(glm::dvec3(pOut), region.hi)))
        return false; // outside the clip box (or the domain): the cut stays at its faces
    // g and its gradient at the last iterate, one tiny step back: the normal, and the residual at
    // the float position to first order (the second-order term is below 1e-10 of a cell's).
    const double gl = glm::length(g);
    if (!(gl > 0.0))
        return false;
    residual = std::abs(v - iso + glm::dot(g, glm::dvec3(pOut) - (mid + (t - step) * d)));
    nOut = glm::vec3(orient * g / gl);
    return !(inner && crease) || (glm::dot(nOut, n0) > 0.0f && glm::dot(nOut, n1) > 0.0f);
}

/// What the sweep shares: the inputs, the mesh, the edges to split and their points.
struct Sweep {
    const MeshField& field;
    double iso, orient, tol, hMin;
    Box3 region; // the mesh's region (world units): new vertices stay inside
    int depth; // halvings per mesh edge; key positions along an edge are multiples of 1 / 2^depth
    const Mesh& mesh;
    std::vector<std::uint32_t> edgeA, edgeB; // step 1: the edges to split, end points a < b
    std::vector<std::uint32_t> ofSide;       // 3 per triangle: the edge of side k (corner k to k + 1), or kNone
    // Step 2: per edge its points [first, first + count) of the arrays below (in order from a to b)
    std::vector<std::uint32_t> first;
    std::vector<std::uint8_t> count;
    std::vector<glm::vec3> pos, nrm;
    std::vector<std::uint8_t> key; // position along the edge, in 1 / 2^depth
};

struct Counts {
    std::int64_t split = 0, kept = 0, limited = 0;
    double residual = 0.0;
    void add(const Counts& o)
    {
        split += o.split;
        kept += o.kept;
        limited += o.limited;
        residual = std::max(residual, o.residual);
    }
};

constexpr double kCheckBelow = 0.25; // estimates from this fraction of the tolerance up are checked at the midpoint

/// sagitta(...) > bound, mostly without square roots: with x = (1 - cos theta) / 2, tan(theta/4)
/// lies in [sqrt(x) / 2, sqrt(x)], so L^2 x / 16 < bound^2 proves it false and L^2 x / 4 ... true.
inline bool candidate(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& n0, const glm::vec3& n1, double bound)
{
    const glm::vec3 e = p1 - p0;
    const double L2 = double(glm::dot(e, e)), x = 0.5 * (1.0 - std::clamp(double(glm::dot(n0, n1)), -1.0, 1.0));
    const double b2 = bound * bound, s2hi = 0.25 * L2 * x; // (L/2)^2 x: the square of the upper bound
    if (s2hi <= b2)
        return false;
    if (0.25 * s2hi > b2)
        return true;
    return sagitta(p0, p1, n0, n1) > bound;
}

/// Whether the chord a-b strays from the surface by more than the tolerance: the circular-arc
/// estimate from the end normals, and where that is within 4x of the tolerance (a surface whose
/// curvature peaks between the ends strays more than the arc), the first-order distance at the
/// midpoint, |g - iso| / |grad g|. A chord whose end normals say less than a quarter of the
/// tolerance is taken as within it.
bool overTolerance(const Sweep& s, Evaluator& ev, const glm::vec3& pa, const glm::vec3& na, const glm::vec3& pb, const glm::vec3& nb,
                   MidSample& mid)
{
    const double est = sagitta(pa, pb, na, nb);
    if (est > s.tol)
        return true;
    if (!(est > kCheckBelow * s.tol))
        return false;
    if (!ev.at(0.5 * (glm::dvec3(pa) + glm::dvec3(pb)), mid.v, mid.g))
        return false;
    mid.have = true;
    return std::abs(mid.v - s.iso) > s.tol * glm::length(mid.g);
}

/// Step 2 for the edges of one chunk: appends their points (in edge order) to the chunk's arrays.
struct EdgeChunk {
    std::vector<glm::vec3> pos, nrm;
    std::vector<std::uint8_t> key;
    std::vector<std::uint8_t> count;
    Counts c;
};

void splitEdge(const Sweep& s, Evaluator& ev, EdgeChunk& out, const glm::vec3& pa, const glm::vec3& na, const glm::vec3& pb,
               const glm::vec3& nb, int lo, int hi, std::uint8_t& n)
{
    MidSample at0;
    if (!overTolerance(s, ev, pa, na, pb, nb, at0))
        return;
    if (hi - lo < 2) {
        ++out.c.limited;
        return;
    }
    glm::vec3 pm, nm;
    double r = 0.0;
    if (!projectMidpoint(ev, s.iso, s.orient, s.hMin, s.tol, false, s.region, pa, pb, na, nb, at0, pm, nm, r)) {
        ++out.c.kept;
        return;
    }
    const int mid = (lo + hi) / 2;
    splitEdge(s, ev, out, pa, na, pm, nm, lo, mid, n);
    out.pos.push_back(pm);
    out.nrm.push_back(nm);
    out.key.push_back(std::uint8_t(mid));
    ++n;
    ++out.c.split;
    out.c.residual = std::max(out.c.residual, r);
    splitEdge(s, ev, out, pm, nm, pb, nb, mid, hi, n);
}

/// Step 3 for the triangles of one chunk.
class TriangleSplitter {
public:
    TriangleSplitter(const Sweep& s, std::uint32_t edgePointBase) : m_s(s), m_ev(s.field), m_base(edgePointBase) {}
    std::vector<glm::vec3> pos, nrm;  // the chunk's inner points (ids kLocal | i)
    std::vector<std::uint32_t> tris; // its triangles (ids: old, edge points, or kLocal | i)
    Counts c;

    void triangle(std::size_t t)
    {
        const std::uint32_t* v = &m_s.mesh.indices[3 * t];
        const std::uint32_t* e = &m_s.ofSide[3 * t];
        if (e[0] == kNone && e[1] == kNone && e[2] == kNone) {
            emit(v[0], v[1], v[2]); // no side over the tolerance (most of a mesh)
            return;
        }
        m_nodes.clear();
        Side sides[3];
        for (int k = 0; k < 3; ++k)
            sides[k] = e[k] == kNone ? Side{false, false, kNone, 0, 0}
                                     : Side{false, v[k] != m_s.edgeA[e[k]], e[k], 0, std::uint8_t(1 << m_s.depth)};
        split(v[0], v[1], v[2], sides, 0);
    }

private:
    /// A side from p to q: a piece [lo, hi] of mesh edge `id` (reversed: q is at lo), or inner
    /// node `id` (reversed: from its q to its p).
    struct Side {
        bool inner, reversed;
        std::uint32_t id;
        std::uint8_t lo, hi;
    };
    struct Node {
        std::uint32_t p, q;
        int depthLeft;
        bool decided = false;
        std::uint32_t mid = kNone;
        std::uint32_t child[2] = {kNone, kNone};
    };
    const Sweep& m_s;
    Evaluator m_ev;
    std::uint32_t m_base; // id of edge point 0
    std::vector<Node> m_nodes;

    const glm::vec3& P(std::uint32_t id) const
    {
        if (id & kLocal)
            return pos[id & ~kLocal];
        return id < m_base ? m_s.mesh.positions[id] : m_s.pos[id - m_base];
    }
    const glm::vec3& N(std::uint32_t id) const
    {
        if (id & kLocal)
            return nrm[id & ~kLocal];
        return id < m_base ? m_s.mesh.normals[id] : m_s.nrm[id - m_base];
    }
    Side innerSide(std::uint32_t p, std::uint32_t q, int depthLeft)
    {
        m_nodes.push_back(Node{p, q, depthLeft});
        return Side{true, false, std::uint32_t(m_nodes.size() - 1), 0, 0};
    }
    static Side rev(Side s)
    {
        s.reversed = !s.reversed;
        return s;
    }
    /// The side's new vertex (kNone: not split) and its halves from p to the new vertex and from
    /// it to q.
    std::uint32_t splitSide(const Side& s, Side& first, Side& second)
    {
        std::uint32_t mid = kNone;
        if (!s.inner) {
            if (s.hi - s.lo < 2)
                return kNone;
            const std::uint8_t k = std::uint8_t((s.lo + s.hi) / 2);
            const std::uint32_t f = m_s.first[s.id];
            for (std::uint32_t i = f; i < f + m_s.count[s.id]; ++i)
                if (m_s.key[i] == k)
                    mid = m_base + i;
            if (mid == kNone)
                return kNone;
            const Side lo{false, s.reversed, s.id, s.lo, k}, hi{false, s.reversed, s.id, k, s.hi};
            first = s.reversed ? hi : lo;
            second = s.reversed ? lo : hi;
            return mid;
        }
        Node& n = m_nodes[s.id];
        if (!n.decided) {
            n.decided = true;
            const glm::vec3 pp = P(n.p), pq = P(n.q), np = N(n.p), nq = N(n.q);
            MidSample at0;
            if (overTolerance(m_s, m_ev, pp, np, pq, nq, at0)) {
                glm::vec3 pm, nm;
                double r = 0.0;
                if (n.depthLeft <= 0) {
                    ++c.limited;
                } else if (!projectMidpoint(m_ev, m_s.iso, m_s.orient, m_s.hMin, m_s.tol, true, m_s.region, pp, pq, np, nq, at0, pm, nm, r)) {
                    ++c.kept;
                } else {
                    const std::uint32_t id = kLocal | std::uint32_t(pos.size());
                    pos.push_back(pm);
                    nrm.push_back(nm);
                    ++c.split;
                    c.residual = std::max(c.residual, r);
                    const std::uint32_t np0 = n.p, nq0 = n.q;
                    const int dl = n.depthLeft - 1;
                    const std::uint32_t self = s.id;
                    const std::uint32_t c0 = innerSide(np0, id, dl).id; // may reallocate m_nodes
                    const std::uint32_t c1 = innerSide(id, nq0, dl).id;
                    m_nodes[self].mid = id;
                    m_nodes[self].child[0] = c0;
                    m_nodes[self].child[1] = c1;
                }
            }
        }
        const Node& d = m_nodes[s.id];
        if (d.mid == kNone)
            return kNone;
        const Side a{true, s.reversed, d.child[0], 0, 0}, b{true, s.reversed, d.child[1], 0, 0};
        first = s.reversed ? b : a;
        second = s.reversed ? a : b;
        return d.mid;
    }
    void emit(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        tris.push_back(x);
        tris.push_back(y);
        tris.push_back(z);
    }
    float len2(std::uint32_t x, std::uint32_t y) const
    {
        const glm::vec3 d = P(x) - P(y);
        return glm::dot(d, d);
    }
    /// Triangle (c0, c1, c2), counter-clockwise, side k from c_k to c_{k+1}; `level` = templates
    /// applied above it.
    void split(std::uint32_t c0, std::uint32_t c1, std::uint32_t c2, const Side* S, int level)
    {
        const std::uint32_t c[3] = {c0, c1, c2};
        std::uint32_t m[3];
        Side h1[3], h2[3];
        int mask = 0;
        for (int k = 0; k < 3; ++k) {
            m[k] = splitSide(S[k], h1[k], h2[k]);
            mask |= int(m[k] != kNone) << k;
        }
        // Inner edges may be halved as often as mesh edges, up to a recursion level that bounds
        // the sweep (then outer pieces, finite, are all that can still split).
        const int dl = level < 2 * m_s.depth ? m_s.depth : 0;
        if (mask == 0) {
            emit(c0, c1, c2);
        } else if (mask == 7) {
            const Side ea = innerSide(m[0], m[1], dl), eb = innerSide(m[1], m[2], dl), ec = innerSide(m[2], m[0], dl);
            const Side t0[3] = {h1[0], rev(ec), h2[2]}, t1[3] = {h2[0], h1[1], rev(ea)}, t2[3] = {rev(eb), h2[1], h1[2]},
                       t3[3] = {ea, eb, ec};
            split(c[0], m[0], m[2], t0, level + 1);
            split(m[0], c[1], m[1], t1, level + 1);
            split(m[2], m[1], c[2], t2, level + 1);
            split(m[0], m[1], m[2], t3, level + 1);
        } else if (mask == 1 || mask == 2 || mask == 4) {
            const int s = mask == 1 ? 0 : mask == 2 ? 1 : 2; // side s split; corner s + 2 is opposite
            const int s1 = (s + 1) % 3, s2 = (s + 2) % 3;
            const Side e = innerSide(m[s], c[s2], dl);
            const Side ta[3] = {h1[s], e, S[s2]}, tb[3] = {h2[s], S[s1], rev(e)};
            split(c[s], m[s], c[s2], ta, level + 1);
            split(m[s], c[s1], c[s2], tb, level + 1);
        } else {
            // Two sides split: the unsplit side x-y, the corner z between the split ones cut off,
            // the quad left split along its shorter diagonal.
            const int u = mask == 6 ? 0 : mask == 5 ? 1 : 2;
            const int u1 = (u + 1) % 3, u2 = (u + 2) % 3;
            const std::uint32_t x = c[u], y = c[u1], z = c[u2], my = m[u1], mz = m[u2];
            const Side e1 = innerSide(my, mz, dl);
            const Side corner[3] = {h2[u1], h1[u2], rev(e1)};
            split(my, z, mz, corner, level + 1);
            if (len2(x, my) <= len2(y, mz)) {
                const Side e2 = innerSide(x, my, dl);
                const Side ta[3] = {S[u], h1[u1], rev(e2)}, tb[3] = {e2, e1, h2[u2]};
                split(x, y, my, ta, level + 1);
                split(x, my, mz, tb, level + 1);
            } else {
                const Side e2 = innerSide(y, mz, dl);
                const Side ta[3] = {S[u], e2, h2[u2]}, tb[3] = {h1[u1], e1, rev(e2)};
                split(x, y, mz, ta, level + 1);
                split(y, my, mz, tb, level + 1);
            }
        }
    }
};

/// Sorts `keys` (with `vals` alongside) by key, stably: least significant digit first, 16 bits
/// at a time, only the digits that `bits` spans.
void radixSort(std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& vals, int bits)
{
    std::vector<std::uint64_t> k2(keys.size());
    std::vector<std::uint32_t> v2(vals.size());
    std::vector<std::size_t> count(1 << 16);
    for (int shift = 0; shift < bits; shift += 16) {
        std::fill(count.begin(), count.end(), 0);
        for (const std::uint64_t k : keys)
            ++count[(k >> shift) & 0xFFFF];
        std::size_t at = 0;
        for (std::size_t& c : count) {
            const std::size_t n = c;
            c = at;
            at += n;
        }
        for (std::size_t i = 0; i < keys.size(); ++i) {
            const std::size_t to = count[(keys[i] >> shift) & 0xFFFF]++;
            k2[to] = keys[i];
            v2[to] = vals[i];
        }
        keys.swap(k2);
        vals.swap(v2);
    }
}

} // namespace

void checkChordOptions(double tolerance, int depth)
{
    if (!(tolerance >= 0.0 && tolerance < std::numeric_limits<double>::infinity()))
        throw InputError("the chord tolerance must be 0 (off) or a positive length, not " + std::to_string(tolerance));
    if (depth < 1 || depth > 7)
        throw InputError("chord refinement halves an edge 1 to 7 times, not " + std::to_string(depth));
}

ChordRefineReport refineChords(const MeshField& field, double iso, bool insideAbove, double toleranceWS, int depth,
                               const Box3& regionWS, Mesh& mesh, Interrupter* intr)
{
    if (!(toleranceWS > 0.0))
        throw InputError("the chord tolerance must be a positive length, not " + std::to_string(toleranceWS));
    checkChordOptions(toleranceWS, depth);
    const glm::dvec3 h = field.grid().cellSizeWS();
    Sweep s{field, iso, insideAbove ? -1.0 : 1.0, toleranceWS, std::min({h.x, h.y, h.z}), regionWS, depth, mesh, {}, {}, {}, {}, {}, {}, {}, {}};
    const std::size_t V = mesh.positions.size(), T = mesh.indices.size() / 3;
    const int K = 1 << depth;
    if (3 * T > std::size_t(kNone))
        throw InputError("the mesh has too many triangles for chord refinement (3 x " + std::to_string(T) + " sides)");
    constexpr std::size_t kChunk = std::size_t(1) << 14;

    // Step 1: the sides over the tolerance, per chunk of triangles, then sorted by end points.
    const std::size_t triChunks = (T + kChunk - 1) / kChunk;
    std::vector<std::vector<std::uint64_t>> overKeys(triChunks);
    std::vector<std::vector<std::uint32_t>> overSides(triChunks);
    reserveHuge(s.ofSide, 3 * T);
    s.ofSide.resize(3 * T);
    parallelFor(
        std::int64_t(triChunks),
        [&](std::int64_t c0, std::int64_t c1) {
            for (std::int64_t c = c0; c < c1; ++c) {
                const std::size_t h0 = std::size_t(c) * kChunk * 3, h1 = std::min(3 * T, h0 + 3 * kChunk);
                for (std::size_t hs = h0; hs < h1; ++hs) {
                    s.ofSide[hs] = kNone;
                    const std::uint32_t p = mesh.indices[hs], q = mesh.indices[hs - hs % 3 + (hs % 3 + 1) % 3];
                    if (p == q)
                        continue; // a degenerate triangle's collapsed side (its others count: see the pairing)
                    const std::uint32_t a = std::min(p, q), b = std::max(p, q);
                    // The candidates: the estimate alone (step 2 checks the midpoints, once per edge).
                    // Both triangles at an edge compute it from the same end points in the same order.
                    if (candidate(mesh.positions[a], mesh.positions[b], mesh.normals[a], mesh.normals[b], kCheckBelow * toleranceWS)) {
                        overKeys[std::size_t(c)].push_back(std::uint64_t(a) << 32 | b);
                        overSides[std::size_t(c)].push_back(std::uint32_t(hs));
                    }
                }
            }
        },
        intr, "refining chords");
    std::vector<std::uint64_t> keys;
    std::vector<std::uint32_t> sides;
    {
        std::size_t n = 0;
        for (const auto& k : overKeys)
            n += k.size();
        keys.reserve(n);
        sides.reserve(n);
        for (std::size_t c = 0; c < triChunks; ++c) {
            keys.insert(keys.end(), overKeys[c].begin(), overKeys[c].end());
            sides.insert(sides.end(), overSides[c].begin(), overSides[c].end());
            overKeys[c] = {};
            overSides[c] = {};
        }
    }
    int vbits = 1;
    while (vbits < 32 && (std::size_t(1) << vbits) < V)
        ++vbits;
    // The key is a << 32 | b: sort on b's bits, then on a's.
    for (auto& k : keys)
        k = (k >> 32) << vbits | (k & 0xFFFFFFFFu);
    radixSort(keys, sides, 2 * vbits);
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i + 1;
        while (j < keys.size() && keys[j] == keys[i])
            ++j;
        auto degenerate = [&](std::uint32_t side) {
            const std::uint32_t* tv = &mesh.indices[side - side % 3];
            return tv[0] == tv[1] || tv[1] == tv[2] || tv[2] == tv[0];
        };
        // An interior edge: two sides, of proper triangles (one side: on the boundary; more: not
        // manifold; a side of a degenerate triangle, which could pair with its own other side:
        // left whole).
        if (j - i == 2 && !degenerate(sides[i]) && !degenerate(sides[i + 1])) {
            const std::uint32_t e = std::uint32_t(s.edgeA.size());
            s.edgeA.push_back(std::uint32_t(keys[i] >> vbits));
            s.edgeB.push_back(std::uint32_t(keys[i] & ((std::uint64_t(1) << vbits) - 1)));
            s.ofSide[sides[i]] = s.ofSide[sides[i + 1]] = e;
        }
        i = j;
    }
    keys = {};
    sides = {};
    const std::size_t E = s.edgeA.size();

    // Step 2, in fixed chunks of edges (the same points for any thread count).
    const std::size_t edgeChunks = (E + kChunk - 1) / kChunk;
    std::vector<EdgeChunk> ec(edgeChunks);
    parallelFor(
        std::int64_t(edgeChunks),
        [&](std::int64_t c0, std::int64_t c1) {
            for (std::int64_t c = c0; c < c1; ++c) {
                Evaluator ev(field); // per chunk: the same cached cells, so the same rounding, for any thread count
                EdgeChunk& out = ec[std::size_t(c)];
                const std::size_t e0 = std::size_t(c) * kChunk, e1 = std::min(E, e0 + kChunk);
                out.count.assign(e1 - e0, 0);
                for (std::size_t e = e0; e < e1; ++e)
                    splitEdge(s, ev, out, mesh.positions[s.edgeA[e]], mesh.normals[s.edgeA[e]], mesh.positions[s.edgeB[e]],
                              mesh.normals[s.edgeB[e]], 0, K, out.count[e - e0]);
            }
        },
        intr, "refining chords");
    Counts total;
    std::size_t edgePoints = 0;
    for (const EdgeChunk& c : ec) {
        edgePoints += c.pos.size();
        total.add(c.c);
    }
    s.first.resize(E);
    s.count.reserve(E);
    s.pos.reserve(edgePoints);
    s.nrm.reserve(edgePoints);
    s.key.reserve(edgePoints);
    for (std::size_t c = 0; c < edgeChunks; ++c) {
        EdgeChunk& ch = ec[c];
        std::uint32_t at = std::uint32_t(s.pos.size());
        for (std::size_t i = 0; i < ch.count.size(); ++i) {
            s.first[c * kChunk + i] = at;
            at += ch.count[i];
        }
        s.count.insert(s.count.end(), ch.count.begin(), ch.count.end());
        s.pos.insert(s.pos.end(), ch.pos.begin(), ch.pos.end());
        s.nrm.insert(s.nrm.end(), ch.nrm.begin(), ch.nrm.end());
        s.key.insert(s.key.end(), ch.key.begin(), ch.key.end());
        ch = EdgeChunk{};
    }
    if (V + edgePoints >= kLocal)
        throw InputError("the refined mesh would have more than 2^31 vertices; use a larger chord tolerance");

    // Step 3, in fixed chunks of triangles.
    const std::uint32_t base = std::uint32_t(V);
    std::vector<TriangleSplitter> tc;
    tc.reserve(triChunks);
    for (std::size_t c = 0; c < triChunks; ++c)
        tc.emplace_back(s, base);
    parallelFor(
        std::int64_t(triChunks),
        [&](std::int64_t c0, std::int64_t c1) {
            for (std::int64_t c = c0; c < c1; ++c) {
                TriangleSplitter& sp = tc[std::size_t(c)];
                const std::size_t t0 = std::size_t(c) * kChunk, t1 = std::min(T, t0 + kChunk);
                sp.tris.reserve(3 * (t1 - t0) + 3 * (t1 - t0) / 4);
                for (std::size_t t = t0; t < t1; ++t)
                    sp.triangle(t);
            }
        },
        intr, "refining chords");

    // Step 4: vertices (old, edge points, each chunk's inner points) and triangles.
    std::size_t vertices = V + edgePoints, indices = 0;
    std::vector<std::size_t> vBase(triChunks), iBase(triChunks);
    for (std::size_t c = 0; c < triChunks; ++c) {
        vBase[c] = vertices;
        iBase[c] = indices;
        vertices += tc[c].pos.size();
        indices += tc[c].tris.size();
        total.add(tc[c].c);
        if (vertices >= kLocal)
            throw InputError("the refined mesh would have more than 2^31 vertices; use a larger chord tolerance");
    }
    ChordRefineReport rep;
    rep.splitEdges = total.split;
    rep.keptEdges = total.kept;
    rep.limitedEdges = total.limited;
    rep.maxResidual = total.residual;
    if (total.split == 0)
        return rep;
    std::vector<std::uint32_t> idx;
    reserveHuge(idx, indices);
    idx.resize(indices);
    {
        std::vector<glm::vec3> p, n;
        reserveHuge(p, vertices);
        reserveHuge(n, vertices);
        p.resize(vertices);
        n.resize(vertices);
        std::copy(mesh.positions.begin(), mesh.positions.end(), p.begin());
        std::copy(mesh.normals.begin(), mesh.normals.end(), n.begin());
        std::copy(s.pos.begin(), s.pos.end(), p.begin() + std::ptrdiff_t(V));
        std::copy(s.nrm.begin(), s.nrm.end(), n.begin() + std::ptrdiff_t(V));
        parallelFor(
            std::int64_t(triChunks),
            [&](std::int64_t c0, std::int64_t c1) {
                for (std::int64_t c = c0; c < c1; ++c) {
                    TriangleSplitter& sp = tc[std::size_t(c)];
                    std::copy(sp.pos.begin(), sp.pos.end(), p.begin() + std::ptrdiff_t(vBase[std::size_t(c)]));
                    std::copy(sp.nrm.begin(), sp.nrm.end(), n.begin() + std::ptrdiff_t(vBase[std::size_t(c)]));
                    const std::uint32_t lb = std::uint32_t(vBase[std::size_t(c)]);
                    std::uint32_t* to = idx.data() + iBase[std::size_t(c)];
                    for (const std::uint32_t i : sp.tris)
                        *to++ = i & kLocal ? lb + (i & ~kLocal) : i;
                }
            },
            intr, "refining chords");
        mesh.positions.swap(p);
        mesh.normals.swap(n);
    }
    mesh.indices = std::move(idx);
    return rep;
}

} // namespace polyiso
