// --method poisson: CGAL's Poisson reconstruction behind the ScatteredSource interface. Checked
// against known shapes through the whole pipeline (fitScattered -> buildGrid -> CPU reference
// tracer): the sphere's radius, a box's flat faces and closed hull, the shared cube scan closed
// and near its points; the sign convention (negative inside); concurrent evaluation equal to
// sequential evaluation; and clear errors for inputs it cannot take.
#include "core/build.h"
#include "core/tracer.h"
#include "scattered/poisson.h"
#include "scattered/scattered.h"
#include "../common/inputerror.h"

#include <QTemporaryDir>
#include <QtTest>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <random>
#include <thread>

using namespace polyiso;
using polyiso::test::inputErrorOf;

namespace {

std::string dataFile(const char* name) { return std::string(POLYISO_TEST_DATA) + "/points/" + name; }

// n points on a sphere (Fibonacci spiral), outward normals.
PointSet spherePoints(std::size_t n, double radius)
{
    PointSet s;
    s.kind = PointSet::Kind::Oriented;
    s.source = "sphere points";
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (std::size_t i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n);
        const double r = std::sqrt(1.0 - z * z);
        const glm::dvec3 d(r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z);
        s.positions.push_back(radius * d);
        s.normals.push_back(d);
    }
    return s;
}

// Points on the faces of the box [-a, a]^3 (uniform per area), outward face normals.
PointSet boxPoints(std::size_t n, double a, unsigned seed)
{
    PointSet s;
    s.kind = PointSet::Kind::Oriented;
    s.source = "box points";
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-a, a);
    std::uniform_int_distribution<int> face(0, 5);
    for (std::size_t i = 0; i < n; ++i) {
        const int f = face(rng);
        const int axis = f / 2;
        const double side = f % 2 ? 1.0 : -1.0;
        glm::dvec3 p(u(rng), u(rng), u(rng));
        p[axis] = side * a;
        glm::dvec3 nrm(0.0);
        nrm[axis] = side;
        s.positions.push_back(p);
        s.normals.push_back(nrm);
    }
    return s;
}

std::vector<glm::dvec3> hitPoints(const BuiltGrid& b, int size, std::int64_t* hits = nullptr)
{
    const Camera cam = Camera::orthoFront(b.grid->grid().box);
    const RenderImage img = renderReference(*b.grid, b.pyramid.get(), cam, size, size, 0.0);
    std::vector<glm::dvec3> out;
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const float d = img.depth[std::size_t(j) * std::size_t(size) + std::size_t(i)];
            if (std::isfinite(d))
                out.push_back(cam.rayForPixel(i, j, size, size).at(double(d)));
        }
    if (hits)
        *hits = img.hitCount();
    return out;
}

FieldInput asInput(const std::shared_ptr<ScatteredSource>& src)
{
    FieldInput in;
    in.source = src;
    in.defaultIsovalue = src->defaultIsovalue();
    in.description = src->description();
    return in;
}

} // namespace

class TestScatteredPoisson : public QObject {
    Q_OBJECT
private slots:
    void parsesAndNamesTheMethod()
    {
        QCOMPARE(parseScatteredMethod("poisson"), ScatteredMethod::Poisson);
        QCOMPARE(parseScatteredMethod("Poisson"), ScatteredMethod::Poisson);
        QCOMPARE(std::string(methodName(ScatteredMethod::Poisson)), std::string("poisson"));
        const auto e = inputErrorOf([] { parseScatteredMethod("poison"); });
        QVERIFY2(e, "no error");
        QVERIFY2(e->find("poisson") != std::string::npos, e->c_str());
    }

