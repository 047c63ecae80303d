#include "sparse/sparsebuild.h"

#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

namespace polyiso {

namespace {

/// Host bytes the per-brick tables of one tiled build may take (bounds, kinds, slots).
constexpr std::int64_t kMaxBrickTableBytes = std::int64_t(4) << 30;

double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string mib(std::int64_t bytes)
{
    std::ostringstream s;
    s.precision(1);
    s << std::fixed << double(bytes) / (1024.0 * 1024.0) << " MiB";
    return s.str();
}

/// A complete sparse grid (every non-constant brick stored) as a FieldSource: resamples a
/// block volume through its native spline without the dense grid.
class SparseSplineSource : public FieldSource {
public:
    SparseSplineSource(std::shared_ptr<const SparseGrid> g, std::string description)
        : m_grid(std::move(g)), m_description(std::move(description))
    {
    }
    double value(const glm::dvec3& p) const override { return m_grid->evalWS(p); }
    Box3 domain() const override { return m_grid->grid().box; }
    bool definedOutside() const override { return true; }
    std::string description() const override { return m_description; }

private:
    std::shared_ptr<const SparseGrid> m_grid;
    std::string m_description;
};

/// Where the samples of a tiled build come from. Exactly one of source / volume / blocks.
struct TileInput {
    GridSpec grid;
    const FieldSource* source = nullptr; ///< sampled at collocation points
    bool exactFaces = false;             ///< source->definedOutside(): faces sampled, not extrapolated
    const SampledField* volume = nullptr;
    const BlockVolume* blocks = nullptr;
};

struct TileResult {
    std::vector<std::int64_t> stored; ///< brick indices, increasing
    std::vector<double> coeffs;       ///< slotEdge^3 per stored brick
};

class TiledBuilder {
public:
    TiledBuilder(const TileInput& in, const RangeOfInterest& roi, const SparseOptions& sopt, int tileCells)
        : m_in(in), m_roi(roi), m_sopt(sopt)
    {
        const int B = sopt.brickCells;
        m_d = in.grid.dims;
        // Tiles of [B, 256] cells (a multiple of B): one window of doubles per thread.
        m_T = std::max(B, (std::clamp(tileCells, 1, 256) + B - 1) / B * B);
        m_tiles = (m_d + m_T - 1) / m_T;
        m_bdims = (m_d + B - 1) / B;
        m_vr = roi.valueRange();
        m_nb = std::int64_t(m_bdims.x) * m_bdims.y * m_bdims.z;
        m_slotBytes = gpu::sparseSlotBytes(B);              // float atlas slot + cell ranges
        m_fixedBytes = gpu::sparseBrickTableBytes(m_bdims); // slot table + pyramid
        // Before the per-brick tables are allocated: they grow with the box, not the scene.
        if (sopt.memoryBudget > 0 && m_fixedBytes > sopt.memoryBudget)
            throw InputError(budgetMessage(0));
        const std::int64_t hostTables = m_nb * std::int64_t(sizeof(glm::dvec2) + sizeof(BrickKind) + sizeof(std::int32_t));
        if (hostTables > kMaxBrickTableBytes)
            throw InputError("sparse grid of " + std::to_string(m_d.x) + "x" + std::to_string(m_d.y) + "x" + std::to_string(m_d.z)
                             + " cells in bricks of " + std::to_string(B) + "^3 has " + std::to_string(m_nb) + " bricks, whose tables need "
                             + mib(hostTables) + " of host memory, more than " + mib(kMaxBrickTableBytes) + "; use larger bricks or fewer cells");
        m_bounds.assign(std::size_t(m_nb), glm::dvec2(0.0));
        m_kinds.assign(std::size_t(m_nb), BrickKind::Empty);
    }

    std::int64_t tileCount() const { return std::int64_t(m_tiles.x) * m_tiles.y * m_tiles.z; }

    void run(Interrupter* intr)
    {
        m_results.assign(std::size_t(tileCount()), {});
        parallelFor(
            tileCount(), [&](std::int64_t t0, std::int64_t t1) {
                for (std::int64_t t = t0; t < t1; ++t)
                    buildTile(t);
            },
            intr, "sparse tiles");
    }

