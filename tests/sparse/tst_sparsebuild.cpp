// buildSparse by tiles (never the dense grid) against the dense path (buildGrid, then
// SparseGrid::build): the same bricks are stored, with the same coefficients to below float
// precision (the tile windows' truncation error, ~3 |z|^12 max|c| with |z| = 3 - 2 sqrt 2), for
// analytic sources (exact faces), sources without exact faces, volumes (extrapolated faces),
// resampled volumes and block volumes; block volumes' uniform regions are not read; the memory
// budget stops the build with a clear message.
#include "core/analytic.h"
#include "core/build.h"
#include "core/reconstruct.h"
#include "sparse/sparsebuild.h"
#include "../common/datatable.h"

#include <QtTest>

#include <atomic>
#include <cmath>
#include <random>

using namespace polyiso;
using polyiso::test::addColumns;
using polyiso::test::addNamedRows;

namespace {

std::shared_ptr<const FieldSource> analytic(const char* name)
{
    return std::shared_ptr<const FieldSource>(makeAnalytic(name));
}

/// A source that does not claim exact values on the faces (the prefilter extrapolates).
class NoFacesSource : public FieldSource {
public:
    explicit NoFacesSource(std::shared_ptr<const FieldSource> s) : m_s(std::move(s)) {}
    double value(const glm::dvec3& p) const override { return m_s->value(p); }
    Box3 domain() const override { return m_s->domain(); }
    bool definedOutside() const override { return false; }
    std::string description() const override { return "no-faces"; }

private:
    std::shared_ptr<const FieldSource> m_s;
};

/// A volume that is 1 outside a ball and smooth inside, served block by block. uniformValue is
/// answered by brute force over the region (exact, hence conservative); reads are counted.
class BallBlocks : public BlockVolume {
public:
    explicit BallBlocks(int n)
    {
        m_field.grid.dims = glm::ivec3(n);
        m_field.grid.box = Box3{glm::dvec3(-1.0), glm::dvec3(1.0)};
        m_field.values.resize(std::size_t(n) * n * n);
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const double r2 = glm::dot(m_field.grid.cellCenterWS(i, j, k), m_field.grid.cellCenterWS(i, j, k)) / 0.09;
                    const double t = r2 < 1.0 ? 1.0 - r2 : 0.0;
                    m_field.values[std::size_t(i) + std::size_t(n) * (std::size_t(j) + std::size_t(n) * k)] = float(1.0 - t * t * t);
                }
    }
    GridSpec grid() const override { return m_field.grid; }
    void readBlock(const glm::ivec3& lo, const glm::ivec3& hi, float* out) const override
    {
        for (int k = lo.z; k < hi.z; ++k)
            for (int j = lo.y; j < hi.y; ++j)
                for (int i = lo.x; i < hi.x; ++i)
                    *out++ = m_field.at(i, j, k);
        const glm::ivec3 e = hi - lo;
        read += std::int64_t(e.x) * e.y * e.z;
    }
    std::optional<float> uniformValue(const glm::ivec3& lo, const glm::ivec3& hi) const override
    {
        const float v = m_field.at(lo.x, lo.y, lo.z);
        for (int k = lo.z; k < hi.z; ++k)
            for (int j = lo.y; j < hi.y; ++j)
                for (int i = lo.x; i < hi.x; ++i)
                    if (m_field.at(i, j, k) != v)
                        return std::nullopt;
        return v;
    }
    glm::dvec2 valueRange() const override { return m_field.valueRange(); }
    std::vector<std::int64_t> histogram(int bins) const override { return polyiso::histogram(m_field.values, valueRange(), bins); }

    SampledField m_field;
    mutable std::atomic<std::int64_t> read{0};
};

struct Diff {
    double coeff = 0.0;  ///< largest |c_tiled - c_dense| over bricks both store
    double bounds = 0.0; ///< largest bound difference over bricks of equal kind
    int kindMismatches = 0;
};

