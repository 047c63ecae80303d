// Right surfaces from point clouds, against independent answers: the data band
// keeps an open scan open and the field outside beyond it; the partition of unity invents no
// zero set far from the data; ray-parity orientation repairs whole faces that point inward
// (cube.pwn, checked against the box's true outward normals); robust MLS keeps a cube's edges
// sharp and ignores outliers; Auto keeps the better of its candidates and reports it.
#include "../common/boxnormals.h"
#include "scattered/scattered.h"
#include "../common/datatable.h"
#include "../common/inputerror.h"

#include <QtTest>

#include <cmath>
#include <random>

using namespace polyiso;
using polyiso::test::addColumns;
using polyiso::test::addRows;
using polyiso::test::inputErrorOf;

namespace {

std::string dataFile(const char* name) { return std::string(POLYISO_TEST_DATA) + "/points/" + name; }

// Fibonacci points on the unit sphere with z >= zMin (zMin = -1: the whole sphere), outward normals.
PointSet spherePoints(int n, double zMin, const char* name)
{
    PointSet s;
    s.kind = PointSet::Kind::Oriented;
    s.source = name;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / n;
        if (z < zMin)
            continue;
        const double r = std::sqrt(1.0 - z * z), a = golden * i;
        const glm::dvec3 p(r * std::cos(a), r * std::sin(a), z);
        s.positions.push_back(p);
        s.normals.push_back(p);
    }
    return s;
}

// Points on the surface of the cube [-0.5, 0.5]^3 on a jittered lattice, exact face normals.
PointSet cubePoints(int perEdge, unsigned seed)
{
    PointSet s;
    s.kind = PointSet::Kind::Oriented;
    s.source = "synthetic cube";
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jit(-0.3, 0.3);
    for (int axis = 0; axis < 3; ++axis)
        for (int side = -1; side <= 1; side += 2)
            for (int i = 0; i < perEdge; ++i)
                for (int j = 0; j < perEdge; ++j) {
                    glm::dvec3 p, n(0.0);
                    const double u = std::clamp((i + 0.5 + jit(rng)) / perEdge - 0.5, -0.5, 0.5);
                    const double v = std::clamp((j + 0.5 + jit(rng)) / perEdge - 0.5, -0.5, 0.5);
                    p[axis] = 0.5 * side;
                    p[(axis + 1) % 3] = u;
                    p[(axis + 2) % 3] = v;
                    n[axis] = side;
                    s.positions.push_back(p);
                    s.normals.push_back(n);
                }
    return s;
}

double nearestDistance(const PointIndex& index, const glm::dvec3& p)
{
    std::uint32_t j = 0;
    double d2 = 0.0;
    index.knn(p, 1, &j, &d2);
    return std::sqrt(d2);
}

// Sign changes of `f` along the edges of an n^3 lattice over `box`: the largest distance from a
// crossing (the edge's midpoint) to the nearest data point, and how many crossings there are.
struct Crossings {
    int count = 0;
    double farthest = 0.0;
};
Crossings latticeCrossings(const FieldSource& f, const Box3& box, int n, const PointIndex& data, double* farShare = nullptr,
                           double farLimit = 0.0)
{
    std::vector<double> v(std::size_t(n) * n * n);
    auto at = [&](int i, int j, int k) { return box.lo + box.extent() * (glm::dvec3(i, j, k) + 0.5) / double(n); };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v[std::size_t(i + n * (j + n * k))] = f.value(at(i, j, k));
    Crossings c;
    int far = 0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (int a = 0; a < 3; ++a) {
                    glm::ivec3 q(i, j, k);
                    q[a] += 1;
                    if (q[a] >= n)
                        continue;
                    const double v0 = v[std::size_t(i + n * (j + n * k))], v1 = v[std::size_t(q.x + n * (q.y + n * q.z))];
                    if ((v0 < 0.0) == (v1 < 0.0))
                        continue;
                    ++c.count;
                    const double d = nearestDistance(data, 0.5 * (at(i, j, k) + at(q.x, q.y, q.z)));
                    c.farthest = std::max(c.farthest, d);
                    far += d > farLimit ? 1 : 0;
                }
    if (farShare)
        *farShare = c.count ? double(far) / double(c.count) : 0.0;
    return c;
}

