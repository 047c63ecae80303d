// The mesher's case table (the triangles of each corner configuration) and its exact topology
// checks of a lattice cube against the spline.
#include "core/mesherimpl.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace polyiso::meshimpl {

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

namespace {

int edgeOf(int c0, int c1)
{
    const int axis = (c0 ^ c1) == 1 ? 0 : (c0 ^ c1) == 2 ? 1 : 2;
    const int a1 = (axis + 1) % 3 < (axis + 2) % 3 ? (axis + 1) % 3 : (axis + 2) % 3;
    const int a2 = 3 - axis - a1;
    return 4 * axis + ((c0 >> a1) & 1) + 2 * ((c0 >> a2) & 1);
}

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

} // namespace

CaseTable::CaseTable() : entries(256 * 64)
{
    for (int c = 0; c < 256; ++c) {
        ambiguous[c] = 0;
        for (int f = 0; f < 6; ++f) {
            const auto q = faceCorners(f);
            const bool a = (c >> q[0]) & 1, b = (c >> q[1]) & 1, cc = (c >> q[2]) & 1, d = (c >> q[3]) & 1;
            if (a == cc && b == d && a != b)
                ambiguous[c] |= std::uint8_t(1 << f);
        }
        for (int bits = 0; bits < 64; ++bits) // only the ambiguous faces' bits matter
            entries[std::size_t(c * 64 + bits)] =
                (bits & ~ambiguous[c]) ? entries[std::size_t(c * 64 + (bits & ambiguous[c]))] : buildCase(c, bits);
    }
}

const CaseTable& caseTable()
{
    static const CaseTable table;
    return table;
}

namespace {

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

} // namespace

bool netMonotone(const double b[27])
{
    double scale = 0.0;
    for (int i = 0; i < 27; ++i)
        scale = std::max(scale, std::abs(b[i]));
    // The net's rounding (a few operations from the coefficients, ~1e-16 relative each) cannot
    // flip a difference larger than this.
    const double eps = 1e-12 * scale;
    const int st[3] = {1, 3, 9};
    for (int a = 0; a < 3; ++a) {
        const int o1 = a == 0 ? 1 : 0, o2 = a == 2 ? 1 : 2;
        const double first = b[st[a]] - b[0];
        if (!(std::abs(first) > eps))
            return false;
        const bool up = first > 0.0;
        for (int q = 0; q < 3; ++q)
            for (int p = 0; p < 3; ++p) {
                const int base = p * st[o1] + q * st[o2];
                for (int m = 0; m < 2; ++m) {
                    const double d = b[base + (m + 1) * st[a]] - b[base + m * st[a]];
                    if (!(up ? d > eps : d < -eps))
                        return false;
                }
            }
    }
    return true;
}

