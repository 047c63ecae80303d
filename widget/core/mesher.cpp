#include "core/mesher.h"

#include "core/memory.h"
#include "core/mesherimpl.h"
#include "core/meshrefine.h"
#include "core/parallel.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace polyiso {

void DenseMeshField::coefficientPlane(int sk, int i0, int i1, int j0, int j1, double* out) const
{
    const double* c = m_grid.coefficients().data();
    const std::size_t n = std::size_t(i1 - i0);
    for (int j = j0; j < j1; ++j, out += n)
        std::memcpy(out, c + m_grid.index(i0, j, sk), n * sizeof(double));
}

const double* DenseMeshField::storedPlane(int sk, std::size_t& rowStride) const
{
    rowStride = m_grid.index(0, 1, 0) - m_grid.index(0, 0, 0);
    return m_grid.coefficients().data() + m_grid.index(0, 0, sk);
}

bool DenseMeshField::cellCoefficients(const glm::ivec3& cell, double c[27]) const
{
    m_grid.cellCoefficients(cell, c);
    return true;
}

namespace {

using namespace meshimpl;

struct Plane {
    int sk = -1;
    const double* raw = nullptr; // stored coefficient (xlo, ylo, sk); rows `stride` apart
    std::size_t stride = 0;
    std::vector<double> copy;    // the plane when the field has no contiguous one
    std::vector<double> rmn, rmx; // scratch: row hulls per brick
    std::vector<double> bmn, bmx; // coefficient hull of each brick over this plane
    std::vector<double> mn, mx;  // of each cell over its 3 x 3, where hullDone (per brick)
    std::vector<std::uint8_t> hullDone;
};

/// The bricks of one cell z (a slab's cell) that may hold the surface.
struct SlabMask {
    int cell = -1;
    std::vector<std::uint8_t> active; // nbx x nby, x fastest
};

struct ChunkOut {
    BlockBuffer<glm::vec3> positions, normals;
    BlockBuffer<std::uint32_t> indices;
    std::size_t bottomEnd = 0; // vertices [0, bottomEnd) of the bottom layer (the previous chunk's top)
    std::size_t topBegin = 0;  // the first vertex of the top layer
    double maxResidual = 0.0;
    std::int64_t topologyCubes = 0, unresolvedCubes = 0;
    std::vector<glm::ivec3> topologyCells;
    std::vector<FlaggedCube> flagged;
};

using Spans = std::vector<std::pair<int, int>>;

struct Mesher {
    const MeshField& field;
    Side inside;
    LatticeAxis ax[3];
    int xlo = 0, xhi = 0, ylo = 0, yhi = 0; // coefficient index ranges [lo, hi)
    int nx = 0, ny = 0;                     // raw plane sizes
    int cx0 = 0, cy0 = 0, ncx = 0, ncy = 0; // cell ranges of the hull arrays
    int nbx = 0, nby = 0;                   // bricks per axis (of the whole grid)
    int bxFirst = 0, bxLast = -1;           // the bricks along x that hold lattice edges
    bool skip = true;                       // skip bricks by their coefficient hull
    int k = 1;                              // lattice steps per cell edge
    glm::dvec3 cellSize;
    GridSpec spec;

    Mesher(const MeshField& f, const Side& s, int k, const glm::dvec3& lo, const glm::dvec3& hi)
        : field(f), inside(s), skip(f.complete()), k(k), cellSize(f.grid().cellSizeWS()), spec(f.grid())
    {
        for (int a = 0; a < 3; ++a)
            ax[a] = makeAxis(lo[a], hi[a], spec.dims[a], k);
        xlo = ax[0].ecell.front();
        xhi = ax[0].ecell.back() + 3;
        ylo = ax[1].ecell.front();
        yhi = ax[1].ecell.back() + 3;
        nx = xhi - xlo;
        ny = yhi - ylo;
        cx0 = xlo;
        cy0 = ylo;
        ncx = nx - 2;
        ncy = ny - 2;
        nbx = int(ax[0].bBeg.size());
        nby = int(ax[1].bBeg.size());
        bxFirst = ax[0].ecell.front() / kBrick;
        bxLast = ax[0].ecell.back() / kBrick;
    }