// Where the zero set crosses the segment a -> b (first sign change, bisected), as a fraction.
double firstCrossing(const FieldSource& f, const glm::dvec3& a, const glm::dvec3& b, int steps = 400)
{
    double prev = f.value(a);
    for (int s = 1; s <= steps; ++s) {
        const double t = double(s) / steps;
        const double cur = f.value(a + t * (b - a));
        if ((prev < 0.0) != (cur < 0.0)) {
            double lo = double(s - 1) / steps, hi = t;
            for (int it = 0; it < 40; ++it) {
                const double mid = 0.5 * (lo + hi);
                ((f.value(a + mid * (b - a)) < 0.0) == (prev < 0.0) ? lo : hi) = mid;
            }
            return 0.5 * (lo + hi);
        }
        prev = cur;
    }
    return -1.0;
}

} // namespace

class TestScatteredQuality : public QObject {
    Q_OBJECT
private slots:
    // An open hemisphere scan (z >= 0, the back missing): with the band, every method's field is
    // outside wherever the data are farther than the band, so the scan stays open (no lid over
    // z = 0, nothing spilling to the domain box), and every crossing lies within the band.
    void openScanStaysOpen_data()
    {
        addRows<int>("method", {
            {"auto", int(ScatteredMethod::Auto)},
            {"mls", int(ScatteredMethod::Mls)},
            {"pu", int(ScatteredMethod::PartitionOfUnity)},
            {"wendland", int(ScatteredMethod::RbfWendland)}
        });
    }
    void openScanStaysOpen()
    {
        QFETCH(int, method);
        PointSet set = spherePoints(8000, 0.0, "hemisphere.xyz");
        const PointIndex data(set.positions);
        ScatteredOptions opt;
        opt.method = ScatteredMethod(method);
        const auto fit = fitScattered(set, opt);
        const auto* banded = dynamic_cast<const BandedSource*>(fit.get());
        QVERIFY(banded);
        const double h = banded->spacing(), band = banded->band() * h;
        QCOMPARE(banded->band(), kDefaultBand);
        QVERIFY2(std::abs(h - medianSpacing(set.positions)) < 1e-12, "spacing is the median nearest-neighbour distance");
        // Beyond the band the field is outside: the fit is clamped beyond one band (the local
        // rescaling is 1 on this even sampling), and the side it is clamped to follows the data's
        // tangent planes within the side grid's cells (half a band, blurred over one more), so
        // everything farther than two bands is outside.
        std::mt19937 rng(5);
        const Box3 box = fit->domain();
        std::uniform_real_distribution<double> u(0.0, 1.0);
        int tested = 0;
        for (int i = 0; i < 4000; ++i) {
            const glm::dvec3 p = box.lo + box.extent() * glm::dvec3(u(rng), u(rng), u(rng));
            if (nearestDistance(data, p) <= 2.0 * band)
                continue;
            ++tested;
            QVERIFY2(fit->value(p) > 0.0, qPrintable(QStringLiteral("inside at (%1, %2, %3)").arg(p.x).arg(p.y).arg(p.z)));
        }
        QVERIFY(tested > 500);
        // The open side: along the axis below the rim no crossing at all; the first crossing
        // from above is the dome at z = 1.
        QCOMPARE(firstCrossing(*fit, {0, 0, -1.05}, {0, 0, 0.5}), -1.0);
        const double top = firstCrossing(*fit, {0, 0, 1.1}, {0, 0, 0.0});
        QVERIFY(top > 0.0);
        QVERIFY2(std::abs(1.1 - 1.1 * top - 1.0) < 0.02, qPrintable(QString::number(1.1 - 1.1 * top)));
        // Every crossing of a 48^3 lattice lies within the band of the data.
        const Crossings c = latticeCrossings(*fit, box, 48, data);
        qInfo("%s: h %.4f, band %.3f; %d lattice crossings, farthest %.3f from the data (%.2f h)", methodName(opt.method), h,
              band, c.count, c.farthest, c.farthest / h);
        QVERIFY(c.count > 1000);
        QVERIFY2(c.farthest < band + 2.0 * h, qPrintable(QString::number(c.farthest / h)));
    }