/// Compares a tiled grid with the dense-path grid. Kinds may differ only where the dense bounds
/// are within `tol` of deciding the other way (a range edge, or constant up to prefilter
/// ringing); anything else is counted as a mismatch.
Diff compare(const SparseGrid& t, const SparseGrid& d, double tol)
{
    Diff out;
    const glm::ivec3 bd = d.brickDims();
    const glm::dvec2 vr = d.valueRange();
    for (int bz = 0; bz < bd.z; ++bz)
        for (int by = 0; by < bd.y; ++by)
            for (int bx = 0; bx < bd.x; ++bx) {
                const glm::ivec3 b(bx, by, bz);
                const BrickKind kt = t.kind(b), kd = d.kind(b);
                const glm::dvec2 rd = d.brickBounds(b), rt = t.brickBounds(b);
                if (kt != kd) {
                    const bool nearEdge = std::abs(rd.x - vr.y) <= tol || std::abs(rd.y - vr.x) <= tol;
                    const bool nearConstant = kt == BrickKind::Constant && rd.y - rd.x <= tol && std::abs(rd.x - rt.x) <= tol;
                    if (!nearEdge && !nearConstant)
                        ++out.kindMismatches;
                    continue;
                }
                out.bounds = std::max({out.bounds, std::abs(rd.x - rt.x), std::abs(rd.y - rt.y)});
                if (kt != BrickKind::Stored)
                    continue;
                const std::size_t slotSize = std::size_t(d.slotEdge()) * d.slotEdge() * d.slotEdge();
                const double* ct = t.atlas().data() + std::size_t(t.indirection()[std::size_t(t.brickIndex(b))]) * slotSize;
                const double* cd = d.atlas().data() + std::size_t(d.indirection()[std::size_t(d.brickIndex(b))]) * slotSize;
                for (std::size_t q = 0; q < slotSize; ++q)
                    out.coeff = std::max(out.coeff, std::abs(ct[q] - cd[q]));
            }
    return out;
}

double coeffScale(const SparseGrid& g)
{
    double m = 0.0;
    for (double v : g.atlas())
        m = std::max(m, std::abs(v));
    return std::max(m, 1e-300);
}

SparseBuildOptions method(SparseBuildOptions::Method m, int tile = 16)
{
    SparseBuildOptions o;
    o.method = m;
    o.tileCells = tile;
    return o;
}

} // namespace

class TestSparseBuild : public QObject {
    Q_OBJECT
private slots:
    void tiledMatchesDense_data()
    {
        addColumns<QString, int, double>("kind", "n", "iso");
        QTest::newRow("hydrogen, exact faces") << "hydrogen" << 48 << 0.05;
        QTest::newRow("tangle, exact faces") << "tangle" << 40 << 0.0;
        QTest::newRow("torus, odd size") << "torus" << 37 << 0.0;
        QTest::newRow("marschner-lobb, extrapolated faces") << "nofaces:marschner-lobb" << 44 << 0.5;
        QTest::newRow("volume, native") << "volume:hydrogen" << 45 << 0.05;
        QTest::newRow("volume, resampled") << "resample:tangle" << 50 << 0.0;
    }
    void tiledMatchesDense()
    {
        QFETCH(QString, kind);
        QFETCH(int, n);
        QFETCH(double, iso);
        FieldInput in;
        BuildOptions bo{n, 4};
        const std::string name = kind.section(':', -1).toStdString();
        if (kind.startsWith("nofaces:")) {
            in.source = std::make_shared<NoFacesSource>(analytic(name.c_str()));
        } else if (kind.startsWith("volume:") || kind.startsWith("resample:")) {
            // A volume of samples (faces extrapolated), native or resampled to n cells.
            auto src = analytic(name.c_str());
            auto v = std::make_shared<SampledField>(sampleSource(NoFacesSource(src), GridSpec::fromLongestAxis(src->domain(), kind.startsWith("volume:") ? n : 31)));
            in.volume = v;
            bo.cellsLongest = kind.startsWith("volume:") ? 0 : n;
        } else {
            in.source = analytic(name.c_str());
        }
        RangeOfInterest roi;
        roi.isovalues = {iso};
        roi.slices = {SlicePlaneWS{glm::normalize(glm::dvec3(1.0, 2.0, 0.5)), 0.1}};
        const BuiltSparse t = buildSparse(in, bo, roi, {}, method(SparseBuildOptions::Method::Tiled));
        const BuiltSparse d = buildSparse(in, bo, roi, {}, method(SparseBuildOptions::Method::Dense));
        QVERIFY(t.tiled && !d.tiled);
        QCOMPARE(t.grid->dims(), d.grid->dims());
        QVERIFY(t.tilesSampled > 1); // several tiles: artificial window ends are exercised
        const double scale = coeffScale(*d.grid);
        // 3 axes x |z|^12 / (1 - |z|) x max|c|, with a factor 10 for the solve's rounding.
        const double z = 3.0 - 2.0 * std::sqrt(2.0);
        const double tol = 10.0 * 3.0 * std::pow(z, kSparseTileMargin) / (1.0 - z) * scale + 1e-13 * scale;
        const Diff diff = compare(*t.grid, *d.grid, tol);
        qInfo("%s N=%d: %lld tiles, stored %lld/%lld (dense %lld), max |dc| = %.3g (%.3g of max|c|), tol %.3g",
              qPrintable(kind), n, (long long)t.tilesSampled, (long long)t.grid->storedCount(), (long long)t.grid->brickCount(),
              (long long)d.grid->storedCount(), diff.coeff, diff.coeff / scale, tol / scale);
        QCOMPARE(diff.kindMismatches, 0);
        QVERIFY2(diff.coeff <= tol, qPrintable(QString::number(diff.coeff / scale)));
        QVERIFY2(diff.bounds <= tol, qPrintable(QString::number(diff.bounds / scale)));
        QVERIFY(t.grid->storedCount() > 0);
        // Sample range as the dense build reports it.
        QVERIFY(std::abs(t.sampleRange.x - d.sampleRange.x) <= 1e-6 * scale);
        QVERIFY(std::abs(t.sampleRange.y - d.sampleRange.y) <= 1e-6 * scale);
        std::int64_t total = 0, moved = 0;
        QCOMPARE(t.histogram.size(), d.histogram.size());
        for (std::size_t i = 0; i < t.histogram.size(); ++i) {
            total += t.histogram[i];
            moved += std::abs(t.histogram[i] - d.histogram[i]);
        }
        QCOMPARE(total, t.grid->grid().cellCount());
        // The same histogram as the dense build, but for samples right at a bin edge.
        QVERIFY2(moved <= total / 200, qPrintable(QString("%1 of %2 samples in other bins").arg(moved).arg(total)));
    }

