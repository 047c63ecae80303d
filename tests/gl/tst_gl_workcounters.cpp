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
        opt.brickCells = 4; // the bricks the counts below were worked out for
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
                                      "view"); // 0 orbit, 1 orthographic front, 2 camera inside the box, 3 far,
                                               // 4 orbit on a 113 x 97 frame (start texels of 4 x 4
                                               // pixels cut by the frame's edges), 5 and 6 an
                                               // orbit zoomed in (fov 8) on 113 x 97 and 5 x 5
                                               // frames (the surface reaches every edge and the
                                               // last texel's centre ray lies beyond the frame)
        QTest::newRow("torus") << "torus" << 40 << 0;
        QTest::newRow("tangle-ortho") << "tangle" << 40 << 1;
        QTest::newRow("sphere-on-faces") << "sphere" << 96 << 1;
        QTest::newRow("tangle-inside") << "tangle" << 40 << 2;
        QTest::newRow("thin-shell") << "thin-shell" << 64 << 0;
        QTest::newRow("marschner-lobb-far") << "marschner-lobb" << 64 << 3;
        QTest::newRow("thin-shell-far") << "thin-shell" << 96 << 3;
        QTest::newRow("tangle-odd-frame") << "tangle" << 48 << 4;
        QTest::newRow("tangle-zoomed-odd-frame") << "tangle" << 40 << 5;
        QTest::newRow("tangle-zoomed-5x5") << "tangle" << 40 << 6;
    }
    void startPassKeepsEveryHit()
    {
        QFETCH(QString, field);
        QFETCH(int, cells);
        QFETCH(int, view);
        const BuiltGrid g = analyticGrid(field.toStdString(), cells);
        const double iso = makeAnalytic(field.toStdString())->defaultIsovalue();
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        const int W = view == 1 ? 48 : view == 4 || view == 5 ? 113 : view == 6 ? 5 : 112;
        const int H = view == 4 || view == 5 ? 97 : W;
        FrameParams p;
        p.width = W;
        p.height = H;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, view == 3 ? 12.0 : 1.6, view == 3 ? 6.0 : 30.0);
        if (view == 1)
            p.camera = Camera::orthoFront(g.grid->grid().box);
        if (view == 5 || view == 6)
            p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6, 8.0);
        if (view == 2) {
            p.camera.eye = glm::dvec3(0.4, 0.3, 2.6);
            p.camera.target = glm::dvec3(0.0);
            p.camera.fovYDeg = 70.0;
        }
        p.isovalue = iso;
        p.outputHitDepth = true;
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, W, H, iso, p.shading);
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

    // The traversal's first pyramid level (setPyramidBaseLevel) changes the work, not the
    // surface: the 2-cell, 4-cell and 8-cell levels and the per-frame choice give the same hits
    // (depths and colours to rounding), and every reference hit. Views where a pixel spans about
    // 0.5 and about 2 cells, so that the automatic choice takes each of the two levels it picks
    // from.
    void baseLevelKeepsThePixels_data()
    {
        addColumns<QString, int, double>("field", "cells", "distance");
        QTest::newRow("thin-shell-near") << "thin-shell" << 32 << 1.6;
        QTest::newRow("tangle-fine") << "tangle" << 128 << 1.6;
    }
    void baseLevelKeepsThePixels()
    {
        QFETCH(QString, field);
        QFETCH(int, cells);
        QFETCH(double, distance);
        const BuiltGrid g = analyticGrid(field.toStdString(), cells);
        QCOMPARE(g.pyramid->levels().front().brickCells, 2);
        const double iso = makeAnalytic(field.toStdString())->defaultIsovalue();
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        FrameParams p;
        p.width = p.height = 96;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, distance, 30.0);
        p.isovalue = iso;
        p.outputHitDepth = true;
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, 96, 96, iso, p.shading);
        RenderImage automatic;
        m_renderer.setPyramidBaseLevel(-1);
        QVERIFY(renderFrame(m_renderer, p, automatic));
        const FrameDiff dRef = compareFrames(automatic, ref);
        QVERIFY2(dRef.refHits > 0 && dRef.missed == 0 && dRef.extra == 0, qPrintable(describe(dRef)));
        qInfo("%s: automatic level against the reference: %s", QTest::currentDataTag(), qPrintable(describe(dRef)));
        for (int level : {0, 1, 2}) {
            RenderImage forced;
            m_renderer.setPyramidBaseLevel(level);
            QVERIFY(renderFrame(m_renderer, p, forced));
            // A brick skip restarts the cell walk at the box's exit, so the next cell's segment
            // ends are rounded differently, which a grazing hit turns into a larger t change:
            // the same hits, and against the reference the limits of tst_gl_frames (depth max
            // 1e-4, mean 5e-6 of the diagonal; measured here: thin-shell at N = 32, level 1
            // against the automatic level 0, 9.1e-5 of the diagonal at one grazing pixel).
            const double diag = g.grid->grid().box.diagonal();
            const FrameDiff d = compareFrames(forced, automatic), r = compareFrames(forced, ref);
            const QString what = QStringLiteral("level %1: against the automatic level %2; against the reference %3")
                                     .arg(level)
                                     .arg(describe(d), describe(r));
            QVERIFY2(d.missed == 0 && d.extra == 0, qPrintable(what));
            QVERIFY2(r.missed == 0 && r.extra == 0, qPrintable(what));
            QVERIFY2(r.depthMax <= 1e-4 * diag && r.depthMean <= 5e-6 * diag, qPrintable(what));
            QVERIFY2(r.colorMax <= 3.0 / 255 + 1e-12, qPrintable(what));
        }
        m_renderer.setPyramidBaseLevel(-1);
    }

    // A host that draws with its own scissor box (in frame pixels) gets, inside the box, the
    // frame it gets without one: the start pass's smaller target is cleared and drawn whole, not
    // through the host's box (which would leave its texels from the previous frame). The frame
    // before is another view, so stale texels would be wrong ones.
    void startPassUnderAHostScissor()
    {
        const BuiltGrid g = analyticGrid("tangle", 40);
        const double iso = makeAnalytic("tangle")->defaultIsovalue();
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        m_renderer.setStartPassEnabled(true);
        const int W = 113, H = 97;
        FrameParams p;
        p.width = W;
        p.height = H;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6, 30.0);
        p.isovalue = iso;
        p.outputHitDepth = true;
        RenderImage plain, other, boxed;
        QVERIFY(renderFrame(m_renderer, p, plain));
        FrameParams q = p;
        q.camera = Camera::orbit(g.grid->grid().box, 120.0, -30.0, 1.6, 30.0);
        QVERIFY(renderFrame(m_renderer, q, other));
        using EnableFn = void (*)(GLenum);
        using ScissorFn = void (*)(GLint, GLint, GLsizei, GLsizei);
        const auto enable = reinterpret_cast<EnableFn>(m_ctx.resolver()("glEnable"));
        const auto disable = reinterpret_cast<EnableFn>(m_ctx.resolver()("glDisable"));
        const auto scissor = reinterpret_cast<ScissorFn>(m_ctx.resolver()("glScissor"));
        QVERIFY(enable && disable && scissor);
        const int x0 = 37, y0 = 23, bw = 50, bh = 41; // window coordinates, y up
        scissor(x0, y0, bw, bh);
        enable(GL_SCISSOR_TEST);
        const bool ok = renderFrame(m_renderer, p, boxed);
        disable(GL_SCISSOR_TEST);
        scissor(0, 0, W, H);
        QVERIFY(ok);
        long long hits = 0, differ = 0;
        for (int y = H - (y0 + bh); y < H - y0; ++y) // image rows, top first
            for (int x = x0; x < x0 + bw; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(W) + std::size_t(x);
                hits += std::isfinite(plain.depth[i]);
                const bool same = (std::isfinite(plain.depth[i]) == std::isfinite(boxed.depth[i]))
                    && (!std::isfinite(plain.depth[i]) || plain.depth[i] == boxed.depth[i]);
                differ += !same;
            }
        qInfo("inside the host's scissor box: %lld hit pixels, %lld differ from the frame without it", hits, differ);
        QVERIFY2(hits > 200, "the box must show the surface");
        QCOMPARE(differ, 0LL);
    }
    // A host that leaves its own pipeline state set (a colour mask without red, culling of every
    // face, blending with a MAX alpha equation, line polygons, a viewport, a vertex array and a
    // depth test of its own) gets the frame it gets without it, and its state back. Without the
    // renderer's PipelineState the culled full-screen triangle is a black frame, and the masked red channel leaves the start pass's R32F target
    // uncleared and unwritten (the previous view's entries: late starts, missed hits).
    void hostPipelineStateIsIgnoredAndRestored()
    {
        const BuiltGrid g = analyticGrid("tangle", 40);
        const double iso = makeAnalytic("tangle")->defaultIsovalue();
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        m_renderer.setStartPassEnabled(true);
        FrameParams p;
        p.width = 113;
        p.height = 97;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6, 30.0);
        p.isovalue = iso;
        p.outputHitDepth = true;
        RenderImage plain, other, hosted;
        QVERIFY(renderFrame(m_renderer, p, plain));
        FrameParams q = p;
        q.camera = Camera::orbit(g.grid->grid().box, 120.0, -30.0, 1.6, 30.0);
        QVERIFY(renderFrame(m_renderer, q, other));
        using EnableFn = void (*)(GLenum);
        using IsEnabledFn = GLboolean (*)(GLenum);
        using ColorMaskFn = void (*)(GLboolean, GLboolean, GLboolean, GLboolean);
        using EnumFn = void (*)(GLenum);
        using Enum2Fn = void (*)(GLenum, GLenum);
        using GetBoolFn = void (*)(GLenum, GLboolean*);
        using GetIntFn = void (*)(GLenum, GLint*);
        const auto& res = m_ctx.resolver();
        const auto enable = reinterpret_cast<EnableFn>(res("glEnable"));
        const auto disable = reinterpret_cast<EnableFn>(res("glDisable"));
        const auto isEnabled = reinterpret_cast<IsEnabledFn>(res("glIsEnabled"));
        const auto colorMask = reinterpret_cast<ColorMaskFn>(res("glColorMask"));
        const auto cullFace = reinterpret_cast<EnumFn>(res("glCullFace"));
        const auto blendEq = reinterpret_cast<Enum2Fn>(res("glBlendEquationSeparate"));
        const auto polygonMode = reinterpret_cast<Enum2Fn>(res("glPolygonMode"));
        const auto getBool = reinterpret_cast<GetBoolFn>(res("glGetBooleanv"));
        const auto getInt = reinterpret_cast<GetIntFn>(res("glGetIntegerv"));
        QVERIFY(enable && disable && isEnabled && colorMask && cullFace && blendEq && polygonMode && getBool && getInt);
        colorMask(GL_FALSE, GL_TRUE, GL_TRUE, GL_TRUE);
        cullFace(GL_FRONT_AND_BACK);
        enable(GL_CULL_FACE);
        enable(GL_BLEND);
        blendEq(GL_FUNC_ADD, GL_MAX);
        polygonMode(GL_FRONT_AND_BACK, GL_LINE);
        // The host's viewport and vertex array (a program of its own would need shaders; 0 is
        // what the passes leave bound, so the vertex array stands for both).
        using ViewportFn = void (*)(GLint, GLint, GLsizei, GLsizei);
        using GenVaoFn = void (*)(GLsizei, GLuint*);
        using BindVaoFn = void (*)(GLuint);
        const auto viewport = reinterpret_cast<ViewportFn>(res("glViewport"));
        const auto genVao = reinterpret_cast<GenVaoFn>(res("glGenVertexArrays"));
        const auto delVao = reinterpret_cast<GenVaoFn>(res("glDeleteVertexArrays"));
        const auto bindVao = reinterpret_cast<BindVaoFn>(res("glBindVertexArray"));
        QVERIFY(viewport && genVao && delVao && bindVao);
        GLuint hostVao = 0;
        genVao(1, &hostVao);
        bindVao(hostVao);
        viewport(5, 7, 31, 29);
        // A depth test that would reject every ray-cast fragment, with depth writes off.
        using DepthMaskFn = void (*)(GLboolean);
        const auto depthFunc = reinterpret_cast<EnumFn>(res("glDepthFunc"));
        const auto depthMask = reinterpret_cast<DepthMaskFn>(res("glDepthMask"));
        QVERIFY(depthFunc && depthMask);
        enable(GL_DEPTH_TEST);
        depthFunc(GL_NEVER);
        depthMask(GL_FALSE);
        const bool ok = renderFrame(m_renderer, p, hosted);
        GLint vp[4] = {0, 0, 0, 0}, vao = 0, dFunc = 0;
        GLboolean dMask = GL_TRUE;
        getInt(GL_VIEWPORT, vp);
        getInt(GL_VERTEX_ARRAY_BINDING, &vao);
        getInt(GL_DEPTH_FUNC, &dFunc);
        getBool(GL_DEPTH_WRITEMASK, &dMask);
        const bool depthTest = isEnabled(GL_DEPTH_TEST);
        disable(GL_DEPTH_TEST);
        depthFunc(GL_LESS);
        depthMask(GL_TRUE);
        bindVao(0);
        delVao(1, &hostVao);
        GLboolean mask[4] = {};
        getBool(GL_COLOR_WRITEMASK, mask);
        GLint eqRgb = 0, eqAlpha = 0, cullMode = 0, poly[2] = {0, 0};
        getInt(GL_BLEND_EQUATION_RGB, &eqRgb);
        getInt(GL_BLEND_EQUATION_ALPHA, &eqAlpha);
        getInt(GL_CULL_FACE_MODE, &cullMode);
        getInt(GL_POLYGON_MODE, poly);
        const bool cull = isEnabled(GL_CULL_FACE), blend = isEnabled(GL_BLEND);
        colorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        cullFace(GL_BACK);
        disable(GL_CULL_FACE);
        disable(GL_BLEND);
        blendEq(GL_FUNC_ADD, GL_FUNC_ADD);
        polygonMode(GL_FRONT_AND_BACK, GL_FILL);
        QVERIFY(ok);
        QVERIFY(!mask[0] && mask[1] && mask[2] && mask[3]);
        QCOMPARE(eqRgb, GLint(GL_FUNC_ADD));
        QCOMPARE(eqAlpha, GLint(GL_MAX));
        QCOMPARE(cullMode, GLint(GL_FRONT_AND_BACK));
        QCOMPARE(poly[0], GLint(GL_LINE));
        QVERIFY(cull && blend);
        QVERIFY(vp[0] == 5 && vp[1] == 7 && vp[2] == 31 && vp[3] == 29);
        QVERIFY(hostVao != 0);
        QCOMPARE(vao, GLint(hostVao));
        QVERIFY(depthTest);
        QCOMPARE(dFunc, GLint(GL_NEVER));
        QVERIFY(!dMask);
        long long hits = 0, differ = 0;
        for (std::size_t i = 0; i < plain.depth.size(); ++i) {
            hits += std::isfinite(plain.depth[i]);
            const bool same = (std::isfinite(plain.depth[i]) == std::isfinite(hosted.depth[i]))
                && (!std::isfinite(plain.depth[i]) || plain.depth[i] == hosted.depth[i]);
            differ += !same;
        }
        qInfo("under the host's state: %lld hit pixels, %lld differ from the frame without it", hits, differ);
        QVERIFY2(hits > 1000, "the frame must show the surface");
        QCOMPARE(differ, 0LL);
        QVERIFY(plain.rgba == hosted.rgba);
    }
};

QTEST_GUILESS_MAIN(TstGlWorkCounters)
#include "tst_gl_workcounters.moc"
