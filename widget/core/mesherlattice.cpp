// The mesher's lattice: the points along each axis (every cell face, k per cell edge, the
// region's faces), the exact roots on its edges, and the cell a grid point is evaluated in.
#include "core/mesherimpl.h"

#include <algorithm>
#include <cmath>

namespace polyiso::meshimpl {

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
    const int nb = (n + kBrick - 1) / kBrick;
    ax.bBeg.assign(std::size_t(nb), 0);
    ax.bEnd.assign(std::size_t(nb), 0);
    for (int i = e - 1; i >= 0; --i)
        ax.bBeg[std::size_t(ax.ecell[std::size_t(i)] / kBrick)] = i;
    for (int i = 0; i < e; ++i)
        ax.bEnd[std::size_t(ax.ecell[std::size_t(i)] / kBrick)] = i + 1;
    for (int i = 0; i <= e; ++i) {
        ax.pbLo.push_back(ax.ecell[std::size_t(std::max(i - 1, 0))] / kBrick);
        ax.pbHi.push_back(ax.ecell[std::size_t(std::min(i, e - 1))] / kBrick);
    }
    return ax;
}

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
    // Start at the closed-form root in the bracket (the numerically stable pair q / A, C / q);
    // the safeguarded Newton steps below then polish it to rounding, typically in one or two.
    double u = (ua * fb - ub * fa) / (fb - fa);
    const double disc = B * B - 4.0 * A * C;
    if (disc >= 0.0) {
        const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        const double r1 = A != 0.0 ? q / A : u, r2 = q != 0.0 ? C / q : u;
        if (r1 > ua && r1 < ub)
            u = r1;
        else if (r2 > ua && r2 < ub)
            u = r2;
    }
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

} // namespace polyiso::meshimpl
