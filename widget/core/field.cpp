#include "core/field.h"

#include "core/bspline.h"
#include "core/memory.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace polyiso {

void GridSpec::validate(std::int64_t maxCells) const
{
    for (int a = 0; a < 3; ++a) {
        if (dims[a] < 1 || dims[a] > kMaxCellsPerAxis) {
            std::ostringstream os;
            os << "grid dimension " << dims[a] << " on axis " << "xyz"[a] << " is outside [1, " << kMaxCellsPerAxis << "]";
            throw InputError(os.str());
        }
    }
    if (cellCount() > maxCells) {
        std::ostringstream os;
        os << "grid of " << dims.x << "x" << dims.y << "x" << dims.z << " cells exceeds the limit of " << maxCells << " cells"
           << (maxCells < kMaxSparseCells ? " of a dense grid (a sparse grid may have up to " + std::to_string(kMaxSparseCells) + ")" : "");
        throw InputError(os.str());
    }
    if (!box.valid())
        throw InputError("domain box is empty or not finite");
}

GridSpec GridSpec::fromLongestAxis(const Box3& box, int cellsLongest, std::int64_t maxCells)
{
    if (!box.valid())
        throw InputError("domain box is empty or not finite");
    if (cellsLongest < 1 || cellsLongest > kMaxCellsPerAxis) {
        std::ostringstream os;
        os << "grid resolution " << cellsLongest << " is outside [1, " << kMaxCellsPerAxis << "]";
        throw InputError(os.str());
    }
    const glm::dvec3 e = box.extent();
    const double longest = std::max(e.x, std::max(e.y, e.z));
    const double h = longest / cellsLongest;
    GridSpec g;
    g.box = box;
    for (int a = 0; a < 3; ++a)
        g.dims[a] = std::clamp(int(std::lround(e[a] / h)), 1, cellsLongest);
    g.validate(maxCells);
    return g;
}

glm::dvec2 SampledField::valueRange() const
{
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (float v : values) {
        if (std::isfinite(v)) {
            lo = std::min(lo, double(v));
            hi = std::max(hi, double(v));
        }
    }
    if (lo > hi)
        return {0.0, 0.0};
    return {lo, hi};
}

void SampledField::validate() const
{
    grid.validate();
    if (std::int64_t(values.size()) != grid.cellCount()) {
        std::ostringstream os;
        os << "volume has " << values.size() << " samples but its grid needs " << grid.cellCount();
        throw InputError(os.str());
    }
    for (float v : values)
        if (!std::isfinite(v))
            throw InputError("volume contains non-finite samples (NaN or Inf)");
    if (!extendedValues.empty()) {
        const glm::ivec3 e = grid.dims + 2;
        if (extendedValues.size() != std::size_t(e.x) * e.y * e.z)
            throw InputError("extended samples do not match the grid");
        for (double v : extendedValues)
            if (!std::isfinite(v))
                throw InputError("field is not finite on the domain boundary");
    }
}

std::int64_t replaceNonFinite(SampledField& field)
{
    const glm::ivec3 d = field.grid.dims;
    std::vector<float>& v = field.values;
    std::int64_t replaced = 0;
    for (float x : v)
        if (!std::isfinite(x))
            ++replaced;
    if (replaced == 0)
        return 0;
    // Fill along one axis at a time: each pass copies the nearest finite value of the line.
    const std::size_t sx = 1, sy = std::size_t(d.x), sz = std::size_t(d.x) * d.y;
    auto fillAxis = [&](int axis) {
        const std::size_t stride = axis == 0 ? sx : axis == 1 ? sy : sz;
        const int n = d[axis];
        const int o1 = d[(axis + 1) % 3], o2 = d[(axis + 2) % 3];
        const std::size_t st1 = (axis + 1) % 3 == 0 ? sx : (axis + 1) % 3 == 1 ? sy : sz;
        const std::size_t st2 = (axis + 2) % 3 == 0 ? sx : (axis + 2) % 3 == 1 ? sy : sz;
        std::vector<int> nearest(static_cast<std::size_t>(n));
        for (int b = 0; b < o2; ++b)
            for (int a = 0; a < o1; ++a) {
                float* line = v.data() + std::size_t(a) * st1 + std::size_t(b) * st2;
                int last = -1;
                bool any = false;
                for (int i = 0; i < n; ++i) {
                    if (std::isfinite(line[i * stride])) {
                        last = i;
                        any = true;
                    }
                    nearest[std::size_t(i)] = last;
                }
                if (!any)
                    continue;
                int nextFinite = -1;
                for (int i = n - 1; i >= 0; --i) {
                    if (std::isfinite(line[i * stride])) {
                        nextFinite = i;
                        continue;
                    }
                    const int l = nearest[std::size_t(i)];
                    int src = l;
                    if (src < 0 || (nextFinite >= 0 && nextFinite - i < i - l))
                        src = nextFinite;
                    line[i * stride] = line[std::size_t(src) * stride];
                }
            }
    };
    for (int axis = 0; axis < 3; ++axis)
        fillAxis(axis);
    for (float& x : v)
        if (!std::isfinite(x))
            x = 0.0f;
    return replaced;
}

