// Implicit surfaces from oriented point clouds, through the whole pipeline: openScattered ->
// buildGrid (sampling, prefilter, bounds) -> CPU reference tracer; the reconstructed surface
// is measured from hit depths. Hard cases: the noisy sphere, the cube's sharp edges, and the
// fin with inconsistently oriented normals.
#include "../common/boxnormals.h"
#include "core/build.h"
#include "core/tracer.h"
#include "scattered/scattered.h"
#include "../common/datatable.h"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

using namespace polyiso;
using polyiso::test::addColumns;

namespace {

std::string dataFile(const char* name) { return std::string(POLYISO_TEST_DATA) + "/points/" + name; }

struct HitStats {
    std::int64_t hits = 0;
    std::vector<glm::dvec3> points;
};

// Orthographic front view of the grid's box; world positions of all hits from the depths.
HitStats renderHits(const BuiltGrid& b, int size, double iso)
{
    const Box3 box = b.grid->grid().box;
    const Camera cam = Camera::orthoFront(box);
    const RenderImage img = renderReference(*b.grid, b.pyramid.get(), cam, size, size, iso);
    HitStats h;
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const float d = img.depth[std::size_t(j) * std::size_t(size) + std::size_t(i)];
            if (!std::isfinite(d))
                continue;
            const Ray r = cam.rayForPixel(i, j, size, size);
            h.points.push_back(r.at(double(d)));
        }
    h.hits = img.hitCount();
    return h;
}

} // namespace

class TestScatteredSurface : public QObject {
    Q_OBJECT
private slots:
    // sphere_20k_normal.xyz: radii 0.84..1.19 (mean 1.001) with noisy normals. The fit must
    // smooth: the rendered surface's radius, measured from hit depths, is close to 1.
    void noisySphereRadiusFromHitDepths_data()
    {
        addColumns<int, double, double, int, double>("method", "meanTol", "maxDev", "k", "hitTol");
        // Measured: PU (auto: one quadric leaf, the noise-aware tolerance stops subdivision)
        // 1886 hits, mean 1.0010, max |r - 1| 0.0032. Implicit MLS with k = 100: 1967 hits,
        // mean 1.0037 (MLS of tangent planes inflates convex shapes a little), max 0.117 --
        // inside the data's own radial noise (0.84 .. 1.19); with k = 30 it follows the noise.
        QTest::newRow("auto (partition of unity)") << int(ScatteredMethod::Auto) << 0.005 << 0.02 << 0 << 0.02;
        QTest::newRow("mls k=100") << int(ScatteredMethod::Mls) << 0.01 << 0.16 << 100 << 0.06;
    }
    void noisySphereRadiusFromHitDepths()
    {
        QFETCH(int, method);
        QFETCH(double, meanTol);
        QFETCH(double, maxDev);
        QFETCH(int, k);
        QFETCH(double, hitTol);
        ScatteredOptions opt;
        opt.method = ScatteredMethod(method);
        opt.k = k;
        const FieldInput in = openScattered(dataFile("sphere_20k_normal.xyz"), opt);
        QCOMPARE(in.defaultIsovalue, 0.0);
        QVERIFY2(!QString::fromStdString(in.description).contains("re-oriented"), in.description.c_str());
        const BuiltGrid b = buildGrid(in, BuildOptions{40});
        const HitStats h = renderHits(b, 64, 0.0);
        double mean = 0.0, dev = 0.0;
        for (const auto& p : h.points)
            mean += glm::length(p - glm::dvec3(0.0));
        mean /= double(h.points.size());
        int far = 0;
        for (const auto& p : h.points) {
            dev = std::max(dev, std::abs(glm::length(p) - 1.0));
            far += std::abs(glm::length(p) - 1.0) > 0.05 ? 1 : 0;
        }
        qInfo("hits with |r - 1| > 0.05: %d", far);
        QVERIFY(far < int(0.02 * double(h.hits)));
        // Projected disc of radius 1 over a box of about 2.4 x 2.4: area fraction pi / 2.4^2.
        const Box3 box = b.grid->grid().box;
        const double expectedHits = M_PI / (box.extent().x * box.extent().y) * 64.0 * 64.0;
        qInfo("%s: %lld hits (disc %.0f), mean radius %.4f, max |r - 1| %.4f, sampling %.0f ms", in.description.c_str(),
              (long long)h.hits, expectedHits, mean, dev, b.sampleMs);
        QVERIFY(std::abs(double(h.hits) - expectedHits) < hitTol * expectedHits);
        QVERIFY2(std::abs(mean - 1.0) < meanTol, qPrintable(QString::number(mean)));
        QVERIFY2(dev < maxDev, qPrintable(QString::number(dev)));
    }

