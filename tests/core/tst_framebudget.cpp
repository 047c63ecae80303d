// The interactive render-scale policy against hand-computed answers and a simulated drag on a
// known cost model (fixed cost + cost per pixel).
#include "core/framebudget.h"

#include <QtTest>

#include <cmath>
#include <limits>

using namespace polyiso;

namespace {

constexpr double kFull = 1280.0 * 800.0;

// A frame's cost on a machine where the frame has a fixed part and a part per shaded pixel.
struct CostModel {
    double fixedMs, perPixelMs;
    double operator()(double scale, double full = kFull) const { return fixedMs + perPixelMs * scale * scale * full; }
};

} // namespace

class TestFrameBudget : public QObject {
    Q_OBJECT
private slots:
    void fitsALinearCostModel()
    {
        FrameBudget b;
        const CostModel cost{4.0, 1.6e-3};
        for (double s : {1.0, 0.5, 0.25, 0.3, 0.7})
            b.record(s * s * kFull, cost(s));
        QCOMPARE(b.samples(), std::size_t(5));
        for (double s : {0.1, 0.2, 0.6, 1.0})
            QVERIFY2(std::fabs(b.predictMs(s * s * kFull) - cost(s)) < 1e-6 * cost(s), qPrintable(QString::number(s)));
    }

    void oneSizeChargesEverythingToPixels()
    {
        FrameBudget b;
        b.record(1000.0, 10.0);
        b.record(1000.0, 14.0);
        // a = 0, b = mean ms / pixels = 12 / 1000.
        QCOMPARE(b.predictMs(2000.0), 24.0);
        QCOMPARE(b.predictMs(0.0), 0.0);
    }

    void picksTheLargestScaleThatFits()
    {
        FrameBudget b;
        b.setTargetMs(50.0);
        b.setMinScale(0.05);
        const CostModel cost{5.0, 1.6e-3}; // the full frame: 1643 ms
        for (double s : {1.0, 0.25, 0.5})
            b.record(s * s * kFull, cost(s));
        const double s = b.interactiveScale(kFull);
        // Hand-computed: sqrt((50 - 5) / (1.6e-3 * 1024000)) = 0.16577; floor to 1/64: 10/64.
        QCOMPARE(s, 10.0 / 64.0);
        QVERIFY(cost(s) <= 50.0);
        QVERIFY(cost(s + 1.0 / 64.0) > 50.0);
    }

    void respectsTheBounds()
    {
        FrameBudget b;
        b.setMinScale(0.3);
        b.record(kFull, 5000.0); // far too slow for 50 ms at any allowed scale
        QCOMPARE(b.interactiveScale(kFull), 0.3);
        FrameBudget fast;
        fast.record(kFull, 2.0); // the full frame fits: scale 1
        QCOMPARE(fast.interactiveScale(kFull), 1.0);
        // No faster than 1.5x growth per frame from the previous scale.
        QCOMPARE(fast.interactiveScale(kFull, 0.2), std::floor(0.3 * 64.0) / 64.0);
        // A fixed cost above the budget leaves only the smallest scale.
        FrameBudget slowFixed;
        slowFixed.setMinScale(0.1);
        slowFixed.record(kFull, 200.0);
        slowFixed.record(0.25 * kFull, 80.0); // a = 40 ms, b from the two frames
        slowFixed.setTargetMs(30.0);
        QCOMPARE(slowFixed.interactiveScale(kFull), 0.1);
    }

    void aSimulatedDragSettlesWithinTheBudget()
    {
        // The first interactive frame follows a full frame; each frame's cost is measured and
        // fed back, as the widget does. The scale must settle (no oscillation) within the
        // budget and within one quantum of the best scale.
        const CostModel cost{12.0, 1.1e-3};
        FrameBudget b;
        b.setTargetMs(50.0);
        b.setMinScale(0.05);
        b.record(kFull, cost(1.0));
        double s = 0;
        std::vector<double> scales;
        for (int frame = 0; frame < 40; ++frame) {
            s = b.interactiveScale(kFull, s);
            scales.push_back(s);
            b.record(s * s * kFull, cost(s));
        }
        const double best = std::floor(std::sqrt((50.0 - 12.0) / (1.1e-3 * kFull)) * 64.0) / 64.0;
        for (std::size_t i = 20; i < scales.size(); ++i) {
            QCOMPARE(scales[i], scales.back());
            QVERIFY2(cost(scales[i]) <= 50.0 * 1.0001, qPrintable(QString::number(cost(scales[i]))));
        }
        QVERIFY2(std::fabs(scales.back() - best) <= 1.0 / 64.0 + 1e-12,
                 qPrintable(QString("%1 vs %2").arg(scales.back()).arg(best)));
    }

    void refinementLadder()
    {
        FrameBudget b;
        QCOMPARE(b.refinementScales(0.25, kFull), std::vector<double>{1.0}); // nothing measured
        b.record(kFull, 1000.0);                                              // all per pixel
        QCOMPARE(b.refinementScales(1.0, kFull), std::vector<double>{});     // already full
        // From 1/4: the 1/2 step costs exactly a quarter of the full frame, so it is left out.
        QCOMPARE(b.refinementScales(0.25, kFull), std::vector<double>{1.0});
        // From 0.2: 0.4 costs 0.16 of the full frame (kept), 0.8 costs 0.64 (left out).
        const std::vector<double> ladder = b.refinementScales(0.2, kFull);
        QCOMPARE(ladder.size(), std::size_t(2));
        QCOMPARE(ladder[0], 0.4);
        QCOMPARE(ladder[1], 1.0);
        // From 0.05: 0.1, 0.2, 0.4 (0.01, 0.04, 0.16 of the full frame), then 1.
        const std::vector<double> longer = b.refinementScales(0.05, kFull);
        QCOMPARE(longer.size(), std::size_t(4));
        QCOMPARE(longer.back(), 1.0);
    }

    void ignoresBadMeasurementsAndForgets()
    {
        FrameBudget b;
        b.record(std::numeric_limits<double>::quiet_NaN(), 5.0);
        b.record(100.0, std::numeric_limits<double>::infinity());
        b.record(0.0, 5.0);
        b.record(100.0, -1.0);
        QCOMPARE(b.samples(), std::size_t(0));
        QCOMPARE(b.predictMs(100.0), -1.0);
        for (int i = 0; i < 30; ++i)
            b.record(100.0 + i, 1.0);
        QCOMPARE(b.samples(), std::size_t(12)); // a window of the recent frames
        b.reset();
        QCOMPARE(b.samples(), std::size_t(0));
        b.setTargetMs(std::numeric_limits<double>::quiet_NaN());
        QCOMPARE(b.targetMs(), 50.0);
        b.setTargetMs(0.0);
        QCOMPARE(b.targetMs(), 1e-3);
        b.setMinScale(2.0);
        QCOMPARE(b.minScale(), 1.0);
    }
};

QTEST_APPLESS_MAIN(TestFrameBudget)
#include "tst_framebudget.moc"