    /// Builds only `tiles` (a re-brick); their results are then in result(t).
    void runTiles(const std::vector<std::int64_t>& tiles, Interrupter* intr)
    {
        m_results.assign(std::size_t(tileCount()), {});
        parallelFor(
            std::int64_t(tiles.size()), [&](std::int64_t i0, std::int64_t i1) {
                for (std::int64_t i = i0; i < i1; ++i)
                    buildTile(tiles[std::size_t(i)]);
            },
            intr, "sparse tiles");
    }
    const TileResult& result(std::int64_t t) const { return m_results[std::size_t(t)]; }
    /// Tile edge in cells.
    int tileCells() const { return m_T; }
    glm::ivec3 tileDims() const { return m_tiles; }

    SparseGrid assemble(BuiltSparse& out)
    {
        SparseGrid::Parts p;
        p.grid = m_in.grid;
        p.brickCells = m_sopt.brickCells;
        p.valueRange = m_vr;
        std::int64_t stored = 0;
        for (const TileResult& r : m_results)
            stored += std::int64_t(r.stored.size());
        const std::int64_t edge = m_sopt.brickCells + 2;
        p.slotBricks.reserve(std::size_t(stored));
        p.atlas.reserve(std::size_t(stored * edge * edge * edge));
        for (TileResult& r : m_results) {
            p.slotBricks.insert(p.slotBricks.end(), r.stored.begin(), r.stored.end());
            p.atlas.insert(p.atlas.end(), r.coeffs.begin(), r.coeffs.end());
            r = {}; // free as we go: peak host memory stays near one copy of the atlas
        }
        p.bounds = std::move(m_bounds);
        p.kinds = std::move(m_kinds);
        out.tilesSampled = m_sampledTiles.load();
        out.tilesUniform = m_uniformTiles.load();
        out.sampleRange = glm::dvec2(m_lo, m_hi);
        return SparseGrid::fromParts(std::move(p));
    }

    /// Collects a histogram of every sample (tile interiors and uniform tiles) during run():
    /// kFineBins bins over `guess` widened by half its width on both sides (values beyond fall
    /// in the end bins), rebinned by histogramCounts() onto the exact [min, max] of the samples.
    void enableHistogram(glm::dvec2 guess)
    {
        const double w = guess.y - guess.x > 0.0 ? guess.y - guess.x : std::max(1.0, std::abs(guess.x));
        m_histRange = glm::dvec2(guess.x - 0.5 * w, guess.y + 0.5 * w);
        m_hist.assign(std::size_t(kFineBins), 0);
    }
    /// kHistogramBins equal bins over the samples' [min, max]: each fine bin goes to the bin of
    /// its centre (clamped into the range), so a count is off by at most one fine bin, 1/8192 of
    /// the guessed range.
    std::vector<std::int64_t> histogramCounts() const
    {
        std::vector<std::int64_t> h(std::size_t(kHistogramBins), 0);
        const double fw = (m_histRange.y - m_histRange.x) / kFineBins, w = m_hi - m_lo;
        for (int f = 0; f < kFineBins; ++f) {
            if (!m_hist[std::size_t(f)])
                continue;
            const double v = std::clamp(m_histRange.x + (f + 0.5) * fw, m_lo, m_hi);
            const int b = w > 0.0 ? std::clamp(int((v - m_lo) / w * kHistogramBins), 0, kHistogramBins - 1) : 0;
            h[std::size_t(b)] += m_hist[std::size_t(f)];
        }
        return h;
    }

private:
    std::string budgetMessage(std::int64_t stored) const
    {
        const glm::ivec3 d = m_d;
        if (stored == 0)
            return "sparse grid of " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z) + " cells has "
                   + std::to_string(m_nb) + " bricks whose tables alone need " + mib(m_fixedBytes) + ", more than the memory budget of "
                   + mib(m_sopt.memoryBudget) + "; use larger bricks or fewer cells";
        return keptMessage(stored);
    }

    std::string keptMessage(std::int64_t stored) const
    {
        const glm::ivec3 d = m_d;
        return "sparse grid of " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z)
               + " cells keeps at least " + std::to_string(stored) + " of " + std::to_string(m_nb) + " bricks and needs at least "
               + mib(stored * m_slotBytes + m_fixedBytes) + ", more than the memory budget of " + mib(m_sopt.memoryBudget)
               + "; narrow the isovalue range, hide slices or use fewer cells";
    }