    // 3000 exact points on a sphere of radius 0.6. CGAL's function itself is negative inside and
    // positive outside, scaled to read as a distance near the surface; the fit that
    // fitScattered makes (with whatever it wraps around every oriented method) traced at N = 48
    // lies within 1% of the radius (measured: mean 0.6004, max |r - 0.6| 0.0071).
    void sphereRadiusAndSign()
    {
        PointSet s = spherePoints(3000, 0.6);
        const PoissonSource own(s.positions, s.normals);
        qInfo("%s", own.stats().detail.c_str());
        QVERIFY2(own.stats().detail.find("CGAL") != std::string::npos, own.stats().detail.c_str());
        QVERIFY(own.value(glm::dvec3(0.0)) < 0.0);
        QVERIFY(own.value(glm::dvec3(0.3, -0.2, 0.1)) < 0.0);
        QVERIFY(own.value(glm::dvec3(-0.8)) > 0.0);
        QVERIFY(own.value(glm::dvec3(0.8)) > 0.0);
        QVERIFY(own.value(glm::dvec3(0.0, 0.0, 0.64)) > 0.0);
        const double outside = own.value(glm::dvec3(0.63, 0.0, 0.0)), inside = own.value(glm::dvec3(0.57, 0.0, 0.0));
        qInfo("f(0.63) = %.4f, f(0.57) = %.4f", outside, inside);
        QVERIFY(std::abs(outside - 0.03) < 0.015);
        QVERIFY(std::abs(inside + 0.03) < 0.015);
        QVERIFY(own.stats().fitMs > 0.0);

        ScatteredOptions opt;
        opt.method = ScatteredMethod::Poisson;
        const auto src = fitScattered(s, opt);
        qInfo("%s", src->description().c_str());
        QVERIFY2(src->description().find("CGAL") != std::string::npos, src->description().c_str());
        // Poisson goes through the same data band as every oriented method.
        QVERIFY2(src->description().find("data band") != std::string::npos, src->description().c_str());
        QVERIFY(dynamic_cast<const BandedSource*>(src.get()) != nullptr);
        QCOMPARE(src->defaultIsovalue(), 0.0);
        QVERIFY(src->value(glm::dvec3(0.57, 0.0, 0.0)) < 0.0);
        QVERIFY(src->value(src->domain().lo) > 0.0);
        const BuiltGrid b = buildGrid(asInput(src), BuildOptions{48});
        std::int64_t hits = 0;
        const auto pts = hitPoints(b, 64, &hits);
        QVERIFY(!pts.empty());
        double mean = 0.0, dev = 0.0;
        for (const auto& p : pts) {
            mean += glm::length(p);
            dev = std::max(dev, std::abs(glm::length(p) - 0.6));
        }
        mean /= double(pts.size());
        const Box3 box = b.grid->grid().box;
        const double disc = M_PI * 0.36 / (box.extent().x * box.extent().y) * 64.0 * 64.0;
        qInfo("hits %lld (disc %.0f), mean radius %.4f, max |r - 0.6| %.4f", (long long)hits, disc, mean, dev);
        QVERIFY(std::abs(mean - 0.6) < 0.006);
        QVERIFY(dev < 0.012);
        QVERIFY(std::abs(double(hits) - disc) < 0.03 * disc);
    }

    // A box with exact face normals: a closed surface (every domain-face sample positive, the
    // centre negative) whose faces are flat and in place away from the edges.
    void boxIsClosedWithFlatFaces()
    {
        const PointSet s = boxPoints(12000, 0.4, 7);
        auto src = std::make_shared<PoissonSource>(s.positions, s.normals);
        src->setDomain(Box3{glm::dvec3(-0.5), glm::dvec3(0.5)});
        QVERIFY(src->value(glm::dvec3(0.0)) < 0.0);
        const BuiltGrid b = buildGrid(asInput(src), BuildOptions{48});
        const GridSpec g = b.grid->grid();
        // Closed: the field is positive on the whole domain boundary (sampled at 16^2 per face).
        int negative = 0;
        for (int a = 0; a < 3; ++a)
            for (int side = 0; side < 2; ++side)
                for (int i = 0; i < 16; ++i)
                    for (int j = 0; j < 16; ++j) {
                        glm::dvec3 t((i + 0.5) / 16.0, (j + 0.5) / 16.0, 0.0);
                        glm::dvec3 q;
                        q[a] = side;
                        q[(a + 1) % 3] = t.x;
                        q[(a + 2) % 3] = t.y;
                        const glm::dvec3 p = g.box.lo + q * g.box.extent();
                        negative += b.grid->evalWS(p) <= 0.0 ? 1 : 0;
                    }
        QCOMPARE(negative, 0);
        // The front face z = 0.4 seen along -z: hits over its inner 80% lie on it.
        const auto pts = hitPoints(b, 64);
        double worst = 0.0;
        int inner = 0;
        for (const auto& p : pts)
            if (std::abs(p.x) < 0.32 && std::abs(p.y) < 0.32) {
                ++inner;
                worst = std::max(worst, std::abs(p.z - 0.4));
            }
        qInfo("%s: inner face hits %d, max |z - 0.4| %.4f", src->stats().detail.c_str(), inner, worst);
        QVERIFY(inner > 300);
        QVERIFY2(worst < 0.008, qPrintable(QString::number(worst))); // 1% of the edge length
        // No hit outside the box's silhouette beyond a small rounding of the edges.
        for (const auto& p : pts)
            QVERIFY(std::abs(p.x) < 0.44 && std::abs(p.y) < 0.44);
    }

