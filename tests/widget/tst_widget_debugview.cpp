// PolyIsoWidget's debug view: the heat map of a per-pixel work counter of the Exact ray caster.
// Checked against a Renderer of the test's own in the widget's context (same grid, camera and
// size: the same counters, so the same heat map and summary), against the analytic sphere (rays
// that miss the domain box count nothing, rays through the sphere count), in PaperMarch (no
// counters: the usual frame and a note) and on the way back (the shaded frame, pixel for pixel).
// The GL layer's headers come before Qt's OpenGL headers (see polyisowidget_p.h).
#include "gl/heatmap.h"
#include "gl/renderer.h"

#include <polyiso/polyisowidget.h>

#include "core/analytic.h"
#include "core/build.h"
#include "core/ray.h"
#include "expectedcamera.h"
#include "../common/datatable.h"
#include "waitforbuild.h"

#include <QtTest>

#include <QOpenGLContext>
#include <QRegularExpression>
#include <QSignalSpy>

#include <cstring>
#include <memory>

using namespace polyiso;
using polyiso::test::addColumns;

namespace {

constexpr int kSize = 96;
constexpr int kCells = 24;
constexpr double kIso = 0.36; // analytic:sphere is |x|^2 over [-1,1]^3: the sphere of radius 0.6

std::unique_ptr<PolyIsoWidget> shownSphere()
{
    auto w = std::make_unique<PolyIsoWidget>();
    w->setGridResolution(kCells);
    w->setProgressive(false);
    w->resize(kSize, kSize);
    w->show();
    if (!QTest::qWaitForWindowExposed(w.get()))
        return nullptr;
    w->setSource(QStringLiteral("analytic:sphere"));
    if (!waitForBuild(*w))
        return nullptr;
    w->setIsovalue(kIso);
    return w;
}

/// Counters of the widget's scene from a Renderer of the test's own, in the widget's context:
/// the same grid (built here), camera, isovalue and frame size.
bool countersOf(PolyIsoWidget& w, gl::WorkCounters& out, QString& error)
{
    FieldInput in;
    in.source = std::shared_ptr<const FieldSource>(makeAnalytic("sphere"));
    const BuiltGrid b = buildGrid(in, BuildOptions{kCells});
    w.makeCurrent();
    QOpenGLContext* ctx = QOpenGLContext::currentContext();
    gl::Renderer r;
    gl::FrameParams p;
    p.width = kSize;
    p.height = kSize;
    p.camera = expectedCamera(w);
    p.isovalue = w.isovalue();
    p.debugCounters = true;
    const Box3 box{glm::dvec3(-1.0), glm::dvec3(1.0)};
    p.nearPlane = 1e-3 * box.diagonal();
    p.farPlane = (w.camera()->distance() + 2.0) * box.diagonal();
    const bool ok = r.initialize([ctx](const char* name) { return reinterpret_cast<void*>(ctx->getProcAddress(name)); })
        && r.setGrid(*b.grid, *b.pyramid) && r.draw(p) && r.readbackCounters(out);
    error = QString::fromStdString(r.errorString());
    r.release();
    w.doneCurrent();
    return ok;
}

QImage toImage(const std::vector<std::uint8_t>& rgba, int width, int height)
{
    QImage img(width, height, QImage::Format_RGBA8888);
    for (int y = 0; y < height; ++y)
        std::memcpy(img.scanLine(y), rgba.data() + std::size_t(y) * std::size_t(width) * 4, std::size_t(width) * 4);
    return img;
}

int differingPixels(const QImage& a, const QImage& b)
{
    const QImage x = a.convertToFormat(QImage::Format_RGBA8888), y = b.convertToFormat(QImage::Format_RGBA8888);
    int n = 0;
    for (int j = 0; j < x.height(); ++j)
        for (int i = 0; i < x.width(); ++i)
            n += x.pixel(i, j) != y.pixel(i, j);
    return n;
}

} // namespace