int checkSubCube(const Side& inside, const double c[27], const double ua[3], const double ub[3], const std::uint8_t config,
                 const bool monotoneShortcut)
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
    // Four independent min/max chains (the one chain was latency-bound).
    double lo4[4] = {b[0], b[1], b[2], b[3]}, hi4[4] = {b[0], b[1], b[2], b[3]};
    for (int i = 4; i < 24; i += 4)
        for (int j = 0; j < 4; ++j) {
            lo4[j] = std::min(lo4[j], b[i + j]);
            hi4[j] = std::max(hi4[j], b[i + j]);
        }
    for (int i = 24; i < 27; ++i) {
        lo4[i - 24] = std::min(lo4[i - 24], b[i]);
        hi4[i - 24] = std::max(hi4[i - 24], b[i]);
    }
    const double lo = std::min(std::min(lo4[0], lo4[1]), std::min(lo4[2], lo4[3]));
    const double hi = std::max(std::max(hi4[0], hi4[1]), std::max(hi4[2], hi4[3]));
    if (inside(lo) == inside(hi))
        return 0; // the net stays on one side: g does too
    if (monotoneShortcut && netMonotone(b))
        return 0; // extremes at the corners (netMonotone): nothing hides from them
    auto ins = [&inside](double v) { return inside(v); };
    // The net indices of each edge's row and each face's 3 x 3, and the corner bits of both.
    struct Tables {
        int ec0[12], ec1[12], erow[12][3];
        int fmask[6], fnet[6][9];
        Tables()
        {
            const int st[3] = {1, 3, 9};
            for (int e = 0; e < 12; ++e) {
                const int axis = e / 4;
                const int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;
                const int b1 = e & 1, b2 = (e >> 1) & 1;
                ec0[e] = (b1 << o1) | (b2 << o2);
                ec1[e] = ec0[e] | (1 << axis);
                for (int m = 0; m < 3; ++m)
                    erow[e][m] = 2 * b1 * st[o1] + 2 * b2 * st[o2] + m * st[axis];
            }
            for (int f = 0; f < 6; ++f) {
                const auto q = faceCorners(f);
                fmask[f] = (1 << q[0]) | (1 << q[1]) | (1 << q[2]) | (1 << q[3]);
                const int a = f / 2, side = f % 2;
                const int o1 = a == 0 ? 1 : 0, o2 = a == 2 ? 1 : 2;
                for (int j = 0; j < 3; ++j)
                    for (int i = 0; i < 3; ++i)
                        fnet[f][i + 3 * j] = 2 * side * st[a] + i * st[o1] + j * st[o2];
            }
        }
    };
    static const Tables tab;
    int result = 0;
    // A cube whose eight corners agree: a hidden component inside. Its whole net is classified
    // first: where subdivision proves g on the corners' side in the whole cube, no edge or face
    // of it can hold a crossing either, and their checks are skipped.
    const bool uniform = config == 0 || config == 255;
    if (uniform) {
        const int n[3] = {3, 3, 3};
        const int r = classifyPatch(b, n, config == 255, 12, 0, ins);
        if (r != 2)
            return r;
        result = 2;
    }
    // Edges: g on an edge is one quadratic (Bernstein b0, b1, b2); two crossings between equal
    // corner signs are hidden.
    for (int e = 0; e < 12; ++e) {
        const bool f0 = (config >> tab.ec0[e]) & 1, f1 = (config >> tab.ec1[e]) & 1;
        if (f0 != f1)
            continue;
        const double p0 = b[tab.erow[e][0]], p1 = b[tab.erow[e][1]], p2 = b[tab.erow[e][2]];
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
        const int corners = config & tab.fmask[f];
        if (corners != 0 && corners != tab.fmask[f])
            continue;
        const bool f0 = corners != 0;
        double face[27];
        bool other = false;
        for (int i = 0; i < 9; ++i) {
            face[i] = b[tab.fnet[f][i]];
            other |= inside(face[i]) != f0;
        }
        if (!other)
            continue; // the face's net stays on its corners' side
        const int n[3] = {3, 3, 1};
        const int r = classifyPatch(face, n, f0, 10, 0, ins);
        if (r == 1)
            return 1;
        result = std::max(result, r);
    }
    return result;
}

double forecastHalved(const MeshField& field, const Side& inside, const std::vector<FlaggedCube>& flagged)
{
    // At most kForecastSample cubes, evenly spaced through the list, stand for all of them: the
    // forecast only has to tell a cut by 4 or more (a thin shell: almost none left) from none.
    constexpr std::size_t kForecastSample = 2048;
    const std::size_t step = std::max<std::size_t>(1, (flagged.size() + kForecastSample - 1) / kForecastSample);
    std::int64_t n = 0, sampled = 0;
    for (std::size_t i = 0; i < flagged.size(); i += step) {
        const FlaggedCube& f = flagged[i];
        ++sampled;
        double c[27];
        if (!field.cellCoefficients(f.cell, c))
            continue;
        bool in[27];
        for (int z = 0; z < 3; ++z)
            for (int y = 0; y < 3; ++y)
                for (int x = 0; x < 3; ++x) {
                    const glm::dvec3 u(f.ua[0] + 0.5 * x * (f.ub[0] - f.ua[0]), f.ua[1] + 0.5 * y * (f.ub[1] - f.ua[1]),
                                       f.ua[2] + 0.5 * z * (f.ub[2] - f.ua[2]));
                    in[x + 3 * y + 9 * z] = inside(evalCell27(c, u));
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
            n += checkSubCube(inside, c, ua, ub, std::uint8_t(config)) == 1;
        }
    }
    return sampled > 0 ? double(n) * double(flagged.size()) / double(sampled) : 0.0;
}

} // namespace polyiso::meshimpl
