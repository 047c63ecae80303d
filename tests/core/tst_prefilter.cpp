// Prefilter: interpolation, boundary rule, polynomial reproduction, C1 continuity, convergence,
// tiny/huge values and degenerate volumes.
#include "core/analytic.h"
#include "core/build.h"
#include "../common/datatable.h"

#include <QtTest>

#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <random>

using namespace polyiso;
using polyiso::test::addRows;

namespace {

class LambdaSource : public FieldSource {
public:
    LambdaSource(std::function<double(const glm::dvec3&)> f, Box3 box, bool outside) : m_f(std::move(f)), m_box(box), m_outside(outside) {}
    double value(const glm::dvec3& p) const override { return m_f(p); }
    Box3 domain() const override { return m_box; }
    bool definedOutside() const override { return m_outside; }
    std::string description() const override { return "test"; }

private:
    std::function<double(const glm::dvec3&)> m_f;
    Box3 m_box;
    bool m_outside;
};

CoefficientGrid build(const FieldSource& src, const glm::ivec3& dims)
{
    GridSpec g;
    g.dims = dims;
    g.box = src.domain();
    return CoefficientGrid::fromSamples(sampleSource(src, g));
}

// A smooth non-polynomial field.
double smooth(const glm::dvec3& p) { return std::sin(2.0 * p.x) * std::cos(3.0 * p.y) * std::exp(0.5 * p.z); }

double quadratic(const glm::dvec3& p)
{
    return 0.3 + 0.7 * p.x - 1.1 * p.y + 0.4 * p.z + 0.9 * p.x * p.x - 0.6 * p.x * p.y + 0.5 * p.y * p.z + 1.3 * p.z * p.z
        - 0.2 * p.y * p.y + 0.8 * p.x * p.z;
}

double maxErrorAtRandomPoints(const CoefficientGrid& g, double (*f)(const glm::dvec3&), int count, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Box3 b = g.grid().box;
    double m = 0.0;
    for (int i = 0; i < count; ++i) {
        const glm::dvec3 p = b.lo + glm::dvec3(u(rng), u(rng), u(rng)) * b.extent();
        m = std::max(m, std::abs(g.evalWS(p) - f(p)));
    }
    return m;
}

} // namespace

class TestPrefilter : public QObject {
    Q_OBJECT
private slots:
    void interpolatesCellCentres_data()
    {
        addRows<bool>("analyticFaces", {{"volume (extrapolated faces)", false}, {"analytic (exact faces)", true}});
    }
    void interpolatesCellCentres()
    {
        QFETCH(bool, analyticFaces);
        const LambdaSource src(smooth, Box3{{-1.0, -0.5, -2.0}, {1.5, 0.7, 1.0}}, analyticFaces);
        const glm::ivec3 dims(23, 11, 30); // anisotropic cells and counts
        GridSpec g{dims, src.domain()};
        SampledField s = sampleSource(src, g);
        const CoefficientGrid c = CoefficientGrid::fromSamples(s);
        double worst = 0.0;
        for (int k = 0; k < dims.z; ++k)
            for (int j = 0; j < dims.y; ++j)
                for (int i = 0; i < dims.x; ++i) {
                    const double f = analyticFaces ? s.extendedValues[c.index(i + 1, j + 1, k + 1)] : double(s.at(i, j, k));
                    const double v = c.evalGS(glm::dvec3(i, j, k) + 0.5);
                    worst = std::max(worst, std::abs(v - f) / std::max(std::abs(f), 1e-3));
                }
        QVERIFY2(worst < 1e-6, qPrintable(QString::number(worst)));
    }

    void exactFaceValues()
    {
        // With exact face values the spline equals f on the faces at the face-centre points of
        // the collocation lattice (s = 0 or N on one axis, i + 1/2 on the others).
        const LambdaSource src(smooth, Box3{{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}}, true);
        const CoefficientGrid c = build(src, {12, 9, 14});
        const glm::ivec3 d = c.dims();
        double worst = 0.0;
        for (int j = 0; j < d.y; ++j)
            for (int k = 0; k < d.z; ++k)
                for (double s0 : {0.0, double(d.x)}) {
                    const glm::dvec3 sg(s0, j + 0.5, k + 0.5);
                    worst = std::max(worst, std::abs(c.evalGS(sg) - smooth(c.grid().gridToWorld(sg))));
                }
        QVERIFY2(worst < 1e-12, qPrintable(QString::number(worst)));
    }

