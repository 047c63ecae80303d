#include "sparse/sparsegrid.h"

#include "core/parallel.h"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace polyiso {

glm::dvec2 RangeOfInterest::valueRange() const
{
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : isovalues) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    if (isoRange.x <= isoRange.y) {
        lo = std::min(lo, isoRange.x);
        hi = std::max(hi, isoRange.y);
    }
    return {lo, hi};
}

bool RangeOfInterest::covers(double iso) const
{
    const glm::dvec2 r = valueRange();
    return r.x <= iso && iso <= r.y;
}

glm::dvec2 cellRangeBounds(const CoefficientGrid& dense, const glm::ivec3& c0, const glm::ivec3& c1)
{
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int k = c0.z; k < c1.z; ++k)
        for (int j = c0.y; j < c1.y; ++j)
            for (int i = c0.x; i < c1.x; ++i) {
                const glm::dvec2 r = dense.cellBounds({i, j, k});
                lo = std::min(lo, r.x);
                hi = std::max(hi, r.y);
            }
    return {lo, hi};
}

namespace {
std::string mib(std::int64_t bytes)
{
    std::ostringstream s;
    s.precision(1);
    s << std::fixed << double(bytes) / (1024.0 * 1024.0) << " MiB";
    return s.str();
}

} // namespace

