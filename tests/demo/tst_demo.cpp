// polyiso-demo's main window driven as a person uses it: the first start's size, the default
// scene, a real CT file, the isovalue slider, the isosurface list, the slice, a resolution
// change that is cancelled, a screenshot, a corrupt file, and scene save/load. Every function
// starts from a fresh window and opens its own scene.
#include "mainwindow.h"
#include "histogramslider.h"
#include "renderpanel.h"

#include <polyiso/polyisowidget.h>

#include "core/build.h"
#include "core/tracer.h"
#include "framecompare.h"
#include "sources/sources.h"

#include <QtTest>
#include <QActionGroup>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMessageBox>
#include <QMetaProperty>
#include <QProcess>
#include <QPushButton>
#include <QScreen>
#include <QSlider>
#include <QSpinBox>
#include <QStatusBar>
#include <QTableWidget>
#include <QTemporaryDir>

#include <algorithm>
#include <cmath>

using namespace polyiso;

namespace {

const QString kSkull = QStringLiteral(POLYISO_TEST_DATA "/volumes/skull_2.9.nhdr");

bool waitForBuild(PolyIsoWidget* w, int timeoutMs = 120000)
{
    QElapsedTimer t;
    t.start();
    QTest::qWait(1);
    while (w->isBuilding() && t.elapsed() < timeoutMs)
        QTest::qWait(10);
    QTest::qWait(20);
    return !w->isBuilding();
}

/// The widget's core camera: core's orbit camera from the public PolyIsoCamera and domain.
Camera expectedCamera(const PolyIsoWidget* w)
{
    const PolyIsoCamera* c = w->camera();
    const Box3 box{glm::dvec3(w->domainMin().x(), w->domainMin().y(), w->domainMin().z()),
                   glm::dvec3(w->domainMax().x(), w->domainMax().y(), w->domainMax().z())};
    return Camera::orbitAround(glm::dvec3(c->target().x(), c->target().y(), c->target().z()), c->azimuth(), c->elevation(),
                               c->distance() * box.diagonal(), c->fieldOfView(), Camera::Projection::Perspective);
}

/// Fraction of pixels whose hit/no-hit differs between the frame and the CPU reference, and
/// the mean colour error where both hit.
QPair<double, double> compareWithReference(const QImage& frameIn, const PolyIsoWidget* w, const QString& spec)
{
    const QImage frame = frameIn.convertToFormat(QImage::Format_RGBA8888);
    const BuiltGrid b = buildGrid(openSource(spec.toStdString()), BuildOptions{w->gridResolution()});
    Shading s;
    s.surfaceColor = glm::dvec3(w->surfaceColor().redF(), w->surfaceColor().greenF(), w->surfaceColor().blueF());
    s.backgroundColor = glm::dvec3(w->backgroundColor().redF(), w->backgroundColor().greenF(), w->backgroundColor().blueF());
    s.lightDirView = glm::dvec3(w->lightDirection().x(), w->lightDirection().y(), w->lightDirection().z());
    const RenderImage ref = renderReference(*b.grid, b.pyramid.get(), expectedCamera(w), frame.width(), frame.height(), w->isovalue(), s);
    const polyiso::test::ImageDiff d = polyiso::test::compareWithReference(frame, ref, w->backgroundColor());
    return {d.mismatchFraction(), d.meanAbs};
}

QList<QMessageBox*> messageBoxes(QWidget* parent)
{
    QList<QMessageBox*> out;
    for (QMessageBox* b : parent->findChildren<QMessageBox*>())
        if (b->isVisible())
            out.append(b);
    return out;
}

} // namespace

class TestDemo : public QObject {
    Q_OBJECT
private:
    // Each test function gets a fresh window with no saved settings and builds its own scene.
    std::unique_ptr<MainWindow> m_win;