    void reproducesQuadratics_data()
    {
        addRows<bool>("analyticFaces", {{"volume", false}, {"analytic", true}});
    }
    void reproducesQuadratics()
    {
        // Both boundary rules reproduce quadratic polynomials exactly on the whole domain.
        QFETCH(bool, analyticFaces);
        const LambdaSource src(quadratic, Box3{{-1.0, -2.0, 0.5}, {2.0, 1.0, 1.5}}, analyticFaces);
        const CoefficientGrid c = build(src, {9, 7, 5});
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        double worst = 0.0, worstGrad = 0.0;
        for (int i = 0; i < 20000; ++i) {
            const glm::dvec3 p = src.domain().lo + glm::dvec3(u(rng), u(rng), u(rng)) * src.domain().extent();
            worst = std::max(worst, std::abs(c.evalWS(p) - quadratic(p)));
            const glm::dvec3 grad(0.7 + 1.8 * p.x - 0.6 * p.y + 0.8 * p.z, -1.1 - 0.6 * p.x + 0.5 * p.z - 0.4 * p.y,
                                  0.4 + 0.5 * p.y + 2.6 * p.z + 0.8 * p.x);
            worstGrad = std::max(worstGrad, glm::length(c.gradWS(p) - grad));
        }
        // Float samples (volume case) limit the accuracy to float rounding of the data, amplified
        // at most ~8x by the face extrapolation and the solve; analytic faces use double samples.
        double fmax = 0.0;
        for (float v : sampleSource(src, c.grid()).values)
            fmax = std::max(fmax, double(std::abs(v)));
        const double tol = analyticFaces ? 1e-11 : 8.0 * fmax * 1.2e-7;
        QVERIFY2(worst < tol, qPrintable(QString::number(worst)));
        QVERIFY2(worstGrad < tol * 20, qPrintable(QString::number(worstGrad)));
    }

    void c1AcrossCellFaces()
    {
        const LambdaSource src(smooth, Box3{{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}}, true);
        const CoefficientGrid c = build(src, {10, 13, 8});
        const glm::ivec3 d = c.dims();
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        double worstV = 0.0, worstG = 0.0;
        for (int n = 0; n < 20000; ++n) {
            const int axis = n % 3;
            glm::dvec3 s(u(rng) * d.x, u(rng) * d.y, u(rng) * d.z);
            s[axis] = 1 + int(u(rng) * (d[axis] - 1)); // an interior face
            // Evaluate from the cell below and the cell above the face explicitly.
            glm::ivec3 below(glm::floor(s)), above = below;
            below[axis] -= 1;
            for (int a = 0; a < 3; ++a)
                if (a != axis) {
                    below[a] = std::min(below[a], d[a] - 1);
                    above[a] = below[a];
                }
            double cb[27], ca[27];
            c.cellCoefficients(below, cb);
            c.cellCoefficients(above, ca);
            const glm::dvec3 ub = s - glm::dvec3(below), ua = s - glm::dvec3(above);
            worstV = std::max(worstV, std::abs(evalCell27(cb, ub) - evalCell27(ca, ua)));
            worstG = std::max(worstG, glm::length(gradCell27<double>(cb, ub) - gradCell27<double>(ca, ua)));
        }
        QVERIFY2(worstV < 1e-13, qPrintable(QString::number(worstV)));
        QVERIFY2(worstG < 1e-12, qPrintable(QString::number(worstG)));
    }

