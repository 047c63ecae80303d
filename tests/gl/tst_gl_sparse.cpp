// Sparse bricked grids on the GPU (issue 9): for isovalues inside the range of interest the
// sparse frame (brick atlas + slot texture, empty bricks skipped by the pyramid) equals the
// dense frame within float tolerance and matches the CPU reference; GPU bytes follow the
// kept bricks; PaperMarch refuses a sparse grid with a message; dense uploads still work after.
#include "glhelpers.h"

#include "sparse/sparsegrid.h"

#include <QTest>

#include <cmath>

using namespace polyiso;
using namespace polyiso::gl;
using namespace polyiso::test;

class TstGlSparse : public QObject {
    Q_OBJECT

private:
    OffscreenContext m_ctx;
    Renderer m_renderer;
    bool m_ok = false;

    bool render(const FrameParams& p, RenderImage& out)
    {
        if (!m_renderer.draw(p)) {
            qWarning("draw failed: %s", m_renderer.errorString().c_str());
            return false;
        }
        return m_renderer.readback(out);
    }

private slots:
    void initTestCase()
    {
        std::string why;
        if (!makeContext(m_ctx, why)) {
            if (allowNoGl())
                QSKIP(qPrintable(QStringLiteral("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1): ") + QString::fromStdString(why)));
            QFAIL(qPrintable(QStringLiteral("no GL 4.5 context: ") + QString::fromStdString(why)));
        }
        if (!m_renderer.initialize(m_ctx.resolver()))
            QFAIL(m_renderer.errorString().c_str());
        m_ok = true;
    }
    void cleanupTestCase()
    {
        if (m_ok) {
            m_ctx.makeCurrent();
            m_renderer.release();
        }
    }

