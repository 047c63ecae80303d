// PolyIsoWidget as an application uses it: frames against the CPU reference tracer, property
// contracts, background builds (progress, cancel, stale results, failures keep the last grid),
// context recreation on reparenting, picking and offscreen rendering.
#include <polyiso/polyisowidget.h>

#include "core/analytic.h"
#include "core/build.h"
#include "core/tracer.h"

#include <QtTest>

#include <QDir>
#include <QMainWindow>
#include <QOpenGLContext>
#include <QSignalSpy>
#include <QVBoxLayout>

#include <cmath>
#include <memory>

using namespace polyiso;

namespace {

constexpr int kSize = 96;

bool waitForBuild(PolyIsoWidget& w, int timeoutMs = 120000)
{
    QElapsedTimer t;
    t.start();
    while (w.isBuilding() && t.elapsed() < timeoutMs)
        QTest::qWait(10);
    QCoreApplication::processEvents();
    return !w.isBuilding();
}

/// The core camera the widget uses for its PolyIsoCamera (independent re-statement of the
/// documented orbit convention).
Camera expectedCamera(const PolyIsoWidget& w)
{
    const PolyIsoCamera* c = w.camera();
    const Box3 box{glm::dvec3(w.domainMin().x(), w.domainMin().y(), w.domainMin().z()),
                   glm::dvec3(w.domainMax().x(), w.domainMax().y(), w.domainMax().z())};
    const double az = glm::radians(c->azimuth()), el = glm::radians(c->elevation());
    Camera cam;
    cam.target = glm::dvec3(c->target().x(), c->target().y(), c->target().z());
    cam.eye = cam.target + c->distance() * box.diagonal() * glm::dvec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    cam.fovYDeg = c->fieldOfView();
    if (c->projection() == PolyIsoCamera::Projection::Orthographic) {
        cam.projection = Camera::Projection::Orthographic;
        cam.orthoHalfHeight = c->distance() * box.diagonal() * std::tan(glm::radians(c->fieldOfView()) * 0.5);
    }
    return cam;
}

struct Diff {
    double maskMismatch = 0; ///< fraction of pixels where one image has a hit and the other not
    double meanAbs = 0;      ///< mean |difference| (0..255) over pixels where both have a hit
    int maxAbs = 0;
    double hitFraction = 0;
};

/// Compares a grabbed frame with the reference. A pixel is a hit in the frame if it differs
/// from the background colour.
Diff compare(const QImage& frameIn, const RenderImage& ref, const QColor& bg, const QString& name)
{
    const QImage frame = frameIn.convertToFormat(QImage::Format_RGBA8888);
    Diff d;
    QImage diff(ref.width, ref.height, QImage::Format_RGBA8888);
    QImage expected(ref.rgba.data(), ref.width, ref.height, ref.width * 4, QImage::Format_RGBA8888);
    std::int64_t mismatch = 0, both = 0, hits = 0;
    double sum = 0;
    for (int y = 0; y < ref.height; ++y)
        for (int x = 0; x < ref.width; ++x) {
            const QColor a = frame.pixelColor(x, y);
            const std::uint8_t* b = ref.rgba.data() + (std::size_t(y) * ref.width + x) * 4;
            const bool refHit = std::isfinite(ref.depth[std::size_t(y) * ref.width + x]);
            const bool frameHit = std::abs(a.red() - bg.red()) + std::abs(a.green() - bg.green()) + std::abs(a.blue() - bg.blue()) > 6;
            hits += refHit;
            int m = std::max({std::abs(a.red() - b[0]), std::abs(a.green() - b[1]), std::abs(a.blue() - b[2])});
            if (refHit != frameHit)
                ++mismatch;
            else if (refHit) {
                ++both;
                sum += m;
                d.maxAbs = std::max(d.maxAbs, m);
            }
            diff.setPixelColor(x, y, QColor(std::min(255, m * 4), refHit != frameHit ? 255 : 0, 0));
        }
    d.maskMismatch = double(mismatch) / double(ref.width * ref.height);
    d.meanAbs = both ? sum / double(both) : 0;
    d.hitFraction = double(hits) / double(ref.width * ref.height);
    QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT));
    frame.save(QStringLiteral(POLYISO_TEST_OUT "/widget_%1_actual.png").arg(name));
    expected.save(QStringLiteral(POLYISO_TEST_OUT "/widget_%1_expected.png").arg(name));
    diff.save(QStringLiteral(POLYISO_TEST_OUT "/widget_%1_diff.png").arg(name));
    return d;
}

