// Exact mode's work counters (FrameParams::debugCounters) on a hand-checked ray, and the start
// pass (Renderer::setStartPassEnabled): frames with and without it against the CPU reference on
// the hard views (orbit, orthographic along cell faces, camera inside the box, thin shell).
#include "glhelpers.h"

#include "gl/heatmap.h"
#include "../common/datatable.h"

#include <QTest>

#include <cmath>

using namespace polyiso;
using namespace polyiso::gl;
using namespace polyiso::test;

namespace {
/// g = z on [-1,1]^3 (the spline reproduces a linear field exactly).
class RampZ : public FieldSource {
public:
    double value(const glm::dvec3& p) const override { return p.z; }
    Box3 domain() const override { return Box3{glm::dvec3(-1.0), glm::dvec3(1.0)}; }
    bool definedOutside() const override { return true; }
};
} // namespace

class TstGlWorkCounters : public RendererTest {
    Q_OBJECT

private:
    bool draw(const FrameParams& p, RenderImage& img, WorkCounters& wc)
    {
        if (!m_renderer.draw(p) || !m_renderer.readback(img) || !m_renderer.readbackCounters(wc)) {
            qWarning("%s", m_renderer.errorString().c_str());
            return false;
        }
        return true;
    }

private slots:
    // g = z, 16 cells per axis (cell k spans z in [-1 + k/8, -1 + (k+1)/8]), 4-cell level-0
    // bricks, levels of 4, 8 and 16 cells. The orthographic front view looks along -z from
    // z = 1; the isovalue is the centre of cell 5. A cell's Bernstein range is exactly its z
    // range (rounded outward), so the only cell that holds the isovalue is cell 5, the only
    // level-0 brick brick 1 (cells 4..7), the only level-1 brick the lower one (cells 0..7).
    // Without the start pass the ray enters at cell 15: level-0 brick 3 fails, level 1 (cells
    // 8..15) fails, level 2 holds it (3 pyramid tests), the box of cells 8..15 is skipped to
    // cell 7, where brick 1 passes (1 test). Then cells 7, 6, 5 are visited (3), one polynomial
    // is built (cell 5), and its root is isolated at the first node (a linear polynomial: one
    // sign change) and polished by Newton in one or two steps (2 or 3 root iterations); the
    // opaque hit ends the ray. With the start pass the ray starts less than a cell above
    // cell 8 (margin: two pixel footprints of 1/4 cell), so the same cells are visited.
    void countersOnAHandCheckedRay_data()
    {
        addRows<bool>("startPass", {{"start pass off", false}, {"start pass on", true}});
    }
    void countersOnAHandCheckedRay()
    {
        QFETCH(bool, startPass);
        FieldInput in;
        in.source = std::make_shared<RampZ>();
        BuildOptions opt;
        opt.cellsLongest = 16;
        const BuiltGrid g = buildGrid(in, opt);
        QCOMPARE(g.pyramid->levels().size(), std::size_t(3));
        QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
        m_renderer.setStartPassEnabled(startPass);
        FrameParams p;
        p.width = p.height = 64; // 4 pixels per cell; pixel 32 is at x = y = 8.125 cells
        p.camera = Camera::orthoFront(g.grid->grid().box);
        p.isovalue = -1.0 + 5.5 / 8.0;
        p.debugCounters = true;
        RenderImage img;
        WorkCounters wc;
        QVERIFY(draw(p, img, wc));
        QCOMPARE(wc.width, 64);
        QCOMPARE(wc.height, 64);
        const glm::vec4 c = wc.perPixel[32 * 64 + 32];
        qInfo("counters at (32,32): cells %g polys %g root iterations %g pyramid tests %g", double(c.x), double(c.y), double(c.z),
              double(c.w));
        QVERIFY(std::isfinite(img.depth[32 * 64 + 32]));
        QCOMPARE(double(c.x), 3.0);
        QCOMPARE(double(c.y), 1.0);
        QVERIFY2(c.z >= 2.0f && c.z <= 3.0f, "one subdivision node and one or two Newton steps");
        QCOMPARE(double(c.w), 4.0);
        // Every pixel's ray is such a ray: the whole frame has the same first three counts.
        const WorkSummary s = summarizeCounters(wc);
        QCOMPARE(s.sum[0], 3.0 * 64 * 64);
        QCOMPARE(s.sum[1], 1.0 * 64 * 64);
        // The counting variant draws the normal frame.
        p.debugCounters = false;
        p.outputHitDepth = true;
        QVERIFY(m_renderer.draw(p));
        RenderImage plain;
        QVERIFY(m_renderer.readback(plain));
        QVERIFY(plain.rgba == img.rgba);
        QVERIFY(plain.depth == img.depth);

        // An isovalue outside the field's range: no cell, no polynomial. Without the start pass
        // each ray tests level 0, 1 and 2 once; with it no ray is cast (the frame is cleared).
        p.isovalue = 5.0;
        p.debugCounters = true;
        QVERIFY(draw(p, img, wc));
        const WorkSummary none = summarizeCounters(wc);
        QCOMPARE(none.sum[0], 0.0);
        QCOMPARE(none.sum[1], 0.0);
        QCOMPARE(none.sum[2], 0.0);
        QCOMPARE(none.max[3], startPass ? 0.0 : 3.0);
        m_renderer.setStartPassEnabled(true);
    }