    void sparseEqualsDense_data()
    {
        QTest::addColumn<QString>("field");
        QTest::addColumn<int>("cells");
        QTest::addColumn<double>("lo");
        QTest::addColumn<double>("hi");
        QTest::addColumn<double>("iso"); // drawn isovalue, inside [lo, hi]
        QTest::newRow("sphere") << "sphere" << 40 << 0.3 << 0.45 << 0.42;
        QTest::newRow("thin-shell") << "thin-shell" << 48 << 0.0 << 1e-3 << 1e-4;
        QTest::newRow("marschner-lobb") << "marschner-lobb" << 48 << 0.45 << 0.55 << 0.5;
        QTest::newRow("tangle (edge bricks)") << "tangle" << 36 << -1.0 << 1.0 << 0.0;
    }
    void sparseEqualsDense()
    {
        QFETCH(QString, field);
        QFETCH(int, cells);
        QFETCH(double, lo);
        QFETCH(double, hi);
        QFETCH(double, iso);
        const BuiltGrid g = analyticGrid(field.toStdString(), cells);
        RangeOfInterest roi;
        roi.isoRange = {lo, hi};
        const SparseGrid s = SparseGrid::build(*g.grid, roi);
        QVERIFY(s.covers(iso));
        QVERIFY2(s.storedCount() < s.brickCount(), "the case must drop bricks");

        FrameParams p;
        p.width = p.height = 96;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
        p.isovalue = iso;
        p.outputHitDepth = true;
        QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
        RenderImage dense;
        QVERIFY(render(p, dense));
        const std::int64_t denseCoeff = m_renderer.gpuMemory().coefficients + m_renderer.gpuMemory().cellBounds;

        QVERIFY2(m_renderer.setSparseGrid(s), m_renderer.errorString().c_str());
        QVERIFY(m_renderer.isSparse());
        const GpuMemory mem = m_renderer.gpuMemory();
        QCOMPARE(mem.brickSlots, s.brickCount() * 8);
        QCOMPARE(mem.cellBounds, std::int64_t(0));
        QVERIFY(mem.coefficients >= s.storedCount() * s.slotEdge() * s.slotEdge() * s.slotEdge() * 4);
        RenderImage sparse;
        QVERIFY(render(p, sparse));

        const double diag = g.grid->grid().box.diagonal();
        const FrameDiff dd = compareFrames(sparse, dense);
        qInfo("%s: sparse vs dense %s; bricks %lld/%lld, coefficient bytes sparse %lld dense %lld", QTest::currentDataTag(),
              qPrintable(describe(dd)), (long long)s.storedCount(), (long long)s.brickCount(),
              (long long)(mem.coefficients + mem.brickSlots), (long long)denseCoeff);
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, p.width, p.height, iso, p.shading);
        const FrameDiff dr = compareFrames(sparse, ref);
        const bool pass = dd.refHits > dd.pixels / 20 && dd.missed + dd.extra <= 2 && dd.depthMax <= 1e-4 * diag && dd.depthMean <= 5e-6 * diag
            && dd.colorMax <= 2.0 / 255 + 1e-12 && dr.outsideBand == 0 && double(dr.missed + dr.extra) <= 0.003 * dr.pixels
            && dr.depthMax <= 1e-4 * diag && dr.depthMean <= 5e-6 * diag;
        if (!pass) {
            writeFailureImages(QStringLiteral("gl-sparse-dense-") + QString::fromLatin1(QTest::currentDataTag()), sparse, dense);
            writeFailureImages(QStringLiteral("gl-sparse-ref-") + QString::fromLatin1(QTest::currentDataTag()), sparse, ref);
        }
        // Same float coefficients, same traversal and root search; the pyramid's base brick is 8
        // cells instead of 4, so skipped runs end at other t and the root is polished on other
        // segments: hit distances agree to the polish tolerance. Measured on llvmpipe: max
        // 6e-5 diag (thin shell), mean <= 2e-6 diag; the limits are tst_gl_frames' float
        // tolerances against the reference (the dense path is no closer to the truth).
        QVERIFY2(dd.refHits > dd.pixels / 20, "the view must show the surface");
        QVERIFY2(dd.missed + dd.extra <= 2, qPrintable(describe(dd)));
        QVERIFY2(dd.depthMax <= 1e-4 * diag, qPrintable(describe(dd)));
        QVERIFY2(dd.depthMean <= 5e-6 * diag, qPrintable(describe(dd)));
        QVERIFY2(dd.colorMax <= 2.0 / 255 + 1e-12, qPrintable(describe(dd)));
        // And against the double-precision reference, with tst_gl_frames' tolerances.
        QVERIFY2(dr.outsideBand == 0, qPrintable(describe(dr)));
        QVERIFY2(double(dr.missed + dr.extra) <= 0.003 * dr.pixels, qPrintable(describe(dr)));
        QVERIFY2(dr.depthMax <= 1e-4 * diag, qPrintable(describe(dr)));
        QVERIFY2(dr.depthMean <= 5e-6 * diag, qPrintable(describe(dr)));
    }

    void sliceThroughKeptBricks()
    {
        const BuiltGrid g = analyticGrid("sphere", 32);
        RangeOfInterest roi;
        roi.isovalues = {0.36};
        roi.slices.push_back(SlicePlaneWS{{0.0, 0.0, 1.0}, 0.1});
        const SparseGrid s = SparseGrid::build(*g.grid, roi);
        FrameParams p;
        p.width = p.height = 64;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
        p.opaqueEnabled = false;
        p.slices.push_back(Slice::axisAligned(2, 0.1));
        p.slices.back().window = {0.0, 3.0};
        p.outputHitDepth = true;
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        RenderImage dense, sparse;
        QVERIFY(render(p, dense));
        QVERIFY(m_renderer.setSparseGrid(s));
        QVERIFY(render(p, sparse));
        int differ = 0, coloured = 0;
        for (std::size_t i = 0; i < dense.rgba.size(); i += 4) {
            int dmax = 0;
            for (int c = 0; c < 3; ++c)
                dmax = std::max(dmax, std::abs(int(dense.rgba[i + std::size_t(c)]) - int(sparse.rgba[i + std::size_t(c)])));
            differ += dmax > 1;
            coloured += dense.rgba[i] != dense.rgba[0] || dense.rgba[i + 1] != dense.rgba[1] || dense.rgba[i + 2] != dense.rgba[2];
        }
        QVERIFY2(coloured > 64 * 64 / 10, "the slice must cover the view");
        QCOMPARE(differ, 0);
    }

    void paperMarchRefusesSparse()
    {
        const BuiltGrid g = analyticGrid("sphere", 24);
        RangeOfInterest roi;
        roi.isoRange = {0.3, 0.4};
        QVERIFY(m_renderer.setSparseGrid(SparseGrid::build(*g.grid, roi)));
        FrameParams p;
        p.width = p.height = 16;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
        p.mode = RenderMode::PaperMarch;
        p.isovalue = 0.36;
        QVERIFY(!m_renderer.draw(p));
        QVERIFY2(QString::fromStdString(m_renderer.errorString()).contains("sparse"), m_renderer.errorString().c_str());
        // A dense grid afterwards is dense again (PaperMarch works, no slot texture counted).
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        QVERIFY(!m_renderer.isSparse());
        QCOMPARE(m_renderer.gpuMemory().brickSlots, std::int64_t(0));
        QVERIFY2(m_renderer.draw(p), m_renderer.errorString().c_str());
    }

    void budgetRefusesSparseWithTheNumbers()
    {
        const BuiltGrid g = analyticGrid("thin-shell", 32);
        RangeOfInterest roi;
        roi.isoRange = {0.0, 1e-3};
        const SparseGrid s = SparseGrid::build(*g.grid, roi);
        m_renderer.setMemoryBudget(1024);
        const bool ok = m_renderer.setSparseGrid(s);
        m_renderer.setMemoryBudget(std::int64_t(4) << 30);
        QVERIFY(!ok);
        const QString e = QString::fromStdString(m_renderer.errorString());
        QVERIFY2(e.contains("budget") && e.contains(QString::number(s.storedCount()) + " of " + QString::number(s.brickCount())),
                 qPrintable(e));
    }
};

QTEST_APPLESS_MAIN(TstGlSparse)
#include "tst_gl_sparse.moc"