    void reconstructionsTiledMatchDense_data()
    {
        addNamedRows("mode", {"interpolate", "approximate", "smooth:1.5", "labels", "auto"});
    }
    /// Every reconstruction gives the same coefficients by tiles as by the dense path (within
    /// 1e-9 of max|c|): it rewrites the samples once, before any build path.
    void reconstructionsTiledMatchDense()
    {
        QFETCH(QString, mode);
        auto v = std::make_shared<SampledField>();
        const int n = 40;
        v->grid.dims = glm::ivec3(n, n - 3, n - 6);
        v->grid.box = Box3{glm::dvec3(0.0), glm::dvec3(v->grid.dims)};
        v->values.resize(std::size_t(v->grid.cellCount()));
        for (int k = 0; k < v->grid.dims.z; ++k)
            for (int j = 0; j < v->grid.dims.y; ++j)
                for (int i = 0; i < n; ++i) {
                    const glm::dvec3 p = glm::dvec3(i, j, k) + 0.5;
                    const bool in = glm::length(p - glm::dvec3(20.3, 17.9, 16.2)) < 12.5 || std::abs(p.x + 0.4 * p.y - 30.0) < 0.6;
                    v->values[std::size_t(i) + std::size_t(n) * (std::size_t(j) + std::size_t(v->grid.dims.y) * k)] = in ? 100.0f : 0.0f;
                }
        FieldInput raw;
        raw.volume = v;
        raw.description = "mask";
        ReconstructOptions o;
        parseReconstruction(mode.toStdString(), o);
        const FieldInput in = reconstructInput(raw, o);
        RangeOfInterest roi;
        roi.isovalues = {50.0};
        const BuildOptions bo{0, 4};
        const BuiltSparse t = buildSparse(in, bo, roi, {}, method(SparseBuildOptions::Method::Tiled));
        const BuiltSparse d = buildSparse(in, bo, roi, {}, method(SparseBuildOptions::Method::Dense));
        QVERIFY(t.tiled && !d.tiled && t.tilesSampled > 1);
        const double scale = coeffScale(*d.grid);
        const Diff diff = compare(*t.grid, *d.grid, 1e-9 * scale);
        qInfo("%s: stored %lld, max |dc| %.3g of max|c|", qPrintable(mode), (long long)t.grid->storedCount(), diff.coeff / scale);
        QCOMPARE(diff.kindMismatches, 0);
        QVERIFY2(diff.coeff <= 1e-9 * scale, qPrintable(QString::number(diff.coeff / scale)));
        QVERIFY(t.grid->storedCount() > 0);
    }

