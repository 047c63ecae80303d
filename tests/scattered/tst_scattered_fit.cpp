// The interpolants against independent answers: exact interpolation of the data (RBF),
// exact reproduction of linear (and, for quadratic bases, quadratic) fields (MLS, PU, RBF),
// accuracy on the hydrogen-like orbital, analytic gradients against finite differences, and
// the hard cases (duplicates, coplanar, collinear, single point, NaN, cancellation).
#include "core/analytic.h"
#include "scattered/ply.h"
#include "scattered/scattered.h"
#include "../common/datatable.h"

#include <QtTest>

#include <fstream>
#include <mutex>
#include <map>
#include <random>

using namespace polyiso;
using polyiso::test::addColumns;
using polyiso::test::addRows;

namespace {

double linearField(const glm::dvec3& p) { return 2.0 + 3.0 * p.x - p.y + 0.5 * p.z; }
double quadraticField(const glm::dvec3& p) { return 1.0 - p.x * p.x + 2.0 * p.y * p.z + 0.3 * p.z * p.z - p.x; }
double smoothField(const glm::dvec3& p) { return std::sin(2.0 * p.x) * std::cos(1.5 * p.y) + 0.5 * std::exp(-p.z * p.z); }

std::vector<glm::dvec3> randomPoints(std::size_t n, const Box3& box, unsigned seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<glm::dvec3> p(n);
    for (auto& q : p)
        q = box.lo + box.extent() * glm::dvec3(u(rng), u(rng), u(rng));
    return p;
}

std::vector<double> valuesOf(const std::vector<glm::dvec3>& p, double (*f)(const glm::dvec3&))
{
    std::vector<double> v(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
        v[i] = f(p[i]);
    return v;
}

Box3 unitBox()
{
    Box3 b;
    b.lo = glm::dvec3(-1.0);
    b.hi = glm::dvec3(1.0);
    return b;
}

PointSet valueSet(const std::vector<glm::dvec3>& p, double (*f)(const glm::dvec3&), const char* name = "test points")
{
    PointSet s;
    s.kind = PointSet::Kind::Values;
    s.positions = p;
    s.values = valuesOf(p, f);
    s.source = name;
    return s;
}

double maxRelDataError(const FieldSource& s, const std::vector<glm::dvec3>& p, const std::vector<double>& v)
{
    double e = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        e = std::max(e, std::abs(s.value(p[i]) - v[i]));
        scale = std::max(scale, std::abs(v[i]));
    }
    return e / scale;
}

// Records progress per stage; checks that it only rises within a stage.
class Recorder : public Interrupter {
public:
    void progress(const char* stage, double f) override
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        double& last = m_last[stage];
        if (f + 1e-12 < last)
            m_fell = true;
        last = std::max(last, f);
    }
    bool fell() const { return m_fell; }
    std::map<std::string, double> last() const { return m_last; }

private:
    std::mutex m_mutex;
    std::map<std::string, double> m_last;
    bool m_fell = false;
};

void expectInputError(const std::function<void()>& fn, const QString& a, const QString& b = QString())
{
    try {
        fn();
        QFAIL("no InputError");
    } catch (const InputError& e) {
        const QString what = QString::fromStdString(e.what());
        QVERIFY2(what.contains(a) && (b.isEmpty() || what.contains(b)), qPrintable(what));
    }
}

} // namespace

class TestScatteredFit : public QObject {
    Q_OBJECT
private slots:
    // RBFs interpolate their data: relative error 1e-8 at the data points.
    void rbfInterpolatesData_data()
    {
        addColumns<int, int, double>("method", "n",
                                     "offTol"); // max error between the data, measured 0.011 / 0.066 / 0.035
        QTest::newRow("thin-plate 800") << int(ScatteredMethod::RbfThinPlate) << 800 << 0.02;
        QTest::newRow("wendland direct 3000") << int(ScatteredMethod::RbfWendland) << 3000 << 0.1;
        QTest::newRow("wendland CG 12000") << int(ScatteredMethod::RbfWendland) << 12000 << 0.06;
    }
    void rbfInterpolatesData()
    {
        QFETCH(int, method);
        QFETCH(int, n);
        QFETCH(double, offTol);
        const auto p = randomPoints(std::size_t(n), unitBox(), 7);
        PointSet s = valueSet(p, smoothField);
        ScatteredOptions opt;
        opt.method = ScatteredMethod(method);
        const auto src = fitScattered(s, opt);
        const double err = maxRelDataError(*src, p, valuesOf(p, smoothField));
        QVERIFY2(err < 1e-8, qPrintable(QStringLiteral("relative data error %1 (%2)").arg(err).arg(
                                  QString::fromStdString(src->stats().detail))));
        // ...and between the data they are a good approximation of the smooth field.
        const auto q = randomPoints(500, Box3{glm::dvec3(-0.8), glm::dvec3(0.8)}, 8);
        double off = 0.0;
        for (const auto& x : q)
            off = std::max(off, std::abs(src->value(x) - smoothField(x)));
        QVERIFY2(off < offTol, qPrintable(QString::number(off)));
    }