RenderImage referenceFor(const PolyIsoWidget& w, const char* analytic, int n, int width, int height)
{
    FieldInput in;
    in.source = std::shared_ptr<const FieldSource>(makeAnalytic(analytic));
    const BuiltGrid b = buildGrid(in, BuildOptions{n, 4});
    Shading s;
    s.surfaceColor = glm::dvec3(w.surfaceColor().redF(), w.surfaceColor().greenF(), w.surfaceColor().blueF());
    s.backgroundColor = glm::dvec3(w.backgroundColor().redF(), w.backgroundColor().greenF(), w.backgroundColor().blueF());
    const QVector3D l = w.lightDirection();
    s.lightDirView = glm::dvec3(l.x(), l.y(), l.z());
    return renderReference(*b.grid, b.pyramid.get(), expectedCamera(w), width, height, w.isovalue(), s);
}

std::unique_ptr<PolyIsoWidget> shownWidget(const QString& source, int n)
{
    auto w = std::make_unique<PolyIsoWidget>();
    w->setGridResolution(n);
    w->setProgressive(false);
    w->resize(kSize, kSize);
    w->show();
    if (!QTest::qWaitForWindowExposed(w.get()))
        return nullptr;
    w->setSource(source);
    if (!waitForBuild(*w))
        return nullptr;
    return w;
}

} // namespace

class TestWidget : public QObject {
    Q_OBJECT
private slots:
    void initTestCase()
    {
        // The frames below are compared pixel by pixel: pin DPR 1.
        QVERIFY2(qApp->devicePixelRatio() == 1.0, "tests need a device pixel ratio of 1");
    }

    void frameMatchesReference_data()
    {
        QTest::addColumn<QString>("field");
        QTest::addColumn<int>("n");
        QTest::addColumn<double>("iso");
        QTest::addColumn<bool>("ortho");
        QTest::newRow("sphere") << "sphere" << 24 << 0.36 << false;
        QTest::newRow("torus ortho") << "torus" << 32 << 0.0625 << true;
        QTest::newRow("tangle") << "tangle" << 32 << 0.0 << false;
    }
    void frameMatchesReference()
    {
        QFETCH(QString, field);
        QFETCH(int, n);
        QFETCH(double, iso);
        QFETCH(bool, ortho);
        auto w = shownWidget("analytic:" + field, n);
        QVERIFY2(w, "widget did not show or build");
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        w->setIsovalue(iso);
        if (ortho)
            w->camera()->setProjection(PolyIsoCamera::Projection::Orthographic);
        const QImage frame = w->grabFramebuffer();
        QCOMPARE(frame.size(), QSize(kSize, kSize));
        const RenderImage ref = referenceFor(*w, field.toLatin1().constData(), n, kSize, kSize);
        const Diff d = compare(frame, ref, w->backgroundColor(), field);
        qInfo("%s: mask mismatch %.4f, colour mean %.2f max %d, hits %.3f", qPrintable(field), d.maskMismatch, d.meanAbs,
              d.maxAbs, d.hitFraction);
        QVERIFY(d.hitFraction > 0.05);
        QVERIFY2(d.maskMismatch <= 0.005, "hit masks differ beyond the silhouette band");
        QVERIFY2(d.meanAbs <= 3.0, "mean colour error too large");
    }