    void buildTile(std::int64_t t)
    {
        const int B = m_sopt.brickCells;
        const glm::ivec3 ti(int(t % m_tiles.x), int((t / m_tiles.x) % m_tiles.y), int(t / (std::int64_t(m_tiles.x) * m_tiles.y)));
        const glm::ivec3 c0 = ti * m_T, c1 = glm::min(c0 + m_T, m_d);
        // Collocation rows of the window: the tile's coefficients are rows [c0, c1 + 2).
        glm::ivec3 w0, w1;
        for (int a = 0; a < 3; ++a) {
            w0[a] = std::max(0, c0[a] - kSparseTileMargin);
            w1[a] = std::min(m_d[a] + 2, c1[a] + 2 + kSparseTileMargin);
        }
        const glm::ivec3 we = w1 - w0;
        // Cells whose centres are rows of the window.
        const glm::ivec3 wc0 = glm::max(w0, 1) - 1, wc1 = glm::min(w1, m_d + 1) - 1;

        if (m_in.blocks) {
            if (const std::optional<float> u = m_in.blocks->uniformValue(wc0, wc1)) {
                const double v = double(*u);
                forBricks(c0, c1, [&](std::int64_t b, const glm::ivec3&, const glm::ivec3&) {
                    m_bounds[std::size_t(b)] = glm::dvec2(v);
                    m_kinds[std::size_t(b)] = BrickKind::Constant;
                });
                const glm::ivec3 n = c1 - c0;
                noteRange(v, v, std::int64_t(n.x) * n.y * n.z, v);
                ++m_uniformTiles;
                return;
            }
        }

        std::vector<double> ext(std::size_t(we.x) * we.y * we.z, 0.0);
        auto at = [&](int i, int j, int k) -> double& {
            return ext[std::size_t(i - w0.x) + std::size_t(we.x) * (std::size_t(j - w0.y) + std::size_t(we.y) * std::size_t(k - w0.z))];
        };
        sampleWindow(w0, w1, wc0, wc1, at);
        // Tile interior samples: range and histogram.
        {
            double lo = std::numeric_limits<double>::infinity(), hi = -lo;
            std::vector<std::int64_t> h(m_hist.empty() ? 0 : std::size_t(kFineBins), 0);
            for (int k = c0.z; k < c1.z; ++k)
                for (int j = c0.y; j < c1.y; ++j)
                    for (int i = c0.x; i < c1.x; ++i) {
                        const double v = double(float(at(i + 1, j + 1, k + 1))); // the float samples, as buildGrid reports them
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                        if (!h.empty())
                            ++h[std::size_t(bin(v))];
                    }
            mergeStats(lo, hi, h);
        }
        if (!m_in.exactFaces)
            extrapolateFaces(w0, w1, at);
        for (int axis = 0; axis < 3; ++axis) {
            const CollocationSolver solver(w0[axis], w1[axis], m_d[axis]);
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            const std::size_t strides[3] = {1, std::size_t(we.x), std::size_t(we.x) * std::size_t(we.y)};
            std::vector<double> tmp(static_cast<std::size_t>(we[axis]));
            for (int q2 = 0; q2 < we[a2]; ++q2)
                for (int q1 = 0; q1 < we[a1]; ++q1)
                    solver.solve(ext.data() + std::size_t(q1) * strides[a1] + std::size_t(q2) * strides[a2], strides[axis], tmp.data());
        }

        // Brick the tile.
        const int edge = B + 2;
        const glm::dvec3 cs = m_in.grid.cellSizeWS();
        const glm::ivec3 cmax = m_d + 1; // last coefficient index per axis
        TileResult res;
        forBricks(c0, c1, [&](std::int64_t b, const glm::ivec3& bc0, const glm::ivec3& bc1) {
            double lo = std::numeric_limits<double>::infinity(), hi = -lo;
            double c[27], bern[27];
            for (int k = bc0.z; k < bc1.z; ++k)
                for (int j = bc0.y; j < bc1.y; ++j)
                    for (int i = bc0.x; i < bc1.x; ++i) {
                        for (int dk = 0; dk < 3; ++dk)
                            for (int dj = 0; dj < 3; ++dj)
                                for (int di = 0; di < 3; ++di)
                                    c[di + 3 * dj + 9 * dk] = at(i + di, j + dj, k + dk);
                        cellBernstein27(c, bern);
                        const auto mm = std::minmax_element(bern, bern + 27);
                        lo = std::min(lo, *mm.first);
                        hi = std::max(hi, *mm.second);
                    }
            m_bounds[std::size_t(b)] = glm::dvec2(lo, hi);
            if (lo == hi) {
                m_kinds[std::size_t(b)] = BrickKind::Constant;
                return;
            }
            bool need = lo <= m_vr.y && hi >= m_vr.x;
            const glm::dvec3 blo = m_in.grid.box.lo + glm::dvec3(bc0) * cs, bhi = m_in.grid.box.lo + glm::dvec3(bc1) * cs;
            for (std::size_t s = 0; !need && s < m_roi.slices.size(); ++s)
                need = sliceCrossesBox(m_roi.slices[s], blo, bhi);
            if (!need)
                return;
            m_kinds[std::size_t(b)] = BrickKind::Stored;
            res.stored.push_back(b);
            const std::size_t base = res.coeffs.size();
            res.coeffs.resize(base + std::size_t(edge) * edge * edge);
            double* out = res.coeffs.data() + base;
            for (int k = 0; k < edge; ++k)
                for (int j = 0; j < edge; ++j)
                    for (int i = 0; i < edge; ++i) {
                        const glm::ivec3 q = glm::min(bc0 + glm::ivec3(i, j, k), cmax);
                        out[i + edge * (j + edge * k)] = at(q.x, q.y, q.z);
                    }
        });
        const std::int64_t total = m_storedCount.fetch_add(std::int64_t(res.stored.size())) + std::int64_t(res.stored.size());
        if (m_sopt.memoryBudget > 0 && total * m_slotBytes + m_fixedBytes > m_sopt.memoryBudget)
            throw InputError(budgetMessage(total));
        m_results[std::size_t(t)] = std::move(res);
        ++m_sampledTiles;
    }

