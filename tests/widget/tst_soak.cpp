// Soak test of PolyIsoWidget through its public API only (widget/polyiso/*.h): a seeded random
// sequence of operations — sources (analytic, expressions, in-memory volumes, callables, a
// missing file), isovalues, grid sizes, sparse on/off, slices, clip boxes, render modes,
// reparenting between windows, cancels, waits and destruction of the widget in the middle of a
// build — then:
//  - no error (CI runs it under ASan + UBSan, where any report aborts the test, and under TSan);
//  - no leak growth: the heap in use after the second half of the operations is not larger than
//    after the first half (both measured with every build finished and deferred deletes run);
//  - the final frame equals that of a fresh widget given the final state.
// POLYISO_SOAK_OPS sets the number of operations (default 2000), POLYISO_SOAK_SEED the seed.
#include "polyiso/polyisowidget.h"
#include "waitforbuild.h"

#include <QtTest>

#include <QVBoxLayout>

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define POLYISO_SOAK_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define POLYISO_SOAK_ASAN 1
#endif
#ifdef POLYISO_SOAK_ASAN
#include <sanitizer/allocator_interface.h>
#include <sanitizer/lsan_interface.h>
#else
#include <malloc.h>
#endif

namespace {

constexpr int kSize = 64;

std::int64_t heapInUse()
{
#ifdef POLYISO_SOAK_ASAN
    return std::int64_t(__sanitizer_get_current_allocated_bytes());
#else
    return std::int64_t(mallinfo2().uordblks);
#endif
}

int envInt(const char* name, int fallback)
{
    bool ok = false;
    const int v = qEnvironmentVariableIntValue(name, &ok);
    return ok && v > 0 ? v : fallback;
}

/// Every build finished, queued signals delivered, deleteLater()s run.
void settle(PolyIsoWidget& w)
{
    QVERIFY(waitForBuild(w, 5));
    for (int i = 0; i < 3; ++i) {
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        QCoreApplication::processEvents();
    }
}

/// One way of giving a widget data; applied again to the fresh widget at the end.
struct DataOp {
    QString name;
    std::function<void(PolyIsoWidget&)> apply;
};

std::unique_ptr<PolyIsoWidget> newWidget();

/// The heap in use with no widget (what the widget holds depends on its data): the widget is
/// destroyed after its builds finish, the deferred deletes run, the heap is measured, and a new
/// widget in `window` gets the same data.
std::int64_t heapWithoutWidget(std::unique_ptr<PolyIsoWidget>& w, QWidget& window, const DataOp& data)
{
    settle(*w);
    w.reset();
    for (int i = 0; i < 3; ++i) {
        QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
        QCoreApplication::processEvents();
    }
    const std::int64_t bytes = heapInUse();
    w = newWidget();
    w->setParent(&window);
    window.layout()->addWidget(w.get());
    w->show();
    data.apply(*w);
    return bytes;
}

DataOp randomData(std::mt19937& rng)
{
    std::uniform_int_distribution<int> pick(0, 5);
    switch (pick(rng)) {
    case 0:
    case 1: {
        static const char* names[] = {"sphere", "torus", "tangle", "marschner-lobb", "thin-shell"};
        const QString s = QStringLiteral("analytic:") + names[std::uniform_int_distribution<int>(0, 4)(rng)];
        return {s, [s](PolyIsoWidget& w) { w.setSource(s); }};
    }
    case 2: {
        const double a = std::uniform_real_distribution<double>(0.5, 3.0)(rng);
        const QString s = QStringLiteral("expr:x*x+y*y/%1+z*z-0.5@-1,-1,-1,1,1,1").arg(a, 0, 'g', 6);
        return {s, [s](PolyIsoWidget& w) { w.setSource(s); }};
    }
    case 3: {
        const int nx = std::uniform_int_distribution<int>(2, 9)(rng), ny = std::uniform_int_distribution<int>(2, 9)(rng),
                  nz = std::uniform_int_distribution<int>(2, 9)(rng);
        QList<float> v(qsizetype(nx) * ny * nz);
        std::uniform_real_distribution<float> val(-1.0f, 1.0f);
        for (float& f : v)
            f = val(rng);
        const QVector3D spacing(1.0f, 0.5f + float(nx % 3), 1.0f);
        return {QStringLiteral("volume %1x%2x%3").arg(nx).arg(ny).arg(nz),
                [v, nx, ny, nz, spacing](PolyIsoWidget& w) { w.setVolume(v, nx, ny, nz, spacing); }};
    }
    case 4: {
        const double r = std::uniform_real_distribution<double>(0.3, 0.9)(rng);
        return {QStringLiteral("function r=%1").arg(r), [r](PolyIsoWidget& w) {
                    w.setFunction([r](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z) - r; },
                                  QVector3D(-1, -1, -1), QVector3D(1, 1, 1), QStringLiteral("ball"));
                }};
    }
    default:
        // A file that does not exist: an error, the grid on screen stays.
        return {QStringLiteral("missing file"), [](PolyIsoWidget& w) { w.setSource(QStringLiteral("/nonexistent/soak.nrrd")); }};
    }
}