    void propertyContracts()
    {
        PolyIsoWidget w;
        QSignalSpy iso(&w, &PolyIsoWidget::isovalueChanged);
        w.setIsovalue(0.5);
        w.setIsovalue(0.5);
        QCOMPARE(iso.count(), 1);
        w.setIsovalue(std::nan(""));
        QCOMPARE(iso.count(), 1);
        QCOMPARE(w.isovalue(), 0.5);

        QSignalSpy op(&w, &PolyIsoWidget::surfaceOpacityChanged);
        w.setSurfaceOpacity(3.0);
        QCOMPARE(w.surfaceOpacity(), 1.0); // clamped, and 1.0 is the default: no signal
        QCOMPARE(op.count(), 0);
        w.setSurfaceOpacity(-1.0);
        QCOMPARE(w.surfaceOpacity(), 0.0);
        QCOMPARE(op.count(), 1);

        QSignalSpy steps(&w, &PolyIsoWidget::maxStepsChanged);
        w.setMaxSteps(0);
        QCOMPARE(w.maxSteps(), 1);
        w.setMaxSteps(1000000);
        QCOMPARE(w.maxSteps(), 10000);
        w.setMaxSteps(10000);
        QCOMPARE(steps.count(), 2);

        QSignalSpy pos(&w, &PolyIsoWidget::slicePositionChanged);
        w.setSlicePosition(2.0);
        QCOMPARE(w.slicePosition(), 1.0);
        w.setSlicePosition(1.0);
        QCOMPARE(pos.count(), 1);

        QSignalSpy mode(&w, &PolyIsoWidget::renderModeChanged);
        w.setRenderMode(PolyIsoWidget::RenderMode::PaperMarch);
        w.setRenderMode(PolyIsoWidget::RenderMode::PaperMarch);
        QCOMPARE(mode.count(), 1);
        QCOMPARE(mode.at(0).at(0).value<PolyIsoWidget::RenderMode>(), PolyIsoWidget::RenderMode::PaperMarch);

        QSignalSpy clip(&w, &PolyIsoWidget::clipBoxChanged);
        w.setClipMin(QVector3D(-1, 0.5, 2));
        QCOMPARE(w.clipMin(), QVector3D(0, 0.5f, 1));
        w.setClipMin(QVector3D(0, 0.5f, 1));
        QCOMPARE(clip.count(), 1);

        QSignalSpy surfaces(&w, &PolyIsoWidget::surfacesChanged);
        PolyIsoSurface s;
        s.value = 0.2;
        s.opacity = 7.0;
        w.setSurfaces({s});
        QCOMPARE(w.surfaces().at(0).opacity, 1.0);
        w.setSurfaces({w.surfaces().at(0)});
        QCOMPARE(surfaces.count(), 1);
        QList<PolyIsoSurface> many;
        for (int i = 0; i < 20; ++i) {
            s.value = i;
            many.append(s);
        }
        w.setSurfaces(many);
        QCOMPARE(w.surfaces().size(), PolyIsoWidget::maxSurfaces());

        QSignalSpy light(&w, &PolyIsoWidget::lightDirectionChanged);
        w.setLightDirection(QVector3D(0, 0, 0));
        QCOMPARE(light.count(), 0);
        w.setLightDirection(QVector3D(0, 0, 5));
        QCOMPARE(w.lightDirection(), QVector3D(0, 0, 1));
        QCOMPARE(light.count(), 1);

        QSignalSpy cam(w.camera(), &PolyIsoCamera::changed);
        w.camera()->setElevation(120.0);
        QCOMPARE(w.camera()->elevation(), 89.9);
        w.camera()->setElevation(89.9);
        QCOMPARE(cam.count(), 1);

        // Through the meta-object system, as Designer and QML would.
        QVERIFY(w.setProperty("sliceAxis", QVariant::fromValue(PolyIsoWidget::Axis::X)));
        QCOMPARE(w.sliceAxis(), PolyIsoWidget::Axis::X);
        QVERIFY(w.setProperty("interactiveScale", 0.01));
        QCOMPARE(w.interactiveScale(), 0.1);
    }

