#include "core/mesher.h"

#include "core/parallel.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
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

bool DenseMeshField::cellCoefficients(const glm::ivec3& cell, double c[27]) const
{
    m_grid.cellCoefficients(cell, c);
    return true;
}

namespace {

// ---- The cube cases ------------------------------------------------------------------------
// Corner c = x + 2y + 4z (bits). Edge e = 4 * axis + (the other two corner bits, lower axis
// first). Face f = 2 * axis + side.

int edgeOf(int c0, int c1)
{
    const int axis = (c0 ^ c1) == 1 ? 0 : (c0 ^ c1) == 2 ? 1 : 2;
    const int a1 = (axis + 1) % 3 < (axis + 2) % 3 ? (axis + 1) % 3 : (axis + 2) % 3;
    const int a2 = 3 - axis - a1;
    return 4 * axis + ((c0 >> a1) & 1) + 2 * ((c0 >> a2) & 1);
}

/// The four corners of face f, counter-clockwise seen from outside the cube.
std::array<int, 4> faceCorners(int f)
{
    const int a = f / 2, s = f % 2;
    int u = (a + 1) % 3, v = (a + 2) % 3;
    if (!s)
        std::swap(u, v);
    const int base = s << a;
    return {base, base | (1 << u), base | (1 << u) | (1 << v), base | (1 << v)};
}

struct CaseEntry {
    std::uint8_t count = 0; // triangles
    std::uint8_t edges[30] = {};
};

// The triangles of one corner configuration and one choice per ambiguous face (bit f set: the
// inside corners of face f are connected across it). Built from the boundary of the inside
// region on the cube's faces: on every face each segment runs from an edge where the boundary
// leaves the inside (walking counter-clockwise) to one where it enters, which chains the
// segments into loops consistently for both cubes of a face; each loop is fan-triangulated.
CaseEntry buildCase(int config, int connectedFaces)
{
    int next[12];
    std::fill(next, next + 12, -1);
    for (int f = 0; f < 6; ++f) {
        const auto q = faceCorners(f);
        bool in[4];
        for (int i = 0; i < 4; ++i)
            in[i] = (config >> q[i]) & 1;
        int e[4];
        for (int i = 0; i < 4; ++i)
            e[i] = edgeOf(q[i], q[(i + 1) % 4]);
        int crossings = 0;
        for (int i = 0; i < 4; ++i)
            crossings += in[i] != in[(i + 1) % 4];
        for (int i = 0; i < 4; ++i) {
            if (!(in[i] && !in[(i + 1) % 4]))
                continue; // not an exit
            int j;
            if (crossings == 2) {
                j = (i + 1) % 4;
                while (!(in[(j + 1) % 4] && !in[j]))
                    j = (j + 1) % 4;
            } else {
                j = (connectedFaces >> f) & 1 ? (i + 1) % 4 : (i + 3) % 4;
            }
            next[e[i]] = e[j];
        }
    }
    CaseEntry ce;
    bool seen[12] = {};
    for (int s = 0; s < 12; ++s) {
        if (next[s] < 0 || seen[s])
            continue;
        int loop[12], n = 0;
        for (int e = s; !seen[e]; e = next[e]) {
            seen[e] = true;
            loop[n++] = e;
        }
        for (int t = 1; t + 1 < n; ++t) {
            ce.edges[3 * ce.count + 0] = std::uint8_t(loop[0]);
            ce.edges[3 * ce.count + 1] = std::uint8_t(loop[t + 1]);
            ce.edges[3 * ce.count + 2] = std::uint8_t(loop[t]);
            ++ce.count;
        }
    }
    return ce;
}

struct CaseTable {
    std::vector<CaseEntry> entries; // config * 64 + connected faces
    std::uint8_t ambiguous[256];    // faces whose diagonal corners are inside (bit f)
    CaseTable() : entries(256 * 64)
    {
        for (int c = 0; c < 256; ++c) {
            ambiguous[c] = 0;
            for (int f = 0; f < 6; ++f) {
                const auto q = faceCorners(f);
                const bool a = (c >> q[0]) & 1, b = (c >> q[1]) & 1, cc = (c >> q[2]) & 1, d = (c >> q[3]) & 1;
                if (a == cc && b == d && a != b)
                    ambiguous[c] |= std::uint8_t(1 << f);
            }
            for (int bits = 0; bits < 64; ++bits)
                entries[std::size_t(c * 64 + bits)] = buildCase(c, bits & ambiguous[c]);
        }
    }
};

const CaseTable& caseTable()
{
    static const CaseTable table;
    return table;
}

// ---- The lattice ---------------------------------------------------------------------------

/// One axis of the lattice: point positions (grid space), the cell each point is evaluated in and
/// its weights, and per edge (point i to i+1) its cell and local bracket.
struct LatticeAxis {
    std::vector<double> pos;
    std::vector<int> pcell;
    std::vector<std::array<double, 3>> pw;
    std::vector<int> ecell;
    std::vector<double> eua, eub;
    int edges() const { return int(pos.size()) - 1; }
};

LatticeAxis makeAxis(double lo, double hi, int n, int k)
{
    LatticeAxis ax;
    ax.pos.push_back(lo);
    const double eps = 1e-9;
    for (int j = std::max(0, int(std::floor(lo))); j <= std::min(n, int(std::ceil(hi))); ++j)
        for (int m = 0; m < k; ++m) {
            const double p = double(j) + double(m) / double(k);
            if (p > lo + eps && p < hi - eps)
                ax.pos.push_back(p);
        }
    ax.pos.push_back(hi);
    const int e = ax.edges();
    for (int i = 0; i < e; ++i) {
        const int c = std::clamp(int(std::floor(0.5 * (ax.pos[i] + ax.pos[i + 1]))), 0, n - 1);
        ax.ecell.push_back(c);
        ax.eua.push_back(ax.pos[i] - c);
        ax.eub.push_back(ax.pos[i + 1] - c);
    }
    for (int i = 0; i <= e; ++i) {
        const int c = ax.ecell[std::size_t(std::min(i, e - 1))];
        ax.pcell.push_back(c);
        std::array<double, 3> w;
        bsplineWeights(ax.pos[std::size_t(i)] - c, w.data());
        ax.pw.push_back(w);
    }
    return ax;
}

/// Root of the quadratic g(u) = sum d_m w_m(u) = iso on [ua, ub] (a bracket by the caller's corner
/// signs): safeguarded Newton, bisection whenever a step leaves the bracket.
double edgeRoot(const double d[3], double ua, double ub, double iso)
{
    const double C = 0.5 * (d[0] + d[1]) - iso, B = d[1] - d[0], A = 0.5 * d[0] - d[1] + 0.5 * d[2];
    auto f = [&](double u) { return (A * u + B) * u + C; };
    const double fa = f(ua), fb = f(ub);
    if (fa == 0.0)
        return ua;
    if (fb == 0.0)
        return ub;
    if ((fa > 0.0) == (fb > 0.0)) // the corner signs came from a rounding-level disagreement
        return std::abs(fa) < std::abs(fb) ? ua : ub;
    double lo = ua, hi = ub;
    const bool loPositive = fa > 0.0;
    double u = (ua * fb - ub * fa) / (fb - fa);
    for (int it = 0; it < 100; ++it) {
        const double fu = f(u);
        if (fu == 0.0)
            break;
        if ((fu > 0.0) == loPositive)
            lo = u;
        else
            hi = u;
        const double dfu = 2.0 * A * u + B;
        double un = dfu != 0.0 ? u - fu / dfu : 0.5 * (lo + hi);
        if (!(un > lo && un < hi))
            un = 0.5 * (lo + hi);
        if (std::abs(un - u) <= 1e-16 * (1.0 + std::abs(u)) || hi - lo <= 1e-16 * (1.0 + std::abs(u))) {
            u = un;
            break;
        }
        u = un;
    }
    return u;
}

/// Restricts a quadratic Bernstein triple on [0,1] to [a, b] (blossoming).
void restrict3(double& b0, double& b1, double& b2, double a, double b)
{
    auto blossom = [&](double s, double t) {
        return (1 - s) * (1 - t) * b0 + ((1 - s) * t + s * (1 - t)) * b1 + s * t * b2;
    };
    const double n0 = blossom(a, a), n1 = blossom(a, b), n2 = blossom(b, b);
    b0 = n0, b1 = n1, b2 = n2;
}

/// Classifies a tensor quadratic Bernstein patch (n[a] = 3 or 1 points per axis, strides 1, 3,
/// 9) whose corners are all on side `flag`: 0 = g stays on that side (proven by the control
/// net), 1 = a point of the other side exists (a sub-patch corner is a value of g), 2 = neither
/// decided within `depth` subdivisions.
template <class Inside>
int classifyPatch(const double* b, const int n[3], bool flag, int depth, int axis, const Inside& inside)
{
    bool other = false;
    for (int z = 0; z < n[2]; ++z)
        for (int y = 0; y < n[1]; ++y)
            for (int x = 0; x < n[0]; ++x)
                other |= inside(b[x + 3 * y + 9 * z]) != flag;
    if (!other)
        return 0;
    for (int z = 0; z < n[2]; z += 2)
        for (int y = 0; y < n[1]; y += 2)
            for (int x = 0; x < n[0]; x += 2)
                if (inside(b[x + 3 * y + 9 * z]) != flag)
                    return 1;
    if (depth == 0)
        return 2;
    int a = axis;
    for (int t = 0; t < 3 && n[a] != 3; ++t)
        a = (a + 1) % 3;
    const int stride = a == 0 ? 1 : a == 1 ? 3 : 9;
    double L[27], R[27];
    std::memcpy(L, b, sizeof L);
    std::memcpy(R, b, sizeof R);
    const int o1 = a == 0 ? 1 : 0, o2 = a == 2 ? 1 : 2;
    const int s1 = o1 == 0 ? 1 : 3, s2 = o2 == 1 ? 3 : 9;
    for (int q = 0; q < n[o2]; ++q)
        for (int p = 0; p < n[o1]; ++p) {
            const int base = p * s1 + q * s2;
            const double b0 = b[base], b1 = b[base + stride], b2 = b[base + 2 * stride];
            const double mid = 0.25 * (b0 + 2 * b1 + b2);
            L[base + stride] = 0.5 * (b0 + b1);
            L[base + 2 * stride] = mid;
            R[base] = mid;
            R[base + stride] = 0.5 * (b1 + b2);
        }
    const int r1 = classifyPatch(L, n, flag, depth - 1, (a + 1) % 3, inside);
    if (r1 == 1)
        return 1;
    const int r2 = classifyPatch(R, n, flag, depth - 1, (a + 1) % 3, inside);
    return r2 == 1 ? 1 : std::max(r1, r2);
}

/// The 27 coefficients of a cell holding grid point `s` (trying the cells that share it when
/// the first is not stored) and the local coordinates; false if none is stored.
bool gatherCell(const MeshField& field, const glm::dvec3& s, double c[27], glm::ivec3& cell, glm::dvec3& u)
{
    const glm::ivec3 dims = field.grid().dims;
    glm::ivec3 base;
    glm::ivec3 alt(0);
    for (int a = 0; a < 3; ++a) {
        const double sa = std::clamp(s[a], 0.0, double(dims[a]));
        base[a] = std::clamp(int(std::floor(sa)), 0, dims[a] - 1);
        if (sa == double(base[a]) && base[a] > 0)
            alt[a] = -1;
        else if (sa == double(base[a] + 1) && base[a] + 1 < dims[a])
            alt[a] = 1;
    }
    for (int combo = 0; combo < 8; ++combo) {
        glm::ivec3 cc = base;
        bool valid = true;
        for (int a = 0; a < 3; ++a)
            if ((combo >> a) & 1) {
                if (alt[a] == 0)
                    valid = false;
                cc[a] += alt[a];
            }
        if (!valid)
            continue;
        if (field.cellCoefficients(cc, c)) {
            cell = cc;
            u = s - glm::dvec3(cc);
            return true;
        }
        if (field.complete())
            break;
    }
    return false;
}

struct Plane {
    int sk = -1;
    std::vector<double> raw, Q, R, T, mn, mx;
};

/// A lattice cube that disagrees with the exact surface: its cell and its box in the cell.
struct FlaggedCube {
    glm::ivec3 cell;
    double ua[3], ub[3];
};

struct ChunkOut {
    std::vector<glm::vec3> positions, normals;
    std::vector<std::uint32_t> indices;
    std::size_t topBegin = 0, topEnd = 0; // vertices of the top layer (shared with the next chunk)
    double maxResidual = 0.0;
    std::int64_t topologyCubes = 0, unresolvedCubes = 0;
    std::vector<glm::ivec3> topologyCells;
    std::vector<FlaggedCube> flagged;
};

struct Mesher {
    const MeshField& field;
    double iso;
    bool insideAbove;
    LatticeAxis ax[3];
    int xlo, xhi, ylo, yhi; // coefficient index ranges [lo, hi)
    int nx, ny;             // raw plane sizes
    int cx0, cy0, ncx, ncy; // cell ranges of the hull arrays
    glm::dvec3 cellSize;
    GridSpec spec;

