// The CPU reference tracer against the analytic sphere (the spline reproduces |p|^2 exactly).
#include "../common/analyticgrid.h"
#include "core/analytic.h"
#include "core/build.h"
#include "core/tracer.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cmath>

using namespace polyiso;
using polyiso::test::buildAnalytic;
using polyiso::test::addColumns;

class TestTracer : public QObject {
    Q_OBJECT
private slots:
    void orthoSphereMatchesAnalytic_data()
    {
        addColumns<int, int, int>("n", "w", "h");
        QTest::newRow("N=16 96x96") << 16 << 96 << 96;
        QTest::newRow("N=41 128x80") << 41 << 128 << 80;
    }
    void orthoSphereMatchesAnalytic()
    {
        QFETCH(int, n);
        QFETCH(int, w);
        QFETCH(int, h);
        const BuiltGrid b = buildAnalytic("sphere", n);
        const Box3 box = b.grid->grid().box;
        const RenderImage img = renderReference(*b.grid, b.pyramid.get(), Camera::orthoFront(box), w, h, 0.36);
        const double r = 0.6, size = box.diagonal();
        int hits = 0;
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                // Pixel centres at (i+1/2)/W of the x extent; top row = max y.
                const double x = box.lo.x + (i + 0.5) / w * box.extent().x;
                const double y = box.hi.y - (j + 0.5) / h * box.extent().y;
                const double q = r * r - x * x - y * y;
                const float d = img.depth[std::size_t(j) * std::size_t(w) + std::size_t(i)];
                if (std::abs(q) < 1e-12)
                    continue; // exactly on the silhouette: either answer is right
                QCOMPARE(std::isfinite(d), q > 0);
                if (q > 0) {
                    ++hits;
                    const double expected = box.hi.z - std::sqrt(q);
                    QVERIFY2(std::abs(double(d) - expected) < 1e-6 * size,
                             qPrintable(QStringLiteral("pixel %1,%2: %3 vs %4").arg(i).arg(j).arg(d).arg(expected)));
                }
            }
        QVERIFY(hits > w * h / 5);
        QCOMPARE(img.hitCount(), std::int64_t(hits));
    }

    void perspectiveSphereMatchesAnalytic()
    {
        const BuiltGrid b = buildAnalytic("sphere", 20);
        const Box3 box = b.grid->grid().box;
        for (double dist : {1.2, 1e4}) { // a near and a very far camera
            const Camera cam = Camera::orbit(box, 35.0, 25.0, dist, dist > 100 ? 0.004 : 40.0);
            const int w = 64, h = 48;
            const RenderImage img = renderReference(*b.grid, b.pyramid.get(), cam, w, h, 0.36);
            int hits = 0;
            for (int j = 0; j < h; ++j)
                for (int i = 0; i < w; ++i) {
                    const Ray ray = cam.rayForPixel(i, j, w, h);
                    // |o + t d|^2 = r^2 with |d| = 1
                    const double bq = glm::dot(ray.origin, ray.dir);
                    const double disc = bq * bq - (glm::dot(ray.origin, ray.origin) - 0.36);
                    const float d = img.depth[std::size_t(j) * w + std::size_t(i)];
                    if (std::abs(disc) < 1e-9)
                        continue;
                    QCOMPARE(std::isfinite(d), disc > 0);
                    if (disc > 0) {
                        ++hits;
                        const double t = -bq - std::sqrt(disc);
                        QVERIFY2(std::abs(double(d) - t) < 1e-6 * std::max(1.0, t),
                                 qPrintable(QStringLiteral("%1 vs %2").arg(double(d), 0, 'g', 12).arg(t, 0, 'g', 12)));
                    }
                }
            QVERIFY(hits > 100);
        }
    }

    void shadingUsesTheAnalyticNormal()
    {
        const BuiltGrid b = buildAnalytic("sphere", 16);
        const Box3 box = b.grid->grid().box;
        const Camera cam = Camera::orthoFront(box);
        Shading s;
        const RenderImage img = renderReference(*b.grid, b.pyramid.get(), cam, 33, 33, 0.36, s);
        // Pixel (20, 10): x, y from the pixel centre, normal = p / r on the sphere.
        const double x = -1.0 + 20.5 / 33 * 2.0, y = 1.0 - 10.5 / 33 * 2.0;
        const glm::dvec3 n(x / 0.6, y / 0.6, std::sqrt(0.36 - x * x - y * y) / 0.6);
        const glm::dvec3 col = shadeBlinnPhong(s, cam, n, {0.0, 0.0, -1.0});
        const std::size_t idx = (10 * 33 + 20) * 4;
        for (int c = 0; c < 3; ++c)
            QVERIFY(std::abs(img.rgba[idx + std::size_t(c)] - col[c] * 255.0) <= 0.51);
        // A background pixel has the background colour.
        QCOMPARE(int(img.rgba[0]), int(std::lround(s.backgroundColor.r * 255.0)));
    }

    void thinShellIsFoundEverywhere()
    {
        // The 0.02-thick shell: every ortho ray whose distance from the axis is < 0.61 - margin
        // must hit the outer sphere of radius sqrt(0.36) +- 0.01.
        const BuiltGrid b = buildAnalytic("thin-shell", 64);
        const Box3 box = b.grid->grid().box;
        const int w = 80, h = 80;
        const RenderImage img = renderReference(*b.grid, b.pyramid.get(), Camera::orthoFront(box), w, h, 1e-4);
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                const double x = -1.0 + (i + 0.5) / w * 2.0, y = 1.0 - (j + 0.5) / h * 2.0;
                const double rho = std::sqrt(x * x + y * y);
                const float d = img.depth[std::size_t(j) * w + std::size_t(i)];
                if (rho < 0.605)
                    QVERIFY2(std::isfinite(d), qPrintable(QStringLiteral("missed shell at %1,%2").arg(i).arg(j)));
                if (rho > 0.615)
                    QVERIFY(!std::isfinite(d));
            }
    }
};

QTEST_APPLESS_MAIN(TestTracer)
#include "tst_tracer.moc"