    /// Calls fn(brick index, first cell, end cell) for the bricks of tile cells [c0, c1).
    template <class Fn>
    void forBricks(const glm::ivec3& c0, const glm::ivec3& c1, Fn&& fn) const
    {
        const int B = m_sopt.brickCells;
        const glm::ivec3 b0 = c0 / B, b1 = (c1 + B - 1) / B;
        for (int bz = b0.z; bz < b1.z; ++bz)
            for (int by = b0.y; by < b1.y; ++by)
                for (int bx = b0.x; bx < b1.x; ++bx) {
                    const glm::ivec3 bi(bx, by, bz);
                    fn(bx + std::int64_t(m_bdims.x) * (by + std::int64_t(m_bdims.y) * bz), bi * B, glm::min(bi * B + B, m_d));
                }
    }

    template <class At>
    void sampleWindow(const glm::ivec3& w0, const glm::ivec3& w1, const glm::ivec3& wc0, const glm::ivec3& wc1, At&& at) const
    {
        const GridSpec& g = m_in.grid;
        if (m_in.source && m_in.exactFaces) {
            for (int k = w0.z; k < w1.z; ++k)
                for (int j = w0.y; j < w1.y; ++j)
                    for (int i = w0.x; i < w1.x; ++i) {
                        const glm::dvec3 s(collocationCoord(i, m_d.x), collocationCoord(j, m_d.y), collocationCoord(k, m_d.z));
                        at(i, j, k) = checkFinite(m_in.source->value(g.gridToWorld(s)));
                    }
            return;
        }
        if (m_in.source) {
            for (int k = wc0.z; k < wc1.z; ++k)
                for (int j = wc0.y; j < wc1.y; ++j)
                    for (int i = wc0.x; i < wc1.x; ++i)
                        at(i + 1, j + 1, k + 1) = double(float(checkFinite(m_in.source->value(g.cellCenterWS(i, j, k)))));
            return;
        }
        if (m_in.volume) {
            for (int k = wc0.z; k < wc1.z; ++k)
                for (int j = wc0.y; j < wc1.y; ++j)
                    for (int i = wc0.x; i < wc1.x; ++i)
                        at(i + 1, j + 1, k + 1) = double(m_in.volume->at(i, j, k));
            return;
        }
        // Block volumes: in the volume's own 8^3-cell blocks, so that the uniform parts of a
        // window (far from a level set's band, say) are filled without reading.
        constexpr int S = 8;
        const glm::ivec3 phase = m_in.blocks->blockPhase();
        glm::ivec3 start;
        for (int a = 0; a < 3; ++a)
            start[a] = wc0[a] - (((wc0[a] - phase[a]) % S) + S) % S;
        std::vector<float> buf(std::size_t(S) * S * S);
        for (int bz = start.z; bz < wc1.z; bz += S)
            for (int by = start.y; by < wc1.y; by += S)
                for (int bx = start.x; bx < wc1.x; bx += S) {
                    const glm::ivec3 lo = glm::max(glm::ivec3(bx, by, bz), wc0), hi = glm::min(glm::ivec3(bx, by, bz) + S, wc1);
                    const glm::ivec3 n = hi - lo;
                    if (const std::optional<float> u = m_in.blocks->uniformValue(lo, hi)) {
                        for (int k = lo.z; k < hi.z; ++k)
                            for (int j = lo.y; j < hi.y; ++j)
                                for (int i = lo.x; i < hi.x; ++i)
                                    at(i + 1, j + 1, k + 1) = double(*u);
                        continue;
                    }
                    m_in.blocks->readBlock(lo, hi, buf.data());
                    for (int k = 0; k < n.z; ++k)
                        for (int j = 0; j < n.y; ++j)
                            for (int i = 0; i < n.x; ++i)
                                at(lo.x + i + 1, lo.y + j + 1, lo.z + k + 1) =
                                    double(buf[std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * k)]);
                }
    }

    // As sampleSource: a value that is not finite as a float (an overflow, too) is refused.
    double checkFinite(double v) const
    {
        if (!std::isfinite(float(v)))
            throw InputError(m_in.source->description() + ": the field is not finite at a sample point");
        return v;
    }

    // Quadratic extrapolation to the faces that lie in the window, axis by axis in the order
    // (and with the arithmetic) of extendByExtrapolation, so face tiles match the dense grid.
    template <class At>
    void extrapolateFaces(const glm::ivec3& w0, const glm::ivec3& w1, At&& at) const
    {
        for (int axis = 0; axis < 3; ++axis) {
            const int n = m_d[axis];
            const bool lowFace = w0[axis] == 0, highFace = w1[axis] == n + 2;
            if (!lowFace && !highFace)
                continue;
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            for (int q2 = w0[a2]; q2 < w1[a2]; ++q2)
                for (int q1 = w0[a1]; q1 < w1[a1]; ++q1) {
                    auto p = [&](int r) -> double& {
                        glm::ivec3 q;
                        q[axis] = r;
                        q[a1] = q1;
                        q[a2] = q2;
                        return at(q.x, q.y, q.z);
                    };
                    extrapolateLineFaces(p, n, lowFace, highFace);
                }
        }
    }

    static constexpr int kFineBins = 1 << 14;

    int bin(double v) const
    {
        const double w = m_histRange.y - m_histRange.x;
        const double b = w > 0.0 ? std::floor((v - m_histRange.x) / w * kFineBins) : 0.0;
        return int(std::clamp(b, 0.0, double(kFineBins - 1)));
    }

    void noteRange(double lo, double hi, std::int64_t count, double v)
    {
        std::vector<std::int64_t> h;
        if (!m_hist.empty()) {
            h.assign(std::size_t(kFineBins), 0);
            h[std::size_t(bin(v))] = count;
        }
        mergeStats(lo, hi, h);
    }

    void mergeStats(double lo, double hi, const std::vector<std::int64_t>& h)
    {
        std::lock_guard<std::mutex> lock(m_statsMutex);
        m_lo = std::min(m_lo, lo);
        m_hi = std::max(m_hi, hi);
        for (std::size_t b = 0; b < h.size(); ++b)
            m_hist[b] += h[b];
    }

    const TileInput& m_in;
    const RangeOfInterest& m_roi;
    SparseOptions m_sopt;
    glm::ivec3 m_d{1}, m_tiles{1}, m_bdims{1};
    int m_T = 64;
    glm::dvec2 m_vr{0.0, -1.0};
    std::int64_t m_nb = 0, m_slotBytes = 0, m_fixedBytes = 0;
    std::vector<glm::dvec2> m_bounds;
    std::vector<BrickKind> m_kinds;
    std::vector<TileResult> m_results;
    std::atomic<std::int64_t> m_storedCount{0}, m_sampledTiles{0}, m_uniformTiles{0};
    std::mutex m_statsMutex;
    double m_lo = std::numeric_limits<double>::infinity(), m_hi = -std::numeric_limits<double>::infinity();
    glm::dvec2 m_histRange{0.0, 1.0};
    std::vector<std::int64_t> m_hist;
};