    void convergesAtLeastLikeH27_data()
    {
        addRows<bool>("analyticFaces", {{"volume", false}, {"analytic", true}});
    }
    void convergesAtLeastLikeH27()
    {
        QFETCH(bool, analyticFaces);
        const LambdaSource src(smooth, Box3{{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}}, analyticFaces);
        double errs[4];
        const int ns[4] = {16, 32, 64, 128};
        for (int i = 0; i < 4; ++i)
            errs[i] = maxErrorAtRandomPoints(build(src, glm::ivec3(ns[i])), smooth, 20000, 3);
        const double rate = std::log2(errs[0] / errs[3]) / 3.0;
        qInfo("max error N=16..128: %.3e %.3e %.3e %.3e, rate h^%.2f", errs[0], errs[1], errs[2], errs[3], rate);
        QVERIFY2(rate >= 2.7, qPrintable(QString::number(rate)));
        for (int i = 1; i < 4; ++i)
            QVERIFY(errs[i] < errs[i - 1]);
    }

    void degenerateVolumes()
    {
        // 1x1x1: a constant; 2x2x2: linear data is reproduced by the linear face extrapolation.
        SampledField one;
        one.grid = GridSpec{glm::ivec3(1), Box3{glm::dvec3(0.0), glm::dvec3(1.0)}};
        one.values = {4.5f};
        const CoefficientGrid c1 = CoefficientGrid::fromSamples(one);
        QVERIFY(std::abs(c1.evalGS({0.1, 0.9, 0.5}) - 4.5) < 1e-12);
        QVERIFY(glm::length(c1.gradGS({0.3, 0.2, 0.7})) < 1e-12);

        SampledField two;
        two.grid = GridSpec{glm::ivec3(2), Box3{glm::dvec3(0.0), glm::dvec3(2.0)}};
        for (int k = 0; k < 2; ++k)
            for (int j = 0; j < 2; ++j)
                for (int i = 0; i < 2; ++i)
                    two.values.push_back(float(1.0 + 2.0 * (i + 0.5) - 3.0 * (j + 0.5) + 0.5 * (k + 0.5)));
        const CoefficientGrid c2 = CoefficientGrid::fromSamples(two);
        for (const glm::dvec3 s : {glm::dvec3(0.0), glm::dvec3(2.0), glm::dvec3(0.3, 1.7, 1.1)})
            QVERIFY(std::abs(c2.evalGS(s) - (1.0 + 2.0 * s.x - 3.0 * s.y + 0.5 * s.z)) < 1e-6);
    }

    void hugeAndTinyValues_data()
    {
        addRows<double>("scale", {{"1e30", 1e30}, {"1e-30", 1e-30}, {"denormal 1e-40", 1e-40}});
    }
    void hugeAndTinyValues()
    {
        // Relative accuracy survives any scale that float samples can hold; denormal data
        // stays finite (no NaN/Inf in the coefficients).
        QFETCH(double, scale);
        SampledField s;
        s.grid = GridSpec{glm::ivec3(8, 6, 5), Box3{glm::dvec3(0.0), glm::dvec3(1.0)}};
        for (int k = 0; k < 5; ++k)
            for (int j = 0; j < 6; ++j)
                for (int i = 0; i < 8; ++i)
                    s.values.push_back(float(scale * (2.0 + std::sin(i * 0.7 + j * 0.3 - k * 0.5))));
        const CoefficientGrid c = CoefficientGrid::fromSamples(s);
        for (double v : c.coefficients())
            QVERIFY(std::isfinite(v));
        double worst = 0.0;
        for (int k = 0; k < 5; ++k)
            for (int j = 0; j < 6; ++j)
                for (int i = 0; i < 8; ++i)
                    worst = std::max(worst, std::abs(c.evalGS(glm::dvec3(i, j, k) + 0.5) / double(s.at(i, j, k)) - 1.0));
        // Denormal floats carry only a few significant bits themselves.
        const double tol = scale < 1e-38 ? 1e-6 : 1e-9;
        QVERIFY2(worst < tol, qPrintable(QString::number(worst)));
    }

