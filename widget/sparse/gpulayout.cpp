#include "sparse/gpulayout.h"

#include "core/parallel.h"
#include "sparse/sparsegrid.h"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace polyiso::gpu {

namespace {
std::int64_t volume(const glm::ivec3& d) { return std::int64_t(d.x) * d.y * d.z; }
glm::ivec3 brickOf(std::int64_t b, const glm::ivec3& bd)
{
    return glm::ivec3(int(b % bd.x), int((b / bd.x) % bd.y), int(b / (std::int64_t(bd.x) * bd.y)));
}
std::size_t linear(const glm::ivec3& p, const glm::ivec3& d)
{
    return std::size_t(p.x) + std::size_t(d.x) * (std::size_t(p.y) + std::size_t(d.y) * std::size_t(p.z));
}
// The next half towards -inf / +inf (infinities stay).
std::uint16_t halfDown(std::uint16_t h)
{
    if (h == 0x0000)
        return 0x8001;
    if (h & 0x8000)
        return h == kHalfNegInf ? h : std::uint16_t(h + 1);
    return std::uint16_t(h - 1);
}
std::uint16_t halfUp(std::uint16_t h)
{
    if (h == 0x8000)
        return 0x0001;
    if (h & 0x8000)
        return std::uint16_t(h - 1);
    return h == kHalfPosInf ? h : std::uint16_t(h + 1);
}
} // namespace

std::int64_t pyramidTexels(const glm::ivec3& level0Dims)
{
    std::int64_t n = 0;
    for (const glm::ivec3& d : BoundsPyramid::levelDims(level0Dims))
        n += volume(d);
    return n;
}

std::int64_t denseCoefficientBytes(const glm::ivec3& cellDims) { return volume(cellDims + 2) * kCoefficientBytes; }
std::int64_t paperMonomialBytes(const glm::ivec3& cellDims) { return volume(cellDims) * kPaperMonomialBytes; }

DenseGpuBytes denseGpuBytes(const glm::ivec3& cellDims, int baseBrick)
{
    baseBrick = std::max(1, baseBrick);
    DenseGpuBytes b;
    b.coefficients = denseCoefficientBytes(cellDims);
    b.cellBounds = volume(cellDims) * kDenseCellRangeBytes;
    b.pyramid = pyramidTexels((cellDims + baseBrick - 1) / baseBrick) * kPyramidTexelBytes;
    b.paperMonomials = paperMonomialBytes(cellDims);
    return b;
}

int subBrickLevels(int B)
{
    int levels = 0;
    while (levels < kMaxSubBrickLevels && B % (2 << levels) == 0)
        ++levels;
    return levels;
}

std::int64_t cellRangeBytesPerSlot(int B)
{
    std::int64_t cells = 0;
    for (int l = 0; l <= subBrickLevels(B); ++l)
        cells += volume(glm::ivec3(B >> l));
    return cells * kSparseCellRangeBytes;
}

std::int64_t sparseSlotBytes(int B, bool halfFloat)
{
    return volume(glm::ivec3(B + 2)) * (halfFloat ? kHalfCoefficientBytes : kCoefficientBytes) + cellRangeBytesPerSlot(B);
}

std::int64_t sparseBrickTableBytes(const glm::ivec3& brickDims)
{
    return volume(brickDims) * kBrickSlotBytes + pyramidTexels(brickDims) * kPyramidTexelBytes;
}

SparseGpuBytes sparseGpuBytes(std::int64_t slotCount, int B, const glm::ivec3& brickDims, bool halfFloat)
{
    SparseGpuBytes b;
    b.atlas = slotCount * volume(glm::ivec3(B + 2)) * (halfFloat ? kHalfCoefficientBytes : kCoefficientBytes);
    b.cellBounds = slotCount * cellRangeBytesPerSlot(B);
    b.pyramid = pyramidTexels(brickDims) * kPyramidTexelBytes;
    b.brickSlots = volume(brickDims) * kBrickSlotBytes;
    return b;
}