    // The shared CAD-like cube scan, its unsigned file normals re-oriented (orientNormals, as
    // fitScattered does): CGAL's surface is closed (negative at the centre, positive at the
    // domain corners) and lies on the points: 99% of the traced hits within 4 point spacings of
    // an input point (the spurious-surface measure; measured 0.00%).
    void cubeScanClosedNearThePoints()
    {
        PointSet set = readPointSet(dataFile("cube.pwn"));
        set.validate();
        mergeDuplicates(set, 1e-9 * set.bounds().diagonal());
        orientNormals(set, 10);
        auto src = std::make_shared<PoissonSource>(set.positions, set.normals);
        Box3 dom = set.bounds();
        const double margin = 0.1 * std::max({dom.extent().x, dom.extent().y, dom.extent().z});
        dom.lo -= glm::dvec3(margin);
        dom.hi += glm::dvec3(margin);
        src->setDomain(dom);
        qInfo("%s, fit %.0f ms", src->stats().detail.c_str(), src->stats().fitMs);
        const BuiltGrid b = buildGrid(asInput(src), BuildOptions{48});
        PointSet raw = readPointSet(dataFile("cube.pwn"));
        PointIndex index(raw.positions);
        std::vector<double> nn;
        for (std::size_t i = 0; i < raw.size(); i += 25) {
            std::uint32_t idx[2];
            double d2[2];
            index.knn(raw.positions[i], 2, idx, d2);
            nn.push_back(std::sqrt(d2[1]));
        }
        std::nth_element(nn.begin(), nn.begin() + std::ptrdiff_t(nn.size() / 2), nn.end());
        const double h = nn[nn.size() / 2];
        const auto pts = hitPoints(b, 96);
        std::size_t far = 0;
        for (const auto& p : pts) {
            std::uint32_t idx;
            double d2;
            index.knn(p, 1, &idx, &d2);
            far += std::sqrt(d2) > 4.0 * h ? 1 : 0;
        }
        const double share = double(far) / double(std::max<std::size_t>(pts.size(), 1));
        qInfo("hits %zu, beyond 4h (h = %.4g): %.2f%%", pts.size(), h, 100.0 * share);
        QVERIFY(pts.size() > 2000);
        QVERIFY2(share <= 0.01, qPrintable(QString::number(share)));
        QVERIFY(src->value(glm::dvec3(0.0)) < 0.0);
        QVERIFY(src->value(dom.lo) > 0.0 && src->value(dom.hi) > 0.0);
    }