/// Range of a lattice of at most 33^3 cell centres of a source, first and last cells included:
/// the guess the histogram's fine bins are laid over.
glm::dvec2 subsampleRange(const FieldSource& src, const GridSpec& g)
{
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const int n = 33;
    auto at = [n](int i, int d) { return d == 1 ? 0 : int(std::int64_t(i) * (d - 1) / (n - 1)); };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const glm::ivec3 c(at(i, g.dims.x), at(j, g.dims.y), at(k, g.dims.z));
                const double v = src.value(g.cellCenterWS(c.x, c.y, c.z));
                if (std::isfinite(v)) {
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
            }
    return lo <= hi ? glm::dvec2(lo, hi) : glm::dvec2(0.0);
}

BuiltSparse buildTiled(const TileInput& in, const RangeOfInterest& roi, const SparseOptions& sopt, int tileCells,
                       Interrupter* intr, const std::vector<std::int64_t>* knownHistogram, const glm::dvec2* knownRange)
{
    BuiltSparse out;
    out.tiled = true;
    TiledBuilder tb(in, roi, sopt, tileCells > 0 ? tileCells : 64);
    if (!knownHistogram)
        tb.enableHistogram(subsampleRange(*in.source, in.grid));
    tb.run(intr);
    out.grid = std::make_shared<const SparseGrid>(tb.assemble(out));
    if (knownHistogram) {
        out.histogram = *knownHistogram;
        out.sampleRange = *knownRange;
    } else {
        out.histogram = tb.histogramCounts();
    }
    return out;
}

