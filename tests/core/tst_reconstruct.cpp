// Reconstructions of sampled volumes (core/reconstruct.h) against independent answers: voxelised
// analytic shapes whose true surface and normals are known, the voxel constraints checked on
// the built spline at every voxel centre, the B-spline approximation's coefficients against the
// samples, and the hard cases (1- and 2-voxel volumes, constants, 1e+-30).
#include "core/build.h"
#include "core/reconstruct.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cmath>
#include <functional>
#include <random>

using namespace polyiso;
using polyiso::test::addNamedRows;
using polyiso::test::addRows;

namespace {

using Shape = std::function<double(const glm::dvec3&)>; // signed distance-like, < 0 inside

/// Rotation used for the shapes that must not line up with the voxel axes.
glm::dmat3 tilt()
{
    const double a = 0.5, b = 0.7;
    const glm::dmat3 rz(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
    const glm::dmat3 rx(1, 0, 0, 0, std::cos(b), std::sin(b), 0, -std::sin(b), std::cos(b));
    return rz * rx;
}

Shape shape(const QString& name)
{
    const glm::dvec3 c(32.3, 31.8, 32.1);
    const glm::dmat3 R = glm::transpose(tilt());
    if (name == "sphere") // the issue's: radius 20.3 voxels about the grid centre
        return [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(32.0)) - 20.3; };
    if (name == "ellipsoid")
        return [=](const glm::dvec3& p) {
            const glm::dvec3 q = R * (p - c);
            return (glm::length(q / glm::dvec3(24, 15, 10)) - 1.0) * 14.0;
        };
    if (name == "torus") // concave inner half
        return [=](const glm::dvec3& p) {
            const glm::dvec3 q = R * (p - c);
            return glm::length(glm::dvec2(glm::length(glm::dvec2(q.x, q.y)) - 17.0, q.z)) - 7.0;
        };
    // rounded box
    return [=](const glm::dvec3& p) {
        const glm::dvec3 q = R * (p - c);
        return glm::length(glm::max(glm::abs(q) - glm::dvec3(14, 10, 8), 0.0)) - 5.0;
    };
}

/// A 0/100 uint8-like mask of `f < 0` on n^3 unit voxels; voxel (i,j,k) has its centre at
/// grid coordinate (i,j,k) + 1/2, which is the world position (box [0, n]^3).
std::shared_ptr<SampledField> mask(int n, const Shape& f, float lo = 0.0f, float hi = 100.0f)
{
    auto v = std::make_shared<SampledField>();
    v->grid.dims = glm::ivec3(n);
    v->grid.box = Box3{glm::dvec3(0.0), glm::dvec3(n)};
    v->values.resize(std::size_t(n) * n * n);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v->values[std::size_t(i) + std::size_t(n) * (std::size_t(j) + std::size_t(n) * k)]
                    = f(glm::dvec3(i, j, k) + 0.5) < 0.0 ? hi : lo;
    v->description = "mask";
    return v;
}

FieldInput volumeInput(std::shared_ptr<SampledField> v)
{
    FieldInput in;
    in.volume = std::move(v);
    in.description = "mask";
    in.defaultIsovalue = 50.0;
    return in;
}

struct SurfaceError {
    int hits = 0;
    double meanDeg = 0.0, p95Deg = 0.0, bias = 0.0;
};

/// Orthographic rays along -z through the spline of `grid` (world = grid space here): the first
/// crossing of `iso` (bisection to 1e-9), its normal from the analytic gradient, against the
/// true normal of `f` (central differences) and f's value (distance) there. Counts the part of
/// the surface facing the viewer (true normal z > 0.2), as the measurement does.
SurfaceError surfaceError(const CoefficientGrid& g, double iso, const Shape& f, bool insideHigh = true)
{
    const int n = g.dims().x;
    std::vector<double> angles;
    double sumBias = 0.0;
    const double s = insideHigh ? 1.0 : -1.0;
    for (int a = 0; a < 90; ++a)
        for (int b = 0; b < 90; ++b) {
            const double x = 4.0 + (n - 8.0) * (a + 0.5) / 90.0, y = 4.0 + (n - 8.0) * (b + 0.5) / 90.0;
            const double dz = 0.05;
            double z0 = n - 0.01;
            double v0 = s * (g.evalGS({x, y, z0}) - iso);
            bool hit = false;
            double z1 = z0;
            for (z1 = z0 - dz; z1 > 0.01; z1 -= dz) {
                const double v1 = s * (g.evalGS({x, y, z1}) - iso);
                if (v0 < 0.0 && v1 >= 0.0) {
                    hit = true;
                    break;
                }
                z0 = z1;
                v0 = v1;
            }
            if (!hit)
                continue;
            double lo = z1, hi = z0; // value >= 0 at lo, < 0 at hi
            while (hi - lo > 1e-9) {
                const double m = 0.5 * (lo + hi);
                (s * (g.evalGS({x, y, m}) - iso) >= 0.0 ? lo : hi) = m;
            }
            const glm::dvec3 p(x, y, 0.5 * (lo + hi));
            const glm::dvec3 normal = -s * glm::normalize(g.gradGS(p));
            glm::dvec3 gt;
            for (int ax = 0; ax < 3; ++ax) {
                glm::dvec3 e(0.0);
                e[ax] = 1e-4;
                gt[ax] = (f(p + e) - f(p - e)) / 2e-4;
            }
            const glm::dvec3 truth = glm::normalize(gt);
            if (truth.z <= 0.2)
                continue;
            angles.push_back(glm::degrees(std::acos(std::clamp(glm::dot(normal, truth), -1.0, 1.0))));
            sumBias += f(p) / glm::length(gt);
        }
    SurfaceError e;
    e.hits = int(angles.size());
    if (angles.empty())
        return e;
    double sum = 0.0;
    for (double v : angles)
        sum += v;
    e.meanDeg = sum / double(angles.size());
    std::sort(angles.begin(), angles.end());
    e.p95Deg = angles[std::size_t(0.95 * double(angles.size() - 1))];
    e.bias = sumBias / double(angles.size());
    return e;
}

/// Every voxel centre on its side: the spline > iso at inside voxels, < iso at outside ones.
int constraintViolations(const CoefficientGrid& g, const SampledField& original, double cut, double iso)
{
    const glm::ivec3 d = original.grid.dims;
    int bad = 0;
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i) {
                const bool inside = original.at(i, j, k) > cut;
                const double v = g.evalGS(glm::dvec3(i, j, k) + 0.5);
                bad += inside ? !(v > iso) : !(v < iso);
            }
    return bad;
}