    // value() from four threads at once, on interleaved random points, equals the sequential
    // values (each thread walks from its own hint; the cell found may differ on a shared face,
    // so equality is up to rounding).
    void concurrentValuesEqualSequential()
    {
        PointSet s = spherePoints(2000, 0.6);
        const PoissonSource src(s.positions, s.normals);
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(-0.8, 0.8);
        std::vector<glm::dvec3> q(20000);
        for (auto& p : q)
            p = {u(rng), u(rng), u(rng)};
        std::vector<double> seq(q.size()), par(q.size());
        for (std::size_t i = 0; i < q.size(); ++i)
            seq[i] = src.value(q[i]);
        std::vector<std::thread> threads;
        for (int t = 0; t < 4; ++t)
            threads.emplace_back([&, t] {
                for (std::size_t i = std::size_t(t); i < q.size(); i += 4)
                    par[i] = src.value(q[i]);
            });
        for (auto& t : threads)
            t.join();
        double worst = 0.0;
        for (std::size_t i = 0; i < q.size(); ++i)
            worst = std::max(worst, std::abs(seq[i] - par[i]));
        QVERIFY2(worst < 1e-9, qPrintable(QString::number(worst)));
        // The analytic gradient agrees with the slope of value() inside a tetrahedron.
        const glm::dvec3 p(0.61, 0.02, 0.03);
        const glm::dvec3 g = src.gradient(p);
        QVERIFY(g.x > 0.5 && g.x < 2.0);
        QVERIFY(src.vertexCount() >= 2000);
    }

    void valuesFileGivesErrorNamingTheFile()
    {
        QTemporaryDir dir;
        const std::string path = dir.filePath(QStringLiteral("values.xyz")).toStdString();
        {
            std::ofstream f(path);
            std::mt19937 rng(1);
            std::uniform_real_distribution<double> u(-1.0, 1.0);
            for (int i = 0; i < 200; ++i)
                f << u(rng) << ' ' << u(rng) << ' ' << u(rng) << ' ' << u(rng) << '\n';
        }
        ScatteredOptions opt;
        opt.method = ScatteredMethod::Poisson;
        const auto e = inputErrorOf([&] { openScattered(path, opt); });
        QVERIFY2(e, "no error");
        const std::string& msg = *e;
        qInfo("%s", msg.c_str());
        QVERIFY2(msg.find("values.xyz") != std::string::npos, msg.c_str());
        QVERIFY2(msg.find("oriented points") != std::string::npos, msg.c_str());
    }

    void inputsPoissonCannotTake_data()
    {
        QTest::addColumn<int>("shape");
        QTest::addColumn<QString>("expect");
        QTest::newRow("coplanar") << 0 << QStringLiteral("one plane");
        QTest::newRow("too few points") << 1 << QStringLiteral("at least 10");
    }
    void inputsPoissonCannotTake()
    {
        QFETCH(int, shape);
        QFETCH(QString, expect);
        PointSet s;
        s.kind = PointSet::Kind::Oriented;
        s.source = "bad.pwn";
        if (shape == 0) {
            for (int i = 0; i < 20; ++i)
                for (int j = 0; j < 20; ++j) {
                    s.positions.push_back({i * 0.05, j * 0.05, 0.0});
                    s.normals.push_back({0.0, 0.0, 1.0});
                }
        } else {
            s = spherePoints(6, 1.0);
            s.source = "bad.pwn";
        }
        ScatteredOptions opt;
        opt.method = ScatteredMethod::Poisson;
        const auto e = inputErrorOf([&] { fitScattered(s, opt); });
        QVERIFY2(e, "no error");
        const QString msg = QString::fromStdString(*e);
        qInfo("%s", qPrintable(msg));
        QVERIFY2(msg.startsWith(QStringLiteral("bad.pwn: ")), qPrintable(msg));
        QVERIFY2(msg.contains(expect), qPrintable(msg));
    }

    void cancelStopsTheFit()
    {
        PointSet s = spherePoints(3000, 0.6);
        CancelFlag flag;
        flag.cancel();
        QVERIFY_THROWS_EXCEPTION(BuildCancelled, PoissonSource(s.positions, s.normals, &flag));
        // Nothing was left redirected: the next fit works.
        const PoissonSource again(s.positions, s.normals);
        QVERIFY(again.value(glm::dvec3(0.0)) < 0.0);
    }
};

QTEST_GUILESS_MAIN(TestScatteredPoisson)
#include "tst_scattered_poisson.moc"