/// True for a volume built at its own resolution (no resampling).
bool atNativeResolution(const FieldInput& input, const BuildOptions& opt)
{
    if (!input.isVolume())
        return false;
    const glm::ivec3 d = input.nativeGrid().dims;
    return opt.cellsLongest <= 0 || opt.cellsLongest == std::max({d.x, d.y, d.z});
}

/// The grid a sparse build of `input` has (up to kMaxSparseCells cells).
GridSpec sparseGridSpec(const FieldInput& input, const BuildOptions& opt, bool native)
{
    const GridSpec grid = native ? input.nativeGrid() : GridSpec::fromLongestAxis(input.domain(), opt.cellsLongest, kMaxSparseCells);
    grid.validate(kMaxSparseCells);
    return grid;
}

/// The incremental re-brick of `prev` for `roi` (see rebrickSparse).
BuiltSparse rebrickTiled(const TileInput& in, const BuiltSparse& prevBuilt, const RangeOfInterest& roi, const SparseOptions& sopt,
                         int tileCells, Interrupter* intr)
{
    const SparseGrid& prev = *prevBuilt.grid;
    const int B = sopt.brickCells;
    const glm::ivec3 bd = prev.brickDims();
    const std::int64_t nb = prev.brickCount();
    const glm::dvec2 vr = roi.valueRange();
    const glm::dvec3 cs = in.grid.cellSizeWS();
    // Kinds from the bounds the previous build found for every brick (isovalue-independent).
    std::vector<BrickKind> kinds(std::size_t(nb), BrickKind::Empty);
    std::vector<char> missing(std::size_t(nb), 0);
    std::int64_t stored = 0;
    for (std::int64_t b = 0; b < nb; ++b) {
        const glm::ivec3 bi(int(b % bd.x), int((b / bd.x) % bd.y), int(b / (std::int64_t(bd.x) * bd.y)));
        const glm::dvec2 r = prev.brickBounds(bi);
        if (prev.kind(bi) == BrickKind::Constant || r.x == r.y) {
            kinds[std::size_t(b)] = BrickKind::Constant;
            continue;
        }
        bool need = r.x <= vr.y && r.y >= vr.x;
        const glm::ivec3 c0 = bi * B, c1 = glm::min(c0 + B, in.grid.dims);
        for (std::size_t k = 0; !need && k < roi.slices.size(); ++k)
            need = sliceCrossesBox(roi.slices[k], in.grid.box.lo + glm::dvec3(c0) * cs, in.grid.box.lo + glm::dvec3(c1) * cs);
        if (!need)
            continue;
        kinds[std::size_t(b)] = BrickKind::Stored;
        missing[std::size_t(b)] = prev.kind(bi) != BrickKind::Stored;
        ++stored;
    }
    const std::int64_t edge = B + 2, slotSize = edge * edge * edge;
    const std::int64_t bytes = gpu::sparseGpuBytes(stored, B, bd).total();
    if (sopt.memoryBudget > 0 && bytes > sopt.memoryBudget)
        throw InputError("sparse grid of " + std::to_string(in.grid.dims.x) + "x" + std::to_string(in.grid.dims.y) + "x"
                         + std::to_string(in.grid.dims.z) + " cells keeps " + std::to_string(stored) + " of " + std::to_string(nb)
                         + " bricks and needs " + mib(bytes) + ", more than the memory budget of " + mib(sopt.memoryBudget)
                         + "; narrow the isovalue range, hide slices or use fewer cells");
    // Only the tiles that hold a brick needed now but not kept before are sampled again.
    TiledBuilder tb(in, roi, sopt, tileCells > 0 ? tileCells : 64);
    const int T = tb.tileCells();
    const glm::ivec3 td = tb.tileDims();
    std::vector<char> tileWanted(std::size_t(tb.tileCount()), 0);
    for (std::int64_t b = 0; b < nb; ++b)
        if (missing[std::size_t(b)]) {
            const glm::ivec3 bi(int(b % bd.x), int((b / bd.x) % bd.y), int(b / (std::int64_t(bd.x) * bd.y)));
            const glm::ivec3 t = bi * B / T;
            tileWanted[std::size_t(t.x + std::int64_t(td.x) * (t.y + std::int64_t(td.y) * t.z))] = 1;
        }
    std::vector<std::int64_t> tiles;
    for (std::int64_t t = 0; t < tb.tileCount(); ++t)
        if (tileWanted[std::size_t(t)])
            tiles.push_back(t);
    tb.runTiles(tiles, intr);

    SparseGrid::Parts p;
    p.grid = prev.grid();
    p.brickCells = B;
    p.valueRange = vr;
    p.bounds.resize(std::size_t(nb));
    for (std::int64_t b = 0; b < nb; ++b)
        p.bounds[std::size_t(b)] = prev.brickBounds({int(b % bd.x), int((b / bd.x) % bd.y), int(b / (std::int64_t(bd.x) * bd.y))});
    p.slotBricks.reserve(std::size_t(stored));
    p.atlas.reserve(std::size_t(stored * slotSize));
    for (std::int64_t b = 0; b < nb; ++b) {
        if (kinds[std::size_t(b)] != BrickKind::Stored)
            continue;
        const double* src = nullptr;
        if (!missing[std::size_t(b)]) {
            src = prev.atlas().data() + std::size_t(prev.indirection()[std::size_t(b)]) * std::size_t(slotSize);
        } else {
            const glm::ivec3 bi(int(b % bd.x), int((b / bd.x) % bd.y), int(b / (std::int64_t(bd.x) * bd.y)));
            const glm::ivec3 t = bi * B / T;
            const TileResult& r = tb.result(t.x + std::int64_t(td.x) * (t.y + std::int64_t(td.y) * t.z));
            const auto it = std::lower_bound(r.stored.begin(), r.stored.end(), b);
            if (it != r.stored.end() && *it == b)
                src = r.coeffs.data() + std::size_t(it - r.stored.begin()) * std::size_t(slotSize);
        }
        if (!src) { // the tile's own bounds (equal to 1e-11) excluded it after all
            kinds[std::size_t(b)] = BrickKind::Empty;
            continue;
        }
        p.slotBricks.push_back(b);
        p.atlas.insert(p.atlas.end(), src, src + slotSize);
    }
    p.kinds = std::move(kinds);
    BuiltSparse out;
    out.tiled = true;
    out.rebrick = true;
    out.tilesSampled = std::int64_t(tiles.size());
    out.grid = std::make_shared<const SparseGrid>(SparseGrid::fromParts(std::move(p)));
    out.sampleRange = prevBuilt.sampleRange;
    out.histogram = prevBuilt.histogram;
    return out;
}

} // namespace