class TestWidgetDebugView : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QVERIFY2(qApp->devicePixelRatio() == 1.0, "tests need a device pixel ratio of 1"); }

    void heatMapOfTheCounter_data()
    {
        addColumns<PolyIsoWidget::DebugView, int, QString>("view", "channel", "name");
        QTest::newRow("cells") << PolyIsoWidget::DebugView::CellsVisited << int(gl::WorkCounter::CellsVisited) << "cells visited";
        QTest::newRow("polys") << PolyIsoWidget::DebugView::PolynomialsBuilt << int(gl::WorkCounter::PolynomialsBuilt)
                               << "polynomials built";
        QTest::newRow("roots") << PolyIsoWidget::DebugView::RootIterations << int(gl::WorkCounter::RootIterations)
                               << "root iterations";
        QTest::newRow("pyramid") << PolyIsoWidget::DebugView::PyramidTests << int(gl::WorkCounter::PyramidTests)
                                 << "pyramid tests";
    }
    void heatMapOfTheCounter()
    {
        QFETCH(PolyIsoWidget::DebugView, view);
        QFETCH(int, channel);
        QFETCH(QString, name);
        auto w = shownSphere();
        QVERIFY2(w, "widget did not show or build");
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        const QImage shaded = w->grabFramebuffer();
        QCOMPARE(w->debugView(), PolyIsoWidget::DebugView::None);
        QVERIFY(w->debugSummary().isEmpty());

        QSignalSpy viewSpy(w.get(), &PolyIsoWidget::debugViewChanged);
        QSignalSpy summarySpy(w.get(), &PolyIsoWidget::debugSummaryChanged);
        w->setDebugView(view);
        w->setDebugView(view);
        QCOMPARE(viewSpy.count(), 1);
        const QImage heat = w->grabFramebuffer();
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QCOMPARE(heat.size(), QSize(kSize, kSize));
        QVERIFY(heat != shaded);
        QCOMPARE(summarySpy.count(), 1);

        // The same counters from a Renderer of the test's own: the same heat map and numbers.
        gl::WorkCounters wc;
        QString error;
        QVERIFY2(countersOf(*w, wc, error), qPrintable(error));
        const auto which = gl::WorkCounter(channel);
        const QImage expected = toImage(gl::counterHeatmap(wc, which), wc.width, wc.height);
        const int differ = differingPixels(heat, expected);
        if (differ > 0) {
            heat.save(QStringLiteral("debugview_%1-actual.png").arg(QTest::currentDataTag()));
            expected.save(QStringLiteral("debugview_%1-expected.png").arg(QTest::currentDataTag()));
        }
        QCOMPARE(differ, 0);
        const gl::WorkSummary s = gl::summarizeCounters(wc);
        const auto k = std::size_t(channel);
        QVERIFY(s.max[k] > 0);
        const QRegularExpressionMatch m = QRegularExpression(QStringLiteral("^(.*): mean ([0-9.]+), max ([0-9]+) per pixel$"))
                                              .match(w->debugSummary());
        QVERIFY2(m.hasMatch(), qPrintable(w->debugSummary()));
        QCOMPARE(m.captured(1), name);
        QVERIFY2(std::abs(m.captured(2).toDouble() - s.sum[k] / double(s.pixels)) <= 0.05, qPrintable(w->debugSummary()));
        QCOMPARE(m.captured(3).toDouble(), s.max[k]);

        // renderToImage gives the same heat map.
        const QImage offscreen = w->renderToImage(QSize(kSize, kSize));
        QVERIFY2(!offscreen.isNull(), qPrintable(w->errorString()));
        QCOMPARE(differingPixels(offscreen, expected), 0);

        // Back to None: the shaded frame as before, pixel for pixel, and no summary.
        w->setDebugView(PolyIsoWidget::DebugView::None);
        QCOMPARE(viewSpy.count(), 2);
        QVERIFY(w->debugSummary().isEmpty());
        QCOMPARE(summarySpy.count(), 2);
        QCOMPARE(differingPixels(w->grabFramebuffer(), shaded), 0);
    }

    void cellsAgainstTheAnalyticSphere()
    {
        auto w = shownSphere();
        QVERIFY2(w, "widget did not show or build");
        w->setDebugView(PolyIsoWidget::DebugView::CellsVisited);
        const QImage heat = w->grabFramebuffer().convertToFormat(QImage::Format_RGBA8888);
        if (qEnvironmentVariableIsSet("POLYISO_DEBUGVIEW_PNG"))
            heat.scaled(4 * kSize, 4 * kSize).save(qEnvironmentVariable("POLYISO_DEBUGVIEW_PNG"));
        const Camera cam = expectedCamera(*w);
        const Box3 grown{glm::dvec3(-1.1), glm::dvec3(1.1)}; // one pixel footprint and more of margin
        int outside = 0, inside = 0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const Ray ray = cam.rayForPixel(x, y, kSize, kSize);
                const QColor c = heat.pixelColor(x, y);
                const bool black = c.red() == 0 && c.green() == 0 && c.blue() == 0;
                double t0 = 0.0, t1 = 0.0;
                if (!intersectBox(ray, grown, 0.0, 1e30, t0, t1)) {
                    ++outside;
                    QVERIFY2(black, qPrintable(QStringLiteral("pixel (%1, %2) misses the domain but counts work").arg(x).arg(y)));
                }
                // Distance of the sphere's centre from the ray: well inside the radius 0.6.
                const glm::dvec3 dir = glm::normalize(ray.dir);
                const glm::dvec3 toCentre = -ray.origin;
                if (glm::length(toCentre - glm::dot(toCentre, dir) * dir) < 0.5) {
                    ++inside;
                    QVERIFY2(!black, qPrintable(QStringLiteral("pixel (%1, %2) crosses the sphere but counts nothing").arg(x).arg(y)));
                }
            }
        QVERIFY2(outside > kSize && inside > kSize, "the view must show both the sphere and the background");
    }

    void paperMarchHasNoCounters()
    {
        auto w = shownSphere();
        QVERIFY2(w, "widget did not show or build");
        w->setRenderMode(PolyIsoWidget::RenderMode::PaperMarch);
        const QImage paper = w->grabFramebuffer();
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        w->setDebugView(PolyIsoWidget::DebugView::RootIterations);
        const QImage debug = w->grabFramebuffer();
        QVERIFY2(w->debugSummary().contains(QLatin1String("no counters in paper march mode")), qPrintable(w->debugSummary()));
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QCOMPARE(differingPixels(debug, paper), 0); // the usual frame, not a black one
        // Exact again: the heat map and its numbers.
        w->setRenderMode(PolyIsoWidget::RenderMode::Exact);
        const QImage heat = w->grabFramebuffer();
        QVERIFY2(w->debugSummary().startsWith(QLatin1String("root iterations: mean")), qPrintable(w->debugSummary()));
        QVERIFY(differingPixels(heat, paper) > kSize);
    }
};

QTEST_MAIN(TestWidgetDebugView)
#include "tst_widget_debugview.moc"
