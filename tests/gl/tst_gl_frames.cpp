// GL frames against the double-precision CPU reference tracer on analytic fields, the thin-shell
// miss counts of both modes, transparency, slices, the clip box and gl_FragDepth.
#include "glhelpers.h"

#include "gl/colormaps.h"
#include "sources/sources.h"
#include "../common/datatable.h"

#include <QDir>
#include <QFile>
#include <QTest>

#include <cmath>
#include <cstring>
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

    /// Renders p, and the reference tracer's frame of the same camera, size, isovalue and
    /// shading; logs the difference and, where hit pixels differ, writes both as failure images
    /// named `name`. False if the GL frame could not be drawn.
    bool renderWithReference(const CoefficientGrid& grid, const BoundsPyramid* pyramid, const FrameParams& p,
                             const QString& name, RenderImage& img, RenderImage& ref, FrameDiff& d)
    {
        if (!render(p, img))
            return false;
        ref = renderReference(grid, pyramid, p.camera, p.width, p.height, p.isovalue, p.shading);
        d = compareFrames(img, ref);
        qInfo("%s: %s", qPrintable(name), qPrintable(describe(d)));
        if (d.missed + d.extra != 0)
            writeFailureImages(name, img, ref);
        return true;
    }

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

    // A row of grazing rays from a far camera. g = (y - 4)^2 + (z - 4)^2 on a 16x8x8 grid of unit
    // cells (integer coefficients, exact in float; the spline reproduces the quadratic), isovalue 4:
    // a cylinder of radius 2 around the x axis line y = z = 4. The camera looks at (8, 4, 4) from
    // 1000 cells away along (0, -1, -1) with the axis as its right vector, so every ray of one pixel
    // row passes the axis at the same distance h (the row's plane contains the axis direction); the
    // field of view puts h = 2 - 1e-5 on row 3. Those 32 double rays dip into the cylinder by 1e-5
    // cells (g 4e-5 below the isovalue over 6e-3 cells). The float ray of the shader (origin and
    // direction uniforms, normalize, o + t d at |o| ~ 700 cells) lies up to ~1e-4 cells off them,
    // so its polynomial may stay above the isovalue: before the cell was searched again on the
    // double ray (traverse.glsl preciseCellSegment), llvmpipe (Mesa 22.3) missed 24 of the 32 pixels here.
    void grazingRowFromFarCamera()
    {
        GridSpec spec;
        spec.dims = glm::ivec3(16, 8, 8);
        spec.box = Box3{glm::dvec3(0.0), glm::dvec3(16.0, 8.0, 8.0)};
        const glm::ivec3 cd = spec.dims + 2;
        std::vector<double> c(std::size_t(cd.x) * std::size_t(cd.y) * std::size_t(cd.z));
        // Coefficient j of an axis sits at s = j + 1/2 (j = -1..N): (j + 1/2 - 4)^2 - 1/4 = j^2 - 7j + 12
        // makes the quadratic B-spline equal (s - 4)^2 exactly.
        auto q = [](int j) { return double(j * j - 7 * j + 12); };
        for (int k = 0; k < cd.z; ++k)
            for (int j = 0; j < cd.y; ++j)
                for (int i = 0; i < cd.x; ++i)
                    c[std::size_t(i) + std::size_t(cd.x) * (std::size_t(j) + std::size_t(cd.y) * std::size_t(k))] = q(j - 1) + q(k - 1);
        const CoefficientGrid grid = CoefficientGrid::fromCoefficients(spec, std::move(c));
        const BoundsPyramid pyramid = BoundsPyramid::build(grid);
        QCOMPARE(grid.evalGS(glm::dvec3(3.3, 5.25, 2.5)), 1.25 * 1.25 + 1.5 * 1.5);
        QVERIFY2(m_renderer.setGrid(grid, pyramid), m_renderer.errorString().c_str());

        const int size = 32, row = 3;
        const double iso = 4.0, distance = 1000.0, depth = 1e-5;
        FrameParams p;
        p.width = p.height = size;
        p.isovalue = iso;
        p.outputHitDepth = true;
        const glm::dvec3 target(8.0, 4.0, 4.0);
        p.camera.target = target;
        p.camera.eye = target + distance * glm::normalize(glm::dvec3(0.0, 1.0, 1.0));
        p.camera.up = glm::dvec3(0.0, 1.0, 0.0);
        // Row r's rays have y = ndc_y tan(fov/2) and pass the axis at distance
        // L y / sqrt(1 + y^2): solve for h = 2 - depth on row 3.
        const double ndcY = 1.0 - (row + 0.5) * 2.0 / size, sh = (2.0 - depth) / distance;
        p.camera.fovYDeg = 2.0 * glm::degrees(std::atan(sh / (ndcY * std::sqrt(1.0 - sh * sh))));
        const CameraBasisWS b = p.camera.basis();
        QVERIFY(std::abs(b.right.x - 1.0) < 1e-12);

        RenderImage img, ref;
        FrameDiff d;
        QVERIFY(renderWithReference(grid, &pyramid, p, QStringLiteral("gl-grazing-row"), img, ref, d));
        int refRow = 0, glRow = 0;
        for (int x = 0; x < size; ++x) {
            refRow += std::isfinite(ref.depth[std::size_t(row * size + x)]);
            glRow += std::isfinite(img.depth[std::size_t(row * size + x)]);
        }
        qInfo("grazing row %d: reference hits %d of %d, GL %d", row, refRow, size, glRow);
        QCOMPARE(refRow, size); // the double rays all dip into the cylinder ...
        QCOMPARE(glRow, size);  // ... and Exact finds every one of them
        QVERIFY(ref.hitCount() > size * size / 4);
        QCOMPARE(d.missed, std::int64_t(0));
        QCOMPARE(d.extra, std::int64_t(0));
    }

    // The hit that Exact missed in the quick bench (kitten.xyz at N = 64, 160x160, the bench's
    // oblique view, isovalue 0): pixel (58, 116) on the silhouette. Its double ray dips 1.1e-6
    // cells into the surface in cell (10, 10, 22) (g 2.2e-8 below the isovalue); the shader's
    // float ray passes 6.9e-6 cells from the reference hit and its cell segment's ends another
    // 2-4e-6 cells off, so its polynomial stayed 2.6e-8 above the isovalue and the cell was
    // rejected. The whole frame must match the reference's hit pixels.
    void kittenSilhouettePixel()
    {
        const FieldInput in = openSource(POLYISO_TEST_DATA "/points/kitten.xyz");
        BuildOptions opt;
        opt.cellsLongest = 64;
        const BuiltGrid g = buildGrid(in, opt);
        QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
        const int size = 160;
        const double iso = 0.0;
        const FrameParams p = orbitFrame(g, size, iso);
        RenderImage img, ref;
        FrameDiff d;
        QVERIFY(renderWithReference(*g.grid, g.pyramid.get(), p, QStringLiteral("gl-kitten-silhouette"), img, ref, d));
        const std::size_t px = std::size_t(116 * size + 58);
        QVERIFY2(std::isfinite(ref.depth[px]), "the reference hits pixel (58, 116)");
        QVERIFY2(std::isfinite(img.depth[px]), "Exact hits pixel (58, 116)");
        QVERIFY(std::abs(double(img.depth[px]) - double(ref.depth[px])) < 1e-4);
        QVERIFY(ref.hitCount() > size * size / 10);
        QCOMPARE(d.missed, std::int64_t(0));
        QCOMPARE(d.extra, std::int64_t(0));
    }

    // A dense grid's coefficients as a buffer texture (the default where they fit) and as a 3D
    // texture are the same floats: the same frame to the byte, surface and slice, and the
    // reference's hit pixels.
    void coefficientStores()
    {
        const FieldInput in = openSource(POLYISO_TEST_DATA "/points/kitten.xyz");
        BuildOptions opt;
        opt.cellsLongest = 48;
        const BuiltGrid g = buildGrid(in, opt);
        const int size = 128;
        const double iso = 0.0;
        FrameParams p = orbitFrame(g, size, iso);
        Slice sl = Slice::axisAligned(2, g.grid->grid().box.center().z);
        sl.window = glm::dvec2(-0.05, 0.05);
        sl.opacity = 0.6;
        p.slices = {sl};
        RenderImage frames[2];
        for (int store = 0; store < 2; ++store) {
            m_renderer.setCoefficientBufferEnabled(store == 0);
            QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
            QCOMPARE(m_renderer.usesCoefficientBuffer(), store == 0);
            QVERIFY(render(p, frames[store]));
        }
        m_renderer.setCoefficientBufferEnabled(true);
        QVERIFY(frames[0].rgba == frames[1].rgba);
        QCOMPARE(frames[0].depth.size(), frames[1].depth.size());
        QVERIFY(std::memcmp(frames[0].depth.data(), frames[1].depth.data(), frames[0].depth.size() * sizeof(float)) == 0);
        // The surface alone against the reference (the slice would cover hits).
        p.slices.clear();
        RenderImage img, ref;
        FrameDiff d;
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        QVERIFY(renderWithReference(*g.grid, g.pyramid.get(), p, QStringLiteral("gl-coefficient-stores"), img, ref, d));
        QVERIFY(ref.hitCount() > size * size / 10);
        QCOMPARE(d.missed, std::int64_t(0));
        QCOMPARE(d.extra, std::int64_t(0));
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