    void isovalueChangeDoesNotRebuild()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 16);
        QVERIFY(w);
        const int builds = w->buildCount();
        QSignalSpy started(w.get(), &PolyIsoWidget::buildStarted);
        const QImage a = w->grabFramebuffer();
        w->setIsovalue(0.16); // radius 0.4
        const QImage b = w->grabFramebuffer();
        QVERIFY(a != b);
        QCOMPARE(w->buildCount(), builds);
        QCOMPARE(started.count(), 0);
        QVERIFY(!w->isBuilding());
        // Painting twice gives the same image.
        QCOMPARE(w->grabFramebuffer(), b);
    }

    void progressAndCancel()
    {
        PolyIsoWidget w;
        w.setGridResolution(160);
        QSignalSpy progress(&w, &PolyIsoWidget::buildProgressChanged);
        QSignalSpy finished(&w, &PolyIsoWidget::buildFinished);
        QSignalSpy failed(&w, &PolyIsoWidget::buildFailed);
        w.setSource(QStringLiteral("analytic:marschner-lobb"));
        QVERIFY(w.isBuilding());
        QVERIFY(waitForBuild(w));
        QCOMPARE(finished.count(), 1);
        int last = -1;
        for (const auto& args : progress) {
            QVERIFY(args.at(0).toInt() >= last || args.at(0).toInt() == 0);
            last = args.at(0).toInt();
        }
        QCOMPARE(last, 100);
        QCOMPARE(w.gridDimensions(), QVector3D(160, 160, 160));

        // Cancel a large build right away: buildFailed, never buildFinished, grid unchanged.
        finished.clear();
        w.setGridResolution(400);
        w.cancelBuild();
        QVERIFY(waitForBuild(w));
        QTest::qWait(50);
        QCOMPARE(finished.count(), 0);
        QCOMPARE(failed.count(), 1);
        QCOMPARE(w.gridDimensions(), QVector3D(160, 160, 160));
    }

    void failedBuildKeepsTheLastGrid()
    {
        auto w = shownWidget(QStringLiteral("analytic:torus"), 24);
        QVERIFY(w);
        const QImage before = w->grabFramebuffer();
        QSignalSpy failed(w.get(), &PolyIsoWidget::buildFailed);
        const QString missing = QStringLiteral("/nonexistent/brain.nii.gz");
        w->setSource(missing);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(failed.count(), 1);
        QVERIFY2(failed.at(0).at(0).toString().contains(QStringLiteral("brain.nii.gz")), qPrintable(failed.at(0).at(0).toString()));
        QCOMPARE(w->errorString(), failed.at(0).at(0).toString());
        QCOMPARE(w->gridDimensions(), QVector3D(24, 24, 24));
        QCOMPARE(w->grabFramebuffer(), before);
        w->setSource(QStringLiteral("analytic:no-such-field"));
        QVERIFY(waitForBuild(*w));
        QCOMPARE(failed.count(), 2);
        QVERIFY(failed.at(1).at(0).toString().contains(QStringLiteral("no-such-field")));
    }

    void reparentRecreatesTheContext()
    {
        auto w = shownWidget(QStringLiteral("analytic:tangle"), 24);
        QVERIFY(w);
        const QImage before = w->grabFramebuffer();
        QOpenGLContext* oldCtx = w->context();
        QMainWindow window;
        QWidget* central = new QWidget;
        auto* layout = new QVBoxLayout(central);
        layout->setContentsMargins(0, 0, 0, 0);
        window.setCentralWidget(central);
        window.resize(kSize, kSize);
        PolyIsoWidget* raw = w.release();
        layout->addWidget(raw);
        raw->setFixedSize(kSize, kSize);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QTest::qWait(50);
        const QImage after = raw->grabFramebuffer();
        QVERIFY(raw->context() != nullptr);
        Q_UNUSED(oldCtx);
        QVERIFY2(raw->errorString().isEmpty(), qPrintable(raw->errorString()));
        QCOMPARE(after.size(), before.size());
        QCOMPARE(after, before);
        // And back to a top-level window of its own.
        raw->setParent(nullptr);
        raw->show();
        QVERIFY(QTest::qWaitForWindowExposed(raw));
        QCOMPARE(raw->grabFramebuffer(), before);
        delete raw;
    }

    void rapidRequestsEndInTheLastState()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 16);
        QVERIFY(w);
        for (int i = 0; i < 50; ++i)
            w->setGridResolution(20 + i);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->gridDimensions(), QVector3D(69, 69, 69));
        QVERIFY(w->errorString().isEmpty());
        // A resolution change while new data loads applies to the new data.
        w->setSource(QStringLiteral("analytic:torus"));
        w->setGridResolution(30);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->source(), QStringLiteral("analytic:torus"));
        QCOMPARE(w->gridDimensions(), QVector3D(30, 30, 30));
        // Destroyed in the middle of a build: the destructor cancels and joins.
        w->setGridResolution(300);
        QVERIFY(w->isBuilding());
        w.reset();
        QTest::qWait(20);
    }

    void pickingLandsOnTheSphere()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 16);
        QVERIFY(w);
        int hits = 0;
        for (const QPoint p : {QPoint(48, 48), QPoint(40, 52), QPoint(55, 45)}) {
            const PolyIsoPick pick = w->pickAt(p);
            QVERIFY(pick.hit);
            ++hits;
            QVERIFY(std::abs(pick.position.length() - 0.6f) < 1e-4f);
            QVERIFY((pick.normal - pick.position.normalized()).length() < 1e-4f);
            QVERIFY(std::abs(pick.value - 0.36) < 1e-6);
        }
        QVERIFY(!w->pickAt(QPoint(1, 1)).hit);
        QCOMPARE(hits, 3);
    }

    void renderToImageAtAnySize()
    {
        auto w = shownWidget(QStringLiteral("analytic:torus"), 24);
        QVERIFY(w);
        const QImage img = w->renderToImage(QSize(160, 90));
        QVERIFY2(!img.isNull(), qPrintable(w->errorString()));
        QCOMPARE(img.size(), QSize(160, 90));
        const RenderImage ref = referenceFor(*w, "torus", 24, 160, 90);
        const Diff d = compare(img, ref, w->backgroundColor(), QStringLiteral("offscreen"));
        QVERIFY(d.hitFraction > 0.05);
        QVERIFY(d.maskMismatch <= 0.005);
        QVERIFY(d.meanAbs <= 3.0);
        QVERIFY(w->renderToImage(QSize(0, 10)).isNull());
        QVERIFY(!w->errorString().isEmpty());
    }

    void progressiveRendersLowResolutionWhileInteracting()
    {
        auto w = shownWidget(QStringLiteral("analytic:tangle"), 24);
        QVERIFY(w);
        w->setProgressive(true);
        w->setInteractiveScale(0.25);
        const QImage full = w->grabFramebuffer();
        w->setInteractive(true);
        const QImage coarse = w->grabFramebuffer();
        QCOMPARE(coarse.size(), full.size());
        QVERIFY(coarse != full);
        w->setRefineDelayMs(0);
        w->setInteractive(false);
        QTest::qWait(50);
        QCOMPARE(w->grabFramebuffer(), full);
    }
};

QTEST_MAIN(TestWidget)
#include "tst_widget.moc"