    void singleTileIsBitIdentical()
    {
        // A tile as large as the grid: the window is the whole axis, the solve is the dense one.
        FieldInput in;
        in.source = analytic("hydrogen");
        RangeOfInterest roi;
        roi.isovalues = {0.05};
        const BuiltSparse t = buildSparse(in, {24, 4}, roi, {}, method(SparseBuildOptions::Method::Tiled, 64));
        const BuiltSparse d = buildSparse(in, {24, 4}, roi, {}, method(SparseBuildOptions::Method::Dense));
        QCOMPARE(t.tilesSampled, std::int64_t(1));
        const Diff diff = compare(*t.grid, *d.grid, 0.0);
        QCOMPARE(diff.kindMismatches, 0);
        QCOMPARE(diff.coeff, 0.0);
        QCOMPARE(diff.bounds, 0.0);
    }

    void blockVolumeSkipsUniformRegions()
    {
        auto blocks = std::make_shared<BallBlocks>(96);
        FieldInput in;
        in.blocks = blocks;
        RangeOfInterest roi;
        roi.isovalues = {0.5};
        const BuiltSparse t = buildSparse(in, {}, roi, {}, method(SparseBuildOptions::Method::Auto, 16));
        QVERIFY(t.tiled); // block volumes always build by tiles
        const std::int64_t cells = t.grid->grid().cellCount();
        qInfo("ball 96^3: %lld tiles sampled, %lld uniform, %lld samples read (%.1f%% of the box), stored %lld/%lld", (long long)t.tilesSampled,
              (long long)t.tilesUniform, (long long)blocks->read.load(), 100.0 * double(blocks->read.load()) / double(cells),
              (long long)t.grid->storedCount(), (long long)t.grid->brickCount());
        QVERIFY(t.tilesUniform > 0);
        QCOMPARE(t.tilesSampled + t.tilesUniform, std::int64_t(6 * 6 * 6));
        // Exactly the tiles whose window (tile + margin, in cells) is not uniform were sampled,
        // and of their windows only the 8^3-aligned blocks that are not uniform were read; both
        // found here by brute force over the samples.
        std::int64_t nonUniform = 0, windowCells = 0, wholeWindows = 0;
        for (int tz = 0; tz < 6; ++tz)
            for (int ty = 0; ty < 6; ++ty)
                for (int tx = 0; tx < 6; ++tx) {
                    const glm::ivec3 c0 = glm::ivec3(tx, ty, tz) * 16;
                    const glm::ivec3 lo = glm::max(c0 - (kSparseTileMargin + 1), 0);
                    const glm::ivec3 hi = glm::min(c0 + 16 + kSparseTileMargin + 1, 96);
                    if (!blocks->uniformValue(lo, hi)) {
                        ++nonUniform;
                        wholeWindows += std::int64_t(hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
                        for (int bz = lo.z / 8 * 8; bz < hi.z; bz += 8)
                            for (int by = lo.y / 8 * 8; by < hi.y; by += 8)
                                for (int bx = lo.x / 8 * 8; bx < hi.x; bx += 8) {
                                    const glm::ivec3 b0 = glm::max(glm::ivec3(bx, by, bz), lo), b1 = glm::min(glm::ivec3(bx, by, bz) + 8, hi);
                                    if (!blocks->uniformValue(b0, b1)) {
                                        const glm::ivec3 e = b1 - b0;
                                        windowCells += std::int64_t(e.x) * e.y * e.z;
                                    }
                                }
                    }
                }
        QCOMPARE(t.tilesSampled, nonUniform);
        QCOMPARE(blocks->read.load(), windowCells);
        // Skipping the uniform blocks reads a small part of what whole windows would be.
        QVERIFY(blocks->read.load() < wholeWindows / 5);
        // Against the dense path of the same samples.
        FieldInput dv;
        dv.volume = std::make_shared<SampledField>(blocks->m_field);
        const BuiltSparse d = buildSparse(dv, {}, roi, {}, method(SparseBuildOptions::Method::Dense));
        const double scale = coeffScale(*d.grid);
        const Diff diff = compare(*t.grid, *d.grid, 1e-7 * scale);
        QCOMPARE(diff.kindMismatches, 0);
        QVERIFY2(diff.coeff <= 1e-7 * scale, qPrintable(QString::number(diff.coeff / scale)));
        // The surface (r = 0.3 (1 - 0.5^(1/3))^(1/2)) is in stored bricks and evaluates to 0.5.
        const double r = 0.3 * std::sqrt(1.0 - std::cbrt(0.5));
        QVERIFY(std::abs(t.grid->evalWS({r, 0.0, 0.0}) - 0.5) < 0.02);
        // Exact histogram and range from the block volume.
        QCOMPARE(t.sampleRange, blocks->valueRange());
        QCOMPARE(t.histogram, blocks->histogram(kHistogramBins));
    }

    void budgetStopsTheBuild()
    {
        FieldInput in;
        in.source = analytic("tangle");
        RangeOfInterest roi;
        roi.isovalues = {0.0};
        const BuiltSparse full = buildSparse(in, {48, 4}, roi, {}, method(SparseBuildOptions::Method::Tiled));
        SparseOptions tight;
        tight.memoryBudget = full.grid->gpuBytes() / 2;
        try {
            buildSparse(in, {48, 4}, roi, tight, method(SparseBuildOptions::Method::Tiled));
            QFAIL("the budget was not enforced");
        } catch (const InputError& e) {
            const QString m = QString::fromUtf8(e.what());
            QVERIFY2(m.contains("memory budget") && m.contains("48x48x48") && m.contains("bricks"), e.what());
        }
        // Budget just enough: builds.
        SparseOptions exact;
        exact.memoryBudget = full.grid->gpuBytes();
        QCOMPARE(buildSparse(in, {48, 4}, roi, exact, method(SparseBuildOptions::Method::Tiled)).grid->storedCount(),
                 full.grid->storedCount());
        // The fixed tables alone above the budget: refused before sampling.
        SparseOptions tiny;
        tiny.memoryBudget = 16;
        QVERIFY_THROWS_EXCEPTION(InputError, buildSparse(in, {48, 4}, roi, tiny, method(SparseBuildOptions::Method::Tiled)));
    }

    void autoChoosesTilesWhenDenseIsTooLarge()
    {
        FieldInput in;
        in.source = analytic("thin-shell");
        RangeOfInterest roi;
        roi.isovalues = {0.0};
        SparseBuildOptions o; // Auto
        o.denseLimitBytes = estimateBuildBytes(glm::ivec3(64)) - 1;
        const BuiltSparse t = buildSparse(in, {64, 4}, roi, {}, o);
        QVERIFY(t.tiled);
        o.denseLimitBytes = estimateBuildBytes(glm::ivec3(64));
        QVERIFY(!buildSparse(in, {64, 4}, roi, {}, o).tiled);
    }

    void rebrickMatchesAFullBuild_data()
    {
        QTest::addColumn<int>("firstMethod"); // the previous grid: 0 dense then bricked, 1 tiled
        QTest::newRow("previous tiled") << 1;
        QTest::newRow("previous dense") << 0;
    }
    void rebrickMatchesAFullBuild()
    {
        QFETCH(int, firstMethod);
        FieldInput in;
        in.source = analytic("hydrogen");
        const BuildOptions bo{48, 4};
        RangeOfInterest first;
        first.isovalues = {0.05};
        const BuiltSparse prev = buildSparse(in, bo, first, {}, method(firstMethod ? SparseBuildOptions::Method::Tiled : SparseBuildOptions::Method::Dense));
        // Move the isovalue out of the range: some bricks are new, some kept, some dropped.
        RangeOfInterest next;
        next.isovalues = {0.02};
        next.isoRange = {0.01, 0.03};
        const BuiltSparse r = rebrickSparse(in, bo, prev, next, {}, method(SparseBuildOptions::Method::Tiled));
        const BuiltSparse full = buildSparse(in, bo, next, {}, method(SparseBuildOptions::Method::Tiled));
        QVERIFY(r.rebrick);
        QCOMPARE(r.grid->valueRange(), glm::dvec2(0.01, 0.03));
        const double scale = coeffScale(*full.grid);
        const Diff diff = compare(*r.grid, *full.grid, 1e-9 * scale);
        qInfo("rebrick: %lld of %lld tiles sampled again, stored %lld (full build %lld, before %lld), max |dc| %.3g of max|c|",
              (long long)r.tilesSampled, (long long)full.tilesSampled, (long long)r.grid->storedCount(),
              (long long)full.grid->storedCount(), (long long)prev.grid->storedCount(), diff.coeff / scale);
        QCOMPARE(diff.kindMismatches, 0);
        QVERIFY2(diff.coeff <= 1e-9 * scale, qPrintable(QString::number(diff.coeff / scale)));
        QVERIFY(r.tilesSampled > 0 && r.tilesSampled < full.tilesSampled);
        QCOMPARE(r.sampleRange, prev.sampleRange);
        QCOMPARE(r.histogram, prev.histogram);
        // The rebricked grid evaluates like the full one where both store the brick.
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(0.0, 48.0);
        for (int t = 0; t < 2000; ++t) {
            const glm::dvec3 sg(u(rng), u(rng), u(rng));
            const double a = r.grid->evalGS(sg), b = full.grid->evalGS(sg);
            QCOMPARE(std::isnan(a), std::isnan(b));
            if (!std::isnan(a))
                QVERIFY(std::abs(a - b) <= 1e-9 * scale);
        }
    }

    void narrowingRebrickSamplesNothing()
    {
        auto blocks = std::make_shared<BallBlocks>(96);
        FieldInput in;
        in.blocks = blocks;
        RangeOfInterest wide;
        wide.isoRange = {0.2, 0.8};
        const BuiltSparse prev = buildSparse(in, {}, wide, {}, method(SparseBuildOptions::Method::Auto, 16));
        const std::int64_t readBefore = blocks->read.load();
        RangeOfInterest narrow;
        narrow.isovalues = {0.5};
        const BuiltSparse r = rebrickSparse(in, {}, prev, narrow, {}, method(SparseBuildOptions::Method::Auto, 16));
        QCOMPARE(r.tilesSampled, std::int64_t(0));
        QCOMPARE(blocks->read.load(), readBefore); // nothing read again
        QVERIFY(r.grid->storedCount() < prev.grid->storedCount());
        // Exactly the bricks a full build keeps, with the previous coefficients bit for bit.
        const BuiltSparse full = buildSparse(in, {}, narrow, {}, method(SparseBuildOptions::Method::Auto, 16));
        const Diff d = compare(*r.grid, *full.grid, 0.0);
        QCOMPARE(d.kindMismatches, 0);
        QCOMPARE(d.coeff, 0.0);
        // A previous grid of another resolution: a full build instead.
        FieldInput src;
        src.source = analytic("sphere");
        RangeOfInterest iso;
        iso.isovalues = {0.36};
        const BuiltSparse other = buildSparse(src, {16, 4}, iso);
        const BuiltSparse fresh = rebrickSparse(src, {24, 4}, other, iso);
        QVERIFY(!fresh.rebrick);
        QCOMPARE(fresh.grid->dims(), glm::ivec3(24));
    }

    void badInput()
    {
        {
            // A value that overflows float is refused, as sampleSource refuses it.
            FieldInput big;
            big.source = std::make_shared<FunctionSource>(
                "overflow", [](const glm::dvec3& p) { return p.x > 0.5 ? 1e39 : p.x; }, Box3{glm::dvec3(-1.0), glm::dvec3(1.0)}, 0.0);
            RangeOfInterest r0;
            r0.isovalues = {0.0};
            try {
                buildSparse(big, {16, 4}, r0, {}, method(SparseBuildOptions::Method::Tiled));
                QFAIL("an overflowing sample was accepted");
            } catch (const InputError& e) {
                QVERIFY2(QString::fromUtf8(e.what()).contains("not finite"), e.what());
            }
            // Brick tables alone over the budget: refused before anything is allocated or sampled.
            SparseOptions tables;
            tables.memoryBudget = 1000;
            try {
                buildSparse(big, {64, 4}, r0, tables, method(SparseBuildOptions::Method::Tiled));
                QFAIL("the budget was not enforced");
            } catch (const InputError& e) {
                QVERIFY2(QString::fromUtf8(e.what()).contains("tables alone") && QString::fromUtf8(e.what()).contains("memory budget"), e.what());
            }
        }
        FieldInput in;
        in.source = analytic("sphere");
        RangeOfInterest roi;
        QVERIFY_THROWS_EXCEPTION(InputError, buildSparse(in, {0, 4}, roi)); // no resolution for a source
        SparseOptions bad;
        bad.brickCells = 0;
        QVERIFY_THROWS_EXCEPTION(InputError, buildSparse(in, {16, 4}, roi, bad));
        roi.slices = {SlicePlaneWS{glm::dvec3(0.0), 0.0}};
        QVERIFY_THROWS_EXCEPTION(InputError, buildSparse(in, {16, 4}, roi));
        QVERIFY_THROWS_EXCEPTION(InputError, buildSparse(FieldInput{}, {16, 4}, RangeOfInterest{}));
    }
};

QTEST_APPLESS_MAIN(TestSparseBuild)
#include "tst_sparsebuild.moc"