    // cube.pwn: a cube with sharp edges. Away from the edges the faces are flat and in place;
    // the edges and corners are rounded by no more than a small distance.
    // cube.pwn: a CAD-like solid (a box with notches and a small inner part) with sharp edges,
    // whose file normals are unsigned (+x, +y, +z: half of them point inwards). Auto mode must
    // detect it and re-orient (MST with the sharp-edge rule). Checks that need no model of the
    // shape: the normals of points on the bounding box's faces must point out of the box; the
    // fit vanishes on the data and changes sign across the normals.
    void cubeSharpEdgesAndUnsignedNormals()
    {
        const polyiso::test::BoxScan cube(dataFile("cube.pwn"));
        const PointSet& pts = cube.points;
        const Box3& bb = cube.box;
        std::size_t onFaces = 0;
        const double before = cube.outward(pts, onFaces);
        QVERIFY(checkOrientation(pts).opposedFraction() > 0.01); // what makes Auto re-orient
        PointSet fixed = pts;
        orientNormals(fixed);
        const double after = cube.outward(fixed, onFaces);
        qInfo("cube: %zu points on the outer faces; normals pointing out %.1f%% in the file, %.1f%% after re-orientation; "
              "opposed neighbour pairs %.2f%% -> %.2f%%",
              onFaces, 100 * before, 100 * after, 100 * checkOrientation(pts).opposedFraction(),
              100 * checkOrientation(fixed).opposedFraction());
        QVERIFY(onFaces > 10000);
        QVERIFY(before < 0.6);
        QVERIFY(after > 0.99);

        const FieldInput in = openScattered(dataFile("cube.pwn"));
        QVERIFY2(QString::fromStdString(in.description).contains("normals re-oriented"), in.description.c_str());
        const auto& f = *in.source;
        QVERIFY(in.domain().contains(bb.lo) && in.domain().contains(bb.hi));
        QVERIFY(f.value(in.domain().hi - 0.01 * in.domain().extent()) > 0.0); // outside positive
        const double diag = bb.diagonal();
        std::vector<double> onSurface;
        int signOk = 0;
        for (std::size_t i = 0; i < fixed.size(); ++i) {
            onSurface.push_back(std::abs(f.value(fixed.positions[i])));
            const double e = 0.003 * diag; // 1 point spacing: inside the data band (it clamps beyond ~1.7 spacings)
            if (f.value(fixed.positions[i] + e * fixed.normals[i]) > 0.0 && f.value(fixed.positions[i] - e * fixed.normals[i]) < 0.0)
                ++signOk;
        }
        std::sort(onSurface.begin(), onSurface.end());
        const double median = onSurface[onSurface.size() / 2], p95 = onSurface[onSurface.size() * 95 / 100];
        qInfo("cube: |f| on the data: median %.3g, 95th percentile %.3g (diag %.3g); sign correct across the normal at "
              "%d of %zu points",
              median, p95, diag, signOk, fixed.size());
        QVERIFY(median < 1e-3 * diag);
        QVERIFY(p95 < 1e-2 * diag);
        QVERIFY(signOk > int(0.95 * double(fixed.size())));
    }

