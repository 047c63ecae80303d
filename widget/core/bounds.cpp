#include "core/bounds.h"

#include "core/memory.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace polyiso {

// Round a double bound outward to float so the float pyramid still contains g exactly.
float floatBelow(double v)
{
    float f = float(v);
    if (double(f) > v)
        f = std::nextafter(f, -std::numeric_limits<float>::infinity());
    return f;
}
float floatAbove(double v)
{
    float f = float(v);
    if (double(f) < v)
        f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
}
glm::vec2 floatOutward(const glm::dvec2& r) { return {floatBelow(r.x), floatAbove(r.y)}; }

std::vector<glm::vec2> cellRangesOutward(const CoefficientGrid& grid, const std::vector<float>& coeffs)
{
    const glm::ivec3 dims = grid.dims();
    const std::int64_t n = std::int64_t(dims.x) * dims.y * dims.z;
    // 8 bytes a cell (134 MB at 256^3), written once: on huge pages (memory.h), not zero-filled
    // on 4 KiB faults first.
    std::vector<glm::vec2> ranges;
    reserveHuge(ranges, static_cast<std::size_t>(n));
    ranges.resize(static_cast<std::size_t>(n));
    const std::size_t sy = grid.index(0, 1, 0) - grid.index(0, 0, 0), sz = grid.index(0, 0, 1) - grid.index(0, 0, 0);
    const int nx = dims.x, np = 2 * nx + 1;
    // One row of cells along x at a time. Its cells' Bernstein nets are 3 x 3 x 3 windows of one
    // (2N+1) x 3 x 3 net of the row: x positions 2i (the mean of coefficients i and i + 1) and
    // 2i + 1 (coefficient i + 1), then the same per-axis step in y and in z, with the operations
    // of cellBernstein27 in its order (the same doubles). The net's min and max over y and z at
    // each x position, then over each cell's three positions, give the cell ranges.
    parallelFor(std::int64_t(dims.y) * dims.z, [&](std::int64_t b, std::int64_t e) {
        const std::size_t n9 = std::size_t(9) * std::size_t(np), n1 = std::size_t(np);
        std::vector<double> X(n9), Y(n9), lo(n1), hi(n1);
        for (std::int64_t row = b; row < e; ++row) {
            const int y = int(row % dims.y), z = int(row / dims.y);
            const float* base = coeffs.data() + grid.index(0, y, z);
            for (int k = 0; k < 3; ++k)
                for (int j = 0; j < 3; ++j) {
                    const float* r = base + j * sy + k * sz;
                    double* x = &X[std::size_t(3 * k + j) * np];
                    for (int i = 0; i <= nx; ++i) {
                        x[2 * i] = 0.5 * (double(r[i]) + double(r[i + 1]));
                        if (i < nx)
                            x[2 * i + 1] = double(r[i + 1]);
                    }
                }
            for (int k = 0; k < 3; ++k) { // y: rows (k, 0..2) of X -> (k, 0..2) of Y
                const double* x0 = &X[std::size_t(3 * k) * np];
                const double *x1 = x0 + np, *x2 = x1 + np;
                double* y0 = &Y[std::size_t(3 * k) * np];
                double *y1 = y0 + np, *y2 = y1 + np;
                for (int p = 0; p < np; ++p) {
                    y0[p] = 0.5 * (x0[p] + x1[p]);
                    y1[p] = x1[p];
                    y2[p] = 0.5 * (x1[p] + x2[p]);
                }
            }
            for (int j = 0; j < 3; ++j) { // z: rows (0..2, j) of Y, then min/max over all nine
                const double* a0 = &Y[std::size_t(j) * np];
                const double *a1 = a0 + 3 * np, *a2 = a1 + 3 * np;
                for (int p = 0; p < np; ++p) {
                    const double z0 = 0.5 * (a0[p] + a1[p]), z1 = a1[p], z2 = 0.5 * (a1[p] + a2[p]);
                    const double l = std::min(std::min(z0, z1), z2), h = std::max(std::max(z0, z1), z2);
                    lo[std::size_t(p)] = j == 0 ? l : std::min(lo[std::size_t(p)], l);
                    hi[std::size_t(p)] = j == 0 ? h : std::max(hi[std::size_t(p)], h);
                }
            }
            glm::vec2* out = ranges.data() + std::size_t(row) * std::size_t(nx);
            for (int x = 0; x < nx; ++x) {
                const std::size_t p = std::size_t(2 * x);
                out[x] = floatOutward({std::min(std::min(lo[p], lo[p + 1]), lo[p + 2]),
                                       std::max(std::max(hi[p], hi[p + 1]), hi[p + 2])});
            }
        }
    });
    return ranges;
}

