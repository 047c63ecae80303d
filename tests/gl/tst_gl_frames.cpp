// GL frames against the double-precision CPU reference tracer on analytic fields, the thin-shell
// miss counts of both modes, transparency, slices, the clip box and gl_FragDepth.
#include "glhelpers.h"

#include "gl/colormaps.h"
#include "../common/datatable.h"

#include <QDir>
#include <QFile>
#include <QTest>

#include <cmath>
#include <limits>
#include <utility>

using namespace polyiso;
using namespace polyiso::gl;
using namespace polyiso::test;


namespace {
/// A linear field a . p on [-1,1]^3 (the spline reproduces it exactly).
class LinearSource : public FieldSource {
public:
    explicit LinearSource(glm::dvec3 a) : m_a(a) {}
    double value(const glm::dvec3& p) const override { return glm::dot(m_a, p); }
    Box3 domain() const override { return Box3{glm::dvec3(-1.0), glm::dvec3(1.0)}; }
    bool definedOutside() const override { return true; }

private:
    glm::dvec3 m_a;
};

BuiltGrid linearGrid(glm::dvec3 a, int cells)
{
    FieldInput in;
    in.source = std::make_shared<LinearSource>(a);
    BuildOptions opt;
    opt.cellsLongest = cells;
    return buildGrid(in, opt);
}

glm::dvec3 pixelColor(const RenderImage& im, int x, int y)
{
    const std::size_t i = (std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * 4;
    return glm::dvec3(im.rgba[i], im.rgba[i + 1], im.rgba[i + 2]) / 255.0;
}
double maxAbs(const glm::dvec3& v) { return std::max(std::abs(v.x), std::max(std::abs(v.y), std::abs(v.z))); }
} // namespace

class TstGlFrames : public RendererTest {
    Q_OBJECT

private slots:
    // Tolerances, per field (see the table's comment for the reasons).
    void matchesReference_data()
    {
        addColumns<QString, int, int, int, double, double, double, double, double>( //
            "field", "cells",
            "view",      // 0 orbit, 1 orthographic front, 2 camera inside the box
            "size",
            "band",      // max fraction of mismatched pixels (all in the silhouette band)
            "depthMax",  // max |t_gl - t_ref| / box diagonal over common hits
            "depthMean", // mean of the same
            "colorMax",  // max channel difference (0..1) over common hits
            "colorMean");
        // The GL side runs in float, the reference in double: t and the normal carry float
        // rounding (~1e-7 relative), which a grazing hit turns into a larger t error, so the max
        // is looser than the mean. Measured on llvmpipe (Mesa 22.3): depth max <= 3.5e-5 diag,
        // mean <= 2e-6 diag, colour max 2/255; the limits leave ~3x headroom. The orthographic
        // rows have rays parallel to cell faces (zero direction components).
        const double b = 0.003, dMax = 1e-4, dMean = 5e-6, cMax = 3.0 / 255, cMean = 0.5 / 255;
        QTest::newRow("sphere") << "sphere" << 40 << 0 << 112 << b << dMax << dMean << cMax << cMean;
        QTest::newRow("torus") << "torus" << 40 << 0 << 112 << b << dMax << dMean << cMax << cMean;
        QTest::newRow("torus-ortho") << "torus" << 40 << 1 << 112 << b << dMax << dMean << cMax << cMean;
        // 48 pixels over 96 cells: every ray runs along cell faces in x and y (to rounding).
        QTest::newRow("sphere-on-faces") << "sphere" << 96 << 1 << 48 << b << dMax << dMean << cMax << cMean;
        QTest::newRow("tangle") << "tangle" << 40 << 0 << 112 << b << dMax << dMean << cMax << cMean;
        QTest::newRow("tangle-inside") << "tangle" << 40 << 2 << 112 << b << dMax << dMean << cMax << cMean;
        QTest::newRow("marschner-lobb") << "marschner-lobb" << 48 << 0 << 112 << b << dMax << dMean << cMax << cMean;
        QTest::newRow("thin-shell") << "thin-shell" << 48 << 0 << 112 << b << dMax << dMean << cMax << cMean;
        QTest::newRow("thin-shell-ortho") << "thin-shell" << 48 << 1 << 112 << b << dMax << dMean << cMax << cMean;
    }
    void matchesReference()
    {
        QFETCH(QString, field);
        QFETCH(int, cells);
        QFETCH(int, view);
        QFETCH(int, size);
        QFETCH(double, band);
        QFETCH(double, depthMax);
        QFETCH(double, depthMean);
        QFETCH(double, colorMax);
        QFETCH(double, colorMean);
        const BuiltGrid g = analyticGrid(field.toStdString(), cells);
        auto src = makeAnalytic(field.toStdString());
        const double iso = src->defaultIsovalue();
        QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
        FrameParams p = orbitFrame(g, size, iso);
        if (view == 1)
            p.camera = Camera::orthoFront(g.grid->grid().box);
        if (view == 2) {
            p.camera.eye = glm::dvec3(0.4, 0.3, 2.6); // inside the [-3,3]^3 box, outside the surface
            p.camera.target = glm::dvec3(0.0, 0.0, 0.0);
            p.camera.fovYDeg = 70.0;
        }
        RenderImage img;
        QVERIFY(render(p, img));
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, size, size, iso, p.shading);
        const FrameDiff d = compareFrames(img, ref);
        if (qEnvironmentVariableIsSet("POLYISO_GL_DEBUG")) {
            for (int i = 0; i < size * size; ++i) {
                const float a = img.depth[std::size_t(i)], b = ref.depth[std::size_t(i)];
                if (std::isfinite(a) && std::isfinite(b) && std::abs(a - b) > 1e-3)
                    qInfo("px %d %d gl %.6f ref %.6f", i % size, i / size, double(a), double(b));
            }
        }
        const double diag = g.grid->grid().box.diagonal();
        qInfo("%s N=%d: %s", QTest::currentDataTag(), cells, qPrintable(describe(d)));
        const bool pass = d.refHits > d.pixels / 20 && d.outsideBand == 0
            && double(d.missed + d.extra) <= band * double(d.pixels) && d.depthMax <= depthMax * diag
            && d.depthMean <= depthMean * diag && d.colorMax <= colorMax + 1e-12 && d.colorMean <= colorMean;
        if (!pass)
            writeFailureImages(QStringLiteral("gl-frames-") + QString::fromLatin1(QTest::currentDataTag()), img, ref);
        QVERIFY2(d.refHits > d.pixels / 20, "the view must show the surface");
        QVERIFY2(d.outsideBand == 0, qPrintable(describe(d)));
        QVERIFY2(double(d.missed + d.extra) <= band * double(d.pixels), qPrintable(describe(d)));
        QVERIFY2(d.depthMax <= depthMax * diag, qPrintable(describe(d)));
        QVERIFY2(d.depthMean <= depthMean * diag, qPrintable(describe(d)));
        QVERIFY2(d.colorMax <= colorMax + 1e-12, qPrintable(describe(d)));
        QVERIFY2(d.colorMean <= colorMean, qPrintable(describe(d)));
    }