BuiltSparse buildSparse(const FieldInput& input, const BuildOptions& opt, const RangeOfInterest& roi,
                        const SparseOptions& sopt, const SparseBuildOptions& bopt, Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    validateSparseRequest(roi, sopt.brickCells);
    if (!input.source && !input.isVolume())
        throw InputError("no field to build");

    // The grid the spline is built on.
    const bool native = atNativeResolution(input, opt);
    if (!input.isVolume() && opt.cellsLongest <= 0)
        throw InputError("a grid resolution is needed for " + input.source->description());
    const GridSpec grid = sparseGridSpec(input, opt, native);

    bool tiled = bopt.method == SparseBuildOptions::Method::Tiled || (input.blocks && bopt.method != SparseBuildOptions::Method::Dense);
    if (bopt.method == SparseBuildOptions::Method::Auto && !tiled)
        tiled = estimateBuildBytes(grid.dims) > bopt.denseLimitBytes;

    BuiltSparse out;
    if (!tiled) {
        const BuiltGrid dense = buildGrid(input, opt, intr);
        out.grid = std::make_shared<const SparseGrid>(SparseGrid::build(*dense.grid, roi, sopt, intr));
        out.sampleRange = dense.sampleRange;
        out.histogram = dense.histogram;
        out.buildMs = msSince(t0);
        return out;
    }

    TileInput ti;
    ti.grid = grid;
    std::shared_ptr<const FieldSource> resampler;
    if (native && input.volume) {
        ti.volume = input.volume.get();
        const glm::dvec2 r = input.volume->valueRange();
        const std::vector<std::int64_t> h = histogram(input.volume->values, r, kHistogramBins);
        out = buildTiled(ti, roi, sopt, bopt.tileCells, intr, &h, &r);
    } else if (native && input.blocks) {
        ti.blocks = input.blocks.get();
        const glm::dvec2 r = input.blocks->valueRange();
        const std::vector<std::int64_t> h = input.blocks->histogram(kHistogramBins);
        out = buildTiled(ti, roi, sopt, bopt.tileCells, intr, &h, &r);
    } else {
        if (input.volume) {
            // Resample through the volume's native spline (as buildGrid does).
            resampler = std::make_shared<const SplineSource>(
                std::make_shared<const CoefficientGrid>(CoefficientGrid::fromSamples(*input.volume, intr)));
        } else if (input.blocks) {
            // The native spline of a block volume, sparse but complete (every brick that is not
            // constant), then resampled.
            FieldInput nat;
            nat.blocks = input.blocks;
            RangeOfInterest all;
            all.isoRange = glm::dvec2(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
            SparseOptions nopt;
            nopt.brickCells = sopt.brickCells;
            resampler = std::make_shared<const SparseSplineSource>(buildSparse(nat, {}, all, nopt, bopt, intr).grid,
                                                                   input.blocks->description());
        } else {
            resampler = input.source;
        }
        ti.source = resampler.get();
        ti.exactFaces = resampler->definedOutside();
        out = buildTiled(ti, roi, sopt, bopt.tileCells, intr, nullptr, nullptr);
    }
    out.buildMs = msSince(t0);
    return out;
}

} // namespace polyiso

