#include "core/bounds.h"

#include "core/memory.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
    std::vector<glm::vec2> ranges(static_cast<std::size_t>(n));
    parallelFor(n, [&](std::int64_t b, std::int64_t e) {
        double c[27], bz[27];
        for (std::int64_t i = b; i < e; ++i) {
            const int x = int(i % dims.x), y = int((i / dims.x) % dims.y), z = int(i / (std::int64_t(dims.x) * dims.y));
            for (int k = 0; k < 3; ++k)
                for (int j = 0; j < 3; ++j)
                    for (int a = 0; a < 3; ++a)
                        c[a + 3 * j + 9 * k] = double(coeffs[grid.index(x + a, y + j, z + k)]);
            cellBernstein27(c, bz);
            const auto mm = std::minmax_element(bz, bz + 27);
            ranges[std::size_t(i)] = floatOutward({*mm.first, *mm.second});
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