    void fillPlane(Plane& p, int sk) const
    {
        p.sk = sk;
        std::size_t stride = 0;
        if (const double* base = field.storedPlane(sk, stride)) {
            p.raw = base + std::size_t(xlo) + std::size_t(ylo) * stride;
            p.stride = stride;
        } else {
            p.copy.resize(std::size_t(nx) * ny);
            field.coefficientPlane(sk, xlo, xhi, ylo, yhi, p.copy.data());
            p.raw = p.copy.data();
            p.stride = std::size_t(nx);
        }
        // Coefficient hull of each brick over this plane (the cells' hulls follow per brick, on
        // demand, in the active ones).
        const int bx0 = cx0 / kBrick, bx1 = (cx0 + ncx - 1) / kBrick, by0 = cy0 / kBrick, by1 = (cy0 + ncy - 1) / kBrick;
        p.rmn.resize(std::size_t(ny) * nbx);
        p.rmx.resize(std::size_t(ny) * nbx);
        for (int j = 0; j < ny; ++j) {
            const double* v = p.raw + std::size_t(j) * p.stride;
            for (int bx = bx0; bx <= bx1; ++bx) {
                const int i0 = std::max(kBrick * bx, cx0) - xlo, i1 = std::min(kBrick * bx + kBrick, cx0 + ncx) + 2 - xlo;
                double lo, hi;
                if (i1 - i0 == kBrick + 2) { // a whole brick: its six coefficients
                    const double* u = v + i0;
                    lo = std::min(std::min(std::min(u[0], u[1]), std::min(u[2], u[3])), std::min(u[4], u[5]));
                    hi = std::max(std::max(std::max(u[0], u[1]), std::max(u[2], u[3])), std::max(u[4], u[5]));
                } else {
                    lo = hi = v[i0];
                    for (int i = i0 + 1; i < i1; ++i) {
                        lo = std::min(lo, v[i]);
                        hi = std::max(hi, v[i]);
                    }
                }
                p.rmn[std::size_t(j) * nbx + bx] = lo;
                p.rmx[std::size_t(j) * nbx + bx] = hi;
            }
        }
        p.bmn.assign(std::size_t(nbx) * nby, std::numeric_limits<double>::infinity());
        p.bmx.assign(std::size_t(nbx) * nby, -std::numeric_limits<double>::infinity());
        for (int by = by0; by <= by1; ++by) {
            const int j0 = std::max(kBrick * by, cy0) - ylo, j1 = std::min(kBrick * by + kBrick, cy0 + ncy) + 2 - ylo;
            for (int j = j0; j < j1; ++j)
                for (int bx = bx0; bx <= bx1; ++bx) {
                    const std::size_t b = std::size_t(by) * nbx + bx;
                    p.bmn[b] = std::min(p.bmn[b], p.rmn[std::size_t(j) * nbx + bx]);
                    p.bmx[b] = std::max(p.bmx[b], p.rmx[std::size_t(j) * nbx + bx]);
                }
        }
        p.mn.resize(std::size_t(ncy) * ncx);
        p.mx.resize(std::size_t(ncy) * ncx);
        p.hullDone.assign(std::size_t(nbx) * nby, 0);
    }

    /// The coefficient hull of each cell of brick (bx, by) over plane p's 3 x 3 neighbourhood.
    void cellHulls(Plane& p, int bx, int by) const
    {
        std::uint8_t& done = p.hullDone[std::size_t(by) * nbx + bx];
        if (done)
            return;
        done = 1;
        for (int cy = std::max(kBrick * by, cy0); cy < std::min(kBrick * by + kBrick, cy0 + ncy); ++cy)
            for (int cx = std::max(kBrick * bx, cx0); cx < std::min(kBrick * bx + kBrick, cx0 + ncx); ++cx) {
                const double* v = p.raw + std::size_t(cy - ylo) * p.stride + std::size_t(cx - xlo);
                double lo = v[0], hi = v[0];
                for (int j = 0; j < 3; ++j)
                    for (int i = 0; i < 3; ++i) {
                        lo = std::min(lo, v[std::size_t(j) * p.stride + std::size_t(i)]);
                        hi = std::max(hi, v[std::size_t(j) * p.stride + std::size_t(i)]);
                    }
                p.mn[std::size_t(cy - cy0) * ncx + std::size_t(cx - cx0)] = lo;
                p.mx[std::size_t(cy - cy0) * ncx + std::size_t(cx - cx0)] = hi;
            }
    }

    /// Marks the bricks of cell z `cell` whose coefficient hull (planes cell .. cell + 2) may reach
    /// iso. The margin keeps every brick active where rounding could put a lattice value on the
    /// other side of iso than all of its coefficients.
    void fillMask(SlabMask& m, int cell, const Plane* const p[3]) const
    {
        m.cell = cell;
        m.active.assign(std::size_t(nbx) * nby, 1);
        if (!skip)
            return;
        const double iso = inside.iso;
        for (std::size_t b = 0; b < m.active.size(); ++b) {
            const double lo = std::min(std::min(p[0]->bmn[b], p[1]->bmn[b]), p[2]->bmn[b]);
            const double hi = std::max(std::max(p[0]->bmx[b], p[1]->bmx[b]), p[2]->bmx[b]);
            const double margin = 1e-12 * std::max(std::abs(lo), std::abs(hi)) + 1e-300;
            m.active[b] = lo <= iso + margin && hi >= iso - margin;
        }
    }

    /// Appends the spans [first, last] of lattice points (or, with edges, [first, last) of lattice
    /// edges) along x of the active bricks in mask rows r0 and r1 (r1 may be null), merged.
    void spansOf(const std::uint8_t* r0, const std::uint8_t* r1, Spans& s) const
    {
        s.clear();
        for (int bx = bxFirst; bx <= bxLast; ++bx) {
            if (!(r0[bx] || (r1 && r1[bx])))
                continue;
            const int a = ax[0].bBeg[std::size_t(bx)], b = ax[0].bEnd[std::size_t(bx)];
            if (!s.empty() && s.back().second >= a)
                s.back().second = b;
            else
                s.emplace_back(a, b);
        }
    }