    // Linear fields are reproduced exactly by every method (polynomial part, trend, basis).
    void linearReproduction_data()
    {
        addColumns<int, int, int>("method", "basis", "weight");
        QTest::newRow("mls linear wendland") << int(ScatteredMethod::Mls) << 0 << 0;
        QTest::newRow("mls linear gaussian") << int(ScatteredMethod::Mls) << 0 << 1;
        QTest::newRow("mls quadratic wendland") << int(ScatteredMethod::Mls) << 1 << 0;
        QTest::newRow("mls quadratic gaussian") << int(ScatteredMethod::Mls) << 1 << 1;
        QTest::newRow("partition of unity") << int(ScatteredMethod::PartitionOfUnity) << 0 << 0;
        QTest::newRow("thin-plate") << int(ScatteredMethod::RbfThinPlate) << 0 << 0;
        QTest::newRow("wendland") << int(ScatteredMethod::RbfWendland) << 0 << 0;
    }
    void linearReproduction()
    {
        QFETCH(int, method);
        QFETCH(int, basis);
        QFETCH(int, weight);
        const auto p = randomPoints(3000, unitBox(), 11);
        PointSet s = valueSet(p, linearField);
        ScatteredOptions opt;
        opt.method = ScatteredMethod(method);
        opt.mlsBasis = MlsSource::Basis(basis);
        opt.mlsWeight = MlsSource::Weight(weight);
        const auto src = fitScattered(s, opt);
        double err = 0.0;
        for (const auto& x : randomPoints(2000, src->domain(), 12)) // the whole padded domain
            err = std::max(err, std::abs(src->value(x) - linearField(x)));
        QVERIFY2(err < 1e-9 * 6.5, qPrintable(QStringLiteral("max error %1").arg(err))); // |f| <= 6.5 on the box
    }

    // Quadratic bases reproduce quadratic fields exactly.
    void quadraticReproduction()
    {
        const auto p = randomPoints(2000, unitBox(), 13);
        PointSet s = valueSet(p, quadraticField);
        ScatteredOptions opt;
        opt.method = ScatteredMethod::Mls;
        opt.mlsBasis = MlsSource::Basis::Quadratic;
        const auto src = fitScattered(s, opt);
        double err = 0.0;
        for (const auto& x : randomPoints(2000, src->domain(), 14))
            err = std::max(err, std::abs(src->value(x) - quadraticField(x)));
        QVERIFY2(err < 1e-9, qPrintable(QString::number(err)));
        // Linear MLS cannot: the same test must see a real error (the check is not vacuous).
        opt.mlsBasis = MlsSource::Basis::Linear;
        PointSet s2 = valueSet(p, quadraticField);
        const auto lin = fitScattered(s2, opt);
        double errLin = 0.0;
        for (const auto& x : randomPoints(2000, lin->domain(), 14))
            errLin = std::max(errLin, std::abs(lin->value(x) - quadraticField(x)));
        QVERIFY(errLin > 1e-3);
    }

