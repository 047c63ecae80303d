// Resolution from an error target: the chosen N meets the target by its own estimate, the N
// below it does not, the true error against the exact (analytic) field is close to the
// estimate, a quadratic field needs the smallest N, and bad targets are refused.
#include "core/analytic.h"
#include "sparse/resolution.h"

#include <QtTest>

#include <random>

using namespace polyiso;

namespace {
FieldInput analytic(const char* name)
{
    FieldInput in;
    in.source = std::shared_ptr<const FieldSource>(makeAnalytic(name));
    return in;
}
double trueError(const FieldInput& in, int n)
{
    BuildOptions opt;
    opt.cellsLongest = n;
    const BuiltGrid g = buildGrid(in, opt);
    const Box3 box = g.grid->grid().box;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double lo = INFINITY, hi = -INFINITY, worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const glm::dvec3 p = box.lo + glm::dvec3(u(rng), u(rng), u(rng)) * box.extent();
        const double f = in.source->value(p);
        lo = std::min(lo, f), hi = std::max(hi, f);
        worst = std::max(worst, std::abs(f - g.grid->evalWS(p)));
    }
    return worst / (hi - lo);
}
} // namespace

class TestResolution : public QObject {
    Q_OBJECT
private slots:
    void quadraticFieldNeedsTheSmallestN()
    {
        // x^2+y^2+z^2 is reproduced exactly by the quadratic spline at every N.
        const ResolutionChoice c = chooseResolution(analytic("sphere"), 1e-6, 4, 64, 2000);
        QCOMPARE(c.cellsLongest, 4);
        QVERIFY(c.estimatedError < 1e-12);
    }

    void chosenNMeetsTheTarget_data()
    {
        QTest::addColumn<QString>("field");
        QTest::addColumn<double>("target");
        QTest::newRow("torus 1e-2") << "torus" << 1e-2; // sqrt kinks on the z axis: slow convergence
        QTest::newRow("marschner-lobb 2e-2") << "marschner-lobb" << 2e-2;
    }
    void chosenNMeetsTheTarget()
    {
        QFETCH(QString, field);
        QFETCH(double, target);
        const FieldInput in = analytic(field.toLatin1().constData());
        ResolutionChoice c;
        try {
            c = chooseResolution(in, target, 4, 64, 4000);
        } catch (const InputError& ex) {
            QFAIL(ex.what());
        }
        qInfo("%s: N = %d (dims %dx%dx%d), estimate %.3g; tried %d", QTest::currentDataTag(), c.cellsLongest, c.dims.x,
              c.dims.y, c.dims.z, c.estimatedError, int(c.tried.size()));
        QVERIFY(c.estimatedError <= target);
        // Every smaller N tried failed the target.
        bool smallerFailed = false;
        for (const auto& t : c.tried) {
            if (t.first < c.cellsLongest)
                QVERIFY2(t.second > target, qPrintable(QString::number(t.first)));
            smallerFailed = smallerFailed || t.first < c.cellsLongest;
        }
        QVERIFY2(smallerFailed, "the case must need more than the smallest N");
        // The estimate tracks the true error against the exact field (O(h^3): ~8/7 of it).
        const double e = trueError(in, c.cellsLongest);
        QVERIFY2(e <= 2.0 * target && e >= 0.25 * c.estimatedError, qPrintable(QString::number(e)));
    }

    void badTargets()
    {
        QVERIFY_THROWS_EXCEPTION(InputError, chooseResolution(analytic("torus"), 0.0));
        QVERIFY_THROWS_EXCEPTION(InputError, chooseResolution(analytic("torus"), 1.5));
        try {
            chooseResolution(analytic("marschner-lobb"), 1e-9, 4, 8, 500);
            QFAIL("an unreachable target must be refused");
        } catch (const InputError& e) {
            QVERIFY2(QString::fromUtf8(e.what()).contains("not met at N = 8"), e.what());
        }
    }
};

QTEST_APPLESS_MAIN(TestResolution)
#include "tst_resolution.moc"