    /// The 27 coefficients of cell (cx, cy, p[0]->sk) read from the resident planes p[0..2]
    /// (planes sk .. sk + 2 of a complete field: every coefficient there is a stored one).
    void residentCell(const Plane* const p[3], int cx, int cy, double c[27]) const
    {
        for (int k = 0; k < 3; ++k) {
            const std::size_t S = p[k]->stride;
            const double* v = p[k]->raw + std::size_t(cy - ylo) * S + std::size_t(cx - xlo);
            for (int j = 0; j < 3; ++j, v += S) {
                c[9 * k + 3 * j] = v[0];
                c[9 * k + 3 * j + 1] = v[1];
                c[9 * k + 3 * j + 2] = v[2];
            }
        }
    }

    /// Emits a vertex at grid point s (on g = iso), which lies in cell `cell` (planes p hold its
    /// coefficients when the field is complete): position, outward normal, residual.
    std::uint32_t emit(ChunkOut& out, const glm::dvec3& s, const glm::ivec3& cell, const Plane* const p[3]) const
    {
        const glm::dvec3 pWS = spec.gridToWorld(s);
        const glm::vec3 pf(pWS);
        double c[27];
        glm::ivec3 at = cell;
        glm::dvec3 u = s - glm::dvec3(cell);
        glm::vec3 n(0.0f);
        bool have = true;
        if (field.complete())
            residentCell(p, cell.x, cell.y, c);
        else
            have = gatherCell(field, s, c, at, u);
        if (have) {
            const glm::dvec3 gWS = gradCell27<double>(c, u) / cellSize;
            const double len = glm::length(gWS);
            if (len > 0.0)
                n = glm::vec3((inside.above ? -1.0 : 1.0) * gWS / len);
            const glm::dvec3 uf = spec.worldToGrid(glm::dvec3(pf)) - glm::dvec3(at);
            out.maxResidual = std::max(out.maxResidual, std::abs(evalCell27(c, uf) - inside.iso));
        }
        out.positions.push_back(pf);
        out.normals.push_back(n);
        return std::uint32_t(out.positions.size() - 1);
    }

    struct Layer {
        std::vector<double> V;
        std::vector<std::uint8_t> in;
        std::vector<std::int32_t> xId, yId;
    };

    /// Per-chunk state: the resident planes, the masks of the last cells, scratch rows.
    struct State {
        std::array<Plane, 4> planes;
        std::array<SlabMask, 3> masks;
        std::vector<double> q[3];
        Spans spans;
        // With k > 1, per cell of the current cell z (shared by its k slabs, ncx x ncy): -1 not
        // yet known, else whether g is monotone along every axis in the cell (netMonotone: its
        // k^3 cubes all agree).
        std::vector<std::int8_t> monotone;
        int monotoneZ = -1;
        Plane& plane(int sk)
        {
            for (Plane& p : planes)
                if (p.sk == sk)
                    return p;
            throw std::logic_error("mesher: plane not resident");
        }
    };

    void ensure(State& st, int first) const
    {
        const int lastPlane = field.grid().dims.z + 1;
        for (int sk = first; sk <= std::min(first + 3, lastPlane); ++sk) {
            if (std::any_of(st.planes.begin(), st.planes.end(), [&](const Plane& p) { return p.sk == sk; }))
                continue;
            Plane* victim = nullptr;
            for (Plane& p : st.planes)
                if (p.sk < first || p.sk > first + 3)
                    victim = &p;
            fillPlane(*victim, sk);
        }
    }

    const SlabMask& mask(State& st, int cell) const
    {
        SlabMask* victim = &st.masks[0];
        for (SlabMask& m : st.masks) {
            if (m.cell == cell)
                return m;
            if (m.cell < victim->cell)
                victim = &m;
        }
        const Plane* p[3] = {&st.plane(cell), &st.plane(cell + 1), &st.plane(cell + 2)};
        fillMask(*victim, cell, p);
        return *victim;
    }

    /// What a chunk works in, kept from one chunk to the next.
    struct Scratch {
        State state;
        Layer bottom, top;
        std::vector<std::int32_t> zId;
    };