    // Hydrogen-like 3d_z2 orbital (values 0..1) sampled at random points: field error against
    // the exact field at random points, and it shrinks as the points get denser.
    void hydrogenAccuracy_data()
    {
        addColumns<int, double, double>("method", "maxErr20k", "rmsErr20k");
        // Thresholds about 1.5x the measured errors (20k points: max 0.107 / 0.197 / 0.173,
        // rms 0.0046 / 0.0111 / 0.0061; fixed seeds, so the numbers are reproducible).
        QTest::newRow("wendland") << int(ScatteredMethod::RbfWendland) << 0.16 << 0.007;
        QTest::newRow("mls") << int(ScatteredMethod::Mls) << 0.3 << 0.016;
        QTest::newRow("partition of unity") << int(ScatteredMethod::PartitionOfUnity) << 0.26 << 0.009;
    }
    void hydrogenAccuracy()
    {
        QFETCH(int, method);
        QFETCH(double, maxErr20k);
        QFETCH(double, rmsErr20k);
        const auto field = makeAnalytic("hydrogen");
        const Box3 box = field->domain();
        Box3 inner;
        inner.lo = box.center() - 0.4 * box.extent();
        inner.hi = box.center() + 0.4 * box.extent();
        const auto test = randomPoints(4000, inner, 99);
        double rms[2] = {0, 0}, mx[2] = {0, 0};
        const std::size_t counts[2] = {2000, 20000};
        for (int c = 0; c < 2; ++c) {
            PointSet s;
            s.kind = PointSet::Kind::Values;
            s.source = "hydrogen samples";
            s.positions = randomPoints(counts[c], box, 5 + unsigned(c));
            for (const auto& p : s.positions)
                s.values.push_back(field->value(p));
            ScatteredOptions opt;
            opt.method = ScatteredMethod(method);
            const auto src = fitScattered(s, opt);
            for (const auto& x : test) {
                const double e = std::abs(src->value(x) - field->value(x));
                rms[c] += e * e;
                mx[c] = std::max(mx[c], e);
            }
            rms[c] = std::sqrt(rms[c] / double(test.size()));
        }
        qInfo("hydrogen: 2k points max %.3g rms %.3g; 20k points max %.3g rms %.3g", mx[0], rms[0], mx[1], rms[1]);
        QVERIFY2(mx[1] < maxErr20k && rms[1] < rmsErr20k, qPrintable(QStringLiteral("max %1 rms %2").arg(mx[1]).arg(rms[1])));
        QVERIFY2(rms[1] < 0.5 * rms[0], "10x more points must at least halve the rms error");
    }

    void analyticGradients_data()
    {
        addRows<int>("method", {
            {"thin-plate", int(ScatteredMethod::RbfThinPlate)},
            {"wendland", int(ScatteredMethod::RbfWendland)},
            {"partition of unity", int(ScatteredMethod::PartitionOfUnity)}
        });
    }
    void analyticGradients()
    {
        QFETCH(int, method);
        const auto p = randomPoints(1500, unitBox(), 21);
        PointSet s = valueSet(p, smoothField);
        ScatteredOptions opt;
        opt.method = ScatteredMethod(method);
        const auto src = fitScattered(s, opt);
        QVERIFY(src->hasAnalyticGradient());
        const double h = 1e-5;
        for (const auto& x : randomPoints(200, Box3{glm::dvec3(-0.9), glm::dvec3(0.9)}, 22)) {
            const glm::dvec3 g = src->gradient(x);
            glm::dvec3 fd;
            for (int a = 0; a < 3; ++a) {
                glm::dvec3 e(0.0);
                e[a] = h;
                fd[a] = (src->value(x + e) - src->value(x - e)) / (2 * h);
            }
            QVERIFY2(glm::length(g - fd) < 1e-5 * std::max(1.0, glm::length(fd)),
                     qPrintable(QStringLiteral("|g - fd| = %1").arg(glm::length(g - fd))));
        }
    }

    void duplicatesAreMerged()
    {
        auto p = randomPoints(300, unitBox(), 31);
        PointSet s = valueSet(p, smoothField);
        // The same position three times with different values: an RBF cannot interpolate that.
        s.positions.push_back(p[10]);
        s.values.push_back(s.values[10] + 1.0);
        s.positions.push_back(p[10]);
        s.values.push_back(s.values[10] + 2.0);
        const double expected = s.values[10] + 1.0; // the mean of v, v+1, v+2
        ScatteredOptions opt;
        opt.method = ScatteredMethod::RbfThinPlate;
        const auto src = fitScattered(s, opt);
        QCOMPARE(s.size(), std::size_t(300));
        QVERIFY(std::abs(src->value(p[10]) - expected) < 1e-8);
        QVERIFY2(QString::fromStdString(src->description()).contains("merged 2 duplicate points"),
                 src->description().c_str());
    }

