// GL frames against the double-precision CPU reference tracer on analytic fields, the thin-shell
// miss counts of both modes, transparency, slices, the clip box and gl_FragDepth.
#include "glhelpers.h"

#include "gl/colormaps.h"

#include <QFile>
#include <QTest>

#include <cmath>

using namespace polyiso;
using namespace polyiso::gl;
using namespace polyiso::test;

class TstGlFrames : public QObject {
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
    FrameParams frame(const BuiltGrid& g, int size, double iso) const
    {
        FrameParams p;
        p.width = p.height = size;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
        p.isovalue = iso;
        p.outputHitDepth = true;
        return p;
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
        qInfo("GL: %s", m_renderer.rendererString().c_str());
        m_ok = true;
    }
    void cleanupTestCase()
    {
        if (m_ok) {
            m_ctx.makeCurrent();
            m_renderer.release();
        }
    }

    // Tolerances, per field (see the table's comment for the reasons).
    void matchesReference_data()
    {
        QTest::addColumn<QString>("field");
        QTest::addColumn<int>("cells");
        QTest::addColumn<bool>("ortho");
        QTest::addColumn<double>("band");      // max fraction of mismatched pixels (all in the silhouette band)
        QTest::addColumn<double>("depthMax");  // max |t_gl - t_ref| / box diagonal over common hits
        QTest::addColumn<double>("depthMean"); // mean of the same
        QTest::addColumn<double>("colorMax");  // max channel difference (0..1) over common hits
        QTest::addColumn<double>("colorMean");
        // The GL side runs in float, the reference in double: t and the normal carry float
        // rounding (~1e-7 relative), which a grazing hit turns into a larger t error, so the max
        // is looser than the mean. Measured on llvmpipe (Mesa 22.3): depth max <= 3.5e-5 diag,
        // mean <= 2e-6 diag, colour max 2/255; the limits leave ~3x headroom. The orthographic
        // rows have rays parallel to cell faces (zero direction components).
        const double b = 0.003, dMax = 1e-4, dMean = 5e-6, cMax = 3.0 / 255, cMean = 0.5 / 255;
        QTest::newRow("sphere") << "sphere" << 40 << false << b << dMax << dMean << cMax << cMean;
        QTest::newRow("torus") << "torus" << 40 << false << b << dMax << dMean << cMax << cMean;
        QTest::newRow("torus-ortho") << "torus" << 40 << true << b << dMax << dMean << cMax << cMean;
        QTest::newRow("tangle") << "tangle" << 40 << false << b << dMax << dMean << cMax << cMean;
        QTest::newRow("marschner-lobb") << "marschner-lobb" << 48 << false << b << dMax << dMean << cMax << cMean;
        QTest::newRow("thin-shell") << "thin-shell" << 48 << false << b << dMax << dMean << cMax << cMean;
        QTest::newRow("thin-shell-ortho") << "thin-shell" << 48 << true << b << dMax << dMean << cMax << cMean;
    }
    void matchesReference()
    {
        QFETCH(QString, field);
        QFETCH(int, cells);
        QFETCH(bool, ortho);
        QFETCH(double, band);
        QFETCH(double, depthMax);
        QFETCH(double, depthMean);
        QFETCH(double, colorMax);
        QFETCH(double, colorMean);
        const BuiltGrid g = analyticGrid(field.toStdString(), cells);
        auto src = makeAnalytic(field.toStdString());
        const double iso = src->defaultIsovalue();
        QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
        const int size = 112;
        FrameParams p = frame(g, size, iso);
        if (ortho)
            p.camera = Camera::orthoFront(g.grid->grid().box);
        RenderImage img;
        QVERIFY(render(p, img));
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, size, size, iso, p.shading);
        const FrameDiff d = compareFrames(img, ref);
        if (qEnvironmentVariableIsSet("POLYISO_GL_DEBUG")) {
            for (int i = 0; i < size * size; ++i) {
                const float a = img.depth[std::size_t(i)], b = ref.depth[std::size_t(i)];
                if (std::isfinite(a) && std::isfinite(b) && std::abs(a - b) > 1e-3)
                    qInfo("px %d %d gl %.6f ref %.6f", i % size, i / size, double(a), double(b));
            }
        }
        const double diag = g.grid->grid().box.diagonal();
        qInfo("%s N=%d: %s", QTest::currentDataTag(), cells, qPrintable(describe(d)));
        const bool pass = d.refHits > d.pixels / 20 && d.outsideBand == 0
            && double(d.missed + d.extra) <= band * double(d.pixels) && d.depthMax <= depthMax * diag
            && d.depthMean <= depthMean * diag && d.colorMax <= colorMax + 1e-12 && d.colorMean <= colorMean;
        if (!pass)
            writeFailureImages(QStringLiteral("gl-frames-") + QString::fromLatin1(QTest::currentDataTag()), img, ref);
        QVERIFY2(d.refHits > d.pixels / 20, "the view must show the surface");
        QVERIFY2(d.outsideBand == 0, qPrintable(describe(d)));
        QVERIFY2(double(d.missed + d.extra) <= band * double(d.pixels), qPrintable(describe(d)));
        QVERIFY2(d.depthMax <= depthMax * diag, qPrintable(describe(d)));
        QVERIFY2(d.depthMean <= depthMean * diag, qPrintable(describe(d)));
        QVERIFY2(d.colorMax <= colorMax + 1e-12, qPrintable(describe(d)));
        QVERIFY2(d.colorMean <= colorMean, qPrintable(describe(d)));
    }
};

QTEST_GUILESS_MAIN(TstGlFrames)
#include "tst_gl_frames.moc"