    // A hole smaller than the band closes smoothly; one larger than the band stays open, and
    // then the inside is outside too (the flood fill of the band's side grid gets in).
    void holesCloseOnlyBelowTheBand()
    {
        PointSet full = spherePoints(20000, -1.0, "sphere");
        const double h = medianSpacing(full.positions);
        auto withHole = [&](double radius) {
            PointSet s;
            s.kind = PointSet::Kind::Oriented;
            s.source = "sphere with a hole";
            for (std::size_t i = 0; i < full.size(); ++i)
                if (glm::length(full.positions[i] - glm::dvec3(0, 0, 1)) > radius) {
                    s.positions.push_back(full.positions[i]);
                    s.normals.push_back(full.normals[i]);
                }
            return s;
        };
        ScatteredOptions opt;
        opt.method = ScatteredMethod::Mls;
        PointSet small = withHole(1.0 * h * kDefaultBand / 2.0);
        PointSet large = withHole(3.0 * h * kDefaultBand);
        const auto fs = fitScattered(small, opt), fl = fitScattered(large, opt);
        // Through the hole's centre along the axis: the small hole has a surface near z = 1, the
        // large one has none there (the ray meets the far side at z = -1 first).
        const double ts = firstCrossing(*fs, {0, 0, 1.2}, {0, 0, -1.2}), tl = firstCrossing(*fl, {0, 0, 1.2}, {0, 0, -1.2});
        const double zs = 1.2 - 2.4 * ts, zl = 1.2 - 2.4 * tl;
        qInfo("h %.4f: small hole (r %.3f) closes at z %.4f; large hole (r %.3f): first crossing at z %.4f", h,
              1.0 * h * kDefaultBand / 2.0, zs, 3.0 * h * kDefaultBand, zl);
        QVERIFY(std::abs(zs - 1.0) < 2.0 * h);
        QVERIFY(zl < 1.0 - 3.0 * h);
        // Far from the data inside: the closed sphere is solid (inside, no inner shell a band
        // below its surface), the one with the wide hole is open (outside).
        const auto* bs = dynamic_cast<const BandedSource*>(fs.get());
        QVERIFY(bs && bs->enclosedCells() > 0);
        QVERIFY(fs->value(glm::dvec3(0.0)) < 0.0);
        QVERIFY(fs->value(glm::dvec3(0.0, 0.0, 0.7)) < 0.0);
        QVERIFY(fl->value(glm::dvec3(0.0)) > 0.0);
        QCOMPARE(dynamic_cast<const BandedSource*>(fl.get())->enclosedCells(), std::size_t(0));
    }

    // The partition of unity on its own (band off) puts no zero set far from the data: on the
    // scanned kitten and the sphere, the lattice crossings farther than 4 spacings are a small
    // share (the old PU: sheets and blobs across the domain).
    void partitionOfUnityInventsNoFarZeroSet_data()
    {
        addColumns<QString, double>("file", "maxShare");
        QTest::newRow("kitten") << QStringLiteral("kitten.xyz") << 0.03;
        QTest::newRow("sphere") << QStringLiteral("sphere_20k_normal.xyz") << 0.01;
    }
    void partitionOfUnityInventsNoFarZeroSet()
    {
        QFETCH(QString, file);
        QFETCH(double, maxShare);
        PointSet set = readPointSet(dataFile(file.toStdString().c_str()));
        ScatteredOptions opt;
        opt.method = ScatteredMethod::PartitionOfUnity;
        opt.band = -1.0;
        const auto fit = fitScattered(set, opt);
        QVERIFY(!dynamic_cast<const BandedSource*>(fit.get()));
        const double h = medianSpacing(set.positions);
        const PointIndex data(set.positions);
        double share = 0.0;
        const Crossings c = latticeCrossings(*fit, fit->domain(), 40, data, &share, 4.0 * h);
        qInfo("%s PU without band: %d crossings, %.2f%% farther than 4 h (farthest %.1f h)", qPrintable(file), c.count,
              100.0 * share, c.farthest / h);
        QVERIFY(c.count > 100);
        QVERIFY2(share <= maxShare, qPrintable(QString::number(share)));
    }

    // cube.pwn: three whole faces point inward in the file, each consistent with its
    // neighbours. The ray-parity repair alone (no MST) must turn every normal on the six faces
    // of the bounding box to the box's true outward normal, and say what it flipped.
    void cubeFacesAreTurnedOutward()
    {
        const polyiso::test::BoxScan cube(dataFile("cube.pwn"));
        PointSet set = cube.points;
        std::size_t onFaces = 0;
        const double before = cube.outward(set, onFaces);
        const GlobalOrientation g = repairGlobalOrientation(set);
        const double after = cube.outward(set, onFaces);
        qInfo("cube.pwn: %zu points on the box faces, outward %.1f%% -> %.2f%%; %s", onFaces, 100 * before, 100 * after,
              g.summary.c_str());
        QVERIFY(onFaces > 25000);
        QVERIFY(before < 0.6);
        QVERIFY(after > 0.995);
        QVERIFY(g.flippedPatches >= 3);
        QVERIFY(QString::fromStdString(g.summary).contains("pointed inward and were flipped"));
        // Through fitScattered the description says it.
        PointSet again = readPointSet(dataFile("cube.pwn"));
        ScatteredOptions opt;
        opt.method = ScatteredMethod::Mls;
        const auto fit = fitScattered(again, opt);
        QVERIFY(cube.outward(again, onFaces) > 0.995);
        QVERIFY2(QString::fromStdString(fit->description()).contains("normals re-oriented"), fit->description().c_str());
    }