    void degenerateSetsGiveClearErrors()
    {
        // All coplanar (values): a 3D field is not determined.
        auto p = randomPoints(500, unitBox(), 41);
        for (auto& q : p)
            q.z = 0.3 * q.x - 0.2 * q.y + 0.1;
        for (auto m : {ScatteredMethod::Auto, ScatteredMethod::RbfWendland, ScatteredMethod::Mls,
                       ScatteredMethod::PartitionOfUnity}) {
            PointSet s = valueSet(p, smoothField, "plane.xyz");
            ScatteredOptions opt;
            opt.method = m;
            expectInputError([&] { fitScattered(s, opt); }, "plane.xyz: all 500 points lie in one plane");
        }
        // Collinear.
        auto l = p;
        for (std::size_t i = 0; i < l.size(); ++i)
            l[i] = glm::dvec3(1.0, 2.0, 3.0) * double(i);
        PointSet line = valueSet(l, smoothField, "line.xyz");
        expectInputError([&] { fitScattered(line, {}); }, "line.xyz: all 500 points lie on one line");
        // A single point, and the same point many times.
        PointSet one = valueSet({glm::dvec3(0.5)}, smoothField, "one.xyz");
        expectInputError([&] { fitScattered(one, {}); }, "one.xyz: 1 point cannot define a 3D field");
        PointSet same = valueSet(std::vector<glm::dvec3>(50, glm::dvec3(0.5)), smoothField, "same.xyz");
        expectInputError([&] { fitScattered(same, {}); }, "same.xyz: only 1 distinct point after merging");
        // NaN coordinates.
        PointSet nan = valueSet(randomPoints(50, unitBox(), 42), smoothField, "nan.xyz");
        nan.positions[17].x = std::nan("");
        expectInputError([&] { fitScattered(nan, {}); }, "nan.xyz: point 18 has a coordinate that is not a finite number");
        // Oriented points on one line: no surface.
        PointSet ol;
        ol.kind = PointSet::Kind::Oriented;
        ol.source = "line.pwn";
        for (int i = 0; i < 20; ++i) {
            ol.positions.emplace_back(i, 0, 0);
            ol.normals.emplace_back(0, 0, 1);
        }
        expectInputError([&] { fitScattered(ol, {}); }, "line.pwn: all 20 oriented points lie on one line");
        // A Wendland support that would make the sparse matrix dense is refused up front.
        PointSet many = valueSet(randomPoints(30000, unitBox(), 44), smoothField, "many.xyz");
        ScatteredOptions wide;
        wide.method = ScatteredMethod::RbfWendland;
        wide.supportRadius = 10.0;
        expectInputError([&] { fitScattered(many, wide); }, "many.xyz: Wendland RBF: support radius", "choose a smaller radius");
        // The dense thin-plate spline has a size limit.
        PointSet big = valueSet(randomPoints(ThinPlateRbf::kMaxPoints + 1, unitBox(), 43), smoothField, "big.xyz");
        ScatteredOptions tp;
        tp.method = ScatteredMethod::RbfThinPlate;
        expectInputError([&] { fitScattered(big, tp); }, "big.xyz: thin-plate spline", "more than the dense solve allows");
    }

    void nanInFileNamesFileAndLine()
    {
        const QString dir = QStringLiteral(POLYISO_TEST_OUT) + "/scattered";
        QDir().mkpath(dir);
        const std::string path = (dir + "/nan.xyz").toStdString();
        {
            std::ofstream f(path);
            f << "0 0 0 1\n1 0 0 1\n0 1 nan 1\n0 0 1 1\n";
        }
        expectInputError([&] { openScattered(path); }, QString::fromStdString(path) + ": line 3: field 3 is not a finite number");
    }

    // Coplanar oriented points are a flat surface: every method reconstructs the plane with
    // signed distance close to the offset along the normal.
    void coplanarOrientedIsAPlane_data()
    {
        addRows<int>("method", {
            {"auto (thin-plate)", int(ScatteredMethod::Auto)},
            {"mls", int(ScatteredMethod::Mls)},
            {"partition of unity", int(ScatteredMethod::PartitionOfUnity)},
            {"wendland", int(ScatteredMethod::RbfWendland)}
        });
    }
    void coplanarOrientedIsAPlane()
    {
        QFETCH(int, method);
        PointSet s;
        s.kind = PointSet::Kind::Oriented;
        s.source = "plane.pwn";
        const glm::dvec3 n = glm::normalize(glm::dvec3(0.2, -0.3, 1.0));
        const glm::dvec3 u = glm::normalize(glm::cross(n, glm::dvec3(1, 0, 0))), v = glm::cross(n, u);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> d(-1.0, 1.0);
        for (int i = 0; i < 600; ++i) {
            s.positions.push_back(d(rng) * u + d(rng) * v);
            s.normals.push_back(n);
        }
        ScatteredOptions opt;
        opt.method = ScatteredMethod(method);
        // The method's own field (the data band, on by default, makes the field "outside"
        // beyond ~1.7 point spacings, here ~0.07: tested in tst_scattered_quality).
        opt.band = -1.0;
        const auto src = fitScattered(s, opt);
        QCOMPARE(src->defaultIsovalue(), 0.0);
        QVERIFY(src->domain().valid());
        for (double t : {-0.05, -0.01, 0.0, 0.01, 0.05})
            for (int i = 0; i < 20; ++i) {
                const glm::dvec3 x = 0.6 * d(rng) * u + 0.6 * d(rng) * v + t * n;
                QVERIFY2(std::abs(src->value(x) - t) < 2e-3,
                         qPrintable(QStringLiteral("t = %1: f = %2").arg(t).arg(src->value(x))));
            }
    }