    void layer(State& st, int L, Layer& layer, ChunkOut& out) const;
    void slab(State& st, int L, const Layer& bottom, const Layer& top, std::vector<std::int32_t>& zId, ChunkOut& out) const;
    void run(int z0, int z1, ChunkOut& out, Scratch& scratch, Interrupter* intr) const;
    int checkCube(const Plane* const p[3], int ix, int iy, int L, std::uint8_t corners, std::int8_t* monotone) const;
};

/// Lattice layer L: its values and inside bits at the points of the bricks of both slabs it
/// bounds, and its vertices on x and y edges (row by row, x edges first, as a dense pass would).
void Mesher::layer(State& st, int L, Layer& layer, ChunkOut& out) const
{
    const int Mx = ax[0].edges(), My = ax[1].edges(), Mz = ax[2].edges();
    const std::size_t W = std::size_t(Mx + 1);
    const int pc = ax[2].pcell[std::size_t(L)];
    const auto& w = ax[2].pw[std::size_t(L)];
    const Plane* p[3] = {&st.plane(pc), &st.plane(pc + 1), &st.plane(pc + 2)};
    const SlabMask* m0 = L > 0 ? &mask(st, ax[2].ecell[std::size_t(L - 1)]) : nullptr;
    const SlabMask* m1 = L < Mz ? &mask(st, ax[2].ecell[std::size_t(L)]) : nullptr;
    std::vector<std::uint8_t> active(std::size_t(nbx) * nby, 0);
    for (std::size_t b = 0; b < active.size(); ++b)
        active[b] = (m0 && m0->active[b]) || (m1 && m1->active[b]);
    layer.V.resize(W * (My + 1));
    layer.in.resize(W * (My + 1));
    layer.xId.resize(std::size_t(Mx) * (My + 1));
    layer.yId.resize(W * std::size_t(My));
    for (auto& q : st.q)
        q.resize(std::size_t(nx));
    Spans& spans = st.spans;
    for (int iy = 0; iy <= My; ++iy) {
        const int b0 = ax[1].pbLo[std::size_t(iy)], b1 = ax[1].pbHi[std::size_t(iy)];
        spansOf(&active[std::size_t(b0) * nbx], b1 != b0 ? &active[std::size_t(b1) * nbx] : nullptr, spans);
        const auto& wy = ax[1].pw[std::size_t(iy)];
        const int ry = ax[1].pcell[std::size_t(iy)] - ylo;
        for (const auto& [a, b] : spans) {
            // Rows of the three planes collapsed along y (x raw), then along x and z.
            const int c0 = ax[0].pcell[std::size_t(a)] - xlo, c1 = ax[0].pcell[std::size_t(b)] - xlo + 2;
            for (int s = 0; s < 3; ++s) {
                const double* r0 = p[s]->raw + std::size_t(ry) * p[s]->stride;
                const std::size_t S = p[s]->stride;
                double* q = st.q[s].data();
                for (int i = c0; i <= c1; ++i)
                    q[i] = wy[0] * r0[i] + wy[1] * r0[i + S] + wy[2] * r0[i + 2 * S];
            }
            double* V = &layer.V[std::size_t(iy) * W];
            std::uint8_t* in = &layer.in[std::size_t(iy) * W];
            for (int ix = a; ix <= b; ++ix) {
                const auto& wx = ax[0].pw[std::size_t(ix)];
                const int c = ax[0].pcell[std::size_t(ix)] - xlo;
                double t[3];
                for (int s = 0; s < 3; ++s) {
                    const double* q = st.q[s].data();
                    t[s] = wx[0] * q[c] + wx[1] * q[c + 1] + wx[2] * q[c + 2];
                }
                V[ix] = w[0] * t[0] + w[1] * t[1] + w[2] * t[2];
            }
            if (!field.complete())
                for (int ix = a; ix <= b; ++ix) {
                    const glm::dvec3 s(ax[0].pos[std::size_t(ix)], ax[1].pos[std::size_t(iy)], ax[2].pos[std::size_t(L)]);
                    if (!field.touchesStored(s))
                        V[ix] = field.substitute(s, inside.iso);
                }
            for (int ix = a; ix <= b; ++ix)
                in[ix] = inside(V[ix]);
            std::int32_t* xId = &layer.xId[std::size_t(iy) * Mx];
            for (int ix = a; ix < b; ++ix) {
                xId[ix] = -1;
                if (in[ix] == in[ix + 1])
                    continue;
                double d[3];
                const int q = ax[0].ecell[std::size_t(ix)] - xlo;
                for (int m = 0; m < 3; ++m)
                    d[m] = w[0] * st.q[0][std::size_t(q + m)] + w[1] * st.q[1][std::size_t(q + m)] + w[2] * st.q[2][std::size_t(q + m)];
                const double u = edgeRoot(d, ax[0].eua[std::size_t(ix)], ax[0].eub[std::size_t(ix)], inside.iso);
                xId[ix] = std::int32_t(
                    emit(out, {ax[0].ecell[std::size_t(ix)] + u, ax[1].pos[std::size_t(iy)], ax[2].pos[std::size_t(L)]},
                         {ax[0].ecell[std::size_t(ix)], ax[1].pcell[std::size_t(iy)], pc}, p));
            }
        }
    }
    for (int iy = 0; iy < My; ++iy) {
        const int by = ax[1].ecell[std::size_t(iy)] / kBrick;
        spansOf(&active[std::size_t(by) * nbx], nullptr, spans);
        const int ey = ax[1].ecell[std::size_t(iy)] - ylo;
        for (const auto& [a, b] : spans)
            for (int ix = a; ix <= b; ++ix) {
                const std::size_t i = std::size_t(iy) * W + std::size_t(ix);
                layer.yId[i] = -1;
                if (layer.in[i] == layer.in[i + W])
                    continue;
                const auto& wx = ax[0].pw[std::size_t(ix)];
                const int c = ax[0].pcell[std::size_t(ix)] - xlo;
                double d[3];
                for (int m = 0; m < 3; ++m) {
                    double R[3];
                    for (int s = 0; s < 3; ++s) {
                        const double* row = p[s]->raw + std::size_t(ey + m) * p[s]->stride;
                        R[s] = wx[0] * row[c] + wx[1] * row[c + 1] + wx[2] * row[c + 2];
                    }
                    d[m] = w[0] * R[0] + w[1] * R[1] + w[2] * R[2];
                }
                const double u = edgeRoot(d, ax[1].eua[std::size_t(iy)], ax[1].eub[std::size_t(iy)], inside.iso);
                layer.yId[i] = std::int32_t(
                    emit(out, {ax[0].pos[std::size_t(ix)], ax[1].ecell[std::size_t(iy)] + u, ax[2].pos[std::size_t(L)]},
                         {ax[0].pcell[std::size_t(ix)], ax[1].ecell[std::size_t(iy)], pc}, p));
            }
    }
}

/// Slab L (between layers L and L + 1): the vertices on its z edges, then its cubes' topology
/// checks and triangles, in the active bricks of its cell.
void Mesher::slab(State& st, int L, const Layer& bottom, const Layer& top, std::vector<std::int32_t>& zId, ChunkOut& out) const
{
    const CaseTable& table = caseTable();
    const int Mx = ax[0].edges(), My = ax[1].edges();
    const std::size_t W = std::size_t(Mx + 1);
    const int ez = ax[2].ecell[std::size_t(L)];
    Plane* pz[3] = {&st.plane(ez), &st.plane(ez + 1), &st.plane(ez + 2)};
    const std::vector<std::uint8_t>& active = mask(st, ez).active;
    for (int by = 0; by < nby; ++by)
        for (int bx = 0; bx < nbx; ++bx)
            if (active[std::size_t(by) * nbx + bx])
                for (Plane* p : pz)
                    cellHulls(*p, bx, by);
    Spans& spans = st.spans;
    for (int iy = 0; iy <= My; ++iy) {
        const int b0 = ax[1].pbLo[std::size_t(iy)], b1 = ax[1].pbHi[std::size_t(iy)];
        spansOf(&active[std::size_t(b0) * nbx], b1 != b0 ? &active[std::size_t(b1) * nbx] : nullptr, spans);
        const auto& wy = ax[1].pw[std::size_t(iy)];
        const int ry = ax[1].pcell[std::size_t(iy)] - ylo;
        for (const auto& [a, b] : spans)
            for (int ix = a; ix <= b; ++ix) {
                const std::size_t i = std::size_t(iy) * W + std::size_t(ix);
                zId[i] = -1;
                if (bottom.in[i] == top.in[i])
                    continue;
                const auto& wx = ax[0].pw[std::size_t(ix)];
                const int c = ax[0].pcell[std::size_t(ix)] - xlo;
                double d[3];
                for (int s = 0; s < 3; ++s) {
                    const double* r0 = pz[s]->raw + std::size_t(ry) * pz[s]->stride;
                    const std::size_t S = pz[s]->stride;
                    double q[3];
                    for (int m = 0; m < 3; ++m)
                        q[m] = wy[0] * r0[c + m] + wy[1] * r0[c + m + S] + wy[2] * r0[c + m + 2 * S];
                    d[s] = wx[0] * q[0] + wx[1] * q[1] + wx[2] * q[2];
                }
                const double u = edgeRoot(d, ax[2].eua[std::size_t(L)], ax[2].eub[std::size_t(L)], inside.iso);
                zId[i] = std::int32_t(emit(out, {ax[0].pos[std::size_t(ix)], ax[1].pos[std::size_t(iy)], ez + u},
                                           {ax[0].pcell[std::size_t(ix)], ax[1].pcell[std::size_t(iy)], ez}, pz));
            }
    }
    if (k > 1 && ez != st.monotoneZ) {
        st.monotone.assign(std::size_t(ncx) * std::size_t(ncy), -1);
        st.monotoneZ = ez;
    }
    for (int iy = 0; iy < My; ++iy) {
        const int cyr = ax[1].ecell[std::size_t(iy)] - cy0;
        spansOf(&active[std::size_t(ax[1].ecell[std::size_t(iy)] / kBrick) * nbx], nullptr, spans);
        for (const auto& [ea, eb] : spans)
            for (int ix = ea; ix < eb; ++ix) {
                const std::size_t i = std::size_t(iy) * W + std::size_t(ix);
                const int config = bottom.in[i] | bottom.in[i + 1] << 1 | bottom.in[i + W] << 2 | bottom.in[i + W + 1] << 3
                    | top.in[i] << 4 | top.in[i + 1] << 5 | top.in[i + W] << 6 | top.in[i + W + 1] << 7;
                // Cubes in a cell whose coefficient hull reaches iso are checked against the
                // exact spline (the others cannot hold the surface).
                const std::size_t hc = std::size_t(cyr) * ncx + std::size_t(ax[0].ecell[std::size_t(ix)] - cx0);
                const double lo = std::min(std::min(pz[0]->mn[hc], pz[1]->mn[hc]), pz[2]->mn[hc]);
                const double hi = std::max(std::max(pz[0]->mx[hc], pz[1]->mx[hc]), pz[2]->mx[hc]);
                if (lo <= inside.iso && inside.iso <= hi) {
                    const int r = checkCube(pz, ix, iy, L, std::uint8_t(config),
                                            k > 1 ? &st.monotone[std::size_t(cyr) * std::size_t(ncx) + std::size_t(ax[0].ecell[std::size_t(ix)] - cx0)] : nullptr);
                    if (r == 1) {
                        ++out.topologyCubes;
                        FlaggedCube fc{{ax[0].ecell[std::size_t(ix)], ax[1].ecell[std::size_t(iy)], ez},
                                       {ax[0].eua[std::size_t(ix)], ax[1].eua[std::size_t(iy)], ax[2].eua[std::size_t(L)]},
                                       {ax[0].eub[std::size_t(ix)], ax[1].eub[std::size_t(iy)], ax[2].eub[std::size_t(L)]}};
                        out.flagged.push_back(fc);
                        if (out.topologyCells.size() < 256)
                            out.topologyCells.push_back(fc.cell);
                    } else if (r == 2) {
                        ++out.unresolvedCubes;
                    }
                }
                if (config == 0 || config == 255)
                    continue;
                int bits = 0;
                if (const int amb = table.ambiguous[config]) {
                    for (int f = 0; f < 6; ++f) {
                        if (!((amb >> f) & 1))
                            continue;
                        // The spline at the face centre decides, the same for both cubes.
                        const int a = f / 2, side = f % 2;
                        const int idx[3] = {ix, iy, L};
                        glm::dvec3 s;
                        for (int b = 0; b < 3; ++b) {
                            const auto& A = ax[b].pos;
                            s[b] = b == a ? A[std::size_t(idx[b] + side)] : 0.5 * (A[std::size_t(idx[b])] + A[std::size_t(idx[b] + 1)]);
                        }
                        double c[27];
                        glm::ivec3 cell;
                        glm::dvec3 u;
                        if (gatherCell(field, s, c, cell, u) && inside(evalCell27(c, u)))
                            bits |= 1 << f;
                    }
                }
                const CaseEntry& ce = table.entries[std::size_t(config * 64 + bits)];
                for (int t = 0; t < 3 * ce.count; ++t) {
                    const int e = ce.edges[t];
                    const int axis = e / 4, p = (e & 1), q = (e >> 1) & 1;
                    std::int32_t id;
                    if (axis == 0)
                        id = (q ? top : bottom).xId[std::size_t(iy + p) * Mx + std::size_t(ix)];
                    else if (axis == 1)
                        id = (q ? top : bottom).yId[std::size_t(iy) * W + std::size_t(ix + p)];
                    else
                        id = zId[std::size_t(iy + q) * W + std::size_t(ix + p)];
                    out.indices.push_back(std::uint32_t(id));
                }
            }
    }
}

void Mesher::run(int z0, int z1, ChunkOut& out, Scratch& scratch, Interrupter* intr) const
{
    const int Mx = ax[0].edges(), My = ax[1].edges();
    State& st = scratch.state;
    for (Plane& p : st.planes)
        p.sk = -1;
    for (SlabMask& m : st.masks)
        m.cell = -1;
    Layer& bottom = scratch.bottom;
    Layer& top = scratch.top;
    std::vector<std::int32_t>& zId = scratch.zId;
    zId.resize(std::size_t(Mx + 1) * (My + 1));
    ensure(st, ax[2].ecell[std::size_t(std::max(z0 - 1, 0))]);
    layer(st, z0, bottom, out);
    out.bottomEnd = out.positions.size();
    for (int L = z0; L < z1; ++L) {
        if (intr && intr->cancelled())
            return;
        ensure(st, ax[2].ecell[std::size_t(L)]);
        if (L + 1 == z1)
            out.topBegin = out.positions.size();
        layer(st, L + 1, top, out);
        slab(st, L, bottom, top, zId, out);
        std::swap(bottom, top);
    }
}

int Mesher::checkCube(const Plane* const p[3], const int ix, const int iy, const int L, const std::uint8_t config,
                      std::int8_t* monotone) const
{
    if (monotone && *monotone == 1)
        return 0;
    const glm::ivec3 cell(ax[0].ecell[std::size_t(ix)], ax[1].ecell[std::size_t(iy)], ax[2].ecell[std::size_t(L)]);
    double c[27];
    if (field.complete())
        residentCell(p, cell.x, cell.y, c);
    else if (!field.cellCoefficients(cell, c))
        return 0;
    // One test for the cell's k^3 cubes: where g is monotone along every axis in the whole cell,
    // none of them can disagree with its corners.
    if (monotone) {
        if (*monotone < 0) {
            double b[27];
            cellBernstein27(c, b);
            *monotone = netMonotone(b) ? 1 : 0;
        }
        if (*monotone)
            return 0;
    }
    const double ua[3] = {ax[0].eua[std::size_t(ix)], ax[1].eua[std::size_t(iy)], ax[2].eua[std::size_t(L)]};
    const double ub[3] = {ax[0].eub[std::size_t(ix)], ax[1].eub[std::size_t(iy)], ax[2].eub[std::size_t(L)]};
    return checkSubCube(inside, c, ua, ub, config);
}

std::string num(double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

MeshResult extractAt(const MeshField& field, const MeshOptions& opt, int k, bool insideAbove, const glm::dvec3& lo,
                     const glm::dvec3& hi, Interrupter* intr, std::vector<FlaggedCube>* flaggedOut = nullptr)
{
    const auto t0 = std::chrono::steady_clock::now();
    const Mesher m(field, Side{opt.isovalue, insideAbove}, k, lo, hi);
    const int Mz = m.ax[2].edges();
    const int chunks = std::min(Mz, workerCount() * 8);
    std::vector<ChunkOut> outs(static_cast<std::size_t>(chunks));
    std::mutex poolMutex;
    std::vector<std::unique_ptr<Mesher::Scratch>> pool;
    parallelFor(
        chunks,
        [&](std::int64_t b, std::int64_t e) {
            std::unique_ptr<Mesher::Scratch> scratch;
            {
                const std::lock_guard<std::mutex> lock(poolMutex);
                if (!pool.empty()) {
                    scratch = std::move(pool.back());
                    pool.pop_back();
                }
            }
            if (!scratch)
                scratch = std::make_unique<Mesher::Scratch>();
            for (std::int64_t c = b; c < e; ++c)
                m.run(int(c * Mz / chunks), int((c + 1) * Mz / chunks), outs[std::size_t(c)], *scratch, intr);
            const std::lock_guard<std::mutex> lock(poolMutex);
            pool.push_back(std::move(scratch));
        },
        intr, "mesh");

    // Stitch the chunks: the bottom layer of chunk c + 1 is the top layer of chunk c, emitted in
    // the same order, so its vertices map onto those (and the mesh is the same for any number
    // of chunks: the order of a single pass).
    MeshResult res;
    std::vector<std::uint64_t> offset(std::size_t(chunks) + 1, 0);
    std::vector<std::size_t> dropped(std::size_t(chunks), 0), triOffset(std::size_t(chunks) + 1, 0);
    for (int c = 0; c < chunks; ++c) {
        const ChunkOut& o = outs[std::size_t(c)];
        dropped[std::size_t(c)] = c > 0 ? o.bottomEnd : 0;
        offset[std::size_t(c) + 1] = offset[std::size_t(c)] + o.positions.size() - dropped[std::size_t(c)];
        triOffset[std::size_t(c) + 1] = triOffset[std::size_t(c)] + o.indices.size();
    }
    if (offset.back() >= std::numeric_limits<std::uint32_t>::max())
        throw InputError("the mesh would have " + std::to_string(offset.back()) + " vertices, more than 2^32 - 1");
    std::vector<std::size_t> topBegin(static_cast<std::size_t>(chunks));
    for (int c = 0; c < chunks; ++c)
        topBegin[std::size_t(c)] = outs[std::size_t(c)].topBegin;
    MeshReport& rep = res.report;
    for (const ChunkOut& o : outs) {
        rep.maxResidual = std::max(rep.maxResidual, o.maxResidual);
        rep.topologyCubes += o.topologyCubes;
        rep.unresolvedCubes += o.unresolvedCubes;
        for (const glm::ivec3& cell : o.topologyCells)
            if (rep.topologyCells.size() < 256)
                rep.topologyCells.push_back(cell);
        if (flaggedOut)
            flaggedOut->insert(flaggedOut->end(), o.flagged.begin(), o.flagged.end());
    }
    // Positions, normals and indices are appended chunk by chunk, one array per task: reserved
    // (on huge pages, memory.h) and inserted, never zero-filled first (that pass touched every
    // page once more).
    Mesh& mesh = res.mesh;
    reserveHuge(mesh.positions, std::size_t(offset.back()));
    reserveHuge(mesh.normals, std::size_t(offset.back()));
    reserveHuge(mesh.indices, triOffset.back());
    parallelFor(3, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t part = b; part < e; ++part)
            for (int c = 0; c < chunks; ++c) {
                const ChunkOut& o = outs[std::size_t(c)];
                const std::size_t d = dropped[std::size_t(c)];
                if (part < 2) {
                    std::vector<glm::vec3>& to = part == 0 ? mesh.positions : mesh.normals;
                    (part == 0 ? o.positions : o.normals).forRuns(d, [&to](const glm::vec3* v, std::size_t n) {
                        to.insert(to.end(), v, v + n);
                    });
                    continue;
                }
                // Chunk c - 1 dropped only its own bottom layer, which precedes its top layer.
                const std::uint64_t prev = c > 0 ? offset[std::size_t(c) - 1] + topBegin[std::size_t(c) - 1] - dropped[std::size_t(c) - 1] : 0;
                const std::uint64_t base = offset[std::size_t(c)];
                o.indices.forRuns(0, [&](const std::uint32_t* v, std::size_t n) {
                    const std::size_t at = mesh.indices.size();
                    mesh.indices.insert(mesh.indices.end(), v, v + n);
                    for (std::size_t i = at; i < at + n; ++i) {
                        const std::uint32_t x = mesh.indices[i];
                        mesh.indices[i] = std::uint32_t(x < d ? prev + x : base + (x - d));
                    }
                });
            }
    });
    outs.clear(); // free the chunks
    rep.refine = k;
    rep.insideAbove = insideAbove;
    rep.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

} // namespace