AtlasLayout atlasLayout(std::int64_t storedBricks, int slotEdge, int max3DTextureSize)
{
    AtlasLayout l;
    l.slotEdge = slotEdge;
    const std::int64_t S = std::max<std::int64_t>(1, storedBricks);
    const int maxSlots = slotEdge > 0 ? max3DTextureSize / slotEdge : 0;
    glm::ivec3& as = l.slotsPerAxis;
    as.x = int(std::min<std::int64_t>(maxSlots, std::int64_t(std::ceil(std::cbrt(double(S))))));
    as.y = int(std::min<std::int64_t>(maxSlots, (S + as.x - 1) / std::max(1, as.x)));
    as.y = int(std::min<std::int64_t>(as.y, std::int64_t(std::ceil(std::sqrt(double((S + as.x - 1) / std::max(1, as.x)))))));
    as.z = int((S + std::int64_t(as.x) * as.y - 1) / std::max<std::int64_t>(1, std::int64_t(as.x) * as.y));
    l.fits = maxSlots >= 1 && as.z <= maxSlots;
    if (!l.fits)
        as = glm::ivec3(1);
    return l;
}

std::uint16_t toHalf(double v) { return glm::packHalf1x16(float(v)); }
double halfValue(std::uint16_t h) { return double(glm::unpackHalf1x16(h)); }

std::uint16_t halfBelow(double v)
{
    std::uint16_t h = toHalf(v);
    while (halfValue(h) > v && h != kHalfNegInf)
        h = halfDown(h);
    return h;
}

std::uint16_t halfAbove(double v)
{
    std::uint16_t h = toHalf(v);
    while (halfValue(h) < v && h != kHalfPosInf)
        h = halfUp(h);
    return h;
}

BoundsPyramid sparsePyramid(const SparseGrid& grid, double halfError)
{
    const glm::ivec3 bd = grid.brickDims();
    const float big = std::numeric_limits<float>::max();
    BoundsPyramid::Level l0;
    l0.dims = bd;
    l0.brickCells = grid.brickCells();
    l0.minMax.resize(std::size_t(grid.brickCount()));
    for (std::int64_t i = 0; i < grid.brickCount(); ++i) {
        const glm::dvec2 r = grid.brickBounds(brickOf(i, bd));
        const std::int32_t slot = grid.indirection()[std::size_t(i)];
        if (slot == SparseGrid::kEmptySlot)
            l0.minMax[std::size_t(i)] = glm::vec2(big, -big);
        else if (slot == SparseGrid::kConstantSlot)
            l0.minMax[std::size_t(i)] = floatOutward(r);
        else
            l0.minMax[std::size_t(i)] = floatOutward(r + glm::dvec2(-halfError, halfError));
    }
    return BoundsPyramid::fromLevel0(std::move(l0));
}

std::vector<glm::vec2> brickSlotTexels(const SparseGrid& grid)
{
    const glm::ivec3 bd = grid.brickDims();
    std::vector<glm::vec2> t(std::size_t(grid.brickCount()));
    for (std::int64_t i = 0; i < grid.brickCount(); ++i) {
        const std::int32_t slot = grid.indirection()[std::size_t(i)];
        if (slot == SparseGrid::kEmptySlot)
            t[std::size_t(i)] = glm::vec2(-1.0f, std::numeric_limits<float>::quiet_NaN());
        else if (slot == SparseGrid::kConstantSlot)
            t[std::size_t(i)] = glm::vec2(-2.0f, float(grid.brickBounds(brickOf(i, bd)).x));
        else
            t[std::size_t(i)] = glm::vec2(float(slot), 0.0f);
    }
    return t;
}

PyramidTexels flattenPyramid(const BoundsPyramid& pyramid)
{
    PyramidTexels p;
    for (const auto& l : pyramid.levels()) {
        p.levelDims.push_back(l.dims);
        p.levelOffset.push_back(int(p.texels.size()));
        p.levelBrick.push_back(l.brickCells);
        p.texels.insert(p.texels.end(), l.minMax.begin(), l.minMax.end());
    }
    return p;
}

