// OpenVDB level sets stay sparse end to end: a narrow-band sphere made with OpenVDB's
// own tools, opened through openInput (a BlockVolume over the tree) and built with the tiled
// buildSparse, never becomes dense memory: nothing reads the whole box, no read is larger than
// one tile window, the tiles whose window no leaf touches become constant bricks without being
// read, and the sparse grid is about 10% of the dense GPU bytes (measured 10.29%, the target is
// 10%). A small level set built both ways (tiled from the tree, and dense then bricked) keeps the
// same bricks with the same coefficients.
// OpenVDB first: Qt's foreach macro would break its headers.
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include "core/build.h"
#include "io/open.h"
#include "sparse/sparsebuild.h"
#include "sparse/sparsegrid.h"

#include <QDir>
#include <QElapsedTimer>
#include <QtTest>

#include <atomic>
#include <cmath>
#include <random>

using namespace polyiso;

namespace {

/// Forwards to a BlockVolume and counts what readBlock was asked for.
class CountingBlocks : public BlockVolume {
public:
    explicit CountingBlocks(std::shared_ptr<const BlockVolume> b) : m_b(std::move(b)) {}
    GridSpec grid() const override { return m_b->grid(); }
    void readBlock(const glm::ivec3& lo, const glm::ivec3& hi, float* out) const override
    {
        const glm::ivec3 n = hi - lo;
        const std::int64_t count = std::int64_t(n.x) * n.y * n.z;
        m_samples += count;
        ++m_reads;
        std::int64_t seen = m_largest.load();
        while (count > seen && !m_largest.compare_exchange_weak(seen, count)) {
        }
        // readAllBlocks reads whole z slabs of the box: a read spanning the whole x-y plane.
        const glm::ivec3 d = m_b->grid().dims;
        if (n.x == d.x && n.y == d.y && d.x * d.y > 1)
            ++m_wholeSlabs;
        m_b->readBlock(lo, hi, out);
    }
    std::optional<float> uniformValue(const glm::ivec3& lo, const glm::ivec3& hi) const override
    {
        ++m_uniformQueries;
        return m_b->uniformValue(lo, hi);
    }
    glm::ivec3 blockPhase() const override { return m_b->blockPhase(); }
    glm::dvec2 valueRange() const override { return m_b->valueRange(); }
    std::vector<std::int64_t> histogram(int bins) const override { return m_b->histogram(bins); }
    std::string description() const override { return m_b->description(); }

    mutable std::atomic<std::int64_t> m_samples{0}, m_reads{0}, m_largest{0}, m_wholeSlabs{0}, m_uniformQueries{0};

private:
    std::shared_ptr<const BlockVolume> m_b;
};

/// Writes a level set sphere of radius 1 with `voxelsPerRadius` voxels along the radius (half
/// band 3 voxels) and opens it through openInput. `background` gets the tree's background. If
/// `farVoxel` is set, that index voxel is made active with the outside value, which widens the
/// active box (the domain) beyond the sphere.
FieldInput openSphere(const char* name, int voxelsPerRadius, float* background = nullptr, const openvdb::Coord* farVoxel = nullptr)
{
    openvdb::initialize();
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), 1.0f / float(voxelsPerRadius), 3.0f);
    g->setName("sphere");
    if (farVoxel)
        g->tree().setValueOn(*farVoxel, g->background());
    QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT));
    const std::string path = std::string(POLYISO_TEST_OUT) + "/" + name;
    openvdb::io::File(path).write({g});
    if (background)
        *background = g->background();
    return openInput(path);
}

RangeOfInterest zeroLevel(double voxel)
{
    RangeOfInterest roi;
    roi.isovalues = {0.0};
    roi.isoRange = {-0.5 * voxel, 0.5 * voxel}; // half a voxel either side of the surface
    return roi;
}

/// Direction uniformly on the unit sphere.
glm::dvec3 randomDirection(std::mt19937& rng)
{
    std::normal_distribution<double> n;
    glm::dvec3 d(n(rng), n(rng), n(rng));
    return glm::normalize(d);
}

} // namespace