    void nonFinitePolicy()
    {
        SampledField s;
        s.grid = GridSpec{glm::ivec3(4, 3, 2), Box3{glm::dvec3(0.0), glm::dvec3(1.0)}};
        s.values.assign(24, 1.0f);
        s.values[5] = std::numeric_limits<float>::quiet_NaN();
        s.values[6] = std::numeric_limits<float>::infinity();
        s.values[0] = 7.0f;
        QVERIFY_THROWS_EXCEPTION(InputError, CoefficientGrid::fromSamples(s));
        QCOMPARE(replaceNonFinite(s), std::int64_t(2));
        for (float v : s.values)
            QVERIFY(std::isfinite(v));
        // Index 5 = (1,1,0), nearest finite along x is (0,1,0) = 1 or (2,1,0)... both 1.
        QCOMPARE(s.values[5], 1.0f);
        const CoefficientGrid c = CoefficientGrid::fromSamples(s);
        QVERIFY(std::isfinite(c.evalGS({1.0, 1.0, 1.0})));
    }

    void badGridsAreRejected()
    {
        QVERIFY_THROWS_EXCEPTION(InputError, GridSpec::fromLongestAxis(Box3{glm::dvec3(0.0), glm::dvec3(1.0)}, 0));
        QVERIFY_THROWS_EXCEPTION(InputError, GridSpec::fromLongestAxis(Box3{glm::dvec3(0.0), glm::dvec3(1.0)}, 1000000));
        QVERIFY_THROWS_EXCEPTION(InputError, GridSpec::fromLongestAxis(Box3{glm::dvec3(1.0), glm::dvec3(1.0)}, 16));
        SampledField s;
        s.grid = GridSpec{glm::ivec3(4), Box3{glm::dvec3(0.0), glm::dvec3(1.0)}};
        s.values.assign(10, 0.0f); // lies about its size
        QVERIFY_THROWS_EXCEPTION(InputError, CoefficientGrid::fromSamples(s));
    }

    void nearCubicCells()
    {
        const GridSpec g = GridSpec::fromLongestAxis(Box3{{0.0, 0.0, 0.0}, {181.0, 217.0, 90.5}}, 128);
        QCOMPARE(g.dims.y, 128);
        const glm::dvec3 h = g.cellSizeWS();
        QVERIFY(std::abs(h.x / h.y - 1.0) < 0.02 && std::abs(h.z / h.y - 1.0) < 0.02);
    }

    void cancellationStopsTheBuild()
    {
        struct CancelAfter : Interrupter {
            mutable std::atomic<int> calls{0};
            bool cancelled() const override { return ++calls > 3; }
        } intr;
        const auto src = makeAnalytic("sphere");
        FieldInput in;
        in.source = std::shared_ptr<const FieldSource>(makeAnalytic("sphere"));
        QVERIFY_THROWS_EXCEPTION(BuildCancelled, buildGrid(in, BuildOptions{96}, &intr));
    }

    void progressOnlyRises()
    {
        struct Recorder : Interrupter {
            std::mutex m;
            std::map<std::string, std::vector<double>> seen;
            void progress(const char* stage, double f) override
            {
                std::lock_guard<std::mutex> l(m);
                seen[stage].push_back(f);
            }
        } rec;
        FieldInput in;
        in.source = std::shared_ptr<const FieldSource>(makeAnalytic("torus"));
        buildGrid(in, BuildOptions{48}, &rec);
        for (const char* stage : {"sampling", "prefilter x", "prefilter y", "prefilter z", "bounds"}) {
            const auto& v = rec.seen[stage];
            QVERIFY2(!v.empty(), stage);
            QCOMPARE(v.back(), 1.0);
            for (std::size_t i = 1; i < v.size(); ++i)
                QVERIFY(v[i] >= v[i - 1]);
        }
    }

    void volumeResamplingThroughItsSpline()
    {
        // A volume of a quadratic resampled to another N is still that quadratic.
        const LambdaSource src(quadratic, Box3{{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}}, false);
        auto vol = std::make_shared<SampledField>(sampleSource(src, GridSpec{glm::ivec3(10), src.domain()}));
        FieldInput in;
        in.volume = vol;
        const BuiltGrid b = buildGrid(in, BuildOptions{17});
        QCOMPARE(b.grid->dims(), glm::ivec3(17));
        QVERIFY(maxErrorAtRandomPoints(*b.grid, quadratic, 5000, 5) < 1e-5);
    }
};

QTEST_APPLESS_MAIN(TestPrefilter)
#include "tst_prefilter.moc"
