// Shared helpers of the GL tests: an OSMesa context that must exist in CI, analytic grids,
// image comparison against the CPU reference with failure images.
#pragma once

#include "core/analytic.h"
#include "core/build.h"
#include "core/tracer.h"
#include "gl/offscreencontext.h"
#include "framecompare.h"
#include "gl/renderer.h"

#include <QObject>
#include <QString>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace polyiso::test {

/// Creates and makes current a GL 4.5 core OSMesa context. Returns false with `why` set; the
/// caller QFAILs unless POLYISO_ALLOW_NO_GL=1 (then it may QSKIP).
bool makeContext(gl::OffscreenContext& ctx, std::string& why);
/// True if POLYISO_ALLOW_NO_GL=1 is set.
bool allowNoGl();
/// In cleanupTestCase: releases `renderer`'s GL objects with `ctx` current.
inline void releaseRenderer(gl::OffscreenContext& ctx, gl::Renderer& renderer)
{
    ctx.makeCurrent();
    renderer.release();
}

/// Draws `p` and reads the frame back; false (with a warning naming the renderer's error) on a
/// GL failure.
bool renderFrame(gl::Renderer& renderer, const gl::FrameParams& p, RenderImage& out);

/// Grid of `cells` along the longest axis for analytic field `name` (with its pyramid).
BuiltGrid analyticGrid(const std::string& name, int cells);

/// A `size` x `size` frame of `g` at isovalue `iso` from the orbit view (azimuth 30, elevation
/// 20, distance 1.6), with hit depths.
gl::FrameParams orbitFrame(const BuiltGrid& g, int size, double iso);

/// The fixture of the GL tests that draw with one renderer: initTestCase makes the GL 4.5
/// context current (or fails, or skips where POLYISO_ALLOW_NO_GL=1) and initialises the
/// renderer; cleanupTestCase releases it with the context current. Test classes derive from it
/// and add their own slots.
class RendererTest : public QObject {
    Q_OBJECT

protected:
    gl::OffscreenContext m_ctx;
    gl::Renderer m_renderer;

    bool render(const gl::FrameParams& p, RenderImage& out) { return renderFrame(m_renderer, p, out); }

private slots:
    void initTestCase();
    void cleanupTestCase();

private:
    bool m_ok = false;
};

/// Result of comparing a GL frame with the reference.
struct FrameDiff {
    std::int64_t pixels = 0;
    std::int64_t refHits = 0;
    std::int64_t glHits = 0;
    std::int64_t missed = 0;        ///< reference hit, GL no hit
    std::int64_t extra = 0;         ///< GL hit, reference no hit
    std::int64_t outsideBand = 0;   ///< mismatches not next to a reference silhouette
    double depthMax = 0.0, depthMean = 0.0;   ///< |t_gl - t_ref| over common hits
    double colorMax = 0.0, colorMean = 0.0;   ///< max channel difference / 255 over common hits
};

FrameDiff compareFrames(const RenderImage& gl, const RenderImage& ref);
/// Writes actual, expected and diff PNGs as POLYISO_TEST_OUT/<tag>-{actual,expected,diff}.png;
/// returns the folder.
QString writeFailureImages(const QString& tag, const RenderImage& gl, const RenderImage& ref);
/// Human-readable summary of a FrameDiff.
QString describe(const FrameDiff& d);

} // namespace polyiso::test

/// In initTestCase: a current GL 4.5 context in `ctx`, or the test case skips (only where
/// POLYISO_ALLOW_NO_GL=1) or fails, saying why.
#define POLYISO_REQUIRE_GL_CONTEXT(ctx)                                                                                   \
    do {                                                                                                                  \
        std::string whyNoGl;                                                                                              \
        if (!polyiso::test::makeContext(ctx, whyNoGl)) {                                                                  \
            if (polyiso::test::allowNoGl())                                                                               \
                QSKIP(qPrintable(QStringLiteral("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1): ") + QString::fromStdString(whyNoGl))); \
            QFAIL(qPrintable(QStringLiteral("no GL 4.5 context: ") + QString::fromStdString(whyNoGl)));                  \
        }                                                                                                                 \
    } while (false)