class TestSparseVdb : public QObject {
    Q_OBJECT
private slots:
    /// Radius 400 voxels: about 806^3 voxels in the box, the band a few percent of it.
    void levelSetEndToEnd()
    {
        const int R = 400;
        const double voxel = 1.0 / R;
        QElapsedTimer timer;
        timer.start();
        float background = 0; // outside +background, inside -background
        const FieldInput opened = openSphere("sparse-levelset.vdb", R, &background);
        const double openMs = double(timer.elapsed());
        QVERIFY(opened.blocks && !opened.volume);
        auto counter = std::make_shared<CountingBlocks>(opened.blocks);
        FieldInput in;
        in.blocks = counter;
        in.defaultIsovalue = opened.defaultIsovalue;
        in.description = opened.description;

        timer.restart();
        const BuiltSparse b = buildSparse(in, {}, zeroLevel(voxel));
        const double buildMs = double(timer.elapsed());
        const SparseGrid& s = *b.grid;
        const glm::ivec3 d = s.dims();
        const std::int64_t box = s.grid().cellCount();
        const double frac = double(s.gpuBytes()) / double(s.denseGpuBytes());
        const double coeffFrac = double(s.coefficientBytes() + s.brickCount() * 12) / double(s.denseCoefficientBytes());
        const double readFrac = double(counter->m_samples.load()) / double(box);
        qInfo("level set R=%d voxels: dims %dx%dx%d, bricks stored %lld / %lld (constant %lld), GPU bytes sparse %lld vs dense %lld "
              "= %.2f%%; tiles sampled %lld, uniform %lld; samples read %lld = %.1f%% of the box in %lld reads (largest %lld); "
              "open %.0f ms, build %.0f ms",
              R, d.x, d.y, d.z, (long long)s.storedCount(), (long long)s.brickCount(), (long long)s.constantCount(),
              (long long)s.gpuBytes(), (long long)s.denseGpuBytes(), 100.0 * frac, (long long)b.tilesSampled,
              (long long)b.tilesUniform, (long long)counter->m_samples.load(), 100.0 * readFrac, (long long)counter->m_reads.load(),
              (long long)counter->m_largest.load(), openMs, buildMs);

        // The bricks an isovalue-0-only range would keep (same rule: not constant, bounds reach 0).
        std::int64_t isoOnly = 0;
        const glm::ivec3 nb = s.brickDims();
        for (int z = 0; z < nb.z; ++z)
            for (int y = 0; y < nb.y; ++y)
                for (int x = 0; x < nb.x; ++x) {
                    const glm::dvec2 bb = s.brickBounds({x, y, z});
                    isoOnly += bb.x < bb.y && bb.x <= 0.0 && bb.y >= 0.0;
                }
        const std::int64_t slotBytes = std::int64_t(sizeof(float)) * s.slotEdge() * s.slotEdge() * s.slotEdge();
        const double isoOnlyFrac =
            double(s.coefficientBytes() + s.brickCount() * 12 - (s.storedCount() - isoOnly) * slotBytes) / double(s.denseCoefficientBytes());
        qInfo("GPU bytes as the Exact renderers hold them: sparse %lld vs dense %lld = %.2f%% (half atlas %.2f%%); coefficients + "
              "brick tables vs the dense coefficient texture %.2f%%, isovalue 0 alone (%lld bricks) %.2f%%",
              (long long)s.gpuBytes(), (long long)s.denseGpuBytes(), 100.0 * frac,
              100.0 * double(s.gpuBytesHalf()) / double(s.denseGpuBytes()), 100.0 * coeffFrac, (long long)isoOnly, 100.0 * isoOnlyFrac);

        QVERIFY(b.tiled);
        // The target: <= 10% of dense, GPU bytes as each renderer holds them. The
        // coefficient texture alone (with the brick tables) is at 10.29% for +-half a voxel
        // (9.55% for the isovalue alone): 8^3 bricks carry a (10/8)^3 apron; a regression limit
        // just above.
        QVERIFY2(frac <= 0.10, qPrintable(QString::number(frac)));
        QVERIFY2(coeffFrac <= 0.105, qPrintable(QString::number(coeffFrac)));
        // The background never became dense: no whole slab was read (as readAllBlocks does), no
        // read was larger than one tile window, and the tiles whose window no leaf touches were
        // not read at all.
        const std::int64_t edge = 64 + 2 + 2 * kSparseTileMargin; // default tiles of 64^3 cells
        const std::int64_t window = edge * edge * edge;
        QCOMPARE(counter->m_wholeSlabs.load(), std::int64_t(0));
        QVERIFY2(counter->m_largest.load() <= window, qPrintable(QString::number(counter->m_largest.load())));
        QVERIFY(b.tilesUniform > b.tilesSampled / 2);
        QVERIFY(counter->m_samples.load() <= b.tilesSampled * window);
        // Inside a sampled window only the 8^3 blocks that are not uniform are read: a small
        // fraction of the box (windows overlap, so band blocks are read by several tiles).
        QVERIFY2(readFrac < 0.20, qPrintable(QString::number(readFrac)));
        // The sample statistics come from the block volume, over the whole box.
        QCOMPARE(b.sampleRange, glm::dvec2(-background, background));

        // On the sphere the spline is ~0; near it, where bricks are stored, it has the signed
        // distance (to well below a voxel); far inside and outside, constant bricks hold -/+ the
        // background.
        std::mt19937 rng(3);
        double worstOn = 0, worstNear = 0;
        int nearStored = 0;
        for (int t = 0; t < 2000; ++t) {
            const glm::dvec3 dir = randomDirection(rng);
            const double on = s.evalWS(dir);
            QVERIFY2(std::isfinite(on), "a point on the surface is in an empty brick");
            worstOn = std::max(worstOn, std::fabs(on));
            // Within 1.5 voxels the samples the spline uses lie inside the band (3 voxels), where
            // the tree holds the exact distance; beyond it they are clamped to the background.
            const double dist = std::uniform_real_distribution<double>(-1.5, 1.5)(rng) * voxel;
            const double v = s.evalWS(dir * (1.0 + dist));
            if (!std::isnan(v)) {
                ++nearStored;
                worstNear = std::max(worstNear, std::fabs(v - dist));
                if (std::fabs(dist) > 0.2 * voxel)
                    QVERIFY2((v < 0) == (dist < 0), qPrintable(QString("%1 at distance %2").arg(v).arg(dist)));
            }
        }
        qInfo("on the sphere max |g| = %.3g voxels, near it max |g - d| = %.3g voxels (%d stored samples)", worstOn / voxel,
              worstNear / voxel, nearStored);
        QVERIFY2(worstOn < 0.02 * voxel, qPrintable(QString::number(worstOn / voxel)));
        QVERIFY2(worstNear < 0.05 * voxel, qPrintable(QString::number(worstNear / voxel)));
        QVERIFY(nearStored > 500);
        // (Points in tiles whose window no leaf touches: their bricks are constant by construction.)
        for (const glm::dvec3 p : {glm::dvec3(0.0), glm::dvec3(0.5, 0.0, 0.0), glm::dvec3(0.0, -0.5, 0.0)})
            QCOMPARE(s.evalWS(p), double(-background));
        const Box3 dom = s.grid().box;
        for (int c = 0; c < 8; ++c)
            QCOMPARE(s.evalWS(glm::dvec3(c & 1 ? dom.hi.x - 0.01 : dom.lo.x + 0.01, c & 2 ? dom.hi.y - 0.01 : dom.lo.y + 0.01,
                                         c & 4 ? dom.hi.z - 0.01 : dom.lo.z + 0.01)),
                     double(background));
    }

