// Root isolation on the degree-6 ray polynomial: known roots, near-double roots, tangency,
// tiny dips, plateaus; and the sphere tangency cases through the whole tracer.
#include "core/analytic.h"
#include "core/build.h"
#include "core/roots.h"
#include "core/tracer.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cmath>
#include <random>
#include <vector>

using namespace polyiso;
using polyiso::test::addColumns;

namespace {

// Bernstein coefficients of prod (tau - r_i) times `scale`, degree = roots.size() (<= 6).
std::vector<double> fromRoots(const std::vector<double>& roots, double scale = 1.0)
{
    std::vector<double> b{scale};
    for (double r : roots) {
        const int n = int(b.size()) - 1;
        std::vector<double> out(std::size_t(n + 2), 0.0);
        // (tau - r) = -r B0 + (1 - r) B1 ; product of degree n and degree 1.
        for (int i = 0; i <= n; ++i) {
            out[std::size_t(i)] += b[std::size_t(i)] * (-r) * double(n + 1 - i) / double(n + 1);
            out[std::size_t(i + 1)] += b[std::size_t(i)] * (1.0 - r) * double(i + 1) / double(n + 1);
        }
        b = out;
    }
    return b;
}

// Degree-elevate (exact) so every test polynomial runs at the renderer's degree 6.
std::vector<double> elevateTo6(std::vector<double> b)
{
    while (b.size() < 7) {
        const int n = int(b.size()) - 1;
        std::vector<double> e(std::size_t(n + 2));
        e[0] = b[0];
        e[std::size_t(n + 1)] = b[std::size_t(n)];
        for (int i = 1; i <= n; ++i)
            e[std::size_t(i)] = (double(i) * b[std::size_t(i - 1)] + double(n + 1 - i) * b[std::size_t(i)]) / double(n + 1);
        b = e;
    }
    return b;
}

double first(const std::vector<double>& b) { return firstRootBernstein(b.data(), int(b.size()) - 1); }

BuiltGrid sphereGrid(int n)
{
    FieldInput in;
    in.source = std::shared_ptr<const FieldSource>(makeAnalytic("sphere"));
    return buildGrid(in, BuildOptions{n});
}

} // namespace