namespace polyiso {

BuiltSparse rebrickSparse(const FieldInput& input, const BuildOptions& opt, const BuiltSparse& previous, const RangeOfInterest& roi,
                          const SparseOptions& sopt, const SparseBuildOptions& bopt, Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    if (!previous.grid || (!input.source && !input.isVolume()) || (!input.isVolume() && opt.cellsLongest <= 0)
        || sopt.brickCells != previous.grid->brickCells())
        return buildSparse(input, opt, roi, sopt, bopt, intr);
    validateSparseRequest(roi, sopt.brickCells);
    const bool native = atNativeResolution(input, opt);
    if (input.isVolume() && !native)
        return buildSparse(input, opt, roi, sopt, bopt, intr); // resampled: the previous build's resampler is gone
    const GridSpec grid = sparseGridSpec(input, opt, native);
    const GridSpec& pg = previous.grid->grid();
    if (pg.dims != grid.dims || pg.box.lo != grid.box.lo || pg.box.hi != grid.box.hi)
        return buildSparse(input, opt, roi, sopt, bopt, intr);
    TileInput ti;
    ti.grid = grid;
    if (input.volume) {
        ti.volume = input.volume.get();
    } else if (input.blocks) {
        ti.blocks = input.blocks.get();
    } else {
        ti.source = input.source.get();
        ti.exactFaces = input.source->definedOutside();
    }
    BuiltSparse out = rebrickTiled(ti, previous, roi, sopt, bopt.tileCells, intr);
    out.buildMs = msSince(t0);
    return out;
}

} // namespace polyiso
