// "expr:" and "analytic:" sources: values against the formulas written in C++, the box syntax,
// thread safety of the muparser source under the core's parallel sampling, and clear errors.
#include "iotest.h"

#include "core/analytic.h"
#include "core/build.h"
#include "io/open.h"

#include <QtTest>

#include <cmath>
#include <random>
#include <thread>

using namespace polyiso;
using namespace polyiso::testio;

namespace {
double tangle(const glm::dvec3& p)
{
    auto q = [](double t) { return t * t * t * t - 5 * t * t; };
    return q(p.x) + q(p.y) + q(p.z) + 11.8;
}
const char* kTangle = "expr:x^4-5*x^2+y^4-5*y^2+z^4-5*z^2+11.8@-3,-3,-3,3,3,3";
} // namespace

class TestIoExpr : public QObject {
    Q_OBJECT
private slots:
    void tangleMatchesFormula()
    {
        const FieldInput in = openInput(kTangle);
        QVERIFY(in.source && !in.volume);
        QCOMPARE(in.source->domain().lo, glm::dvec3(-3));
        QCOMPARE(in.source->domain().hi, glm::dvec3(3));
        QVERIFY(in.source->definedOutside());
        QCOMPARE(in.defaultIsovalue, 0.0);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(-3.5, 3.5);
        for (int n = 0; n < 2000; ++n) {
            const glm::dvec3 p(u(rng), u(rng), u(rng));
            const double want = tangle(p);
            QVERIFY(std::fabs(in.source->value(p) - want) <= 1e-12 * std::max(1.0, std::fabs(want)));
        }
    }

    void radiusVariableAndConstants()
    {
        const FieldInput in = openInput("expr:r - 0.5*pi + sin(x)*0");
        QCOMPARE(in.source->domain().lo, glm::dvec3(-1)); // OpenOptions::exprBox default
        const glm::dvec3 p(0.3, -0.4, 1.2);
        QVERIFY(std::fabs(in.source->value(p) - (glm::length(p) - 0.5 * M_PI)) < 1e-12);
        OpenOptions opt;
        opt.exprBox = Box3{{0, 0, 0}, {2, 3, 4}};
        QCOMPARE(openInput("expr:x*y", opt).source->domain().hi, glm::dvec3(2, 3, 4));
    }

    void parallelEvaluationIsThreadSafe()
    {
        // Many threads on one source at once must give exactly the single-thread values.
        const FieldInput in = openInput(kTangle);
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> u(-3, 3);
        std::vector<glm::dvec3> pts(4000);
        for (auto& p : pts)
            p = glm::dvec3(u(rng), u(rng), u(rng));
        std::vector<double> ref(pts.size());
        for (std::size_t i = 0; i < pts.size(); ++i)
            ref[i] = in.source->value(pts[i]);
        std::atomic<int> mismatches{0};
        std::vector<std::thread> threads;
        for (int t = 0; t < 8; ++t)
            threads.emplace_back([&, t] {
                for (int rep = 0; rep < 5; ++rep)
                    for (std::size_t i = std::size_t(t); i < pts.size(); i += 3)
                        if (in.source->value(pts[i]) != ref[i])
                            ++mismatches;
            });
        for (auto& th : threads)
            th.join();
        QCOMPARE(mismatches.load(), 0);
        // Two sources used alternately on the same threads keep their own parsers.
        const FieldInput other = openInput("expr:x+2*y+3*z");
        QCOMPARE(other.source->value({1, 1, 1}), 6.0);
        QCOMPARE(in.source->value({1, 1, 1}), tangle({1, 1, 1}));
        QCOMPARE(other.source->value({1, 0, 0}), 1.0);
    }