SparseAtlasTexels sparseAtlasTexels(const SparseGrid& grid, const AtlasLayout& layout, bool halfFloat)
{
    SparseAtlasTexels out;
    out.halfFloat = halfFloat;
    const int B = grid.brickCells();
    const int e = grid.slotEdge();
    const glm::ivec3 bd = grid.brickDims();
    const glm::ivec3 ad = layout.texels();
    const glm::ivec3 rd = layout.slotsPerAxis * B; // cell ranges: B^3 cells per slot, same slot layout
    const std::size_t atlasTexels = std::size_t(volume(ad));
    if (halfFloat)
        out.atlasHalf.assign(atlasTexels, std::uint16_t(0));
    else
        out.atlasFloat.assign(atlasTexels, 0.0f);
    std::vector<std::uint16_t> ranges(std::size_t(volume(rd)) * 2);
    for (std::size_t i = 0; i < ranges.size(); i += 2) {
        ranges[i] = kHalfPosInf;
        ranges[i + 1] = kHalfNegInf;
    }
    const std::vector<double>& src = grid.atlas();
    const std::size_t slotSize = std::size_t(e) * e * e;
    const glm::ivec3 dims = grid.dims();
    parallelFor(grid.storedCount(), [&](std::int64_t s0, std::int64_t s1) {
        std::vector<double> v(slotSize);
        double c[27], bz[27];
        for (std::int64_t s = s0; s < s1; ++s) {
            const glm::ivec3 so = layout.slotOrigin(s);
            const glm::ivec3 o = so * e;
            for (int k = 0; k < e; ++k)
                for (int j = 0; j < e; ++j)
                    for (int i = 0; i < e; ++i) {
                        const std::size_t li = std::size_t(i + e * (j + e * k));
                        const std::size_t ai = linear(o + glm::ivec3(i, j, k), ad);
                        const float f = float(src[std::size_t(s) * slotSize + li]);
                        if (halfFloat) {
                            out.atlasHalf[ai] = glm::packHalf1x16(f);
                            v[li] = halfValue(out.atlasHalf[ai]);
                        } else {
                            out.atlasFloat[ai] = f;
                            v[li] = double(f);
                        }
                    }
            const glm::ivec3 c0 = brickOf(grid.slotBricks()[std::size_t(s)], bd) * B;
            const glm::ivec3 n = glm::min(glm::ivec3(B), dims - c0);
            const glm::ivec3 ro = so * B;
            for (int z = 0; z < n.z; ++z)
                for (int y = 0; y < n.y; ++y)
                    for (int x = 0; x < n.x; ++x) {
                        for (int k = 0; k < 3; ++k)
                            for (int j = 0; j < 3; ++j)
                                for (int i = 0; i < 3; ++i)
                                    c[i + 3 * j + 9 * k] = v[std::size_t((x + i) + e * ((y + j) + e * (z + k)))];
                        cellBernstein27(c, bz);
                        const auto mm = std::minmax_element(bz, bz + 27);
                        const std::size_t ri = 2 * linear(ro + glm::ivec3(x, y, z), rd);
                        ranges[ri] = halfBelow(*mm.first);
                        ranges[ri + 1] = halfAbove(*mm.second);
                    }
        }
    });
    out.cellRangeDims.push_back(rd);
    out.cellRanges.push_back(std::move(ranges));
    // Sub-brick ranges: min of the mins, max of the maxes (exact on half values).
    for (int l = 1; l <= subBrickLevels(B); ++l) {
        const std::vector<std::uint16_t>& prev = out.cellRanges.back();
        const glm::ivec3 pd = out.cellRangeDims.back();
        const glm::ivec3 ld = pd / 2;
        std::vector<std::uint16_t> cur(std::size_t(volume(ld)) * 2);
        for (int z = 0; z < ld.z; ++z)
            for (int y = 0; y < ld.y; ++y)
                for (int x = 0; x < ld.x; ++x) {
                    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
                    std::uint16_t hlo = kHalfPosInf, hhi = kHalfNegInf;
                    for (int q = 0; q < 8; ++q) {
                        const glm::ivec3 child(2 * x + (q & 1), 2 * y + ((q >> 1) & 1), 2 * z + (q >> 2));
                        const std::size_t pi = 2 * linear(child, pd);
                        const double a = halfValue(prev[pi]), b = halfValue(prev[pi + 1]);
                        if (a < lo) {
                            lo = a;
                            hlo = prev[pi];
                        }
                        if (b > hi) {
                            hi = b;
                            hhi = prev[pi + 1];
                        }
                    }
                    const std::size_t ci = 2 * linear({x, y, z}, ld);
                    cur[ci] = hlo;
                    cur[ci + 1] = hhi;
                }
        out.cellRangeDims.push_back(ld);
        out.cellRanges.push_back(std::move(cur));
    }
    return out;
}

} // namespace polyiso::gpu