    bool inside(double v) const { return insideAbove ? v > iso : v < iso; }

    void fillPlane(Plane& p, int sk) const
    {
        p.sk = sk;
        const int Mx = ax[0].edges(), My = ax[1].edges();
        p.raw.resize(std::size_t(nx) * ny);
        field.coefficientPlane(sk, xlo, xhi, ylo, yhi, p.raw.data());
        p.Q.assign(std::size_t(My + 1) * nx, 0.0);
        for (int iy = 0; iy <= My; ++iy) {
            const auto& w = ax[1].pw[std::size_t(iy)];
            const int r = ax[1].pcell[std::size_t(iy)] - ylo;
            const double* r0 = &p.raw[std::size_t(r) * nx];
            double* q = &p.Q[std::size_t(iy) * nx];
            for (int i = 0; i < nx; ++i)
                q[i] = w[0] * r0[i] + w[1] * r0[i + nx] + w[2] * r0[i + 2 * nx];
        }
        p.R.assign(std::size_t(ny) * (Mx + 1), 0.0);
        for (int j = 0; j < ny; ++j) {
            const double* row = &p.raw[std::size_t(j) * nx];
            double* r = &p.R[std::size_t(j) * (Mx + 1)];
            for (int ix = 0; ix <= Mx; ++ix) {
                const auto& w = ax[0].pw[std::size_t(ix)];
                const int c = ax[0].pcell[std::size_t(ix)] - xlo;
                r[ix] = w[0] * row[c] + w[1] * row[c + 1] + w[2] * row[c + 2];
            }
        }
        p.T.assign(std::size_t(My + 1) * (Mx + 1), 0.0);
        for (int iy = 0; iy <= My; ++iy) {
            const double* q = &p.Q[std::size_t(iy) * nx];
            double* t = &p.T[std::size_t(iy) * (Mx + 1)];
            for (int ix = 0; ix <= Mx; ++ix) {
                const auto& w = ax[0].pw[std::size_t(ix)];
                const int c = ax[0].pcell[std::size_t(ix)] - xlo;
                t[ix] = w[0] * q[c] + w[1] * q[c + 1] + w[2] * q[c + 2];
            }
        }
        // Coefficient hull of each cell over this plane's 3 x 3 neighbourhood.
        std::vector<double> mnx(std::size_t(ny) * ncx), mxx(std::size_t(ny) * ncx);
        for (int j = 0; j < ny; ++j)
            for (int c = 0; c < ncx; ++c) {
                const double* v = &p.raw[std::size_t(j) * nx + std::size_t(cx0 - xlo + c)];
                mnx[std::size_t(j) * ncx + c] = std::min({v[0], v[1], v[2]});
                mxx[std::size_t(j) * ncx + c] = std::max({v[0], v[1], v[2]});
            }
        p.mn.resize(std::size_t(ncy) * ncx);
        p.mx.resize(std::size_t(ncy) * ncx);
        for (int r = 0; r < ncy; ++r)
            for (int c = 0; c < ncx; ++c) {
                const std::size_t b = std::size_t(cy0 - ylo + r) * ncx + c;
                p.mn[std::size_t(r) * ncx + c] = std::min({mnx[b], mnx[b + ncx], mnx[b + 2 * ncx]});
                p.mx[std::size_t(r) * ncx + c] = std::max({mxx[b], mxx[b + ncx], mxx[b + 2 * ncx]});
            }
    }