    void countersNeedExact()
    {
        const BuiltGrid g = analyticGrid("sphere", 16);
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        FrameParams p;
        p.width = p.height = 16;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
        p.mode = RenderMode::PaperMarch;
        p.debugCounters = true;
        QVERIFY(!m_renderer.draw(p));
        QVERIFY(QString::fromStdString(m_renderer.errorString()).contains(QStringLiteral("Exact")));
        WorkCounters wc;
        p.mode = RenderMode::Exact;
        p.debugCounters = false;
        p.outputHitDepth = true;
        QVERIFY(m_renderer.draw(p));
        QVERIFY2(!m_renderer.readbackCounters(wc), "no counters after a frame drawn without them");
    }

    // The start pass must not lose a hit: frames with and without it, both against the
    // reference (0 missed, 0 extra away from silhouettes), the views of the hard cases.
    void startPassKeepsEveryHit_data()
    {
        addColumns<QString, int, int>("field", "cells",
                                      "view"); // 0 orbit, 1 orthographic front, 2 camera inside the box, 3 far
        QTest::newRow("torus") << "torus" << 40 << 0;
        QTest::newRow("tangle-ortho") << "tangle" << 40 << 1;
        QTest::newRow("sphere-on-faces") << "sphere" << 96 << 1;
        QTest::newRow("tangle-inside") << "tangle" << 40 << 2;
        QTest::newRow("thin-shell") << "thin-shell" << 64 << 0;
        QTest::newRow("marschner-lobb-far") << "marschner-lobb" << 64 << 3;
    }
    void startPassKeepsEveryHit()
    {
        QFETCH(QString, field);
        QFETCH(int, cells);
        QFETCH(int, view);
        const BuiltGrid g = analyticGrid(field.toStdString(), cells);
        const double iso = makeAnalytic(field.toStdString())->defaultIsovalue();
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        const int size = view == 1 ? 48 : 112;
        FrameParams p;
        p.width = p.height = size;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, view == 3 ? 12.0 : 1.6, view == 3 ? 6.0 : 30.0);
        if (view == 1)
            p.camera = Camera::orthoFront(g.grid->grid().box);
        if (view == 2) {
            p.camera.eye = glm::dvec3(0.4, 0.3, 2.6);
            p.camera.target = glm::dvec3(0.0);
            p.camera.fovYDeg = 70.0;
        }
        p.isovalue = iso;
        p.outputHitDepth = true;
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, size, size, iso, p.shading);
        RenderImage on, off;
        m_renderer.setStartPassEnabled(false);
        QVERIFY(renderFrame(m_renderer, p, off));
        m_renderer.setStartPassEnabled(true);
        QVERIFY(renderFrame(m_renderer, p, on));
        const FrameDiff dOn = compareFrames(on, ref), dOff = compareFrames(off, ref), dMutual = compareFrames(on, off);
        qInfo("%s: on %s | off %s | on vs off %s", QTest::currentDataTag(), qPrintable(describe(dOn)), qPrintable(describe(dOff)),
              qPrintable(describe(dMutual)));
        QVERIFY2(dOn.refHits > 0, "the view must show the surface");
        QVERIFY2(dOn.missed <= dOff.missed && dOn.extra <= dOff.extra, qPrintable(describe(dOn)));
        QVERIFY2(dOn.outsideBand == 0, qPrintable(describe(dOn)));
        QCOMPARE(dMutual.missed, std::int64_t(0));
        QCOMPARE(dMutual.extra, std::int64_t(0));
        QVERIFY2(dMutual.depthMax <= 1e-5 * g.grid->grid().box.diagonal(), qPrintable(describe(dMutual)));
        QVERIFY2(dMutual.colorMax <= 1.0 / 255 + 1e-12, qPrintable(describe(dMutual)));
    }
};

QTEST_GUILESS_MAIN(TstGlWorkCounters)
#include "tst_gl_workcounters.moc"
