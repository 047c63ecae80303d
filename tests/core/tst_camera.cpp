// The camera model against its documented conventions: the orbit eye, the view basis, the light
// in world space and the orthographic height (the tracer, the renderer and the widget share them).
#include "core/camera.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cmath>

using namespace polyiso;
using polyiso::test::addColumns;

namespace {
bool near(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-12) { return glm::length(a - b) <= tol; }
QByteArray str(const glm::dvec3& v) { return QByteArray::number(v.x) + ", " + QByteArray::number(v.y) + ", " + QByteArray::number(v.z); }
} // namespace

Q_DECLARE_METATYPE(glm::dvec3)

class TestCamera : public QObject {
    Q_OBJECT
private slots:
    void orbitEye_data()
    {
        addColumns<double, double, glm::dvec3>("az", "el", "direction");
        QTest::newRow("front") << 0.0 << 0.0 << glm::dvec3(0, 0, 1);
        QTest::newRow("az 90 = +x") << 90.0 << 0.0 << glm::dvec3(1, 0, 0);
        QTest::newRow("az -90 = -x") << -90.0 << 0.0 << glm::dvec3(-1, 0, 0);
        QTest::newRow("az 180 = -z") << 180.0 << 0.0 << glm::dvec3(0, 0, -1);
        QTest::newRow("el 90 = +y") << 0.0 << 90.0 << glm::dvec3(0, 1, 0);
        QTest::newRow("az 90 el 45") << 90.0 << 45.0 << glm::dvec3(std::sqrt(0.5), std::sqrt(0.5), 0);
    }
    void orbitEye()
    {
        QFETCH(double, az);
        QFETCH(double, el);
        QFETCH(glm::dvec3, direction);
        const glm::dvec3 target(0.5, -2.0, 3.0);
        const glm::dvec3 eye = orbitEyeWS(target, az, el, 4.0);
        QVERIFY2(near(eye, target + 4.0 * direction, 1e-12), str(eye).constData());
    }

    void basisAndLight()
    {
        // From the front (+z), looking down -z: right is +x, up is +y.
        const Camera c = Camera::orbitAround(glm::dvec3(1, 2, 3), 0.0, 0.0, 5.0, 30.0, Camera::Projection::Perspective);
        const CameraBasisWS b = c.basis();
        QVERIFY(near(b.forward, glm::dvec3(0, 0, -1)));
        QVERIFY(near(b.right, glm::dvec3(1, 0, 0)));
        QVERIFY(near(b.up, glm::dvec3(0, 1, 0)));
        // View space: x right, y up, z towards the viewer.
        QVERIFY(near(c.lightToWorld(glm::dvec3(0, 0, 1)), glm::dvec3(0, 0, 1)));
        QVERIFY(near(c.lightToWorld(glm::dvec3(2, 0, 0)), glm::dvec3(1, 0, 0)));
        // From the side (+x): the light towards the viewer points to +x, right is -z.
        const Camera s = Camera::orbitAround(glm::dvec3(0), 90.0, 0.0, 5.0, 30.0, Camera::Projection::Perspective);
        QVERIFY(near(s.lightToWorld(glm::dvec3(0, 0, 1)), glm::dvec3(1, 0, 0), 1e-12));
        QVERIFY(near(s.basis().right, glm::dvec3(0, 0, -1), 1e-12));
        // An orthonormal frame in a general direction.
        const CameraBasisWS g = Camera::orbitAround(glm::dvec3(0), 33.0, -21.0, 2.0, 30.0, Camera::Projection::Perspective).basis();
        QVERIFY(std::abs(glm::dot(g.forward, g.right)) < 1e-12 && std::abs(glm::dot(g.forward, g.up)) < 1e-12);
        QVERIFY(std::abs(glm::length(g.up) - 1.0) < 1e-12 && std::abs(glm::length(g.right) - 1.0) < 1e-12);
    }

    void centreRayHitsTarget()
    {
        // The centre pixel of an odd-sized image looks at the target, in both projections.
        const glm::dvec3 target(0.25, 0.5, -1.0);
        for (auto proj : {Camera::Projection::Perspective, Camera::Projection::Orthographic}) {
            const Camera c = Camera::orbitAround(target, 40.0, 15.0, 3.0, 30.0, proj);
            const Ray r = c.rayForPixel(5, 5, 11, 11);
            const double t = glm::dot(target - r.origin, r.dir);
            QVERIFY2(near(r.origin + t * r.dir, target, 1e-12), str(r.origin + t * r.dir).constData());
        }
    }

    void orthographicHeight()
    {
        // An orthographic orbit shows the height a perspective view shows at the target.
        const Camera c = Camera::orbitAround(glm::dvec3(0), 0.0, 0.0, 2.0, 60.0, Camera::Projection::Orthographic);
        QCOMPARE(c.projection, Camera::Projection::Orthographic);
        QVERIFY(std::abs(c.orthoHalfHeight - 2.0 * std::tan(M_PI / 6.0)) < 1e-12);
        const Ray top = c.rayForPixel(0, 0, 1, 1);
        QVERIFY(near(top.dir, glm::dvec3(0, 0, -1)));
    }

    void boxOrbitClampsElevation()
    {
        // Camera::orbit (polyiso-render's --camera) looks at the box centre from distance x diagonal
        // and keeps the elevation off the poles.
        const Box3 box{glm::dvec3(-1, 0, 2), glm::dvec3(1, 4, 3)};
        const Camera c = Camera::orbit(box, 10.0, 95.0, 1.5);
        QVERIFY(near(c.target, box.center()));
        QVERIFY(near(c.eye, orbitEyeWS(box.center(), 10.0, 89.9, 1.5 * box.diagonal())));
        QVERIFY(std::abs(glm::length(c.eye - c.target) - 1.5 * box.diagonal()) < 1e-12);
    }
};

QTEST_APPLESS_MAIN(TestCamera)
#include "tst_camera.moc"