CoefficientGrid splineOf(const FieldInput& in) { return *buildGrid(in, {}).grid; }

} // namespace

class TestReconstruct : public QObject {
    Q_OBJECT
private slots:
    void parsing()
    {
        ReconstructOptions o;
        parseReconstruction("labels", o);
        QCOMPARE(o.mode, Reconstruction::Labels);
        parseReconstruction("Smooth:2.5", o);
        QCOMPARE(o.mode, Reconstruction::Smooth);
        QCOMPARE(o.smoothing, 2.5);
        parseReconstruction("interpolate", o);
        QCOMPARE(o.mode, Reconstruction::Interpolate);
        for (const char* bad : {"smooth:0", "smooth:-1", "smooth:x", "smooth:", "smooth:100", "blur", "labels:3", ""})
            QVERIFY_THROWS_EXCEPTION(InputError, parseReconstruction(bad, o));
    }

    void levels()
    {
        QCOMPARE(*labelLevels({0.f, 100.f, 0.f, 100.f}), (std::vector<double>{0.0, 100.0}));
        QCOMPARE(*labelLevels({5.f, -2.f, 3.f}), (std::vector<double>{-2.0, 3.0, 5.0}));
        QVERIFY(!labelLevels({0.f, 0.5f}));
        std::vector<float> many;
        for (int i = 0; i < 17; ++i)
            many.push_back(float(i));
        QVERIFY(!labelLevels(many));
        many.pop_back();
        QCOMPARE(labelLevels(many)->size(), std::size_t(16));
    }