    /// A small level set (60 voxels across) built from the tree by tiles and from the dense grid
    /// keeps the same bricks with the same coefficients. One active voxel far from the sphere
    /// widens the box, so that some tile windows touch no leaf (uniform, not read).
    void tiledMatchesDense()
    {
        const int R = 30;
        const double voxel = 1.0 / R;
        const openvdb::Coord far(80, 70, 60);
        const FieldInput in = openSphere("sparse-levelset-small.vdb", R, nullptr, &far);
        QVERIFY(in.blocks);
        const RangeOfInterest roi = zeroLevel(voxel);
        SparseBuildOptions tiledOpt;
        tiledOpt.tileCells = 16; // several tiles across the box, some of them uniform
        const BuiltSparse tb = buildSparse(in, {}, roi, {}, tiledOpt);
        QVERIFY(tb.tiled && tb.tilesUniform > 0 && tb.tilesSampled > 0);
        const BuiltGrid dense = buildGrid(in, {});
        const SparseGrid ds = SparseGrid::build(*dense.grid, roi);
        const SparseGrid& ts = *tb.grid;
        QCOMPARE(ts.dims(), ds.dims());
        QCOMPARE(ts.brickDims(), ds.brickDims());
        QCOMPARE(tb.sampleRange, dense.sampleRange);
        const double tol = 1e-6 * (dense.sampleRange.y - dense.sampleRange.x);
        const int edge = ts.slotEdge();
        const std::size_t slotSize = std::size_t(edge) * edge * edge;
        int stored = 0, constant = 0, constantVsEmpty = 0;
        double worst = 0;
        const glm::ivec3 nb = ts.brickDims();
        for (int bz = 0; bz < nb.z; ++bz)
            for (int by = 0; by < nb.y; ++by)
                for (int bx = 0; bx < nb.x; ++bx) {
                    const glm::ivec3 brick(bx, by, bz);
                    const BrickKind tk = ts.kind(brick), dk = ds.kind(brick);
                    const QString where = QString("brick (%1,%2,%3)").arg(bx).arg(by).arg(bz);
                    const glm::dvec2 tbnd = ts.brickBounds(brick), dbnd = ds.brickBounds(brick);
                    if (tk == BrickKind::Constant && dk == BrickKind::Empty) {
                        // Uniform tile window in the tiled build; the dense prefilter rings by ~1e-10.
                        ++constantVsEmpty;
                        QVERIFY2(std::fabs(dbnd.x - tbnd.x) <= tol && std::fabs(dbnd.y - tbnd.x) <= tol, qPrintable(where));
                        continue;
                    }
                    QVERIFY2(tk == dk, qPrintable(where + QString(": kinds %1 vs %2").arg(int(tk)).arg(int(dk))));
                    QVERIFY2(std::fabs(tbnd.x - dbnd.x) <= tol && std::fabs(tbnd.y - dbnd.y) <= tol, qPrintable(where));
                    if (tk == BrickKind::Constant) {
                        ++constant;
                        QVERIFY2(std::fabs(ts.constantValue(brick) - ds.constantValue(brick)) <= tol, qPrintable(where));
                    }
                    if (tk != BrickKind::Stored)
                        continue;
                    ++stored;
                    const std::int64_t index = ts.brickIndex(brick);
                    const double* tc = ts.atlas().data() + std::size_t(ts.indirection()[std::size_t(index)]) * slotSize;
                    const double* dc = ds.atlas().data() + std::size_t(ds.indirection()[std::size_t(index)]) * slotSize;
                    for (std::size_t q = 0; q < slotSize; ++q)
                        worst = std::max(worst, std::fabs(tc[q] - dc[q]));
                }
        qInfo("small level set %dx%dx%d: %d bricks stored in both, %d constant in both, %d constant (tiled) vs empty (dense); "
              "max coefficient difference %.3g (%.3g of the value range)",
              ts.dims().x, ts.dims().y, ts.dims().z, stored, constant, constantVsEmpty, worst,
              worst / (dense.sampleRange.y - dense.sampleRange.x));
        QCOMPARE(std::int64_t(stored), ds.storedCount());
        QVERIFY(stored > 50);
        QVERIFY2(worst <= tol, qPrintable(QString::number(worst)));
    }
};

QTEST_APPLESS_MAIN(TestSparseVdb)
#include "tst_sparse_vdb.moc"