std::unique_ptr<PolyIsoWidget> newWidget()
{
    auto w = std::make_unique<PolyIsoWidget>();
    w->setGridResolution(12); // not 0 (96 cells for analytic sources): many small builds, not a few big ones
    w->setProgressive(false);
    w->resize(kSize, kSize);
    return w;
}

/// The state the final frame depends on, read back through the getters.
struct State {
    int gridResolution = 0;
    bool sparse = false;
    double isovalue = 0;
    bool sliceEnabled = false;
    PolyIsoWidget::Axis sliceAxis{};
    double slicePosition = 0;
    bool clipEnabled = false;
    QVector3D clipMin, clipMax;
    PolyIsoWidget::RenderMode renderMode{};
    int maxSteps = 0;

    static State of(const PolyIsoWidget& w)
    {
        State s;
        s.gridResolution = w.gridResolution();
        s.sparse = w.sparse();
        s.isovalue = w.isovalue();
        s.sliceEnabled = w.sliceEnabled();
        s.sliceAxis = w.sliceAxis();
        s.slicePosition = w.slicePosition();
        s.clipEnabled = w.clipEnabled();
        s.clipMin = w.clipMin();
        s.clipMax = w.clipMax();
        s.renderMode = w.renderMode();
        s.maxSteps = w.maxSteps();
        return s;
    }
    void applyView(PolyIsoWidget& w) const
    {
        w.setIsovalue(isovalue);
        w.setSliceEnabled(sliceEnabled);
        w.setSliceAxis(sliceAxis);
        w.setSlicePosition(slicePosition);
        w.setClipEnabled(clipEnabled);
        w.setClipMin(clipMin);
        w.setClipMax(clipMax);
        w.setRenderMode(renderMode);
        w.setMaxSteps(maxSteps);
    }
};

} // namespace

class TestSoak : public QObject {
    Q_OBJECT
private slots:
    void initTestCase()
    {
        QVERIFY2(qApp->devicePixelRatio() == 1.0, "frames are compared pixel by pixel: device pixel ratio 1");
    }