    void autoChoice()
    {
        ReconstructReport rep;
        // A mask: labels, the value scale kept and the default isovalue on the midpoint.
        FieldInput m = volumeInput(mask(16, [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(8.2)) - 5.0; }));
        m.defaultIsovalue = 3.0; // a reader's guess anywhere between the two values
        const FieldInput r = reconstructInput(m, {}, &rep);
        QCOMPARE(rep.used, Reconstruction::Labels);
        QCOMPARE(r.defaultIsovalue, 50.0);
        QVERIFY(r.volume != m.volume);
        const glm::dvec2 range = r.volume->valueRange();
        QVERIFY2(range.x > -15.0 && range.y < 115.0, qPrintable(QString("%1 %2").arg(range.x).arg(range.y)));
        // Smooth float data: the very same volume (frames equal to --reconstruct interpolate).
        auto smooth = std::make_shared<SampledField>(*m.volume);
        for (std::size_t p = 0; p < smooth->values.size(); ++p)
            smooth->values[p] = float(std::sin(0.1 * double(p)));
        const FieldInput s = volumeInput(smooth);
        QVERIFY(reconstructInput(s, {}, &rep).volume == s.volume);
        QCOMPARE(rep.used, Reconstruction::Interpolate);
        QVERIFY(QString::fromStdString(rep.reason).contains("distinct"));
        // Too small for auto.
        const FieldInput tiny = volumeInput(mask(7, shape("sphere")));
        QVERIFY(reconstructInput(tiny, {}, &rep).volume == tiny.volume);
        QVERIFY(QString::fromStdString(rep.reason).contains("8^3"));
        // The plan says the same without doing it.
        QCOMPARE(planReconstruction(m, {}).used, Reconstruction::Labels);
        QCOMPARE(planReconstruction(s, {}).used, Reconstruction::Interpolate);
        // Not a volume.
        FieldInput src;
        src.source = std::make_shared<SplineSource>(std::make_shared<const CoefficientGrid>(splineOf(s)));
        src.description = "spline";
        QVERIFY(reconstructInput(src, {}, &rep).source == src.source);
        QCOMPARE(QString::fromStdString(rep.reason), QString("not a sampled volume"));
        ReconstructOptions lab;
        lab.label = 1.0;
        QVERIFY_THROWS_EXCEPTION(InputError, reconstructInput(src, lab));
    }

    void labelsAreSmoothAndDoNotMove_data()
    {
        addNamedRows("name", {"sphere", "ellipsoid", "torus", "rounded box"});
    }
    /// The done-when on the binary sphere (and the same on rotated and concave shapes):
    /// mean normal error <= 2 degrees, p95 <= 5, mean radius bias within +-0.15 voxel. The
    /// interpolating spline of the same mask fails all of it (the metric can fail).
    void labelsAreSmoothAndDoNotMove()
    {
        QFETCH(QString, name);
        const Shape f = shape(name);
        const FieldInput m = volumeInput(mask(64, f));
        ReconstructReport rep;
        const FieldInput r = reconstructInput(m, {}, &rep);
        QCOMPARE(rep.used, Reconstruction::Labels);
        const SurfaceError e = surfaceError(splineOf(r), 50.0, f);
        const SurfaceError raw = surfaceError(splineOf(m), 50.0, f);
        qInfo("%s: labels mean %.2f p95 %.2f bias %+.3f (%d hits, %lld constrained, %.0f ms); interpolate mean %.2f p95 %.2f",
              qPrintable(name), e.meanDeg, e.p95Deg, e.bias, e.hits, (long long)rep.constrainedVoxels, rep.ms, raw.meanDeg, raw.p95Deg);
        QVERIFY(e.hits > 2000);
        QVERIFY2(e.meanDeg <= 2.0, qPrintable(QString::number(e.meanDeg)));
        QVERIFY2(e.p95Deg <= 5.0, qPrintable(QString::number(e.p95Deg)));
        QVERIFY2(std::abs(e.bias) <= 0.15, qPrintable(QString::number(e.bias)));
        QVERIFY(raw.meanDeg > 10.0);
    }

    /// Inside voxels stay inside and outside voxels outside, thin parts included (a tilted plate
    /// one voxel thick, which a Gaussian of 1.5 voxels alone erases).
    void labelsKeepTheVoxelConstraints_data()
    {
        addRows<QString>("name", {
            {"sphere", QString("sphere")},
            {"rounded box", QString("rounded box")},
            {"thin plate", QString("plate")}
        });
    }
    void labelsKeepTheVoxelConstraints()
    {
        QFETCH(QString, name);
        const glm::dmat3 R = glm::transpose(tilt());
        const Shape f = name == "plate" ? Shape([=](const glm::dvec3& p) {
            const glm::dvec3 q = R * (p - glm::dvec3(24.2, 23.9, 24.1));
            return std::max(std::abs(q.z) - 0.55, glm::length(glm::dvec2(q.x, q.y)) - 18.0);
        })
                                        : shape(name);
        const FieldInput m = volumeInput(mask(48, f));
        ReconstructReport rep;
        const FieldInput r = reconstructInput(m, {}, &rep);
        QCOMPARE(rep.used, Reconstruction::Labels);
        QCOMPARE(constraintViolations(splineOf(r), *m.volume, 50.0, 50.0), 0);
        // The plain Gaussian loses the plate: its voxel constraints are not kept.
        if (name == "plate") {
            ReconstructOptions g;
            g.mode = Reconstruction::Smooth;
            g.smoothing = 1.5;
            QVERIFY(constraintViolations(splineOf(reconstructInput(m, g)), *m.volume, 50.0, 50.0) > 100);
        }
    }

    /// A label map of three nested regions (values 0, 3, 7): each boundary keeps its voxel
    /// constraints at the midpoint between its two values; one label alone is its indicator.
    void multiLabelAndOneLabel()
    {
        auto v = mask(40, [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(20.0)) - 15.0; }, 0.0f, 3.0f);
        for (int k = 0; k < 40; ++k)
            for (int j = 0; j < 40; ++j)
                for (int i = 0; i < 40; ++i)
                    if (glm::length(glm::dvec3(i, j, k) + 0.5 - glm::dvec3(23.0, 20.0, 19.0)) < 7.5)
                        v->values[std::size_t(i) + 40 * (std::size_t(j) + 40 * std::size_t(k))] = 7.0f;
        const FieldInput m = volumeInput(v);
        ReconstructReport rep;
        const FieldInput r = reconstructInput(m, {}, &rep);
        QCOMPARE(rep.used, Reconstruction::Labels);
        QCOMPARE(rep.levels, (std::vector<double>{0.0, 3.0, 7.0}));
        const CoefficientGrid g = splineOf(r);
        QCOMPARE(constraintViolations(g, *v, 1.5, 1.5), 0);
        QCOMPARE(constraintViolations(g, *v, 5.0, 5.0), 0);
        // Label 7 alone: 0/1 indicator, isovalue 0.5, constraints of that label.
        ReconstructOptions one;
        one.label = 7.0;
        const FieldInput l = reconstructInput(m, one, &rep);
        QCOMPARE(l.defaultIsovalue, 0.5);
        QCOMPARE(rep.used, Reconstruction::Labels);
        QCOMPARE(constraintViolations(splineOf(l), *v, 5.0, 0.5), 0);
        // Label 3 alone includes nothing of label 7.
        one.label = 3.0;
        const FieldInput l3 = reconstructInput(m, one);
        QVERIFY(splineOf(l3).evalGS(glm::dvec3(23.5, 20.5, 19.5)) < 0.5);
        QVERIFY(splineOf(l3).evalGS(glm::dvec3(8.5, 20.5, 20.5)) > 0.5);
        one.label = 5.0;
        try {
            reconstructInput(m, one);
            QFAIL("label 5 does not occur");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).contains("label 5") && QString(e.what()).contains("0, 3, 7"), e.what());
        }
    }

    /// smooth:3 on a voxelised sphere of radius 16: a Gaussian of 3 voxels alone moves the
    /// isosurface inward by about sigma^2 / R = 0.56 voxel; the curvature step brings it back.
    void smoothDoesNotShrink()
    {
        const Shape f = [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(24.1, 23.8, 24.3)) - 16.0; };
        const FieldInput m = volumeInput(mask(48, f));
        ReconstructOptions o;
        o.mode = Reconstruction::Smooth;
        o.smoothing = 3.0;
        ReconstructReport rep;
        const SurfaceError e = surfaceError(splineOf(reconstructInput(m, o, &rep)), 50.0, f);
        QCOMPARE(rep.used, Reconstruction::Smooth);
        QCOMPARE(rep.smoothing, 3.0);
        qInfo("smooth:3 bias %+.3f mean %.2f p95 %.2f", e.bias, e.meanDeg, e.p95Deg);
        QVERIFY2(std::abs(e.bias) <= 0.15, qPrintable(QString::number(e.bias)));
        QVERIFY(e.meanDeg < 2.0);
        // A linear field is left as it is (Gaussian and curvature step both reproduce it).
        auto lin = std::make_shared<SampledField>(*m.volume);
        for (int k = 0; k < 48; ++k)
            for (int j = 0; j < 48; ++j)
                for (int i = 0; i < 48; ++i)
                    lin->values[std::size_t(i) + 48 * (std::size_t(j) + 48 * std::size_t(k))] = float(0.5 * i - 0.25 * j + 0.125 * k);
        const FieldInput sl = reconstructInput(volumeInput(lin), o);
        double err = 0.0;
        for (int k = 12; k < 36; ++k)
            for (int j = 12; j < 36; ++j)
                for (int i = 12; i < 36; ++i)
                    err = std::max(err, std::abs(double(sl.volume->at(i, j, k)) - lin->at(i, j, k)));
        QVERIFY2(err < 1e-4, qPrintable(QString::number(err)));
    }

    /// approximate: coefficients equal the samples, away from the faces (whose extrapolated rows
    /// reach in by (3 - 2 sqrt 2)^k).
    void approximateHasTheSamplesAsCoefficients()
    {
        auto v = mask(32, shape("sphere"));
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        for (float& x : v->values)
            x = u(rng);
        ReconstructOptions o;
        o.mode = Reconstruction::Approximate;
        const CoefficientGrid g = splineOf(reconstructInput(volumeInput(v), o));
        double err = 0.0;
        for (int k = 8; k < 24; ++k)
            for (int j = 8; j < 24; ++j)
                for (int i = 8; i < 24; ++i)
                    err = std::max(err, std::abs(g.coeff(i, j, k) - v->at(i, j, k)));
        QVERIFY2(err < 1e-5, qPrintable(QString::number(err)));
    }

    void hardCases_data()
    {
        addNamedRows("mode", {"auto", "interpolate", "approximate", "smooth:1", "labels"});
    }
    void hardCases()
    {
        QFETCH(QString, mode);
        ReconstructOptions o;
        parseReconstruction(mode.toStdString(), o);
        for (int n : {1, 2, 3}) {
            for (float scale : {1.0f, 1e30f, 1e-30f}) {
                auto v = mask(n, [](const glm::dvec3& p) { return p.x - 1.0; }, 0.0f, scale);
                const FieldInput in = volumeInput(v);
                const FieldInput r = reconstructInput(in, o);
                for (float x : r.volume->values)
                    QVERIFY(std::isfinite(x));
                const CoefficientGrid g = splineOf(r);
                for (double c : g.coefficients())
                    QVERIFY(std::isfinite(c));
            }
            // Constants stay exactly constant.
            auto c = mask(n, [](const glm::dvec3&) { return 1.0; }, 7.0f, 7.0f);
            const FieldInput rc = reconstructInput(volumeInput(c), o);
            for (float x : rc.volume->values)
                QCOMPARE(x, 7.0f);
        }
        // 1e30 mask, large enough for labels: constraints hold at that scale too.
        if (mode == "labels" || mode == "auto") {
            auto big = mask(24, [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(12.2)) - 8.0; }, 0.0f, 1e30f);
            const FieldInput r = reconstructInput(volumeInput(big), o);
            QCOMPARE(constraintViolations(splineOf(r), *big, 5e29, 5e29), 0);
        }
    }
};

QTEST_APPLESS_MAIN(TestReconstruct)
#include "tst_reconstruct.moc"