    void cancellationAndProgress()
    {
        PointSet s = valueSet(randomPoints(8000, unitBox(), 51), smoothField);
        for (auto m : {ScatteredMethod::RbfWendland, ScatteredMethod::PartitionOfUnity, ScatteredMethod::RbfThinPlate}) {
            CancelFlag cancel;
            cancel.cancel();
            PointSet copy = m == ScatteredMethod::RbfThinPlate ? valueSet(randomPoints(1000, unitBox(), 52), smoothField) : s;
            ScatteredOptions opt;
            opt.method = m;
            bool thrown = false;
            try {
                fitScattered(copy, opt, &cancel);
            } catch (const BuildCancelled&) {
                thrown = true;
            }
            QVERIFY2(thrown, methodName(m));
        }
        Recorder rec;
        ScatteredOptions opt;
        opt.method = ScatteredMethod::RbfWendland; // 8000 > direct limit: conjugate gradients
        PointSet copy = s;
        fitScattered(copy, opt, &rec);
        QVERIFY(!rec.fell());
        int solves = 0;
        for (const auto& [stage, last] : rec.last()) {
            QVERIFY2(last == 1.0, stage.c_str()); // every stage finishes
            solves += QString::fromStdString(stage).endsWith("solve") ? 1 : 0;
        }
        QCOMPARE(solves, 2); // two levels: 8000 points and 1000
    }

    void methodNames()
    {
        for (auto m : {ScatteredMethod::Auto, ScatteredMethod::RbfWendland, ScatteredMethod::RbfThinPlate, ScatteredMethod::Mls,
                       ScatteredMethod::PartitionOfUnity})
            QCOMPARE(parseScatteredMethod(methodName(m)), m);
        expectInputError([] { parseScatteredMethod("kriging"); }, "unknown scattered-data method 'kriging'");
    }

    // Values through a PLY file: the file path reaches the field description, isovalue is the
    // midpoint of the value range, the domain pads the bounding box by 2% of the largest extent.
    void openScatteredFromPly()
    {
        const auto p = randomPoints(400, Box3{glm::dvec3(0, 0, 0), glm::dvec3(2, 1, 1)}, 61);
        PointSet s = valueSet(p, linearField);
        const QString dir = QStringLiteral(POLYISO_TEST_OUT) + "/scattered";
        QDir().mkpath(dir);
        const std::string path = (dir + "/values.ply").toStdString();
        {
            std::ofstream f(path, std::ios::binary);
            f << writePly(s, PlyHeader::Format::BinaryLittleEndian);
        }
        const FieldInput in = openScattered(path);
        QVERIFY(in.source);
        QVERIFY(QString::fromStdString(in.description).contains("scattered:values.ply (400 points with values, thin-plate"));
        const auto mm = std::minmax_element(s.values.begin(), s.values.end());
        QCOMPARE(in.defaultIsovalue, 0.5 * (*mm.first + *mm.second));
        const Box3 b = s.bounds();
        const double m = 0.02 * (b.hi.x - b.lo.x);
        QVERIFY(std::abs(in.domain().lo.x - (b.lo.x - m)) < 1e-12 && std::abs(in.domain().hi.z - (b.hi.z + m)) < 1e-12);
        QVERIFY(std::abs(in.source->value(glm::dvec3(1.0, 0.5, 0.5)) - linearField(glm::dvec3(1.0, 0.5, 0.5))) < 1e-9);
    }
};

QTEST_APPLESS_MAIN(TestScatteredFit)
#include "tst_scattered_fit.moc"