bool sliceCrossesBox(const SlicePlaneWS& p, const glm::dvec3& lo, const glm::dvec3& hi)
{
    double dmin = std::numeric_limits<double>::infinity(), dmax = -dmin;
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 q((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        const double d = glm::dot(p.normalWS, q) - p.offset;
        dmin = std::min(dmin, d);
        dmax = std::max(dmax, d);
    }
    return dmin <= 0.0 && dmax >= 0.0;
}

void validateSparseRequest(const RangeOfInterest& roi, int brickCells)
{
    if (brickCells < 1 || brickCells > 64)
        throw InputError("sparse grid: brick size " + std::to_string(brickCells) + " is outside [1, 64] cells");
    for (const SlicePlaneWS& s : roi.slices)
        if (!std::isfinite(s.offset) || !std::isfinite(s.normalWS.x) || !std::isfinite(s.normalWS.y)
            || !std::isfinite(s.normalWS.z) || glm::length(s.normalWS) == 0.0)
            throw InputError("sparse grid: a slice plane has a zero or non-finite normal or offset");
}

SparseGrid SparseGrid::fromParts(Parts p)
{
    p.grid.validate(kMaxSparseCells);
    validateSparseRequest(RangeOfInterest{}, p.brickCells);
    SparseGrid g;
    g.m_grid = p.grid;
    g.m_brick = p.brickCells;
    g.m_brickDims = (p.grid.dims + p.brickCells - 1) / p.brickCells;
    g.m_valueRange = p.valueRange;
    const std::int64_t nb = g.brickCount();
    const std::int64_t edge = p.brickCells + 2;
    if (std::int64_t(p.bounds.size()) != nb || std::int64_t(p.kinds.size()) != nb
        || std::int64_t(p.atlas.size()) != std::int64_t(p.slotBricks.size()) * edge * edge * edge)
        throw InputError("sparse grid: the brick tables do not match the grid");
    if (std::int64_t(p.slotBricks.size()) > std::numeric_limits<std::int32_t>::max())
        throw InputError("sparse grid: " + std::to_string(p.slotBricks.size()) + " bricks are more than an int32 indirection can address");
    g.m_slot.assign(std::size_t(nb), kEmptySlot);
    for (std::int64_t b = 0; b < nb; ++b)
        if (p.kinds[std::size_t(b)] == BrickKind::Constant) {
            g.m_slot[std::size_t(b)] = kConstantSlot;
            ++g.m_constantCount;
        }
    for (std::size_t s = 0; s < p.slotBricks.size(); ++s) {
        const std::int64_t b = p.slotBricks[s];
        if (b < 0 || b >= nb || p.kinds[std::size_t(b)] != BrickKind::Stored || g.m_slot[std::size_t(b)] != kEmptySlot)
            throw InputError("sparse grid: slot " + std::to_string(s) + " does not hold a distinct stored brick");
        g.m_slot[std::size_t(b)] = std::int32_t(s);
    }
    for (std::int64_t b = 0; b < nb; ++b)
        if (p.kinds[std::size_t(b)] == BrickKind::Stored && g.m_slot[std::size_t(b)] < 0)
            throw InputError("sparse grid: a stored brick has no slot");
    g.m_bounds = std::move(p.bounds);
    g.m_slotBrick = std::move(p.slotBricks);
    g.m_atlas = std::move(p.atlas);
    return g;
}

SparseGrid SparseGrid::build(const CoefficientGrid& dense, const RangeOfInterest& roi, const SparseOptions& opt,
                             Interrupter* intr)
{
    validateSparseRequest(roi, opt.brickCells);
    const glm::ivec3 cd = dense.coeffDims();
    if (dense.coefficients().empty() || dense.coefficients().size() != std::size_t(cd.x) * cd.y * cd.z)
        throw InputError("sparse grid: the dense coefficient grid is empty or inconsistent");

    SparseGrid g;
    g.m_grid = dense.grid();
    g.m_brick = opt.brickCells;
    const int B = g.m_brick;
    const glm::ivec3 d = dense.dims();
    g.m_brickDims = (d + B - 1) / B;
    g.m_valueRange = roi.valueRange();
    const std::int64_t nb = g.brickCount();
    g.m_bounds.assign(std::size_t(nb), glm::dvec2(0.0));
    g.m_slot.assign(std::size_t(nb), kEmptySlot);

    const glm::dvec2 vr = g.m_valueRange;
    const glm::dvec3 cs = g.m_grid.cellSizeWS();
    std::vector<std::int8_t> keep(std::size_t(nb), 0); // 0 empty, 1 constant, 2 stored
    parallelFor(
        nb,
        [&](std::int64_t b0, std::int64_t b1) {
            for (std::int64_t idx = b0; idx < b1; ++idx) {
                const glm::ivec3 bi(int(idx % g.m_brickDims.x), int((idx / g.m_brickDims.x) % g.m_brickDims.y),
                                    int(idx / (std::int64_t(g.m_brickDims.x) * g.m_brickDims.y)));
                const glm::ivec3 c0 = bi * B, c1 = glm::min(c0 + B, d);
                const glm::dvec2 r = cellRangeBounds(dense, c0, c1);
                g.m_bounds[std::size_t(idx)] = r;
                if (r.x == r.y) {
                    keep[std::size_t(idx)] = 1;
                    continue;
                }
                bool need = r.x <= vr.y && r.y >= vr.x;
                const glm::dvec3 lo = g.m_grid.box.lo + glm::dvec3(c0) * cs, hi = g.m_grid.box.lo + glm::dvec3(c1) * cs;
                for (std::size_t s = 0; !need && s < roi.slices.size(); ++s)
                    need = sliceCrossesBox(roi.slices[s], lo, hi);
                keep[std::size_t(idx)] = need ? 2 : 0;
            }
        },
        intr, "bricks");

    std::int64_t stored = 0;
    for (std::int64_t idx = 0; idx < nb; ++idx) {
        if (keep[std::size_t(idx)] == 1) {
            g.m_slot[std::size_t(idx)] = kConstantSlot;
            ++g.m_constantCount;
        } else if (keep[std::size_t(idx)] == 2) {
            ++stored;
        }
    }
    if (stored > std::numeric_limits<std::int32_t>::max())
        throw InputError("sparse grid: " + std::to_string(stored) + " bricks are more than an int32 indirection can address");
    const std::int64_t edge = B + 2;
    const std::int64_t slotSize = edge * edge * edge;
    const std::int64_t bytes = gpu::sparseGpuBytes(stored, B, g.m_brickDims).total();
    if (opt.memoryBudget > 0 && bytes > opt.memoryBudget)
        throw InputError("sparse grid of " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z)
                         + " cells keeps " + std::to_string(stored) + " of " + std::to_string(nb) + " bricks and needs "
                         + mib(bytes) + ", more than the memory budget of " + mib(opt.memoryBudget)
                         + "; narrow the isovalue range, hide slices or use fewer cells");

    g.m_slotBrick.reserve(std::size_t(stored));
    for (std::int64_t idx = 0; idx < nb; ++idx)
        if (keep[std::size_t(idx)] == 2) {
            g.m_slot[std::size_t(idx)] = std::int32_t(g.m_slotBrick.size());
            g.m_slotBrick.push_back(idx);
        }
    g.m_atlas.assign(std::size_t(stored * slotSize), 0.0);
    const std::vector<double>& c = dense.coefficients();
    parallelFor(
        stored,
        [&](std::int64_t s0, std::int64_t s1) {
            for (std::int64_t s = s0; s < s1; ++s) {
                const std::int64_t idx = g.m_slotBrick[std::size_t(s)];
                const glm::ivec3 bi(int(idx % g.m_brickDims.x), int((idx / g.m_brickDims.x) % g.m_brickDims.y),
                                    int(idx / (std::int64_t(g.m_brickDims.x) * g.m_brickDims.y)));
                const glm::ivec3 base = bi * B;
                double* out = g.m_atlas.data() + s * slotSize;
                for (int k = 0; k < edge; ++k)
                    for (int j = 0; j < edge; ++j)
                        for (int i = 0; i < edge; ++i) {
                            const glm::ivec3 q = glm::min(base + glm::ivec3(i, j, k), cd - 1);
                            out[i + edge * (j + edge * k)] = c[dense.index(q.x, q.y, q.z)];
                        }
            }
        },
        intr, "bricks");
    return g;
}