MeshResult extractMesh(const MeshField& field, const MeshOptions& opt, Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    const GridSpec& spec = field.grid();
    const double iso = opt.isovalue;
    if (!std::isfinite(iso))
        throw InputError("the isovalue must be finite");
    checkChordOptions(opt.chordTolerance, opt.chordDepth);
    if (opt.refine < 0 || opt.refine > 8)
        throw InputError("mesh refinement must be between 1 and 8 lattice steps per cell (0 = automatic), not " +
                         std::to_string(opt.refine));
    glm::dvec3 lo(0.0), hi(spec.dims);
    if (opt.regionWS) {
        const glm::dvec3 rlo = spec.worldToGrid(opt.regionWS->lo), rhi = spec.worldToGrid(opt.regionWS->hi);
        lo = glm::max(lo, rlo);
        hi = glm::min(hi, rhi);
        if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
            throw InputError("the clip box does not overlap the domain: nothing to mesh");
    }

    // Auto: the outside is the side most of the region's boundary is on.
    bool insideAbove = opt.inside == MeshInside::Above;
    if (opt.inside == MeshInside::Auto) {
        std::int64_t above = 0, below = 0;
        for (int a = 0; a < 3; ++a)
            for (int side = 0; side < 2; ++side) {
                const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
                const int n1 = std::min(64, spec.dims[b1]), n2 = std::min(64, spec.dims[b2]);
                for (int j = 0; j <= n2; ++j)
                    for (int i = 0; i <= n1; ++i) {
                        glm::dvec3 s;
                        s[a] = side ? hi[a] : lo[a];
                        s[b1] = lo[b1] + (hi[b1] - lo[b1]) * i / n1;
                        s[b2] = lo[b2] + (hi[b2] - lo[b2]) * j / n2;
                        double c[27], v;
                        glm::ivec3 cell;
                        glm::dvec3 u;
                        if (gatherCell(field, s, c, cell, u))
                            v = evalCell27(c, u);
                        else
                            v = field.substitute(s, iso);
                        above += v > iso;
                        below += v < iso;
                    }
            }
        insideAbove = below > above;
    }

    MeshResult res;
    if (opt.refine > 0) {
        res = extractAt(field, opt, opt.refine, insideAbove, lo, hi, intr);
    } else {
        // Refine while it resolves the disagreements (a thin shell between the corners); keep
        // the coarser mesh where it does not (a surface tangent to a lattice plane stays on
        // one at every k).
        // A forecast from the flagged cubes alone (halved) skips the finer run where it would not
        // help.
        int k = 1;
        std::vector<FlaggedCube> flagged;
        res = extractAt(field, opt, k, insideAbove, lo, hi, intr, &flagged);
        const std::int64_t first = res.report.topologyCubes;
        while (res.report.topologyCubes > 0 && k < 4) {
            const int nk = 2 * k;
            const glm::dvec3 e = (hi - lo) * double(nk) + 3.0;
            if (e.x * e.y * e.z > double(opt.maxAutoLatticePoints))
                break;
            if (forecastHalved(field, Side{iso, insideAbove}, flagged) * 4 > res.report.topologyCubes)
                break;
            flagged.clear();
            MeshResult finer = extractAt(field, opt, nk, insideAbove, lo, hi, intr, &flagged);
            if (finer.report.topologyCubes * 4 > res.report.topologyCubes)
                break;
            res = std::move(finer);
            k = nk;
        }
        res.report.topologyCubesAtRefine1 = first;
    }
    if (res.mesh.triangleCount() == 0) {
        // Only now the pass over every coefficient that says why (the lattice has seen every
        // point of the region; a non-empty mesh needs no range check).
        const glm::dvec2 range = field.valueBound();
        if (iso < range.x || iso > range.y)
            throw InputError("isovalue " + num(iso) + " is outside the field's range [" + num(range.x) + ", " + num(range.y) +
                             "]: the isosurface is empty");
        throw InputError("the isosurface at " + num(iso) + " is empty" + std::string(opt.regionWS ? " inside the clip box" : "") +
                         ": no cell crosses it");
    }
    if (opt.chordTolerance > 0.0) {
        res.report.chords = refineChords(field, iso, insideAbove, opt.chordTolerance, opt.chordDepth,
                                         Box3{spec.gridToWorld(lo), spec.gridToWorld(hi)}, res.mesh, intr);
        res.report.maxResidual = std::max(res.report.maxResidual, res.report.chords.maxResidual);
    }
    res.report.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

} // namespace polyiso