class TestRoots : public QObject {
    Q_OBJECT
private slots:
    void rayPolynomialMatchesTheSpline()
    {
        std::mt19937 rng(1);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int trial = 0; trial < 500; ++trial) {
            double c[27], b[7];
            for (double& v : c)
                v = 2.0 * u(rng) - 1.0;
            const glm::dvec3 a(u(rng), u(rng), u(rng)), e(u(rng), u(rng), u(rng));
            rayCellBernstein(c, a, e, b);
            for (int k = 0; k < 8; ++k) {
                const double tau = u(rng);
                const double direct = evalCell27(c, a + tau * (e - a));
                QVERIFY(std::abs(evalBernstein(b, 6, tau) - direct) < 1e-13);
            }
        }
    }

    void knownRoots_data()
    {
        addColumns<QVector<double>, double, double>("roots", "expected", "tol");
        QTest::newRow("simple") << QVector<double>{0.37} << 0.37 << 1e-12;
        QTest::newRow("first of three") << QVector<double>{0.8, 0.2, 0.55} << 0.2 << 1e-12;
        QTest::newRow("roots 1e-6 apart") << QVector<double>{0.3 + 1e-6, 0.3} << 0.3 << 1e-9;
        QTest::newRow("six roots") << QVector<double>{0.9, 0.1, 0.3, 0.5, 0.7, 0.05} << 0.05 << 1e-12;
        QTest::newRow("root at the start") << QVector<double>{0.0, 0.6} << 0.0 << 0.0;
        QTest::newRow("double root (tangency)") << QVector<double>{0.4, 0.4} << 0.4 << 1e-6;
        QTest::newRow("outside the interval") << QVector<double>{1.3, -0.2} << -1.0 << 0.0;
    }
    void knownRoots()
    {
        QFETCH(QVector<double>, roots);
        QFETCH(double, expected);
        QFETCH(double, tol);
        const auto b = elevateTo6(fromRoots(std::vector<double>(roots.begin(), roots.end())));
        const double r = first(b);
        if (expected < 0.0)
            QCOMPARE(r, -1.0);
        else
            QVERIFY2(std::abs(r - expected) <= tol, qPrintable(QString::number(r, 'g', 17)));
    }

    void nearTangency()
    {
        // (tau - 0.4)^2 + eps: no root for eps > 0, two roots 0.4 -+ sqrt(-eps) for eps < 0.
        for (double eps : {1e-8, 1e-10, 1e-12}) {
            auto b = elevateTo6(fromRoots({0.4, 0.4}));
            for (double& v : b)
                v += eps; // adding a constant to every Bernstein coefficient adds it to p
            QCOMPARE(first(b), -1.0);
            for (double& v : b)
                v -= 2.0 * eps;
            const double r = first(b);
            QVERIFY2(std::abs(r - (0.4 - std::sqrt(eps))) < 1e-9, qPrintable(QString::number(r, 'g', 17)));
        }
    }

    void dipOverOnePercent()
    {
        // A cell whose 27 coefficients are 1 except the centre one: along the x-ray through the
        // cell centre g < 0 only for |u - 1/2| < 0.005, i.e. 1% of the segment.
        double c[27];
        std::fill(c, c + 27, 1.0);
        const double wStar = 0.75 - 0.005 * 0.005; // w1 at u = 0.495
        c[13] = 1.0 - 1.0 / (0.5625 * wStar);
        double b[7];
        rayCellBernstein(c, {0.0, 0.5, 0.5}, {1.0, 0.5, 0.5}, b);
        const double tau = firstRootBernstein(b, 6);
        QVERIFY2(std::abs(tau - 0.495) < 1e-9, qPrintable(QString::number(tau, 'g', 17)));
        // The control polygon's end values are both positive: only subdivision can find it.
        QVERIFY(b[0] > 0.0 && b[6] > 0.0);
        // Narrower still: 1e-4 of the segment.
        c[13] = 1.0 - 1.0 / (0.5625 * (0.75 - 0.00005 * 0.00005));
        rayCellBernstein(c, {0.0, 0.5, 0.5}, {1.0, 0.5, 0.5}, b);
        QVERIFY(std::abs(firstRootBernstein(b, 6) - 0.49995) < 1e-9);
    }

    void plateauDoesNotHang()
    {
        const double zero[7] = {0, 0, 0, 0, 0, 0, 0};
        QCOMPARE(firstRootBernstein(zero, 6), 0.0);
        const double nan[7] = {std::nan(""), 1, 1, 1, 1, 1, 1};
        QCOMPARE(firstRootBernstein(nan, 6), -1.0);
        // Touching zero at the end only.
        const double endZero[7] = {1, 1, 1, 1, 1, 1, 0};
        QCOMPARE(firstRootBernstein(endZero, 6), 1.0);
        // A whole constant grid at the isovalue: the ray hits at its entry, value = iso.
        SampledField s;
        s.grid = GridSpec{glm::ivec3(4), Box3{glm::dvec3(-1.0), glm::dvec3(1.0)}};
        s.values.assign(64, 0.25f);
        const CoefficientGrid g = CoefficientGrid::fromSamples(s);
        const auto hit = traceFirstHit(g, nullptr, Ray{{0.1, 0.2, 3.0}, {0.0, 0.0, -1.0}}, 0.25);
        QVERIFY(hit);
        QCOMPARE(hit->t, 2.0);
        QVERIFY(std::isfinite(hit->normalWS.x));
    }

    void sphereTangency_data()
    {
        addColumns<double, int>("angle", "n");
        QTest::newRow("x axis, N=32") << 0.0 << 32;
        QTest::newRow("oblique, N=32") << 0.7 << 32;
        QTest::newRow("oblique, N=37") << 2.1 << 37;
        QTest::newRow("oblique, N=128") << 4.0 << 128;
    }
    void sphereTangency()
    {
        // Rays along -z at distance r (1 -+ 1e-6) from the axis: inside tangency hits, outside not.
        QFETCH(double, angle);
        QFETCH(int, n);
        const BuiltGrid b = sphereGrid(n);
        const double r = 0.6;
        for (double rel : {-1e-6, 1e-6}) {
            const double d = r * (1.0 + rel);
            const Ray ray{{d * std::cos(angle), d * std::sin(angle), 1.0}, {0.0, 0.0, -1.0}};
            const auto hit = traceFirstHit(*b.grid, b.pyramid.get(), ray, 0.36);
            if (rel < 0) {
                QVERIFY2(hit.has_value(), "missed a ray 1e-6 inside tangency");
                const double expected = 1.0 - std::sqrt(r * r - d * d);
                QVERIFY(std::abs(hit->t - expected) < 1e-6);
            } else {
                QVERIFY2(!hit.has_value(), "hit a ray 1e-6 outside tangency");
            }
        }
    }

    void cameraInsideTheObject()
    {
        // From the centre of the sphere (g < iso) the first crossing is the exit at radius r.
        const BuiltGrid b = sphereGrid(24);
        std::mt19937 rng(3);
        std::normal_distribution<double> nd;
        for (int i = 0; i < 200; ++i) {
            const glm::dvec3 dir = glm::normalize(glm::dvec3(nd(rng), nd(rng), nd(rng)));
            const auto hit = traceFirstHit(*b.grid, b.pyramid.get(), Ray{glm::dvec3(0.0), dir}, 0.36);
            QVERIFY(hit);
            QVERIFY(std::abs(hit->t - 0.6) < 1e-9);
            QVERIFY(glm::dot(hit->normalWS, dir) > 0.999999);
        }
    }
};

QTEST_APPLESS_MAIN(TestRoots)
#include "tst_roots.moc"
