// Cell evaluation: analytic gradient, Bernstein bounds and the pyramid contain g, the monomial
// forms agree with the B-spline form, and the local form keeps its digits where the global
// (paper-style) form loses them.
#include "../common/analyticgrid.h"
#include "../common/randompoints.h"
#include "core/analytic.h"
#include "core/bounds.h"
#include "core/build.h"

#include <QtTest>

#include <cmath>
#include <random>

using namespace polyiso;
using polyiso::test::buildAnalytic;

class TestEvaluation : public QObject {
    Q_OBJECT
private slots:
    void gradientMatchesFiniteDifferences()
    {
        const BuiltGrid b = buildAnalytic("marschner-lobb", 24);
        const CoefficientGrid& g = *b.grid;
        double worst = 0.0;
        for (const glm::dvec3& s : polyiso::test::randomPoints(1, 2000, 0.05, 0.95, 24)) {
            const glm::dvec3 grad = g.gradGS(s);
            const double h = 1e-6;
            for (int a = 0; a < 3; ++a) {
                glm::dvec3 sp = s, sm = s;
                sp[a] += h;
                sm[a] -= h;
                const double fd = (g.evalGS(sp) - g.evalGS(sm)) / (2 * h);
                worst = std::max(worst, std::abs(fd - grad[a]));
            }
        }
        QVERIFY2(worst < 1e-6, qPrintable(QString::number(worst)));
    }

    void boundsContainTheSpline_data()
    {
        QTest::addColumn<QString>("field");
        for (const char* f : {"marschner-lobb", "hydrogen", "tangle", "thin-shell"})
            QTest::newRow(f) << QString::fromLatin1(f);
    }
    void boundsContainTheSpline()
    {
        QFETCH(QString, field);
        const BuiltGrid b = buildAnalytic(field.toLatin1().constData(), 40);
        const CoefficientGrid& g = *b.grid;
        const BoundsPyramid& pyr = *b.pyramid;
        int tightCells = 0;
        for (const glm::dvec3& s : polyiso::test::randomPoints(2, 100000, 0.0, 1.0, 40)) {
            glm::dvec3 local;
            const glm::ivec3 cell = g.cellOfGS(s, local);
            const double v = g.evalGS(s);
            const glm::dvec2 cb = g.cellBounds(cell);
            QVERIFY(cb.x <= v && v <= cb.y);
            // The Bernstein bound is never looser than the raw coefficient bound.
            double c[27];
            g.cellCoefficients(cell, c);
            const auto mm = std::minmax_element(c, c + 27);
            QVERIFY(cb.x >= *mm.first && cb.y <= *mm.second);
            if (cb.x > *mm.first || cb.y < *mm.second)
                ++tightCells;
            for (int l = 0; l < int(pyr.levels().size()); ++l) {
                const glm::vec2 r = pyr.brickRangeOfCell(l, cell);
                QVERIFY(double(r.x) <= v && v <= double(r.y));
            }
        }
        QVERIFY(tightCells > 0);
        QCOMPARE(pyr.levels().back().dims, glm::ivec3(1));
        // The coarsest level's range is the whole grid's Bernstein range.
        const glm::vec2 top = pyr.levels().back().minMax[0];
        QVERIFY(double(top.x) <= b.sampleRange.x && double(top.y) >= b.sampleRange.y);
    }

    void monomialFormsAgree()
    {
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (int trial = 0; trial < 200; ++trial) {
            double c[27], m[27], gm[27];
            for (double& v : c)
                v = u(rng);
            cellMonomials27(c, m);
            const glm::ivec3 cell(trial % 7, (trial / 7) % 5, 3), dims(8, 6, 5);
            localToGlobalMonomials(m, cell, dims, gm);
            for (int k = 0; k < 10; ++k) {
                const glm::dvec3 loc(0.5 * (u(rng) + 1.0), 0.5 * (u(rng) + 1.0), 0.5 * (u(rng) + 1.0));
                const double ref = evalCell27(c, loc);
                QVERIFY(std::abs(evalMonomials27(m, loc.x, loc.y, loc.z) - ref) < 1e-13);
                const glm::dvec3 X = (glm::dvec3(cell) + loc) / glm::dvec3(dims);
                QVERIFY(std::abs(evalMonomials27(gm, X.x, X.y, X.z) - ref) < 1e-10);
            }
        }
    }

    void localMonomialsKeepDigitsGlobalLoseThem()
    {
        // Float evaluation (as on the GPU) of the last cell of an N-cell axis, against the
        // double B-spline value. The local form's error is independent of N; the global
        // form's grows like N^2 (cancellation at X ~ 1).
        std::mt19937 rng(4);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        double localErr[4] = {0, 0, 0, 0}, globalErr[4] = {0, 0, 0, 0};
        const int ns[4] = {16, 64, 256, 1024};
        for (int ni = 0; ni < 4; ++ni) {
            const int n = ns[ni];
            for (int trial = 0; trial < 200; ++trial) {
                double c[27], m[27], gm[27];
                for (double& v : c)
                    v = 1.0 + 0.1 * u(rng);
                cellMonomials27(c, m);
                const glm::ivec3 cell(n - 1), dims(n);
                localToGlobalMonomials(m, cell, dims, gm);
                float mf[27], gf[27];
                for (int i = 0; i < 27; ++i)
                    mf[i] = float(m[i]), gf[i] = float(gm[i]);
                for (int k = 0; k < 20; ++k) {
                    const glm::dvec3 loc(u(rng), u(rng), u(rng));
                    const double ref = evalCell27(c, loc);
                    const glm::vec3 lf(loc);
                    const glm::vec3 Xf = (glm::vec3(cell) + lf) / glm::vec3(dims);
                    localErr[ni] = std::max(localErr[ni], std::abs(double(evalMonomials27(mf, lf.x, lf.y, lf.z)) - ref) / std::abs(ref));
                    globalErr[ni] = std::max(globalErr[ni], std::abs(double(evalMonomials27(gf, Xf.x, Xf.y, Xf.z)) - ref) / std::abs(ref));
                }
            }
            qInfo("N=%4d  float relative error: local monomials %.2e, global monomials %.2e", n, localErr[ni], globalErr[ni]);
        }
        for (int ni = 0; ni < 4; ++ni)
            QVERIFY(localErr[ni] < 1e-5);
        QVERIFY(globalErr[3] > 100.0 * globalErr[0]);
        QVERIFY(globalErr[3] > 1e-2);
        QVERIFY(globalErr[1] > 10.0 * localErr[1]);
    }

    void floatAndDoubleEvaluationAgree()
    {
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int trial = 0; trial < 1000; ++trial) {
            double c[27];
            float cf[27];
            for (int i = 0; i < 27; ++i)
                c[i] = u(rng), cf[i] = float(c[i]);
            const glm::dvec3 loc(u(rng), u(rng), u(rng));
            QVERIFY(std::abs(double(evalCell27(cf, glm::vec3(loc))) - evalCell27(c, loc)) < 1e-6);
        }
    }
};

QTEST_APPLESS_MAIN(TestEvaluation)
#include "tst_evaluation.moc"