    /// Emits a vertex at grid point s (on g = iso): position, outward normal, residual.
    std::uint32_t emit(ChunkOut& out, const glm::dvec3& s) const
    {
        const glm::dvec3 pWS = spec.gridToWorld(s);
        const glm::vec3 pf(pWS);
        double c[27];
        glm::ivec3 cell;
        glm::dvec3 u;
        glm::vec3 n(0.0f);
        if (gatherCell(field, s, c, cell, u)) {
            const glm::dvec3 gWS = gradCell27<double>(c, u) / cellSize;
            const double len = glm::length(gWS);
            if (len > 0.0)
                n = glm::vec3((insideAbove ? -1.0 : 1.0) * gWS / len);
            const glm::dvec3 uf = spec.worldToGrid(glm::dvec3(pf)) - glm::dvec3(cell);
            out.maxResidual = std::max(out.maxResidual, std::abs(evalCell27(c, uf) - iso));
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

    void run(int z0, int z1, ChunkOut& out, Interrupter* intr) const;
    int checkCube(const int ix, const int iy, const int L, const std::uint8_t corners) const;
    /// 0 = agrees, 1 = disagrees (proven), 2 = undecided; c = the cell's coefficients, the cube
    /// [ua, ub] in its local coordinates, config = its corners' inside bits.
    int checkSubCube(const double c[27], const double ua[3], const double ub[3], const std::uint8_t config) const;
};

void Mesher::run(int z0, int z1, ChunkOut& out, Interrupter* intr) const
{
    const CaseTable& table = caseTable();
    const int Mx = ax[0].edges(), My = ax[1].edges();
    const std::size_t W = std::size_t(Mx + 1);
    // Planes first .. first + 3 resident (a slab needs its cell's three and the next layer's).
    std::array<Plane, 4> cache;
    const int lastPlane = field.grid().dims.z + 1;
    auto ensure = [&](int first) {
        for (int sk = first; sk <= std::min(first + 3, lastPlane); ++sk) {
            if (std::any_of(cache.begin(), cache.end(), [&](const Plane& p) { return p.sk == sk; }))
                continue;
            Plane* victim = nullptr;
            for (Plane& p : cache)
                if (p.sk < first || p.sk > first + 3)
                    victim = &p;
            fillPlane(*victim, sk);
        }
    };
    auto plane = [&](int sk) -> const Plane& {
        for (const Plane& p : cache)
            if (p.sk == sk)
                return p;
        throw std::logic_error("mesher: plane not resident");
    };
    auto computeLayer = [&](int L, Layer& layer) {
        const int pc = ax[2].pcell[std::size_t(L)];
        const auto& w = ax[2].pw[std::size_t(L)];
        const Plane& p0 = plane(pc);
        const Plane& p1 = plane(pc + 1);
        const Plane& p2 = plane(pc + 2);
        layer.V.resize(W * (My + 1));
        layer.in.resize(W * (My + 1));
        for (std::size_t i = 0; i < layer.V.size(); ++i)
            layer.V[i] = w[0] * p0.T[i] + w[1] * p1.T[i] + w[2] * p2.T[i];
        if (!field.complete())
            for (int iy = 0; iy <= My; ++iy)
                for (int ix = 0; ix <= Mx; ++ix) {
                    const glm::dvec3 s(ax[0].pos[std::size_t(ix)], ax[1].pos[std::size_t(iy)], ax[2].pos[std::size_t(L)]);
                    if (!field.touchesStored(s))
                        layer.V[std::size_t(iy) * W + std::size_t(ix)] = field.substitute(s, iso);
                }
        for (std::size_t i = 0; i < layer.V.size(); ++i)
            layer.in[i] = inside(layer.V[i]);
    };
    auto emitLayerEdges = [&](int L, Layer& layer) {
        const int pc = ax[2].pcell[std::size_t(L)];
        const auto& w = ax[2].pw[std::size_t(L)];
        const Plane* p[3] = {&plane(pc), &plane(pc + 1), &plane(pc + 2)};
        layer.xId.assign(std::size_t(Mx) * (My + 1), -1);
        layer.yId.assign(W * std::size_t(My), -1);
        for (int iy = 0; iy <= My; ++iy)
            for (int ix = 0; ix < Mx; ++ix) {
                const std::size_t i = std::size_t(iy) * W + std::size_t(ix);
                if (layer.in[i] == layer.in[i + 1])
                    continue;
                double d[3];
                const std::size_t q = std::size_t(iy) * nx + std::size_t(ax[0].ecell[std::size_t(ix)] - xlo);
                for (int m = 0; m < 3; ++m)
                    d[m] = w[0] * p[0]->Q[q + m] + w[1] * p[1]->Q[q + m] + w[2] * p[2]->Q[q + m];
                const double u = edgeRoot(d, ax[0].eua[std::size_t(ix)], ax[0].eub[std::size_t(ix)], iso);
                layer.xId[std::size_t(iy) * Mx + std::size_t(ix)] = std::int32_t(
                    emit(out, {ax[0].ecell[std::size_t(ix)] + u, ax[1].pos[std::size_t(iy)], ax[2].pos[std::size_t(L)]}));
            }
        for (int iy = 0; iy < My; ++iy)
            for (int ix = 0; ix <= Mx; ++ix) {
                const std::size_t i = std::size_t(iy) * W + std::size_t(ix);
                if (layer.in[i] == layer.in[i + W])
                    continue;
                double d[3];
                const int ey = ax[1].ecell[std::size_t(iy)] - ylo;
                for (int m = 0; m < 3; ++m) {
                    const std::size_t r = std::size_t(ey + m) * W + std::size_t(ix);
                    d[m] = w[0] * p[0]->R[r] + w[1] * p[1]->R[r] + w[2] * p[2]->R[r];
                }
                const double u = edgeRoot(d, ax[1].eua[std::size_t(iy)], ax[1].eub[std::size_t(iy)], iso);
                layer.yId[i] = std::int32_t(
                    emit(out, {ax[0].pos[std::size_t(ix)], ax[1].ecell[std::size_t(iy)] + u, ax[2].pos[std::size_t(L)]}));
            }
    };

    Layer bottom, top;
    std::vector<std::int32_t> zId(W * (My + 1));
    ensure(ax[2].pcell[std::size_t(z0)]);
    computeLayer(z0, bottom);
    emitLayerEdges(z0, bottom);
    for (int L = z0; L < z1; ++L) {
        if (intr && intr->cancelled())
            return;
        ensure(ax[2].ecell[std::size_t(L)]);
        computeLayer(L + 1, top);
        if (L + 1 == z1)
            out.topBegin = out.positions.size();
        emitLayerEdges(L + 1, top);
        if (L + 1 == z1)
            out.topEnd = out.positions.size();
        const int ez = ax[2].ecell[std::size_t(L)];
        const Plane* pz[3] = {&plane(ez), &plane(ez + 1), &plane(ez + 2)};
        std::fill(zId.begin(), zId.end(), -1);
        for (std::size_t i = 0; i < zId.size(); ++i) {
            if (bottom.in[i] == top.in[i])
                continue;
            const double d[3] = {pz[0]->T[i], pz[1]->T[i], pz[2]->T[i]};
            const double u = edgeRoot(d, ax[2].eua[std::size_t(L)], ax[2].eub[std::size_t(L)], iso);
            const int ix = int(i % W), iy = int(i / W);
            zId[i] = std::int32_t(emit(out, {ax[0].pos[std::size_t(ix)], ax[1].pos[std::size_t(iy)], ez + u}));
        }
        for (int iy = 0; iy < My; ++iy) {
            const int cyr = ax[1].ecell[std::size_t(iy)] - cy0;
            for (int ix = 0; ix < Mx; ++ix) {
                const std::size_t i = std::size_t(iy) * W + std::size_t(ix);
                const int config = bottom.in[i] | bottom.in[i + 1] << 1 | bottom.in[i + W] << 2 | bottom.in[i + W + 1] << 3
                    | top.in[i] << 4 | top.in[i + 1] << 5 | top.in[i + W] << 6 | top.in[i + W + 1] << 7;
                // Cubes in a cell whose coefficient hull reaches iso are checked against the
                // exact spline (the others cannot hold the surface).
                const std::size_t hc = std::size_t(cyr) * ncx + std::size_t(ax[0].ecell[std::size_t(ix)] - cx0);
                const double lo = std::min({pz[0]->mn[hc], pz[1]->mn[hc], pz[2]->mn[hc]});
                const double hi = std::max({pz[0]->mx[hc], pz[1]->mx[hc], pz[2]->mx[hc]});
                if (lo <= iso && iso <= hi) {
                    const int r = checkCube(ix, iy, L, std::uint8_t(config));
                    if (r == 1) {
                        ++out.topologyCubes;
                        FlaggedCube fc{{ax[0].ecell[std::size_t(ix)], ax[1].ecell[std::size_t(iy)], ax[2].ecell[std::size_t(L)]},
                                       {ax[0].eua[std::size_t(ix)], ax[1].eua[std::size_t(iy)], ax[2].eua[std::size_t(L)]},
                                       {ax[0].eub[std::size_t(ix)], ax[1].eub[std::size_t(iy)], ax[2].eub[std::size_t(L)]}};
                        out.flagged.push_back(fc);
                        if (out.topologyCells.size() < 256)
                            out.topologyCells.push_back(
                                {ax[0].ecell[std::size_t(ix)], ax[1].ecell[std::size_t(iy)], ax[2].ecell[std::size_t(L)]});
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
        std::swap(bottom, top);
    }
}

int Mesher::checkCube(const int ix, const int iy, const int L, const std::uint8_t config) const
{
    const glm::ivec3 cell(ax[0].ecell[std::size_t(ix)], ax[1].ecell[std::size_t(iy)], ax[2].ecell[std::size_t(L)]);
    double c[27];
    if (!field.cellCoefficients(cell, c))
        return 0;
    const double ua[3] = {ax[0].eua[std::size_t(ix)], ax[1].eua[std::size_t(iy)], ax[2].eua[std::size_t(L)]};
    const double ub[3] = {ax[0].eub[std::size_t(ix)], ax[1].eub[std::size_t(iy)], ax[2].eub[std::size_t(L)]};
    return checkSubCube(c, ua, ub, config);
}

int Mesher::checkSubCube(const double c[27], const double ua[3], const double ub[3], const std::uint8_t config) const
{
    // The cube's Bernstein net (the cell's, restricted to the lattice cube): its corners are the
    // values at the cube's corners, its edge rows, face nets and whole net bound g there.
    double b[27];
    cellBernstein27(c, b);
    for (int a = 0; a < 3; ++a) {
        if (ua[a] == 0.0 && ub[a] == 1.0)
            continue;
        const int st = a == 0 ? 1 : a == 1 ? 3 : 9;
        const int o1 = a == 0 ? 1 : 0, o2 = a == 2 ? 1 : 2;
        const int s1 = o1 == 0 ? 1 : 3, s2 = o2 == 1 ? 3 : 9;
        for (int q = 0; q < 3; ++q)
            for (int p = 0; p < 3; ++p) {
                const int base = p * s1 + q * s2;
                restrict3(b[base], b[base + st], b[base + 2 * st], ua[a], ub[a]);
            }
    }
    bool anyIn = false, anyOut = false;
    for (double v : b)
        (inside(v) ? anyIn : anyOut) = true;
    if (!(anyIn && anyOut))
        return 0; // the net stays on one side: g does too
    auto ins = [this](double v) { return inside(v); };
    const int st[3] = {1, 3, 9};
    int result = 0;
    // Edges: g on an edge is one quadratic (Bernstein b0, b1, b2); two crossings between equal
    // corner signs are hidden.
    for (int e = 0; e < 12; ++e) {
        const int axis = e / 4;
        const int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;
        const int b1 = e & 1, b2 = (e >> 1) & 1;
        const int c0 = (b1 << o1) | (b2 << o2);
        const bool f0 = (config >> c0) & 1, f1 = (config >> (c0 | (1 << axis))) & 1;
        if (f0 != f1)
            continue;
        const int base = 2 * b1 * st[o1] + 2 * b2 * st[o2];
        const double p0 = b[base], p1 = b[base + st[axis]], p2 = b[base + 2 * st[axis]];
        if (inside(p1) == f0)
            continue; // the control polygon stays on the corners' side
        const double den = p0 - 2.0 * p1 + p2;
        if (den == 0.0)
            continue;
        const double t = (p0 - p1) / den;
        if (t > 0.0 && t < 1.0 && inside((1 - t) * (1 - t) * p0 + 2 * t * (1 - t) * p1 + t * t * p2) != f0)
            return 1;
    }
    // Faces whose four corners agree: a closed curve of the surface on the face is hidden.
    for (int f = 0; f < 6; ++f) {
        const auto q = faceCorners(f);
        const bool f0 = (config >> q[0]) & 1;
        if (((config >> q[1]) & 1) != f0 || ((config >> q[2]) & 1) != f0 || ((config >> q[3]) & 1) != f0)
            continue;
        const int a = f / 2, side = f % 2;
        const int o1 = a == 0 ? 1 : 0, o2 = a == 2 ? 1 : 2;
        double face[27] = {};
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                face[i + 3 * j] = b[2 * side * st[a] + i * st[o1] + j * st[o2]];
        const int n[3] = {3, 3, 1};
        const int r = classifyPatch(face, n, f0, 10, 0, ins);
        if (r == 1)
            return 1;
        result = std::max(result, r);
    }
    // A cube whose eight corners agree: a hidden component inside.
    if (config == 0 || config == 255) {
        const int n[3] = {3, 3, 3};
        const int r = classifyPatch(b, n, config == 255, 12, 0, ins);
        if (r == 1)
            return 1;
        result = std::max(result, r);
    }
    return result;
}

std::string num(double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

/// How many of the halved sub-cubes of the flagged cubes still disagree (a cheap forecast of the
/// count at twice the refinement, from the flagged cells alone).
std::int64_t forecastHalved(const MeshField& field, double iso, bool insideAbove, const std::vector<FlaggedCube>& flagged)
{
    Mesher m{field, iso, insideAbove, {}, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, field.grid().cellSizeWS(), field.grid()};
    std::int64_t n = 0;
    for (const FlaggedCube& f : flagged) {
        double c[27];
        if (!field.cellCoefficients(f.cell, c))
            continue;
        bool in[27];
        for (int z = 0; z < 3; ++z)
            for (int y = 0; y < 3; ++y)
                for (int x = 0; x < 3; ++x) {
                    const glm::dvec3 u(f.ua[0] + 0.5 * x * (f.ub[0] - f.ua[0]), f.ua[1] + 0.5 * y * (f.ub[1] - f.ua[1]),
                                       f.ua[2] + 0.5 * z * (f.ub[2] - f.ua[2]));
                    in[x + 3 * y + 9 * z] = m.inside(evalCell27(c, u));
                }
        for (int sub = 0; sub < 8; ++sub) {
            const int sx = sub & 1, sy = (sub >> 1) & 1, sz = (sub >> 2) & 1;
            double ua[3], ub[3];
            const int s3[3] = {sx, sy, sz};
            for (int a = 0; a < 3; ++a) {
                const double h = 0.5 * (f.ub[a] - f.ua[a]);
                ua[a] = f.ua[a] + s3[a] * h;
                ub[a] = ua[a] + h;
            }
            int config = 0;
            for (int corner = 0; corner < 8; ++corner)
                config |= int(in[(sx + (corner & 1)) + 3 * (sy + ((corner >> 1) & 1)) + 9 * (sz + ((corner >> 2) & 1))]) << corner;
            n += m.checkSubCube(c, ua, ub, std::uint8_t(config)) == 1;
        }
    }
    return n;
}

MeshResult extractAt(const MeshField& field, const MeshOptions& opt, int k, bool insideAbove, const glm::dvec3& lo,
                     const glm::dvec3& hi, Interrupter* intr, std::vector<FlaggedCube>* flaggedOut = nullptr)
{
    const auto t0 = std::chrono::steady_clock::now();
    const GridSpec& spec = field.grid();
    Mesher m{field, opt.isovalue, insideAbove, {}, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, spec.cellSizeWS(), spec};
    for (int a = 0; a < 3; ++a)
        m.ax[a] = makeAxis(lo[a], hi[a], spec.dims[a], k);
    m.xlo = m.ax[0].ecell.front();
    m.xhi = m.ax[0].ecell.back() + 3;
    m.ylo = m.ax[1].ecell.front();
    m.yhi = m.ax[1].ecell.back() + 3;
    m.nx = m.xhi - m.xlo;
    m.ny = m.yhi - m.ylo;
    m.cx0 = m.xlo;
    m.cy0 = m.ylo;
    m.ncx = m.nx - 2;
    m.ncy = m.ny - 2;

    const int Mz = m.ax[2].edges();
    const int chunks = std::min(Mz, workerCount() * 8);
    std::vector<ChunkOut> outs(static_cast<std::size_t>(chunks));
    parallelFor(
        chunks,
        [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t c = b; c < e; ++c)
                m.run(int(c * Mz / chunks), int((c + 1) * Mz / chunks), outs[std::size_t(c)], intr);
        },
        intr, "mesh");

    // Stitch the chunks: the top layer of chunk c is the bottom layer of chunk c + 1, emitted
    // in the same order, so its vertices map onto those.
    MeshResult res;
    std::vector<std::uint64_t> offset(std::size_t(chunks) + 1, 0);
    for (int c = 0; c < chunks; ++c) {
        const ChunkOut& o = outs[std::size_t(c)];
        const std::size_t dropped = c + 1 < chunks ? o.topEnd - o.topBegin : 0;
        offset[std::size_t(c) + 1] = offset[std::size_t(c)] + o.positions.size() - dropped;
    }
    if (offset.back() >= std::numeric_limits<std::uint32_t>::max())
        throw InputError("the mesh would have " + std::to_string(offset.back()) + " vertices, more than 2^32 - 1");
    std::size_t triangles = 0;
    for (const ChunkOut& o : outs)
        triangles += o.indices.size();
    res.mesh.positions.reserve(std::size_t(offset.back()));
    res.mesh.normals.reserve(std::size_t(offset.back()));
    res.mesh.indices.reserve(triangles);
    MeshReport& rep = res.report;
    for (int c = 0; c < chunks; ++c) {
        ChunkOut& o = outs[std::size_t(c)];
        const bool last = c + 1 == chunks;
        const std::size_t a = o.topBegin, b = o.topEnd;
        const std::size_t dropped = last ? 0 : b - a;
        for (std::size_t v = 0; v < o.positions.size(); ++v)
            if (last || v < a || v >= b) {
                res.mesh.positions.push_back(o.positions[v]);
                res.mesh.normals.push_back(o.normals[v]);
            }
        for (std::uint32_t v : o.indices) {
            std::uint64_t g;
            if (last || v < a)
                g = offset[std::size_t(c)] + v;
            else if (v < b)
                g = offset[std::size_t(c) + 1] + (v - a);
            else
                g = offset[std::size_t(c)] + v - dropped;
            res.mesh.indices.push_back(std::uint32_t(g));
        }
        rep.maxResidual = std::max(rep.maxResidual, o.maxResidual);
        rep.topologyCubes += o.topologyCubes;
        rep.unresolvedCubes += o.unresolvedCubes;
        for (const glm::ivec3& cell : o.topologyCells)
            if (rep.topologyCells.size() < 256)
                rep.topologyCells.push_back(cell);
        if (flaggedOut)
            flaggedOut->insert(flaggedOut->end(), o.flagged.begin(), o.flagged.end());
        o = ChunkOut(); // free the chunk before the next one is copied
    }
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
    if (opt.refine < 0 || opt.refine > 8)
        throw InputError("mesh refinement must be between 1 and 8 lattice steps per cell (0 = automatic), not " +
                         std::to_string(opt.refine));
    const glm::dvec2 range = field.valueBound();
    if (iso < range.x || iso > range.y)
        throw InputError("isovalue " + num(iso) + " is outside the field's range [" + num(range.x) + ", " + num(range.y) +
                         "]: the isosurface is empty");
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
            if (forecastHalved(field, iso, insideAbove, flagged) * 4 > res.report.topologyCubes)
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
    if (res.mesh.triangleCount() == 0)
        throw InputError("the isosurface at " + num(iso) + " is empty" + std::string(opt.regionWS ? " inside the clip box" : "") +
                         ": no cell crosses it");
    res.report.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

} // namespace polyiso