    void parallelSamplingAndSplineReproduceAQuadratic()
    {
        // The core samples the source in parallel; the quadratic spline reproduces a quadratic
        // polynomial exactly (boundary faces use the exact values of the source).
        const FieldInput in = openInput("expr:x^2+0.5*y^2-z^2+x*y-0.25@-1,-2,-1,1,2,3");
        const BuiltGrid b = buildGrid(in, BuildOptions{20});
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> ux(-1, 1), uy(-2, 2), uz(-1, 3);
        double worst = 0;
        for (int n = 0; n < 3000; ++n) {
            const glm::dvec3 p(ux(rng), uy(rng), uz(rng));
            const double want = p.x * p.x + 0.5 * p.y * p.y - p.z * p.z + p.x * p.y - 0.25;
            worst = std::max(worst, std::fabs(b.grid->evalWS(p) - want));
        }
        QVERIFY2(worst < 1e-9, std::to_string(worst).c_str());
    }

    void analyticNames()
    {
        for (const std::string& name : polyiso::analyticNames()) {
            VolumeInfo info;
            const FieldInput in = openInput("analytic:" + name, {}, &info);
            QVERIFY(in.source);
            QCOMPARE(info.format, std::string("analytic"));
            QCOMPARE(in.defaultIsovalue, makeAnalytic(name)->defaultIsovalue());
            QVERIFY(info.valueRange.x < info.valueRange.y);
        }
        const std::string err = openError("analytic:nosuchfield");
        QVERIFY2(err.find("nosuchfield") != std::string::npos && err.find("sphere") != std::string::npos, err.c_str());
    }

    void inspectProbesTheField()
    {
        const VolumeInfo info = inspectInput("expr:x@-1,-1,-1,1,1,1");
        QCOMPARE(info.format, std::string("expression"));
        QCOMPARE(info.dims, glm::ivec3(32));
        QCOMPARE(info.valueRange, glm::dvec2(-1 + 1.0 / 32, 1 - 1.0 / 32)); // probe at cell centres
        QCOMPARE(int(info.histogram.size()), kInfoHistogramBins);
        QVERIFY(formatInfo(info).find("expression") != std::string::npos);
    }

    void nonFiniteExpression()
    {
        // sqrt(x) is NaN for x < 0: inspect warns; the build refuses with a clear error.
        const VolumeInfo info = inspectInput("expr:sqrt(x)");
        bool warned = false;
        for (const auto& w : info.warnings)
            warned = warned || w.find("not finite at 16384 of 32768") != std::string::npos;
        QVERIFY(warned);
        const FieldInput in = openInput("expr:sqrt(x)");
        bool threw = false;
        try {
            buildGrid(in, BuildOptions{8});
        } catch (const InputError& e) {
            threw = std::string(e.what()).find("sqrt(x)") != std::string::npos;
        }
        QVERIFY(threw);
    }

    void badExpressions_data()
    {
        QTest::addColumn<QString>("spec");
        QTest::addColumn<QString>("needle");
        QTest::newRow("syntax") << "expr:x+*y" << "position";
        QTest::newRow("unknown variable") << "expr:x+w" << "w";
        QTest::newRow("unknown function") << "expr:foo(x)" << "foo";
        QTest::newRow("empty") << "expr:" << "empty";
        QTest::newRow("empty with box") << "expr:  @0,0,0,1,1,1" << "empty";
        QTest::newRow("short box") << "expr:x@1,2" << "six numbers";
        QTest::newRow("box not numbers") << "expr:x@a,b,c,d,e,f" << "six numbers";
        QTest::newRow("inverted box") << "expr:x@1,1,1,0,0,0" << "lo < hi";
        QTest::newRow("trailing text") << "expr:x@0,0,0,1,1,1,5" << "unexpected";
        QTest::newRow("two results") << "expr:x,y" << "one value";
        QTest::newRow("unbalanced") << "expr:(x+y" << "position";
    }
    void badExpressions()
    {
        QFETCH(QString, spec);
        QFETCH(QString, needle);
        const std::string err = openError(spec.toStdString());
        QVERIFY2(!err.empty(), "no error");
        QVERIFY2(err.find(spec.toStdString()) == 0, err.c_str()); // names the spec first
        QVERIFY2(err.find(needle.toStdString()) != std::string::npos, err.c_str());
    }
};

QTEST_GUILESS_MAIN(TestIoExpr)
#include "tst_io_expr.moc"