    /// Opens `spec` at grid resolution `n` and waits for its build.
    bool openScene(const QString& spec, int n = 0)
    {
        m_win->view()->setGridResolution(n);
        m_win->openSource(spec);
        return waitForBuild(m_win->view()) && m_win->lastError().isEmpty();
    }

private slots:
    void initTestCase()
    {
        QCoreApplication::setOrganizationName(QStringLiteral("PolyIsoTests"));
        QCoreApplication::setApplicationName(QStringLiteral("tst_demo"));
    }
    void init()
    {
        QSettings().clear();
        m_win = std::make_unique<MainWindow>();
        m_win->resize(900, 600);
        m_win->show();
        QVERIFY(QTest::qWaitForWindowExposed(m_win.get()));
        m_win->view()->setProgressive(false);
    }
    void cleanup() { m_win.reset(); }
    void cleanupTestCase() { QSettings().clear(); }

    // With no saved geometry the window opens on 80% of the screen's available area, centred;
    // a saved geometry too small to use is replaced the same way, a usable one is kept.
    void firstStartFillsMostOfTheScreen()
    {
        m_win.reset();
        QSettings().clear();
        auto expectFitted = [](MainWindow& w) {
            const QRect avail = w.screen()->availableGeometry();
            const QRect g = w.geometry();
            QVERIFY2(std::abs(g.width() - 0.8 * avail.width()) <= 1.0 && std::abs(g.height() - 0.8 * avail.height()) <= 1.0,
                     qPrintable(QStringLiteral("%1x%2 on %3x%4").arg(g.width()).arg(g.height()).arg(avail.width()).arg(avail.height())));
            QVERIFY((g.center() - avail.center()).manhattanLength() <= 2);
        };
        {
            MainWindow first;
            expectFitted(first);
            first.show();
            QVERIFY(QTest::qWaitForWindowExposed(&first));
            first.resize(300, 200); // a strip: not worth restoring
            first.close();
        }
        QVERIFY(QSettings().contains(QStringLiteral("window/geometry")));
        const QSize usable(std::min(700, QGuiApplication::primaryScreen()->availableGeometry().width()),
                           std::min(500, QGuiApplication::primaryScreen()->availableGeometry().height()));
        {
            MainWindow second;
            expectFitted(second);
            second.show();
            QVERIFY(QTest::qWaitForWindowExposed(&second));
            second.resize(usable);
            QTRY_COMPARE(second.size(), usable);
            second.close();
        }
        MainWindow third;
        QCOMPARE(third.size(), usable);
    }

    // A scripted run (screenshot) leaves no window geometry behind, in the window and in the
    // real polyiso-demo run, whose other options are saved as usual.
    void screenshotRunSavesNoGeometry()
    {
        m_win->setRemembersLayout(false);
        m_win->resize(300, 200);
        m_win->close();
        QVERIFY(!QSettings().contains(QStringLiteral("window/geometry")));
        QVERIFY(QSettings().contains(QStringLiteral("options/renderMode")));

        QTemporaryDir config;
        QProcess demo;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert(QStringLiteral("XDG_CONFIG_HOME"), config.path());
        demo.setProcessEnvironment(env);
        const QString shot = config.filePath(QStringLiteral("shot.png"));
        demo.start(QStringLiteral(POLYISO_DEMO_EXE), {QStringLiteral("analytic:sphere"), QStringLiteral("--grid"), QStringLiteral("16"),
                                                       QStringLiteral("--screenshot"), shot, QStringLiteral("--size"), QStringLiteral("64x48")});
        QVERIFY(demo.waitForFinished(120000));
        QVERIFY2(demo.exitStatus() == QProcess::NormalExit && demo.exitCode() == 0, demo.readAllStandardError().constData());
        QCOMPARE(QImage(shot).size(), QSize(64, 48));
        const QSettings saved(config.filePath(QStringLiteral("PolyIso/polyiso-demo.conf")), QSettings::IniFormat);
        QVERIFY(saved.contains(QStringLiteral("options/renderMode"))); // the window was closed and saved
        QVERIFY(!saved.contains(QStringLiteral("window/geometry")));
        QVERIFY(!saved.contains(QStringLiteral("window/state")));
    }

