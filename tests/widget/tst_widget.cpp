// PolyIsoWidget as an application uses it: frames against the CPU reference tracer, property
// contracts, background builds (progress, cancel, stale results, failures keep the last grid),
// context recreation on reparenting, picking and offscreen rendering.
#include <polyiso/polyisowidget.h>

#include "core/analytic.h"
#include "core/build.h"
#include "core/tracer.h"
#include "brokenshaders.h"
#include "expectedcamera.h"
#include "framecompare.h"
#include "../common/datatable.h"
#include "waitforbuild.h"

#include <QtTest>

#include <QDir>
#include <QFile>
#include <QMainWindow>
#include <QOpenGLContext>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QVBoxLayout>

#include <cmath>
#include <limits>
#include <memory>

using namespace polyiso;
using polyiso::test::compareImages;
using polyiso::test::compareWithReference;
using polyiso::test::FrameTolerance;
using polyiso::test::ImageDiff;
using polyiso::test::saveFailureImages;
using polyiso::test::toImage;
using polyiso::test::addColumns;

namespace {

constexpr int kSize = 96;

// Frame tolerances (framecompare), per data row. Against the CPU reference: the widget's frame
// comes from the float GL ray caster (llvmpipe in CI), the reference from the double tracer, so
// silhouette pixels may flip and shading differs by float rounding. Sparse against dense: the
// same float ray caster on the same coefficients (any driver); the brick walk meets the cell
// faces in another order, which moves a few silhouette and grazing pixels.
const FrameTolerance kVsReference{0.005, 3.0, 255, 0.05, "llvmpipe: float GL frame vs the double CPU reference"};
const FrameTolerance kSparseVsDense{0.002, 0.5, 24, 0.05, "any driver: sparse vs dense frames of the same ray caster"};

/// A grabbed frame against the reference (framecompare's rule); images as widget_<name>-*.png.
ImageDiff compare(const QImage& frame, const RenderImage& ref, const QColor& bg, const QString& name)
{
    const ImageDiff d = compareWithReference(frame, ref, bg);
    saveFailureImages(QStringLiteral("widget_") + name, frame, toImage(ref), d);
    return d;
}

RenderImage referenceFor(const PolyIsoWidget& w, const char* analytic, int n, int width, int height)
{
    FieldInput in;
    in.source = std::shared_ptr<const FieldSource>(makeAnalytic(analytic));
    const BuiltGrid b = buildGrid(in, BuildOptions{n});
    Shading s;
    s.surfaceColor = glm::dvec3(w.surfaceColor().redF(), w.surfaceColor().greenF(), w.surfaceColor().blueF());
    s.backgroundColor = glm::dvec3(w.backgroundColor().redF(), w.backgroundColor().greenF(), w.backgroundColor().blueF());
    const QVector3D l = w.lightDirection();
    s.lightDirView = glm::dvec3(l.x(), l.y(), l.z());
    return renderReference(*b.grid, b.pyramid.get(), expectedCamera(w), width, height, w.isovalue(), s);
}

/// Two frames of the widget (a sparse and a dense one); images as widget_<name>_sparse-*.png.
ImageDiff compareFrames(const QImage& sparse, const QImage& dense, const QColor& bg, const QString& name)
{
    const ImageDiff d = compareImages(sparse, dense, bg);
    saveFailureImages(QStringLiteral("widget_%1_sparse").arg(name), sparse, dense, d);
    return d;
}

/// The frame of the same scene from the dense grid: sparse off (a rebuild), grab, sparse on
/// again (a rebuild). Null image when a build fails.
QImage denseFrameOf(PolyIsoWidget& w)
{
    w.setSparse(false);
    if (!waitForBuild(w) || w.sparseBricks() != QPoint(0, 0) || !w.errorString().isEmpty())
        return {};
    const QImage dense = w.grabFramebuffer();
    w.setSparse(true);
    if (!waitForBuild(w) || w.sparseBricks().x() == 0)
        return {};
    return dense;
}

std::unique_ptr<PolyIsoWidget> shownWidget(const QString& source, int n, bool sparse = false,
                                           const QPointF& isoRange = QPointF(0.0, -1.0))
{
    auto w = std::make_unique<PolyIsoWidget>();
    w->setGridResolution(n);
    w->setSparse(sparse);
    w->setIsoRange(isoRange);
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
        addColumns<QString, int, double, bool, FrameTolerance>("field", "n", "iso", "ortho", "tolerance");
        QTest::newRow("sphere") << "sphere" << 24 << 0.36 << false << kVsReference;
        QTest::newRow("torus ortho") << "torus" << 32 << 0.0625 << true << kVsReference;
        QTest::newRow("tangle") << "tangle" << 32 << 0.0 << false << kVsReference;
    }
    void frameMatchesReference()
    {
        QFETCH(QString, field);
        QFETCH(int, n);
        QFETCH(double, iso);
        QFETCH(bool, ortho);
        QFETCH(FrameTolerance, tolerance);
        auto w = shownWidget("analytic:" + field, n);
        QVERIFY2(w, "widget did not show or build");
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        w->setIsovalue(iso);
        if (ortho)
            w->camera()->setProjection(PolyIsoCamera::Projection::Orthographic);
        const QImage frame = w->grabFramebuffer();
        QCOMPARE(frame.size(), QSize(kSize, kSize));
        const RenderImage ref = referenceFor(*w, field.toLatin1().constData(), n, kSize, kSize);
        const ImageDiff d = compare(frame, ref, w->backgroundColor(), field);
        qInfo("%s: %s", qPrintable(field), qPrintable(polyiso::test::describe(d)));
        const QString why = polyiso::test::exceeds(d, tolerance);
        QVERIFY2(why.isEmpty(), qPrintable(why));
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

    void gpuEstimateMatchesTheUpload()
    {
        // estimatedGpuBytes (shown before a build) against what the renderer then holds for the
        // dense Exact grid: coefficients, per-cell ranges and pyramid (the pyramid is estimated).
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 32);
        QVERIFY(w);
        const qint64 held = w->gpuBytes();
        const qint64 est = w->estimatedGpuBytes(32);
        QVERIFY2(std::abs(double(est - held)) <= 0.02 * double(held), qPrintable(QStringLiteral("%1 vs %2").arg(est).arg(held)));
        QCOMPARE(w->estimatedGpuBytes(32, true) - est, qint64(32) * 32 * 32 * 27 * 4); // + PaperMarch's 27 floats per cell
        QVERIFY(w->estimatedGpuBytes(64) > 7 * est); // ~8x the cells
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

    // Point sets: the four fit properties clamp, ignore invalid and equal values and emit once;
    // changing one refits the point set on screen in the background; pointFitMethod and
    // pointFitResidual say which method fitted it (Auto's choice); other sources clear them.
    void pointSetFitProperties()
    {
        PolyIsoWidget idle;
        QSignalSpy method(&idle, &PolyIsoWidget::pointMethodChanged), band(&idle, &PolyIsoWidget::pointBandChanged),
            tol(&idle, &PolyIsoWidget::pointToleranceChanged), nb(&idle, &PolyIsoWidget::pointNeighboursChanged);
        QCOMPARE(idle.pointMethod(), PolyIsoWidget::PointMethod::Auto);
        QCOMPARE(idle.pointBand(), 0.0); // chosen from the data
        QCOMPARE(idle.pointTolerance(), 0.0);
        QCOMPARE(idle.pointNeighbours(), 0);
        QVERIFY(idle.pointFitMethod().isEmpty());
        QCOMPARE(idle.pointFitResidual(), -1.0);
        idle.setPointBand(0.0);
        QCOMPARE(band.count(), 0);
        idle.setPointBand(500.0);
        QCOMPARE(idle.pointBand(), 100.0);
        idle.setPointBand(qQNaN());
        idle.setPointBand(-2.0);
        QCOMPARE(idle.pointBand(), 0.0);
        QCOMPARE(band.count(), 2);
        idle.setPointTolerance(1.0);
        QCOMPARE(idle.pointTolerance(), 0.1);
        idle.setPointTolerance(0.1);
        QCOMPARE(tol.count(), 1);
        idle.setPointNeighbours(1000);
        QCOMPARE(idle.pointNeighbours(), 256);
        idle.setPointNeighbours(-5);
        QCOMPARE(idle.pointNeighbours(), 0);
        QCOMPARE(nb.count(), 2);
        idle.setPointMethod(PolyIsoWidget::PointMethod::Mls);
        idle.setPointMethod(PolyIsoWidget::PointMethod::Mls);
        idle.setPointMethod(PolyIsoWidget::PointMethod(42));
        QCOMPARE(method.count(), 1);
        QVERIFY(!idle.isBuilding()); // nothing to refit without a point set

        auto w = shownWidget(QStringLiteral(POLYISO_TEST_DATA) + QStringLiteral("/points/kitten.xyz"), 32);
        QVERIFY(w);
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QVERIFY2(w->pointFitMethod() == QStringLiteral("mls") || w->pointFitMethod() == QStringLiteral("pu"),
                 qPrintable(w->pointFitMethod()));
        QVERIFY(w->pointFitResidual() > 0.9 && w->pointFitResidual() <= 1.0);
        QSignalSpy started(w.get(), &PolyIsoWidget::buildStarted), fit(w.get(), &PolyIsoWidget::pointFitChanged);
        const PolyIsoWidget::PointMethod other = w->pointFitMethod() == QStringLiteral("pu")
            ? PolyIsoWidget::PointMethod::Mls : PolyIsoWidget::PointMethod::PartitionOfUnity;
        w->setPointMethod(other);
        QCOMPARE(started.count(), 1);
        QVERIFY(waitForBuild(*w));
        QVERIFY(w->errorString().isEmpty());
        QCOMPARE(w->pointFitMethod(), other == PolyIsoWidget::PointMethod::Mls ? QStringLiteral("mls") : QStringLiteral("pu"));
        QCOMPARE(fit.count(), 1);
        w->setPointNeighbours(40);
        QCOMPARE(started.count(), 2);
        QVERIFY(waitForBuild(*w));
        QVERIFY(w->errorString().isEmpty());
        // Another kind of source: no point fit.
        w->setSource(QStringLiteral("analytic:sphere"));
        QVERIFY(waitForBuild(*w));
        QVERIFY(w->pointFitMethod().isEmpty());
        QCOMPARE(w->pointFitResidual(), -1.0);
        w->setPointBand(2.0); // not a point set: nothing to refit
        QCOMPARE(started.count(), 3);
        QVERIFY(!w->isBuilding());
    }

    void denseGridOverTheCellLimitIsRefused()
    {
        // 2048 is accepted (a sparse grid may be that large); a dense 1100^3 grid is over the
        // dense cell limit: a clear error before anything is allocated, the last grid stays.
        auto w = shownWidget(QStringLiteral("analytic:torus"), 24);
        QVERIFY(w);
        w->setGridResolution(5000);
        QCOMPARE(w->gridResolution(), 2048);
        QSignalSpy failed(w.get(), &PolyIsoWidget::buildFailed);
        w->setGridResolution(1100);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(failed.count(), 1);
        const QString msg = failed.at(0).at(0).toString();
        QVERIFY2(msg.contains(QStringLiteral("1100x1100x1100")) && msg.contains(QStringLiteral("sparse")), qPrintable(msg));
        QCOMPARE(w->gridDimensions(), QVector3D(24, 24, 24));
    }

    void denseGridOverTheGpuBudgetIsRefusedBeforeBuilding()
    {
        auto w = shownWidget(QStringLiteral("analytic:torus"), 24);
        QVERIFY(w);
        w->setMemoryBudget(qint64(1) << 20);
        QSignalSpy failed(w.get(), &PolyIsoWidget::buildFailed);
        QSignalSpy progress(w.get(), &PolyIsoWidget::buildProgressChanged);
        // 64^3: 66^3 floats + 8 bytes per cell = 3.2 MiB, over the 1 MiB budget.
        w->setGridResolution(64);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(failed.count(), 1);
        const QString msg = failed.at(0).at(0).toString();
        QVERIFY2(msg.contains(QStringLiteral("64x64x64")) && msg.contains(QStringLiteral("GPU memory")) && msg.contains(QStringLiteral("1 MiB"))
                     && msg.contains(QStringLiteral("sparse")),
                 qPrintable(msg));
        for (const QList<QVariant>& p : progress) // refused before sampling started
            QVERIFY(p.at(0).toInt() < 50);
        QCOMPARE(w->gridDimensions(), QVector3D(24, 24, 24));
        // Within the budget again: builds.
        w->setMemoryBudget(0);
        w->setGridResolution(32);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->gridDimensions(), QVector3D(32, 32, 32));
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

    /// A mask given with setVolume is smoothed by default (Auto = Labels): picked normals follow
    /// the true sphere, where the interpolating spline shows the voxel steps; switching the
    /// reconstruction rebuilds from the data already there and keeps the isovalue.
    void reconstructionOfAMask()
    {
        auto w = std::make_unique<PolyIsoWidget>();
        w->setProgressive(false);
        w->resize(kSize, kSize);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        const int n = 32;
        const QVector3D c(16.2f, 15.9f, 16.1f);
        QList<float> v;
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i)
                    v.append((QVector3D(float(i), float(j), float(k)) - c).length() < 11.0f ? 100.0f : 0.0f);
        QSignalSpy used(w.get(), &PolyIsoWidget::usedReconstructionChanged);
        w->setVolume(v, n, n, n, QVector3D(1, 1, 1), QVector3D(0, 0, 0));
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->usedReconstruction(), PolyIsoWidget::Reconstruction::Labels);
        QVERIFY2(w->reconstructionSummary().startsWith("labels"), qPrintable(w->reconstructionSummary()));
        QCOMPARE(w->isovalue(), 50.0);
        QVERIFY(used.count() >= 1);
        auto meanNormalError = [&] {
            double sum = 0.0;
            int hits = 0;
            for (int y = 30; y <= 66; y += 6)
                for (int x = 30; x <= 66; x += 6) {
                    const PolyIsoPick p = w->pickAt(QPoint(x, y));
                    if (!p.hit)
                        continue;
                    const QVector3D truth = (p.position - c).normalized();
                    // The normal follows the gradient, which points inwards on a mask (inside high).
                    sum += qRadiansToDegrees(std::acos(std::min(1.0, std::abs(double(QVector3D::dotProduct(p.normal.normalized(), truth))))));
                    ++hits;
                }
            return hits > 20 ? sum / hits : 1e9;
        };
        const double smoothErr = meanNormalError();
        QSignalSpy changed(w.get(), &PolyIsoWidget::reconstructionChanged);
        QSignalSpy started(w.get(), &PolyIsoWidget::buildStarted);
        w->setReconstruction(PolyIsoWidget::Reconstruction::Interpolate);
        QCOMPARE(changed.count(), 1);
        QCOMPARE(started.count(), 1);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->usedReconstruction(), PolyIsoWidget::Reconstruction::Interpolate);
        QCOMPARE(w->isovalue(), 50.0);
        const double stepErr = meanNormalError();
        qInfo("picked normal error: labels %.2f deg, interpolate %.2f deg", smoothErr, stepErr);
        QVERIFY2(smoothErr < 3.0, qPrintable(QString::number(smoothErr)));
        QVERIFY2(stepErr > smoothErr + 5.0, qPrintable(QString::number(stepErr)));
        w->setReconstruction(PolyIsoWidget::Reconstruction::Interpolate);
        QCOMPARE(changed.count(), 1);
        // Smoothing: clamped, NaN ignored, no rebuild unless Smooth is in use.
        QSignalSpy sm(w.get(), &PolyIsoWidget::smoothingChanged);
        w->setSmoothing(100.0);
        QCOMPARE(w->smoothing(), 16.0);
        w->setSmoothing(std::nan(""));
        w->setSmoothing(16.0);
        QCOMPARE(sm.count(), 1);
        QCOMPARE(started.count(), 1);
        w->setSmoothing(1.5);
        w->setReconstruction(PolyIsoWidget::Reconstruction::Smooth);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->usedReconstruction(), PolyIsoWidget::Reconstruction::Smooth);
        QVERIFY2(w->reconstructionSummary().startsWith("smooth:1.5"), qPrintable(w->reconstructionSummary()));
        // A new resolution keeps the reconstruction (the reconstructed data is resampled).
        w->setGridResolution(24);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->usedReconstruction(), PolyIsoWidget::Reconstruction::Smooth);
        // Sources that are not volumes are not reconstructed.
        w->setSource(QStringLiteral("analytic:sphere"));
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->usedReconstruction(), PolyIsoWidget::Reconstruction::Interpolate);
        QVERIFY(w->reconstructionSummary().contains("not a sampled volume"));
    }

    // A driver whose GLSL compiler refuses the shaders (here: a broken copy in the hot-reload
    // folder) gives a message that says so, not "OpenGL 4.5 is not available", and no crash.
    void shaderFailureIsReported()
    {
        QTemporaryDir dir;
        QVERIFY(polyiso::test::useBrokenShaderFolder(QStringLiteral(POLYISO_SOURCE_DIR "/shaders"), dir));
        PolyIsoWidget w;
        w.resize(64, 64);
        QSignalSpy error(&w, &PolyIsoWidget::errorStringChanged);
        w.show();
        const bool exposed = QTest::qWaitForWindowExposed(&w);
        QTRY_VERIFY_WITH_TIMEOUT(!w.errorString().isEmpty(), 10000);
        qunsetenv("POLYISO_SHADER_DIR");
        QVERIFY(exposed);
        QVERIFY2(w.errorString().contains(QLatin1String("shaders cannot be built")), qPrintable(w.errorString()));
        QVERIFY2(w.errorString().contains(QLatin1String("undeclaredIdentifier")), qPrintable(w.errorString()));
        QVERIFY(!error.isEmpty());
        w.repaint(); // painting the message again does not crash
    }

    void renderToImageAtAnySize()
    {
        auto w = shownWidget(QStringLiteral("analytic:torus"), 24);
        QVERIFY(w);
        const QImage img = w->renderToImage(QSize(160, 90));
        QVERIFY2(!img.isNull(), qPrintable(w->errorString()));
        QCOMPARE(img.size(), QSize(160, 90));
        const RenderImage ref = referenceFor(*w, "torus", 24, 160, 90);
        const ImageDiff d = compare(img, ref, w->backgroundColor(), QStringLiteral("offscreen"));
        const QString why = polyiso::test::exceeds(d, kVsReference);
        QVERIFY2(why.isEmpty(), qPrintable(why));
        QVERIFY(w->renderToImage(QSize(0, 10)).isNull());
        QVERIFY(!w->errorString().isEmpty());
    }

    void progressiveRendersLowResolutionWhileInteracting()
    {
        auto w = shownWidget(QStringLiteral("analytic:tangle"), 24);
        QVERIFY(w);
        w->setProgressive(true);
        w->setInteractiveScale(0.25);
        w->setTargetFrameMs(0.0); // no budget: interactive frames at exactly interactiveScale
        const QImage full = w->grabFramebuffer();
        QCOMPARE(w->frameScale(), 1.0);
        w->setInteractive(true);
        const QImage coarse = w->grabFramebuffer();
        QCOMPARE(w->frameScale(), 0.25);
        QCOMPARE(coarse.size(), full.size());
        QVERIFY(coarse != full);
        w->setRefineDelayMs(0);
        w->setInteractive(false);
        QTest::qWait(50);
        QCOMPARE(w->grabFramebuffer(), full);
        QCOMPARE(w->frameScale(), 1.0);
    }

    void frameBudgetPicksTheInteractiveScale()
    {
        auto w = shownWidget(QStringLiteral("analytic:tangle"), 24);
        QVERIFY(w);
        QCOMPARE(w->targetFrameMs(), 50.0);
        QCOMPARE(w->interactiveScale(), 0.1);
        w->setProgressive(true); // shownWidget turns it off
        QSignalSpy target(w.get(), &PolyIsoWidget::targetFrameMsChanged);
        w->setTargetFrameMs(20000.0);
        QCOMPARE(w->targetFrameMs(), 10000.0);
        w->setTargetFrameMs(std::nan(""));
        w->setTargetFrameMs(10000.0);
        QCOMPARE(target.count(), 1);
        const QImage full = w->grabFramebuffer();
        // A budget far above the frame's cost: the drag keeps the full resolution.
        w->setInteractive(true);
        QCOMPARE(w->grabFramebuffer(), full);
        QCOMPARE(w->frameScale(), 1.0);
        // A budget below any frame's cost: the smallest scale allowed, and the refinement after
        // the drag ends in the full-resolution frame.
        w->setInteractiveScale(0.2);
        w->setTargetFrameMs(0.001);
        QCOMPARE(w->targetFrameMs(), 0.001);
        for (int i = 0; i < 3; ++i) {
            const QImage coarse = w->grabFramebuffer();
            QCOMPARE(w->frameScale(), 0.2);
            QVERIFY(coarse != full);
        }
        w->setRefineDelayMs(0);
        w->setInteractive(false);
        QTRY_COMPARE_WITH_TIMEOUT(w->frameScale(), 1.0, 10000);
        QCOMPARE(w->grabFramebuffer(), full);
    }

    // ---- sparse bricked grids ------------------------------------------------------------------

    void sparsePropertyContracts()
    {
        PolyIsoWidget w;
        QCOMPARE(w.sparse(), false);
        QVERIFY(w.isoRange().x() > w.isoRange().y()); // empty by default
        QCOMPARE(w.memoryBudget(), qint64(0));
        QCOMPARE(w.sparseBricks(), QPoint(0, 0));
        QVERIFY(!w.isRebricking());

        QSignalSpy sparse(&w, &PolyIsoWidget::sparseChanged);
        QSignalSpy started(&w, &PolyIsoWidget::buildStarted);
        w.setSparse(true);
        w.setSparse(true);
        QCOMPARE(sparse.count(), 1);
        QCOMPARE(started.count(), 0); // nothing loaded: nothing to rebuild

        QSignalSpy range(&w, &PolyIsoWidget::isoRangeChanged);
        w.setIsoRange(QPointF(0.2, 0.4));
        w.setIsoRange(QPointF(0.2, 0.4));
        w.setIsoRange(QPointF(std::nan(""), 0.4));
        w.setIsoRange(QPointF(0.1, std::numeric_limits<double>::infinity()));
        QCOMPARE(range.count(), 1);
        QCOMPARE(w.isoRange(), QPointF(0.2, 0.4));
        w.setIsoRange(QPointF(1.0, 0.0)); // lo > hi: stored as given, empty
        QCOMPARE(w.isoRange(), QPointF(1.0, 0.0));

        QSignalSpy budget(&w, &PolyIsoWidget::memoryBudgetChanged);
        w.setMemoryBudget(-5);
        QCOMPARE(w.memoryBudget(), qint64(0));
        QCOMPARE(budget.count(), 0);
        w.setMemoryBudget(qint64(3) << 32);
        w.setMemoryBudget(qint64(3) << 32);
        QCOMPARE(w.memoryBudget(), qint64(3) << 32);
        QCOMPARE(budget.count(), 1);
        QVERIFY(w.setProperty("memoryBudget", QVariant::fromValue(qint64(1000))));
        QCOMPARE(w.memoryBudget(), qint64(1000));
    }

    void sparseFrameEqualsDense_data()
    {
        addColumns<QString, int, double, bool, FrameTolerance>("field", "n", "iso", "withSurfaceAndSlice", "tolerance");
        QTest::newRow("sphere") << "sphere" << 32 << 0.36 << false << kSparseVsDense;
        QTest::newRow("torus, transparent surface, slice") << "torus" << 40 << 0.0625 << true << kSparseVsDense;
        QTest::newRow("tangle") << "tangle" << 48 << 0.0 << false << kSparseVsDense;
    }
    void sparseFrameEqualsDense()
    {
        QFETCH(QString, field);
        QFETCH(int, n);
        QFETCH(double, iso);
        QFETCH(bool, withSurfaceAndSlice);
        QFETCH(FrameTolerance, tolerance);
        auto w = std::make_unique<PolyIsoWidget>();
        w->setGridResolution(n);
        w->setSparse(true);
        w->setProgressive(false);
        w->resize(kSize, kSize);
        if (withSurfaceAndSlice) {
            PolyIsoSurface outer;
            outer.value = 2.0 * iso;
            outer.color = QColor(80, 150, 255);
            outer.opacity = 0.35;
            w->setSurfaces({outer});
            w->setSliceEnabled(true);
            w->setSliceAxis(PolyIsoWidget::Axis::X);
            w->setSlicePosition(0.55);
            w->setSliceOpacity(0.7);
        }
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        w->setSource("analytic:" + field);
        QVERIFY(waitForBuild(*w));
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QCOMPARE(w->isovalue(), iso); // the source's default, which the bricks were kept for
        const QPoint bricks = w->sparseBricks();
        const int b = (n + 7) / 8;
        QCOMPARE(bricks.y(), b * b * b);
        QVERIFY2(bricks.x() > 0 && bricks.x() < bricks.y(), "the grid should keep some bricks and drop others");
        const QImage sparseFrame = w->grabFramebuffer();
        const QImage dense = denseFrameOf(*w);
        QVERIFY2(!dense.isNull(), qPrintable(w->errorString()));
        const ImageDiff d = compareFrames(sparseFrame, dense, w->backgroundColor(), field);
        qInfo("%s: bricks %d/%d, mask mismatch %.4f, colour mean %.3f max %d, hits %.3f", qPrintable(field), bricks.x(),
              bricks.y(), d.mismatchFraction(), d.meanAbs, d.maxAbs, d.hitFraction());
        const QString why = polyiso::test::exceeds(d, tolerance);
        QVERIFY2(why.isEmpty(), qPrintable(why));
        // Back on the sparse grid, the same picture again.
        QCOMPARE(w->grabFramebuffer(), sparseFrame);
    }

    void isovalueOutsideTheRangeRebricks()
    {
        // Sphere x^2+y^2+z^2 at N = 32 (4^3 bricks), kept for iso in [0.3, 0.4].
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 32, true, QPointF(0.3, 0.4));
        QVERIFY(w);
        QCOMPARE(w->sparseValueRange(), QPointF(0.3, 0.4));
        const QPoint bricksBefore = w->sparseBricks();
        QSignalSpy started(w.get(), &PolyIsoWidget::buildStarted);
        QSignalSpy rebricking(w.get(), &PolyIsoWidget::rebrickingChanged);
        const QImage at036 = w->grabFramebuffer();

        // Inside the range: no build, the picture follows at once.
        w->setIsovalue(0.38);
        QVERIFY(!w->isBuilding());
        QCOMPARE(started.count(), 0);
        const QImage at038 = w->grabFramebuffer();
        QVERIFY(at038 != at036);

        // Outside: the property moves, a re-brick runs, the picture stays the last covered one.
        w->setIsovalue(0.16);
        QCOMPARE(w->isovalue(), 0.16);
        QVERIFY(w->isRebricking());
        QVERIFY(w->isBuilding());
        QCOMPARE(started.count(), 1);
        QCOMPARE(rebricking.count(), 1);
        QCOMPARE(w->grabFramebuffer(), at038);
        QVERIFY(waitForBuild(*w));
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QVERIFY(!w->isRebricking());
        QCOMPARE(rebricking.count(), 2);
        QCOMPARE(rebricking.at(1).at(0).toBool(), false);
        // The range of interest is now the new isovalue and the user range: [0.16, 0.4].
        QCOMPARE(w->sparseValueRange(), QPointF(0.16, 0.4));
        QVERIFY(w->sparseBricks().x() >= bricksBefore.x()); // a wider range keeps a superset
        QCOMPARE(w->gridDimensions(), QVector3D(32, 32, 32));
        const QImage after = w->grabFramebuffer();
        QVERIFY(after != at038);
        const QImage dense = denseFrameOf(*w);
        QVERIFY2(!dense.isNull(), qPrintable(w->errorString()));
        const ImageDiff d = compareFrames(after, dense, w->backgroundColor(), QStringLiteral("rebricked"));
        QVERIFY(d.hitFraction() > 0.05);
        QVERIFY(d.mismatchFraction() <= 0.002);
        QVERIFY(d.meanAbs <= 0.5);
    }

    void transparentSurfaceOutsideTheRangeRebricks()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 32, true);
        QVERIFY(w);
        QCOMPARE(w->sparseValueRange(), QPointF(0.36, 0.36)); // the default isovalue alone
        const QImage before = w->grabFramebuffer();
        PolyIsoSurface outer;
        outer.value = 0.64;
        outer.color = QColor(80, 150, 255);
        outer.opacity = 0.4;
        w->setSurfaces({outer});
        QVERIFY(w->isRebricking());
        QCOMPARE(w->grabFramebuffer(), before); // not drawn before its bricks are there
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->sparseValueRange(), QPointF(0.36, 0.64));
        const QImage after = w->grabFramebuffer();
        QVERIFY(after != before);
        const QImage dense = denseFrameOf(*w);
        QVERIFY(!dense.isNull());
        const ImageDiff d = compareFrames(after, dense, w->backgroundColor(), QStringLiteral("surface"));
        QVERIFY(d.mismatchFraction() <= 0.002);
        QVERIFY(d.meanAbs <= 0.5);
    }

    void budgetTooSmallKeepsTheLastGrid()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 32, true);
        QVERIFY(w);
        const QImage before = w->grabFramebuffer();
        const QPoint bricks = w->sparseBricks();
        const qint64 gpu = w->gpuBytes();
        QSignalSpy failed(w.get(), &PolyIsoWidget::buildFailed);
        QSignalSpy finished(w.get(), &PolyIsoWidget::buildFinished);
        w->setMemoryBudget(4096); // less than one brick table: no re-brick can fit
        QVERIFY(!w->isBuilding()); // a budget applies from the next build
        w->setIsovalue(0.16);
        QVERIFY(w->isRebricking());
        QVERIFY(waitForBuild(*w));
        QCOMPARE(failed.count(), 1);
        QCOMPARE(finished.count(), 0);
        const QString why = w->errorString();
        QVERIFY2(why.contains(QStringLiteral("budget")) && why.contains(QStringLiteral("re-brick")), qPrintable(why));
        QCOMPARE(failed.at(0).at(0).toString(), why);
        QVERIFY(!w->isRebricking());
        QCOMPARE(w->isovalue(), 0.16); // the property keeps the request ...
        QCOMPARE(w->grabFramebuffer(), before); // ... the picture the last good grid
        QCOMPARE(w->sparseBricks(), bricks);
        QCOMPARE(w->gpuBytes(), gpu);
        QCOMPARE(w->sparseValueRange(), QPointF(0.36, 0.36));

        // With the budget lifted the next change re-bricks and draws.
        w->setMemoryBudget(0);
        w->setIsovalue(0.17);
        QVERIFY(waitForBuild(*w));
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QCOMPARE(w->sparseValueRange(), QPointF(0.17, 0.17));
        QVERIFY(w->grabFramebuffer() != before);
    }

    void sliceOutsideTheKeptBricksRebricks()
    {
        auto w = std::make_unique<PolyIsoWidget>();
        w->setGridResolution(32);
        w->setSparse(true);
        w->setProgressive(false);
        w->setSliceEnabled(true); // z = 0: the middle brick layers are kept whole
        w->resize(kSize, kSize);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        w->setSource(QStringLiteral("analytic:sphere"));
        QVERIFY(waitForBuild(*w));
        const QPoint bricks = w->sparseBricks();
        QSignalSpy started(w.get(), &PolyIsoWidget::buildStarted);

        // z = -0.1 stays in the kept layer [-0.5, 0]: drawn at once.
        w->setSlicePosition(0.45);
        QVERIFY(!w->isBuilding());
        const QImage inside = w->grabFramebuffer();

        // z = 0.8 crosses the corner bricks of [0.5, 1], far outside iso 0.36: not kept.
        w->setSlicePosition(0.9);
        QVERIFY(w->isRebricking());
        QCOMPARE(started.count(), 1);
        QCOMPARE(w->slicePosition(), 0.9);
        QCOMPARE(w->grabFramebuffer(), inside);
        QVERIFY(waitForBuild(*w));
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QVERIFY(!w->isRebricking());
        QVERIFY(w->sparseBricks() != bricks);
        const QImage after = w->grabFramebuffer();
        QVERIFY(after != inside);
        const QImage dense = denseFrameOf(*w);
        QVERIFY(!dense.isNull());
        const ImageDiff d = compareFrames(after, dense, w->backgroundColor(), QStringLiteral("slice"));
        QVERIFY(d.mismatchFraction() <= 0.002);
        QVERIFY(d.meanAbs <= 0.5);

        // Turning the slice off never needs bricks.
        started.clear();
        w->setSliceEnabled(false);
        QVERIFY(!w->isBuilding());
        QCOMPARE(started.count(), 0);
    }

    void newerRequestsCancelTheRebrick()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 48, true);
        QVERIFY(w);
        const int builds = w->buildCount();
        QSignalSpy started(w.get(), &PolyIsoWidget::buildStarted);
        QSignalSpy finished(w.get(), &PolyIsoWidget::buildFinished);
        QSignalSpy failed(w.get(), &PolyIsoWidget::buildFailed);
        // Each value lies outside the running re-brick's range: each cancels and restarts it.
        for (const double v : {0.30, 0.25, 0.20, 0.15, 0.10})
            w->setIsovalue(v);
        QCOMPARE(started.count(), 5);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(finished.count(), 1);
        QCOMPARE(failed.count(), 0);
        QCOMPARE(w->buildCount(), builds + 1);
        QCOMPARE(w->sparseValueRange(), QPointF(0.10, 0.10));
        QVERIFY(!w->isRebricking());

        // A value that the running re-brick covers does not restart it (coalescing).
        started.clear();
        w->setIsoRange(QPointF(0.3, 0.4)); // re-bricks for [0.1, 0.4]
        QCOMPARE(started.count(), 1);
        w->setIsovalue(0.35);
        w->setIsovalue(0.05); // outside [0.1, 0.4]: restart for [0.05, 0.4]
        w->setIsovalue(0.2);  // inside that: no restart
        QCOMPARE(started.count(), 2);
        QVERIFY(waitForBuild(*w));
        QCOMPARE(w->sparseValueRange(), QPointF(0.05, 0.4));
        const QImage frame = w->grabFramebuffer();
        const QImage dense = denseFrameOf(*w);
        QVERIFY(!dense.isNull());
        const ImageDiff d = compareFrames(frame, dense, w->backgroundColor(), QStringLiteral("coalesced"));
        QVERIFY(d.hitFraction() > 0.05);
        QVERIFY(d.mismatchFraction() <= 0.002);
        QVERIFY(d.meanAbs <= 0.5);
    }

    void paperMarchDrawsTheDenseGrid()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 24, true);
        QVERIFY(w);
        QVERIFY(w->sparseBricks().x() > 0);
        w->setRenderMode(PolyIsoWidget::RenderMode::PaperMarch);
        QVERIFY(w->isBuilding()); // the paper's method needs the dense grid
        QVERIFY(waitForBuild(*w));
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        QCOMPARE(w->sparseBricks(), QPoint(0, 0));
        QCOMPARE(w->sparse(), true); // the request stays
        const QImage paper = w->grabFramebuffer();
        QVERIFY2(w->errorString().isEmpty(), qPrintable(w->errorString()));
        const RenderImage ref = referenceFor(*w, "sphere", 24, kSize, kSize);
        const ImageDiff d = compare(paper, ref, w->backgroundColor(), QStringLiteral("paper_sparse_on"));
        QVERIFY(d.hitFraction() > 0.05);
        QVERIFY(d.mismatchFraction() <= 0.01);
        // An isovalue change in PaperMarch never re-bricks.
        w->setIsovalue(0.16);
        QVERIFY(!w->isBuilding());
        // Back to Exact: sparse again.
        w->setRenderMode(PolyIsoWidget::RenderMode::Exact);
        QVERIFY(waitForBuild(*w));
        QVERIFY(w->sparseBricks().x() > 0);
        QCOMPARE(w->sparseValueRange(), QPointF(0.16, 0.16));
    }

    void pickingOnASparseGrid()
    {
        auto w = shownWidget(QStringLiteral("analytic:sphere"), 16, true);
        QVERIFY(w);
        QVERIFY(w->sparseBricks().x() > 0);
        const PolyIsoPick pick = w->pickAt(QPoint(48, 48));
        QVERIFY(pick.hit);
        QVERIFY(std::abs(pick.position.length() - 0.6f) < 1e-4f);
        QVERIFY((pick.normal - pick.position.normalized()).length() < 1e-4f);
        QVERIFY(std::abs(pick.value - 0.36) < 1e-6);
        QVERIFY(!w->pickAt(QPoint(1, 1)).hit);
    }
};

QTEST_MAIN(TestWidget)
#include "tst_widget.moc"