    // Parity leaves correct and open data alone: a consistently oriented sphere and an open
    // hemisphere (both rays even: undecided) flip nothing; a sphere whose upper cap points
    // inward gets exactly that cap flipped.
    void parityLeavesGoodDataAlone()
    {
        PointSet sphere = spherePoints(6000, -1.0, "sphere");
        QCOMPARE(repairGlobalOrientation(sphere).flippedPoints, std::size_t(0));
        PointSet half = spherePoints(6000, 0.0, "hemisphere");
        QCOMPARE(repairGlobalOrientation(half).flippedPoints, std::size_t(0));
        // A cap separated by a band without points, all its normals inward.
        PointSet capped;
        capped.kind = PointSet::Kind::Oriented;
        capped.source = "capped";
        std::size_t cap = 0;
        for (std::size_t i = 0; i < sphere.size(); ++i) {
            const double z = sphere.positions[i].z;
            capped.positions.push_back(sphere.positions[i]);
            capped.normals.push_back(z > 0.6 ? -sphere.normals[i] : sphere.normals[i]);
            cap += z > 0.6 ? 1 : 0;
        }
        const GlobalOrientation g = repairGlobalOrientation(capped);
        QCOMPARE(g.flippedPoints, cap);
        for (std::size_t i = 0; i < capped.size(); ++i)
            QVERIFY(glm::dot(capped.normals[i], capped.positions[i]) > 0.0);
    }