    void defaultScene()
    {
        PolyIsoWidget* v = m_win->view();
        m_win->loadDefaultScene();
        QVERIFY(waitForBuild(v));
        QCOMPARE(v->source(), QStringLiteral("analytic:hydrogen"));
        QCOMPARE(v->isovalue(), 0.05); // the scene's value, not the source's default
        QCOMPARE(v->surfaces().size(), 1);
        QVERIFY(v->sliceEnabled());
        QCOMPARE(v->camera()->azimuth(), 35.0);
        QCOMPARE(m_win->surfaceTable()->rowCount(), 1);
        QVERIFY(m_win->isoSlider()->value() == 0.05);
    }

    void openRealFileAndMoveTheSlider()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY2(openScene(kSkull), qPrintable(m_win->lastError()));
        QCOMPARE(v->gridDimensions(), QVector3D(64, 64, 64));
        QVERIFY(v->valueRange().x() >= 0.0 && v->valueRange().y() > 5.0 && v->valueRange().y() < 5.5);
        QVERIFY(!v->valueHistogram().isEmpty());
        v->setSurfaces({});
        v->setSliceEnabled(false);
        const int builds = v->buildCount();

        // Drag the slider to the position of isovalue 2.9 (CGAL meshes this CT at 2.9).
        QSlider* s = m_win->isoSlider()->slider();
        const QPointF r = v->valueRange();
        const int pos = int(std::lround((2.9 - r.x()) / (r.y() - r.x()) * s->maximum()));
        s->setValue(pos);
        QVERIFY(std::abs(v->isovalue() - 2.9) < (r.y() - r.x()) / s->maximum());
        QCOMPARE(v->buildCount(), builds); // live, no rebuild
        const QImage frame = v->grabFramebuffer();
        const auto [mismatch, meanColour] = compareWithReference(frame, v, kSkull);
        qInfo("skull at iso %.4f: mask mismatch %.4f, colour error %.2f", v->isovalue(), mismatch, meanColour);
        QVERIFY(mismatch <= 0.005);
        QVERIFY(meanColour <= 3.0);