bool SparseGrid::coversSlice(int axis, double positionWS) const
{
    const int a = axis, b1 = (a + 1) % 3, b2 = (a + 2) % 3;
    const double h = m_grid.cellSizeWS()[a];
    const int B = m_brick;
    for (int layer = 0; layer < m_brickDims[a]; ++layer) {
        const double lo = m_grid.box.lo[a] + double(layer * B) * h;
        const double hi = m_grid.box.lo[a] + double(std::min(layer * B + B, m_grid.dims[a])) * h;
        if (positionWS < lo || positionWS > hi)
            continue;
        glm::ivec3 b;
        b[a] = layer;
        for (b[b2] = 0; b[b2] < m_brickDims[b2]; ++b[b2])
            for (b[b1] = 0; b[b1] < m_brickDims[b1]; ++b[b1])
                if (kind(b) == BrickKind::Empty)
                    return false;
    }
    return true;
}

BrickKind SparseGrid::kind(const glm::ivec3& brick) const
{
    const std::int32_t s = m_slot[std::size_t(brickIndex(brick))];
    return s >= 0 ? BrickKind::Stored : s == kConstantSlot ? BrickKind::Constant : BrickKind::Empty;
}

bool SparseGrid::cellCoefficients(const glm::ivec3& cell, double c[27]) const
{
    const glm::ivec3 b = brickOfCell(cell);
    const std::int32_t s = m_slot[std::size_t(brickIndex(b))];
    if (s < 0)
        return false;
    const int edge = m_brick + 2;
    const glm::ivec3 l = cell - b * m_brick;
    const double* base = m_atlas.data() + std::size_t(s) * std::size_t(edge * edge * edge);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                c[i + 3 * j + 9 * k] = base[(l.x + i) + edge * ((l.y + j) + edge * (l.z + k))];
    return true;
}

double SparseGrid::evalGS(const glm::dvec3& sGS) const
{
    glm::dvec3 u;
    const glm::ivec3 cell = cellOfGridPoint(m_grid.dims, sGS, u);
    double c[27];
    if (cellCoefficients(cell, c))
        return evalCell27(c, u);
    const glm::ivec3 b = brickOfCell(cell);
    return kind(b) == BrickKind::Constant ? constantValue(b) : std::numeric_limits<double>::quiet_NaN();
}

glm::dvec3 SparseGrid::gradGS(const glm::dvec3& sGS) const
{
    glm::dvec3 u;
    const glm::ivec3 cell = cellOfGridPoint(m_grid.dims, sGS, u);
    double c[27];
    if (cellCoefficients(cell, c))
        return gradCell27<double>(c, u);
    return kind(brickOfCell(cell)) == BrickKind::Constant ? glm::dvec3(0.0)
                                                           : glm::dvec3(std::numeric_limits<double>::quiet_NaN());
}

std::optional<Hit> traceFirstHit(const SparseGrid& g, const Ray& rayWS, double iso)
{
    return traceFirstHitCells(g.grid(), rayWS, iso, 0.0, std::numeric_limits<double>::infinity(), RootOptions{},
                              [&](const glm::ivec3& cell, double c[27]) {
                                  const glm::dvec2 r = g.brickBounds(g.brickOfCell(cell));
                                  return r.x <= iso && iso <= r.y && g.cellCoefficients(cell, c);
                              });
}

std::int64_t SparseGrid::gpuBytes() const { return gpu::sparseGpuBytes(storedCount(), m_brick, m_brickDims).total(); }

std::int64_t SparseGrid::gpuBytesHalf() const { return gpu::sparseGpuBytes(storedCount(), m_brick, m_brickDims, true).total(); }

double SparseGrid::halfFloatError() const
{
    double worst = 0.0;
    for (double v : m_atlas) {
        if (std::abs(v) > 65504.0)
            return std::numeric_limits<double>::infinity();
        const double h = double(glm::unpackHalf1x16(glm::packHalf1x16(float(v))));
        worst = std::max(worst, std::abs(h - v));
    }
    return worst;
}

std::int64_t SparseGrid::denseCoefficientBytes() const { return gpu::denseCoefficientBytes(m_grid.dims); }

std::int64_t SparseGrid::denseGpuBytes() const { return gpu::denseGpuBytes(m_grid.dims).exact(); }

std::vector<float> SparseGrid::atlasFloat() const
{
    std::vector<float> f(m_atlas.size());
    std::transform(m_atlas.begin(), m_atlas.end(), f.begin(), [](double v) { return float(v); });
    return f;
}

} // namespace polyiso