BoundsPyramid BoundsPyramid::build(const CoefficientGrid& grid, int baseBrick, Interrupter* intr)
{
    baseBrick = std::max(1, baseBrick);
    BoundsPyramid p;
    const glm::ivec3 d = grid.dims();
    Level l0;
    l0.brickCells = baseBrick;
    l0.dims = (d + baseBrick - 1) / baseBrick;
    reserveHuge(l0.minMax, std::size_t(l0.dims.x) * l0.dims.y * l0.dims.z);
    l0.minMax.assign(std::size_t(l0.dims.x) * l0.dims.y * l0.dims.z, glm::vec2(0.0f));
    parallelFor(
        std::int64_t(l0.minMax.size()),
        [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t idx = b; idx < e; ++idx) {
                const glm::ivec3 bi(int(idx % l0.dims.x), int((idx / l0.dims.x) % l0.dims.y),
                                    int(idx / (std::int64_t(l0.dims.x) * l0.dims.y)));
                double lo = std::numeric_limits<double>::infinity(), hi = -lo;
                const glm::ivec3 c0 = bi * baseBrick;
                const glm::ivec3 c1 = glm::min(c0 + baseBrick, d);
                for (int k = c0.z; k < c1.z; ++k)
                    for (int j = c0.y; j < c1.y; ++j)
                        for (int i = c0.x; i < c1.x; ++i) {
                            const glm::dvec2 r = grid.cellBounds({i, j, k});
                            lo = std::min(lo, r.x);
                            hi = std::max(hi, r.y);
                        }
                l0.minMax[std::size_t(idx)] = glm::vec2(floatBelow(lo), floatAbove(hi));
            }
        },
        intr, "bounds");
    return fromLevel0(std::move(l0));
}

BoundsPyramid BoundsPyramid::fromLevel0(Level l0)
{
    BoundsPyramid p;
    p.m_levels.push_back(std::move(l0));
    while (glm::any(glm::greaterThan(p.m_levels.back().dims, glm::ivec3(1)))) {
        const Level& prev = p.m_levels.back();
        Level next;
        next.brickCells = prev.brickCells * 2;
        next.dims = (prev.dims + 1) / 2;
        next.minMax.assign(std::size_t(next.dims.x) * next.dims.y * next.dims.z,
                           glm::vec2(std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()));
        for (int k = 0; k < prev.dims.z; ++k)
            for (int j = 0; j < prev.dims.y; ++j)
                for (int i = 0; i < prev.dims.x; ++i) {
                    const glm::vec2 r = prev.minMax[std::size_t(i) + std::size_t(prev.dims.x) * (std::size_t(j) + std::size_t(prev.dims.y) * k)];
                    glm::vec2& t = next.minMax[std::size_t(i / 2) + std::size_t(next.dims.x) * (std::size_t(j / 2) + std::size_t(next.dims.y) * (k / 2))];
                    t.x = std::min(t.x, r.x);
                    t.y = std::max(t.y, r.y);
                }
        p.m_levels.push_back(std::move(next));
    }
    return p;
}

std::vector<glm::ivec3> BoundsPyramid::levelDims(const glm::ivec3& level0Dims)
{
    std::vector<glm::ivec3> dims{level0Dims};
    while (glm::any(glm::greaterThan(dims.back(), glm::ivec3(1))))
        dims.push_back((dims.back() + 1) / 2);
    return dims;
}

glm::vec2 BoundsPyramid::brickRangeOfCell(int level, const glm::ivec3& cell) const
{
    const Level& l = m_levels[std::size_t(level)];
    const glm::ivec3 b = glm::min(cell / l.brickCells, l.dims - 1);
    return l.minMax[std::size_t(b.x) + std::size_t(l.dims.x) * (std::size_t(b.y) + std::size_t(l.dims.y) * b.z)];
}

std::int64_t BoundsPyramid::bytes() const
{
    std::int64_t n = 0;
    for (const Level& l : m_levels)
        n += std::int64_t(l.minMax.size() * sizeof(glm::vec2));
    return n;
}

} // namespace polyiso