    // Robust MLS keeps a cube's edges sharp: along the bisector of an edge the zero set lies
    // within 0.5 spacings of the true edge (plain MLS of tangent planes rounds it off by more),
    // and 2% outliers with random normals move the flat faces by less than 0.3 spacings.
    void robustMlsKeepsEdgesSharp()
    {
        PointSet cube = cubePoints(60, 3);
        const double h = medianSpacing(cube.positions);
        MlsSource::Options plainOpt, robustOpt;
        robustOpt.robust = true;
        const MlsSource plain(cube.positions, cube.normals, plainOpt), robust(cube.positions, cube.normals, robustOpt);
        // Across face x = 0.5 at distances e from its edge with face y = 0.5: where the zero set
        // crosses the line (0.5 + t, 0.5 - e, 0.1). The tangent planes of the other face pull the
        // plain MLS outwards there (a bulge along every convex edge); robust weights drop them.
        auto bulge = [&](const FieldSource& f) {
            double worst = 0.0;
            for (double e : {0.25, 0.5, 1.0, 2.0, 3.0}) {
                const glm::dvec3 a(0.5 + 0.1, 0.5 - e * h, 0.1), b(0.5 - 0.1, 0.5 - e * h, 0.1);
                const double t = firstCrossing(f, a, b);
                worst = std::max(worst, std::abs(0.1 - 0.2 * t));
            }
            return worst;
        };
        const double ip = bulge(plain), ir = bulge(robust);
        // Near the corner (0.5, 0.5, 0.5), across face x = 0.5 at 0.5 h from both other faces.
        auto cbulge = [&](const FieldSource& f) {
            const glm::dvec3 a(0.6, 0.5 - 0.5 * h, 0.5 - 0.5 * h), b(0.4, 0.5 - 0.5 * h, 0.5 - 0.5 * h);
            return std::abs(0.1 - 0.2 * firstCrossing(f, a, b));
        };
        const double cp = cbulge(plain), cr = cbulge(robust);
        qInfo("h %.4f: edge bulge plain %.2f h, robust %.2f h; at the corner plain %.2f h, robust %.2f h", h, ip / h, ir / h,
              cp / h, cr / h);
        QVERIFY(ir < 0.25 * h);
        QVERIFY(ir < 0.5 * ip);
        QVERIFY(cr < 0.5 * h);

        // Outliers: 2% of points moved off the surface by up to 3 h with random normals. Robust
        // MLS keeps the face where it is (plain MLS is pulled by 0.17 h).
        PointSet noisy = cube;
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (std::size_t i = 0; i < noisy.size(); i += 50) {
            noisy.positions[i] += 3.0 * h * noisy.normals[i] * u(rng);
            noisy.normals[i] = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) + 1e-3);
        }
        const MlsSource rn(noisy.positions, noisy.normals, robustOpt), pn(noisy.positions, noisy.normals, plainOpt);
        double worstRobust = 0.0, worstPlain = 0.0;
        for (int i = 0; i < 200; ++i) {
            // Through the top face z = 0.5, from 5 h above to 5 h below.
            const glm::dvec3 a(0.4 * u(rng), 0.4 * u(rng), 0.5 + 5.0 * h), b(a.x, a.y, 0.5 - 5.0 * h);
            worstRobust = std::max(worstRobust, std::abs((0.5 + 5.0 * h) - 10.0 * h * firstCrossing(rn, a, b) - 0.5));
            worstPlain = std::max(worstPlain, std::abs((0.5 + 5.0 * h) - 10.0 * h * firstCrossing(pn, a, b) - 0.5));
        }
        qInfo("2%% outliers: face moved by at most %.2f h (robust), %.2f h (plain)", worstRobust / h, worstPlain / h);
        QVERIFY(worstRobust < 0.1 * h);
        QVERIFY(worstRobust < worstPlain);
    }

    // Auto fits robust MLS and PU and keeps the one with the better score; the stats say which,
    // with its parameters and residual, and the residual is the chosen fit's own.
    void autoChoosesByQuality()
    {
        PointSet set = readPointSet(dataFile("kitten.xyz"));
        const auto fit = fitScattered(set);
        const FitStats& st = fit->stats();
        QVERIFY2(st.method == "mls" || st.method == "pu", st.method.c_str());
        QVERIFY(st.residual >= 0.0 && st.residual <= 1.0);
        QVERIFY(st.residualTolerance > 0.0);
        QVERIFY(QString::fromStdString(fit->description()).contains("auto chose"));
        bool hasBand = false;
        for (const auto& kv : st.parameters)
            hasBand = hasBand || kv.first == "band";
        QVERIFY(hasBand);
        double other = -1.0, own = -1.0;
        for (ScatteredMethod m : {ScatteredMethod::Mls, ScatteredMethod::PartitionOfUnity}) {
            PointSet s = readPointSet(dataFile("kitten.xyz"));
            ScatteredOptions opt;
            opt.method = m;
            opt.band = -1.0;
            const auto f = fitScattered(s, opt);
            const double score = measureOrientedFit(*f, s, st.residualTolerance).score();
            (methodName(m) == st.method ? own : other) = score;
        }
        qInfo("kitten: auto chose %s (residual %.3f); its score %.3f, the other's %.3f", st.method.c_str(), st.residual, own, other);
        QVERIFY(own + 0.011 >= other);
    }

    // Oriented-only methods and options refuse data without normals with a clear message.
    void badInputsGiveClearErrors()
    {
        PointSet values;
        values.kind = PointSet::Kind::Values;
        values.source = "values.xyz";
        std::mt19937 rng(2);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (int i = 0; i < 200; ++i) {
            values.positions.emplace_back(u(rng), u(rng), u(rng));
            values.values.push_back(u(rng));
        }
        ScatteredOptions opt;
        opt.method = ScatteredMethod::Poisson;
        auto e = inputErrorOf([&] { fitScattered(values, opt); });
        QVERIFY2(e, "no InputError");
        QVERIFY2(QString::fromStdString(*e).contains("values.xyz: Poisson reconstruction needs oriented points"), e->c_str());
        // Oriented duplicates only.
        PointSet dup;
        dup.kind = PointSet::Kind::Oriented;
        dup.source = "dup.pwn";
        dup.positions.assign(30, glm::dvec3(0.25));
        dup.normals.assign(30, glm::dvec3(0, 0, 1));
        e = inputErrorOf([&] { fitScattered(dup); });
        QVERIFY2(e, "no InputError");
        QVERIFY2(QString::fromStdString(*e).contains("dup.pwn: only 1 distinct point"), e->c_str());
        // The band needs points with a spacing.
        const auto sphere = std::make_shared<MlsSource>(std::vector<glm::dvec3>(3, glm::dvec3(1.0)),
                                                         std::vector<glm::dvec3>(3, glm::dvec3(0, 0, 1)), MlsSource::Options{});
        e = inputErrorOf(
            [&] { applyDataBand(sphere, std::vector<glm::dvec3>(3, glm::dvec3(1.0)), std::vector<glm::dvec3>(3, glm::dvec3(0, 0, 1))); });
        QVERIFY2(e, "no InputError");
        QVERIFY2(QString::fromStdString(*e).contains("no spacing"), e->c_str());
    }
};

QTEST_APPLESS_MAIN(TestScatteredQuality)
#include "tst_scattered_quality.moc"