    void randomOperations()
    {
        const int ops = envInt("POLYISO_SOAK_OPS", 2000);
        const unsigned seed = unsigned(envInt("POLYISO_SOAK_SEED", 20));
        std::mt19937 rng(seed);
        qInfo("%d operations, seed %u", ops, seed);

        // Two windows to reparent the widget between (and the widget on its own, top level).
        QWidget windows[2];
        for (QWidget& win : windows) {
            win.resize(kSize + 20, kSize + 20);
            new QVBoxLayout(&win);
            win.show();
            QVERIFY(QTest::qWaitForWindowExposed(&win));
        }
        auto w = newWidget();
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        DataOp last = {QStringLiteral("analytic:sphere"), [](PolyIsoWidget& v) { v.setSource(QStringLiteral("analytic:sphere")); }};
        last.apply(*w);

        std::int64_t heapHalf = 0;
        int destroyed = 0, reparented = 0, cancels = 0, dataOps = 0;
        std::uniform_int_distribution<int> op(0, 99);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        static const int grids[] = {4, 6, 8, 12, 16, 20};
        QString lastError;
        int previous = -1;
        for (int i = 0; i < ops; ++i) {
            if (w->errorString() != lastError) {
                lastError = w->errorString();
                if (lastError.contains(QLatin1String("GL")))
                    qInfo("after operation %d (kind %d): errorString \"%s\"", i - 1, previous, qPrintable(lastError));
            }
            const int o = op(rng);
            previous = o;
            if (o < 12) { // new data
                last = randomData(rng);
                last.apply(*w);
                ++dataOps;
            } else if (o < 24) {
                w->setIsovalue(-0.6 + 1.2 * unit(rng));
            } else if (o < 32) {
                w->setGridResolution(grids[std::uniform_int_distribution<int>(0, 5)(rng)]);
            } else if (o < 38) {
                w->setSparse(!w->sparse());
            } else if (o < 48) {
                switch (std::uniform_int_distribution<int>(0, 2)(rng)) {
                case 0: w->setSliceEnabled(!w->sliceEnabled()); break;
                case 1: w->setSliceAxis(PolyIsoWidget::Axis(std::uniform_int_distribution<int>(0, 2)(rng))); break;
                default: w->setSlicePosition(unit(rng)); break;
                }
            } else if (o < 53) {
                w->setClipEnabled(!w->clipEnabled());
                w->setClipMin(QVector3D(float(0.4 * unit(rng)), float(0.4 * unit(rng)), 0.0f));
                w->setClipMax(QVector3D(1.0f, float(0.6 + 0.4 * unit(rng)), float(0.6 + 0.4 * unit(rng))));
            } else if (o < 56) {
                w->setRenderMode(PolyIsoWidget::RenderMode(std::uniform_int_distribution<int>(0, 1)(rng)));
            } else if (o < 60) { // reparent: window 0, window 1 or top level
                const int to = std::uniform_int_distribution<int>(0, 2)(rng);
                if (to < 2) {
                    w->setParent(&windows[to]);
                    windows[to].layout()->addWidget(w.get());
                } else {
                    w->setParent(nullptr);
                    w->resize(kSize, kSize);
                }
                w->show();
                ++reparented;
            } else if (o < 66) {
                w->cancelBuild();
                ++cancels;
            } else if (o < 69) { // destroy, mid-build if one runs, and start over
                w.reset();
                w = newWidget();
                w->setParent(&windows[destroyed % 2]);
                windows[destroyed % 2].layout()->addWidget(w.get());
                w->show();
                last.apply(*w);
                ++destroyed;
            } else if (o < 79) {
                QVERIFY2(waitForBuild(*w, 5), "a build did not finish");
            } else if (o < 84) {
                const QImage im = w->renderToImage(QSize(24 + int(16 * unit(rng)), 24));
                QVERIFY2(!im.isNull() || !w->errorString().isEmpty(), "renderToImage failed without an errorString");
            } else {
                QTest::qWait(std::uniform_int_distribution<int>(0, 3)(rng));
            }
            if (i + 1 == ops / 2)
                heapHalf = heapWithoutWidget(w, windows[0], last);
        }
        const std::int64_t heapEnd = heapWithoutWidget(w, windows[0], last);
        qInfo("%d data operations, %d reparentings, %d cancels, %d widgets destroyed", dataOps, reparented, cancels, destroyed);
        qInfo("heap in use after %d operations: %lld bytes, after %d: %lld bytes", ops / 2, (long long)heapHalf, ops,
              (long long)heapEnd);

        // The final state, given to a fresh widget: the same frame. The data goes first (a build of
        // new data sets the isovalue to the source's suggestion), then the rest of the state.
        last.apply(*w); // the grid on screen is the last data (not a cancelled or failed one)
        settle(*w);
        const State s = State::of(*w);
        s.applyView(*w);
        w->setParent(nullptr);
        w->resize(kSize, kSize);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        w->resetView();
        auto fresh = newWidget();
        fresh->setGridResolution(s.gridResolution);
        fresh->setSparse(s.sparse);
        fresh->show();
        QVERIFY(QTest::qWaitForWindowExposed(fresh.get()));
        last.apply(*fresh);
        settle(*fresh);
        s.applyView(*fresh);
        fresh->resetView();
        QVERIFY2(fresh->errorString() == w->errorString(), qPrintable(fresh->errorString() + " / " + w->errorString()));
        const QImage a = w->grabFramebuffer(), b = fresh->grabFramebuffer();
        QCOMPARE(a.size(), QSize(kSize, kSize));
        QCOMPARE(b.size(), a.size());
        if (a != b) {
            QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT));
            a.save(QStringLiteral(POLYISO_TEST_OUT "/soak-final.png"));
            b.save(QStringLiteral(POLYISO_TEST_OUT "/soak-fresh.png"));
        }
        QVERIFY2(a == b, qPrintable(QStringLiteral("final frame of %1 differs from a fresh widget's (test-output/soak-*.png)").arg(last.name)));
        fresh.reset();
        w.reset();

        // No leak growth: the heap after the second half is not larger than after the first half,
        // with a margin for what Qt and the GL driver keep (glyph and shader caches).
        constexpr std::int64_t kMargin = 2 << 20;
        QVERIFY2(heapEnd <= heapHalf + kMargin,
                 qPrintable(QStringLiteral("heap grew by %1 bytes over the second %2 operations").arg(heapEnd - heapHalf).arg(ops - ops / 2)));
#ifdef POLYISO_SOAK_ASAN
        // And no leak so far (LeakSanitizer; the GL and X libraries' own are suppressed in CI).
        QCOMPARE(__lsan_do_recoverable_leak_check(), 0);
#endif
    }
};

QTEST_MAIN(TestSoak)
#include "tst_soak.moc"