    // Exact mode must find every hit of the thin shell that the reference finds. PaperMarch at
    // Mmax = 100 may miss; the count is recorded (qInfo + test-output file) to keep it visible.
    void thinShellMisses()
    {
        const BuiltGrid g = analyticGrid("thin-shell", 64);
        QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
        const int size = 128;
        FrameParams p = orbitFrame(g, size, 1e-4);
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, size, size, 1e-4, p.shading);
        RenderImage exact, paper100, paper200;
        QVERIFY(render(p, exact));
        p.mode = RenderMode::PaperMarch;
        p.maxSteps = 100;
        QVERIFY(render(p, paper100));
        p.maxSteps = 200;
        QVERIFY(render(p, paper200));
        const FrameDiff de = compareFrames(exact, ref), d100 = compareFrames(paper100, ref), d200 = compareFrames(paper200, ref);
        const QString line = QStringLiteral("thin-shell N=64 %1x%1: reference hits %2; missed: Exact %3, PaperMarch(100) %4, PaperMarch(200) %5")
                                 .arg(size).arg(ref.hitCount()).arg(de.missed).arg(d100.missed).arg(d200.missed);
        qInfo("%s", qPrintable(line));
        QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT));
        QFile f(QStringLiteral(POLYISO_TEST_OUT "/gl-thin-shell-misses.txt"));
        if (f.open(QIODevice::WriteOnly | QIODevice::Truncate))
            f.write(line.toUtf8() + '\n');
        if (de.missed != 0)
            writeFailureImages(QStringLiteral("gl-thin-shell-exact"), exact, ref);
        QVERIFY(ref.hitCount() > size * size / 20);
        QCOMPARE(de.missed, std::int64_t(0));
        QVERIFY2(de.outsideBand == 0, qPrintable(describe(de)));
        // PaperMarch's sign test cannot invent hits far from the surface: its extra hits stay in the band.
        QVERIFY2(d100.outsideBand <= d100.missed, qPrintable(describe(d100)));
    }

    // Two nested spheres seen head-on at the centre pixel: the composited colour is known.
    void transparencyComposite_data()
    {
        addColumns<int, double, double>("cells", "innerR", "outerR");
        // 16 cells: 0.70 and 0.71 fall in the same cell along the centre ray.
        QTest::newRow("separate-cells") << 24 << 0.4 << 0.8;
        QTest::newRow("same-cell") << 16 << 0.70 << 0.71;
    }
    void transparencyComposite()
    {
        QFETCH(int, cells);
        QFETCH(double, innerR);
        QFETCH(double, outerR);
        const BuiltGrid g = analyticGrid("sphere", cells);
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        const int size = 97; // odd: the centre pixel's ray runs along the z axis
        FrameParams p;
        p.width = p.height = size;
        p.camera = Camera::orthoFront(g.grid->grid().box);
        p.outputHitDepth = true;
        p.shading.backgroundColor = glm::dvec3(0.1, 0.2, 0.3);
        const double aIn = 0.4, aOut = 0.25;
        const glm::dvec3 cIn(0.9, 0.2, 0.1), cOut(0.1, 0.8, 0.3);
        auto shadeHeadOn = [&](const glm::dvec3& col) {
            Shading s = p.shading;
            s.surfaceColor = col;
            return shadeBlinnPhong(s, p.camera, glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1));
        };
        const glm::dvec3 sIn = shadeHeadOn(cIn), sOut = shadeHeadOn(cOut), bg = p.shading.backgroundColor;

        // (a) both transparent: outer front, inner front, inner back, outer back, background.
        p.opaqueEnabled = false;
        p.transparent = {{innerR * innerR, cIn, aIn}, {outerR * outerR, cOut, aOut}};
        RenderImage img;
        QVERIFY(render(p, img));
        glm::dvec3 expect(0.0);
        double T = 1.0;
        for (auto [c, a] : {std::pair{sOut, aOut}, {sIn, aIn}, {sIn, aIn}, {sOut, aOut}}) {
            expect += T * a * c;
            T *= 1.0 - a;
        }
        expect += T * bg;
        const glm::dvec3 got = pixelColor(img, size / 2, size / 2);
        QVERIFY2(maxAbs(got - expect) <= 1.5 / 255, qPrintable(QStringLiteral("got %1 %2 %3, expected %4 %5 %6")
                                                                   .arg(got.x).arg(got.y).arg(got.z).arg(expect.x).arg(expect.y).arg(expect.z)));
        QVERIFY(!std::isfinite(img.depth[std::size_t(size / 2) * size + size / 2])); // no opaque hit

        // (b) the inner sphere opaque: outer front, then the inner sphere ends the ray.
        p.opaqueEnabled = true;
        p.isovalue = innerR * innerR;
        p.shading.surfaceColor = cIn;
        p.transparent = {{outerR * outerR, cOut, aOut}};
        QVERIFY(render(p, img));
        const glm::dvec3 expectB = aOut * sOut + (1.0 - aOut) * sIn;
        const glm::dvec3 gotB = pixelColor(img, size / 2, size / 2);
        QVERIFY2(maxAbs(gotB - expectB) <= 1.5 / 255, qPrintable(QStringLiteral("got %1 %2 %3, expected %4 %5 %6")
                                                                     .arg(gotB.x).arg(gotB.y).arg(gotB.z).arg(expectB.x).arg(expectB.y).arg(expectB.z)));
        // The opaque hit depth is the distance from the image plane (z = 1) to z = innerR.
        QVERIFY(std::abs(double(img.depth[std::size_t(size / 2) * size + size / 2]) - (1.0 - innerR)) < 1e-4);
    }

    // The frame does not depend on the order of the transparent isovalue list.
    void transparencyOrderIndependent()
    {
        const BuiltGrid g = analyticGrid("torus", 32);
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        FrameParams p = orbitFrame(g, 96, 0.02);
        const std::vector<TransparentSurface> list = {{0.0625, {0.2, 0.4, 0.9}, 0.3}, {0.04, {0.9, 0.3, 0.2}, 0.5},
                                                      {0.1, {0.3, 0.9, 0.3}, 0.2}};
        RenderImage a, b, c;
        p.transparent = list;
        QVERIFY(render(p, a));
        p.transparent = {list[2], list[0], list[1]};
        QVERIFY(render(p, b));
        p.transparent = {list[1], list[2], list[0]};
        QVERIFY(render(p, c));
        QVERIFY(a.rgba == b.rgba);
        QVERIFY(a.rgba == c.rgba);
        QVERIFY(a.depth == b.depth);
        // And the transparent layers change the picture (the test would be empty otherwise).
        RenderImage none;
        p.transparent.clear();
        QVERIFY(render(p, none));
        QVERIFY(none.rgba != a.rgba);
    }

    // Slices through linear fields show the colour map's value at each pixel.
    void slices_data()
    {
        addColumns<int, int, double>("kind", // 0: g = x, slice z = 0 (axis-aligned); 1: g = z, plane x + z = 0
                                     "map", "opacity");
        QTest::newRow("axis-gray") << 0 << int(ColorMap::Grayscale) << 1.0;
        QTest::newRow("axis-viridis") << 0 << int(ColorMap::Viridis) << 1.0;
        QTest::newRow("axis-gray-translucent") << 0 << int(ColorMap::Grayscale) << 0.5;
        QTest::newRow("plane-coolwarm") << 1 << int(ColorMap::CoolWarm) << 1.0;
    }
    void slices()
    {
        QFETCH(int, kind);
        QFETCH(int, map);
        QFETCH(double, opacity);
        const BuiltGrid g = linearGrid(kind == 0 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1), 8);
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        const int size = 101;
        FrameParams p;
        p.width = p.height = size;
        p.camera = Camera::orthoFront(g.grid->grid().box);
        p.outputHitDepth = true;
        p.opaqueEnabled = false;
        p.shading.backgroundColor = glm::dvec3(0.0, 0.5, 1.0);
        Slice sl = kind == 0 ? Slice::axisAligned(2, 0.0) : Slice{};
        if (kind == 1) {
            sl.normalWS = glm::dvec3(1, 0, 1);
            sl.offset = 0.0;
        }
        sl.colorMap = ColorMap(map);
        sl.window = glm::dvec2(-1.0, 1.0);
        sl.opacity = opacity;
        p.slices = {sl};
        RenderImage img;
        QVERIFY(render(p, img));
        double worst = 0.0;
        for (int y = 2; y < size - 2; ++y)
            for (int x = 2; x < size - 2; ++x) {
                const double wx = -1.0 + (x + 0.5) * 2.0 / size;
                // g = x on the plane z = 0; g = z = -x on the plane x + z = 0.
                const double value = kind == 0 ? wx : -wx;
                const glm::dvec3 expect = opacity * colorMapValue(ColorMap(map), (value + 1.0) / 2.0)
                    + (1.0 - opacity) * p.shading.backgroundColor;
                worst = std::max(worst, maxAbs(pixelColor(img, x, y) - expect));
            }
        // 8-bit output (0.5/255) + the 256-entry table's linear interpolation of the map.
        QVERIFY2(worst <= 2.0 / 255, qPrintable(QStringLiteral("worst channel error %1").arg(worst * 255)));
    }

    // The clip box cuts the sphere; inside it the first crossing is the back side.
    void clipBox()
    {
        const BuiltGrid g = analyticGrid("sphere", 24);
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        const int size = 96;
        FrameParams p;
        p.width = p.height = size;
        p.camera = Camera::orthoFront(g.grid->grid().box); // rays along -z from z = 1
        p.isovalue = 0.36;                                 // r = 0.6
        p.outputHitDepth = true;
        p.clipEnabled = true;
        p.clipBox = Box3{glm::dvec3(-0.5, -2.0, -2.0), glm::dvec3(2.0, 2.0, 0.3)};
        RenderImage img;
        QVERIFY(render(p, img));
        int checked = 0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double wx = -1.0 + (x + 0.5) * 2.0 / size, wy = 1.0 - (y + 0.5) * 2.0 / size;
                const double r2 = wx * wx + wy * wy;
                const float t = img.depth[std::size_t(y) * size + std::size_t(x)];
                if (std::abs(wx + 0.5) < 0.03 || std::abs(r2 - 0.36) < 0.03 || std::abs(r2 - 0.27) < 0.02)
                    continue; // pixels on the clip edge or silhouettes
                double expect = std::numeric_limits<double>::infinity();
                if (wx > -0.5 && r2 < 0.36)
                    expect = r2 < 0.27 ? 1.0 + std::sqrt(0.36 - r2)  // entered inside: back side
                                       : 1.0 - std::sqrt(0.36 - r2); // front side below z = 0.3
                if (std::isinf(expect))
                    QVERIFY2(std::isinf(t), qPrintable(QStringLiteral("pixel %1,%2 should miss, t=%3").arg(x).arg(y).arg(t)));
                else
                    QVERIFY2(std::abs(double(t) - expect) < 1e-4,
                             qPrintable(QStringLiteral("pixel %1,%2: t=%3, expected %4").arg(x).arg(y).arg(t).arg(expect)));
                ++checked;
            }
        QVERIFY(checked > size * size / 2);
    }

    // gl_FragDepth of the first opaque hit follows the host's projection.
    void fragDepth_data()
    {
        addRows<bool>("ortho", {{"orthographic", true}, {"perspective", false}});
    }
    void fragDepth()
    {
        QFETCH(bool, ortho);
        const BuiltGrid g = analyticGrid("sphere", 24);
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        const int size = 97;
        FrameParams p;
        p.width = p.height = size;
        p.camera = ortho ? Camera::orthoFront(g.grid->grid().box) : Camera::orbit(g.grid->grid().box, 0.0, 0.0, 1.2);
        p.isovalue = 0.36;
        p.outputHitDepth = true;
        p.nearPlane = 0.05;
        p.farPlane = 20.0;
        RenderImage img;
        QVERIFY(render(p, img));
        std::vector<float> wd;
        QVERIFY(m_renderer.readbackWindowDepth(wd));
        const double n = p.nearPlane, f = p.farPlane;
        int hits = 0;
        for (int y = 0; y < size; y += 3)
            for (int x = 0; x < size; x += 3) {
                const std::size_t i = std::size_t(y) * size + std::size_t(x);
                if (!std::isfinite(img.depth[i])) {
                    QCOMPARE(wd[i], 1.0f);
                    continue;
                }
                ++hits;
                // Eye-space distance along the view axis; the standard GL depth of it.
                const Ray ray = p.camera.rayForPixel(x, y, size, size);
                const double zEye = double(img.depth[i]) * glm::dot(ray.dir, p.camera.basis().forward);
                const double expect = ortho ? (zEye - n) / (f - n) : (f / (f - n)) * (1.0 - n / zEye);
                QVERIFY2(std::abs(double(wd[i]) - expect) < 2e-5,
                         qPrintable(QStringLiteral("pixel %1,%2: depth %3, expected %4").arg(x).arg(y).arg(wd[i]).arg(expect)));
            }
        QVERIFY(hits > 50);
    }
};

QTEST_GUILESS_MAIN(TstGlFrames)
#include "tst_gl_frames.moc"