        s->setValue(s->maximum() / 10);
        QVERIFY(v->grabFramebuffer() != frame);
        QCOMPARE(v->buildCount(), builds);
    }

    // A point set: the status bar names the method that fitted it; the method combo refits in
    // the background (progress and Cancel shown) and the label follows.
    void pointSetControlsRefit()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY2(openScene(QStringLiteral(POLYISO_TEST_DATA) + QStringLiteral("/points/kitten.xyz"), 32), qPrintable(m_win->lastError()));
        QVERIFY(m_win->fitLabel()->isVisibleTo(m_win.get()));
        QVERIFY2(m_win->fitLabel()->text().contains(QStringLiteral("(auto)")), qPrintable(m_win->fitLabel()->text()));
        QSignalSpy started(v, &PolyIsoWidget::buildStarted);
        m_win->pointMethodCombo()->setCurrentIndex(int(PolyIsoWidget::PointMethod::PartitionOfUnity));
        QCOMPARE(v->pointMethod(), PolyIsoWidget::PointMethod::PartitionOfUnity);
        QCOMPARE(started.count(), 1);
        QVERIFY(m_win->cancelButton()->isVisibleTo(m_win.get()) || !v->isBuilding());
        QVERIFY(waitForBuild(v));
        QCOMPARE(v->pointFitMethod(), QStringLiteral("pu"));
        QVERIFY2(m_win->fitLabel()->text().contains(QStringLiteral("partition of unity"))
                     && !m_win->fitLabel()->text().contains(QStringLiteral("(auto)")),
                 qPrintable(m_win->fitLabel()->text()));
        m_win->pointBandSpin()->setValue(4.0);
        QCOMPARE(v->pointBand(), 4.0);
        QCOMPARE(started.count(), 2);
        QVERIFY(waitForBuild(v));
        m_win->pointMethodCombo()->setCurrentIndex(0);
        m_win->pointBandSpin()->setValue(0.0);
        QVERIFY(waitForBuild(v));
        // Another source: no fit shown.
        QVERIFY(openScene(QStringLiteral("analytic:torus")));
        QVERIFY(!m_win->fitLabel()->isVisibleTo(m_win.get()));
    }

    // A label map: Auto smooths it and the status bar says so; Field > Reconstruction switches
    // to the interpolating spline (rebuilt in the background) and the label goes away.
    void reconstructionMenuAndStatus()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY2(openScene(QStringLiteral(POLYISO_TEST_DATA) + QStringLiteral("/volumes/liver_labels.nrrd")), qPrintable(m_win->lastError()));
        QCOMPARE(v->usedReconstruction(), PolyIsoWidget::Reconstruction::Labels);
        QVERIFY(m_win->reconstructionLabel()->isVisibleTo(m_win.get()));
        QCOMPARE(m_win->reconstructionLabel()->text(), QStringLiteral("label map: smoothed"));
        QVERIFY(m_win->reconstructionLabel()->toolTip().startsWith(QStringLiteral("labels (5 values")));
        const QList<QAction*> actions = m_win->reconstructionGroup()->actions();
        QCOMPARE(actions.size(), 5);
        QVERIFY(actions[0]->isChecked());
        QSignalSpy started(v, &PolyIsoWidget::buildStarted);
        actions[int(PolyIsoWidget::Reconstruction::Interpolate)]->trigger();
        QCOMPARE(v->reconstruction(), PolyIsoWidget::Reconstruction::Interpolate);
        QCOMPARE(started.count(), 1);
        QVERIFY(waitForBuild(v));
        QCOMPARE(v->usedReconstruction(), PolyIsoWidget::Reconstruction::Interpolate);
        QVERIFY(!m_win->reconstructionLabel()->isVisibleTo(m_win.get()));
        QVERIFY(actions[int(PolyIsoWidget::Reconstruction::Interpolate)]->isChecked());
        v->setReconstruction(PolyIsoWidget::Reconstruction::Auto); // the property drives the menu too
        QVERIFY(actions[0]->isChecked());
        QVERIFY(waitForBuild(v));
        QCOMPARE(m_win->reconstructionLabel()->text(), QStringLiteral("label map: smoothed"));
        // A field that is not sampled: no reconstruction shown.
        QVERIFY(openScene(QStringLiteral("analytic:torus")));
        QVERIFY(!m_win->reconstructionLabel()->isVisibleTo(m_win.get()));
    }

    void addAnIsosurfaceAndToggleTheSlice()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY(openScene(QStringLiteral("analytic:torus")));
        v->setSurfaces({});
        v->setSliceEnabled(false);
        const QImage before = v->grabFramebuffer();
        QTest::mouseClick(m_win->addSurfaceButton(), Qt::LeftButton);
        QCOMPARE(v->surfaces().size(), 1);
        QCOMPARE(v->surfaces().at(0).value, v->isovalue());
        QCOMPARE(m_win->surfaceTable()->rowCount(), 1);
        // Edit its value in the table.
        auto* spin = qobject_cast<QDoubleSpinBox*>(m_win->surfaceTable()->cellWidget(0, 0));
        QVERIFY(spin);
        spin->setValue(1.5);
        QCOMPARE(v->surfaces().at(0).value, 1.5);
        const QImage withSurface = v->grabFramebuffer();
        QVERIFY(withSurface != before);
        // Click on the box itself (the check box is wider than its indicator and label).
        QTest::mouseClick(m_win->sliceCheck(), Qt::LeftButton, {}, QPoint(8, m_win->sliceCheck()->height() / 2));
        QVERIFY(v->sliceEnabled());
        QVERIFY(v->grabFramebuffer() != withSurface);
    }

    void debugViewComboShowsTheHeatMap()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY(openScene(QStringLiteral("analytic:torus"), 24));
        auto* panel = m_win->findChild<RenderPanel*>();
        QVERIFY(panel);
        QComboBox* combo = panel->debugViewCombo();
        QCOMPARE(combo->count(), 5);
        QCOMPARE(combo->currentIndex(), 0);
        const QImage shaded = v->grabFramebuffer();
        combo->setCurrentIndex(int(PolyIsoWidget::DebugView::RootIterations));
        QCOMPARE(v->debugView(), PolyIsoWidget::DebugView::RootIterations);
        const QImage heat = v->grabFramebuffer();
        QVERIFY(heat != shaded);
        QVERIFY2(v->debugSummary().startsWith(QLatin1String("root iterations: mean")), qPrintable(v->debugSummary()));
        QCOMPARE(panel->debugSummaryLabel()->text(), v->debugSummary());
        v->setDebugView(PolyIsoWidget::DebugView::None); // the property drives the combo too
        QCOMPARE(combo->currentIndex(), 0);
        QVERIFY(panel->debugSummaryLabel()->text().isEmpty());
        QCOMPARE(v->grabFramebuffer(), shaded);
    }

    void changeResolutionAndCancel()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY(openScene(QStringLiteral("analytic:torus")));
        const QVector3D dims = v->gridDimensions();
        m_win->gridSpin()->setValue(300);
        QVERIFY(!m_win->memoryLabel()->text().isEmpty()); // cost shown before building
        QTest::mouseClick(m_win->applyGridButton(), Qt::LeftButton);
        QVERIFY(v->isBuilding());
        QVERIFY(m_win->cancelButton()->isVisible());
        QTest::mouseClick(m_win->cancelButton(), Qt::LeftButton);
        QVERIFY(waitForBuild(v));
        QCOMPARE(v->gridDimensions(), dims);
        QVERIFY(messageBoxes(m_win.get()).isEmpty()); // a cancel is not an error
        QVERIFY(!m_win->cancelButton()->isVisible());
    }

    void screenshot()
    {
        QVERIFY(openScene(QStringLiteral("analytic:torus")));
        m_win->view()->setSliceEnabled(true);
        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("shot.png"));
        QString err;
        QVERIFY2(m_win->saveScreenshot(path, QSize(320, 200), &err), qPrintable(err));
        const QImage img(path);
        QCOMPARE(img.size(), QSize(320, 200));
        const QColor bg = m_win->view()->backgroundColor();
        int nonBackground = 0;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                nonBackground += polyiso::test::isHit(img.pixelColor(x, y), bg);
        QVERIFY(nonBackground > 320 * 200 / 20);
    }

    // A failure the widget reports only through errorString (here: a render request it refuses)
    // shows in the status bar.
    void widgetErrorsReachTheStatusBar()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY(openScene(QStringLiteral("analytic:sphere")));
        QVERIFY(v->renderToImage(QSize(0, 10)).isNull());
        QVERIFY(!v->errorString().isEmpty());
        QCOMPARE(m_win->statusBar()->currentMessage(), v->errorString());
    }

    void corruptFileKeepsTheScene()
    {
        PolyIsoWidget* v = m_win->view();
        QVERIFY(openScene(QStringLiteral("analytic:torus")));
        const QString before = v->source();
        const QVector3D dims = v->gridDimensions();
        const QImage frame = v->grabFramebuffer();
        QTemporaryDir dir;
        // A NRRD header that promises more data than the file has.
        const QString bad = dir.filePath(QStringLiteral("truncated.nrrd"));
        QFile f(bad);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("NRRD0004\ntype: float\ndimension: 3\nsizes: 64 64 64\nencoding: raw\nendian: little\n\n");
        f.write(QByteArray(1000, '\0'));
        f.close();
        m_win->openSource(bad);
        QVERIFY(waitForBuild(v));
        QTRY_VERIFY(!messageBoxes(m_win.get()).isEmpty());
        QMessageBox* box = messageBoxes(m_win.get()).front();
        QVERIFY2(box->text().contains(QStringLiteral("truncated.nrrd")), qPrintable(box->text()));
        QCOMPARE(m_win->lastError(), box->text());
        box->close();
        QCOMPARE(v->source(), before);
        QCOMPARE(v->gridDimensions(), dims);
        QCOMPARE(v->grabFramebuffer(), frame);
    }

    void sceneRoundTrip()
    {
        PolyIsoWidget* v = m_win->view();
        m_win->resize(420, 300); // small frames: PaperMarch on a CPU rasteriser is slow
        m_win->openSource(QStringLiteral("analytic:torus"));
        QVERIFY(waitForBuild(v));
        // Non-default values for every kind of property.
        v->setIsovalue(0.05);
        PolyIsoSurface s1, s2;
        s1.value = 0.02, s1.color = QColor(10, 200, 30, 128), s1.opacity = 0.4;
        s2.value = 0.09, s2.color = QColor(200, 20, 90), s2.opacity = 0.15;
        v->setSurfaces({s1, s2});
        v->setSurfaceColor(QColor(12, 34, 56));
        v->setSurfaceOpacity(0.75);
        v->setSliceEnabled(true);
        v->setSliceAxis(PolyIsoWidget::Axis::X);
        v->setSlicePosition(0.3);
        v->setSliceOpacity(0.6);
        v->setColorMap(PolyIsoWidget::ColorMap::CoolWarm);
        v->setValueWindow(QPointF(0.01, 0.2));
        v->setClipEnabled(true);
        v->setClipMin(QVector3D(0.1f, 0.2f, 0.0f));
        v->setClipMax(QVector3D(0.9f, 1.0f, 0.7f));
        v->setRenderMode(PolyIsoWidget::RenderMode::PaperMarch);
        v->setMaxSteps(150);
        v->setGridResolution(40);
        v->setSmoothing(2.0);
        v->setReconstruction(PolyIsoWidget::Reconstruction::Smooth);
        v->setPointMethod(PolyIsoWidget::PointMethod::Mls);
        v->setPointBand(4.0);
        v->setPointNeighbours(24);
        QVERIFY(waitForBuild(v));
        v->setBackgroundColor(QColor(40, 40, 60));
        v->setLightDirection(QVector3D(1, 1, 1));
        v->setInteractiveScale(0.3);
        v->setRefineDelayMs(300);
        v->camera()->setView(-60.0, 40.0, 2.5, QVector3D(0.1f, 0.0f, -0.2f));
        v->camera()->setProjection(PolyIsoCamera::Projection::Orthographic);
        v->camera()->setFieldOfView(45.0);

        QTemporaryDir dir;
        const QString path = dir.filePath(QStringLiteral("scene.json"));
        QString err;
        QVERIFY2(m_win->saveScene(path, &err), qPrintable(err));
        const QJsonObject saved = m_win->sceneToJson();

        // A fresh window loads it and ends in the same state, property by property.
        MainWindow other;
        other.resize(420, 300);
        other.show();
        QVERIFY(QTest::qWaitForWindowExposed(&other));
        QVERIFY2(other.loadScene(path, &err), qPrintable(err));
        QVERIFY(waitForBuild(other.view()));
        QTRY_COMPARE(other.view()->source(), QStringLiteral("analytic:torus"));
        QTest::qWait(50);
        const QMetaObject& mo = PolyIsoWidget::staticMetaObject;
        int compared = 0;
        for (int i = mo.propertyOffset(); i < mo.propertyCount(); ++i) {
            const QMetaProperty p = mo.property(i);
            if (!p.isWritable())
                continue;
            QCOMPARE(p.read(other.view()), p.read(v));
            ++compared;
        }
        QVERIFY(compared >= 20);
        const QMetaObject& cmo = PolyIsoCamera::staticMetaObject;
        for (int i = cmo.propertyOffset(); i < cmo.propertyCount(); ++i)
            QCOMPARE(cmo.property(i).read(other.view()->camera()), cmo.property(i).read(v->camera()));
        QCOMPARE(other.sceneToJson(), saved);
    }
};

QTEST_MAIN(TestDemo)
#include "tst_demo.moc"