SampledField sampleSource(const FieldSource& source, const GridSpec& grid, Interrupter* intr)
{
    grid.validate();
    SampledField out;
    out.grid = grid;
    out.description = source.description();
    const glm::ivec3 d = grid.dims;
    reserveHuge(out.values, std::size_t(grid.cellCount()));
    out.values.resize(std::size_t(grid.cellCount()));
    const bool extended = source.definedOutside();
    if (extended) {
        // Collocation points per axis: 0 (face), i + 1/2, N (face), in grid coordinates.
        const glm::ivec3 e = d + 2;
        reserveHuge(out.extendedValues, std::size_t(e.x) * e.y * e.z);
        out.extendedValues.resize(std::size_t(e.x) * e.y * e.z);
        parallelFor(
            std::int64_t(e.y) * e.z,
            [&](std::int64_t b, std::int64_t en) {
                for (std::int64_t row = b; row < en; ++row) {
                    const int j = int(row % e.y), k = int(row / e.y);
                    for (int i = 0; i < e.x; ++i) {
                        const glm::dvec3 s(collocationCoord(i, d.x), collocationCoord(j, d.y), collocationCoord(k, d.z));
                        out.extendedValues[std::size_t(i) + std::size_t(e.x) * std::size_t(row)] = source.value(grid.gridToWorld(s));
                    }
                }
            },
            intr, "sampling");
        for (int k = 0; k < d.z; ++k)
            for (int j = 0; j < d.y; ++j)
                for (int i = 0; i < d.x; ++i)
                    out.values[std::size_t(i) + std::size_t(d.x) * (std::size_t(j) + std::size_t(d.y) * k)] = float(
                        out.extendedValues[std::size_t(i + 1) + std::size_t(e.x) * (std::size_t(j + 1) + std::size_t(e.y) * (k + 1))]);
    } else {
        parallelFor(
            std::int64_t(d.y) * d.z,
            [&](std::int64_t b, std::int64_t en) {
                for (std::int64_t row = b; row < en; ++row) {
                    const int j = int(row % d.y), k = int(row / d.y);
                    for (int i = 0; i < d.x; ++i)
                        out.values[std::size_t(i) + std::size_t(d.x) * std::size_t(row)] = float(source.value(grid.cellCenterWS(i, j, k)));
                }
            },
            intr, "sampling");
    }
    std::int64_t bad = 0;
    for (float x : out.values)
        if (!std::isfinite(x))
            ++bad;
    for (double x : out.extendedValues)
        if (!std::isfinite(x))
            ++bad;
    if (bad) {
        std::ostringstream os;
        os << source.description() << ": the field is not finite at " << bad << " sample points";
        throw InputError(os.str());
    }
    return out;
}

SampledField readAllBlocks(const BlockVolume& blocks, Interrupter* intr)
{
    SampledField out;
    out.grid = blocks.grid();
    try {
        out.grid.validate();
    } catch (const InputError& e) {
        throw InputError(blocks.description() + ": " + e.what() + " (too large for a dense build; build it sparse)");
    }
    out.description = blocks.description();
    const glm::ivec3 d = out.grid.dims;
    reserveHuge(out.values, std::size_t(out.grid.cellCount()));
    out.values.resize(std::size_t(out.grid.cellCount()));
    // One z slab at a time: each block is a contiguous part of the x-fastest array.
    parallelFor(
        d.z,
        [&](std::int64_t k0, std::int64_t k1) {
            for (std::int64_t k = k0; k < k1; ++k)
                blocks.readBlock({0, 0, int(k)}, {d.x, d.y, int(k) + 1},
                                 out.values.data() + std::size_t(k) * std::size_t(d.x) * std::size_t(d.y));
        },
        intr, "reading");
    return out;
}

std::vector<std::int64_t> histogram(const std::vector<float>& values, glm::dvec2 range, int bins)
{
    std::vector<std::int64_t> h(std::size_t(std::max(bins, 1)), 0);
    const double w = range.y - range.x;
    for (float v : values) {
        if (!std::isfinite(v))
            continue;
        int b = w > 0 ? int((double(v) - range.x) / w * double(h.size())) : 0;
        b = std::clamp(b, 0, int(h.size()) - 1);
        ++h[std::size_t(b)];
    }
    return h;
}

} // namespace polyiso