    // fin90_with_PCA_normals.xyz: an open, bent sheet whose PCA normals, as shipped, agree
    // between neighbours (0 opposed pairs). Flip 30% of them at random -- the inconsistent
    // orientation that raw PCA gives -- and the check must see it, the MST propagation must
    // restore one consistent orientation (the original up to a global sign), and the fit from
    // the scrambled file must match the fit from the original.
    void inconsistentNormalsAreReoriented()
    {
        PointSet raw = readPointSet(dataFile("fin90_with_PCA_normals.xyz"));
        raw.validate();
        QCOMPARE(checkOrientation(raw).opposed, std::size_t(0));
        PointSet scrambled = raw;
        std::mt19937 rng(90);
        for (auto& n : scrambled.normals)
            if (rng() % 10 < 3)
                n = -n;
        const OrientationCheck before = checkOrientation(scrambled);
        PointSet fixed = scrambled;
        const std::size_t flipped = orientNormals(fixed);
        const OrientationCheck after = checkOrientation(fixed);
        int agree = 0;
        for (std::size_t i = 0; i < raw.size(); ++i)
            agree += glm::dot(fixed.normals[i], raw.normals[i]) > 0.0 ? 1 : 0;
        const int consistent = std::max(agree, int(raw.size()) - agree); // up to one global sign
        qInfo("fin90 scrambled: opposed neighbour pairs %.1f%% before, %.2f%% after, %zu flipped, %d of %zu consistent "
              "with the file",
              100 * before.opposedFraction(), 100 * after.opposedFraction(), flipped, consistent, raw.size());
        QVERIFY(before.opposedFraction() > 0.2);
        QCOMPARE(after.opposed, std::size_t(0));
        QCOMPARE(consistent, int(raw.size()));

        // Through openScattered (Auto re-orients and says so), against the original's fit.
        const QString dir = QStringLiteral(POLYISO_TEST_OUT) + "/scattered";
        QDir().mkpath(dir);
        const std::string path = (dir + "/fin90_scrambled.xyz").toStdString();
        {
            std::ofstream out(path);
            out.precision(17);
            for (std::size_t i = 0; i < scrambled.size(); ++i)
                out << scrambled.positions[i].x << ' ' << scrambled.positions[i].y << ' ' << scrambled.positions[i].z << ' '
                    << scrambled.normals[i].x << ' ' << scrambled.normals[i].y << ' ' << scrambled.normals[i].z << '\n';
        }
        const FieldInput good = openScattered(dataFile("fin90_with_PCA_normals.xyz"));
        QVERIFY2(!QString::fromStdString(good.description).contains("re-oriented"), good.description.c_str());
        const FieldInput in = openScattered(path);
        QVERIFY2(QString::fromStdString(in.description).contains("normals re-oriented"), in.description.c_str());
        ScatteredOptions keep;
        keep.orientation = NormalOrientation::Keep;
        const FieldInput bad = openScattered(path, keep);
        QVERIFY2(QString::fromStdString(bad.description).contains("warning"), bad.description.c_str());
        // The re-oriented fit is the original's up to the global sign; the kept one is not.
        const double diag = raw.bounds().diagonal();
        const double sign = agree > int(raw.size()) / 2 ? 1.0 : -1.0;
        double diffFixed = 0.0, diffKept = 0.0;
        for (std::size_t i = 0; i < raw.size(); ++i) {
            const glm::dvec3 p = raw.positions[i] + 0.01 * diag * raw.normals[i];
            diffFixed = std::max(diffFixed, std::abs(sign * in.source->value(p) - good.source->value(p)));
            diffKept = std::max(diffKept, std::abs(bad.source->value(p) - good.source->value(p)));
        }
        qInfo("fin90: max |f_reoriented - f_original| %.3g, kept scrambled %.3g (diag %.3g)", diffFixed, diffKept, diag);
        QVERIFY(diffFixed < 1e-9 * diag);
        QVERIFY(diffKept > 1e-3 * diag);
    }

    // A build can be cancelled while the scattered source is sampled on the grid.
    void cancelDuringSampling()
    {
        const FieldInput in = openScattered(dataFile("fin90_with_PCA_normals.xyz"));
        CancelFlag cancel;
        cancel.cancel();
        QVERIFY_THROWS_EXCEPTION(BuildCancelled, buildGrid(in, BuildOptions{32}, &cancel));
    }
};

QTEST_APPLESS_MAIN(TestScatteredSurface)
#include "tst_scattered_surface.moc"
