// The host's pipeline state around PolyIso's draws. The renderer draws inside the host's frame
// (QOpenGLWidget::paintGL, an application's own GL loop), where the host may have left any state
// set: a colour mask, culling, blending, a line polygon mode, rasterizer discard. Each of these
// would silently change or blank the ray-cast frame (a culled full-screen triangle is a black
// frame; a masked red channel leaves the start pass's R32F target holding the last frame's entry
// distances, so rays start late and miss surfaces). PipelineState saves that state, sets what
// the pass needs, and puts the host's back when it goes out of scope, on every return path.
// It also puts back the host's viewport, program, vertex array binding and depth state, which
// the passes change. Scissor and framebuffer bindings have their own handling at the call sites
// (the scissor box is honoured, not ignored).
#pragma once

#include "gl/glfunctions.h"

namespace polyiso::gl {

class PipelineState {
public:
    /// Draw buffers whose indexed state is saved and set: PolyIso's targets have at most three
    /// colour attachments (colour, hit depth, work counters).
    static constexpr GLuint kDrawBuffers = 3;

    /// What a pass needs beyond colour writes, no culling, filled polygons and no discard.
    enum class Pass {
        /// The ray caster: no blending; every fragment writes its gl_FragDepth (the depth test on,
        /// as depth writes need, with GL_ALWAYS and the depth mask on).
        Cast,
        /// The start pass: blending GL_MIN for RGB and alpha (the nearest entry kept), no depth test.
        Start,
    };

    /// Saves the host's state and sets: colour writes on, culling off, polygons filled,
    /// rasterizer discard off, and the blending and depth state of `pass`.
    PipelineState(const GlFunctions& f, Pass pass) : m_f(f)
    {
        const bool minBlend = pass == Pass::Start;
        for (GLuint i = 0; i < kDrawBuffers; ++i) {
            f.GetBooleani_v(GL_COLOR_WRITEMASK, i, m_mask[i]);
            m_blend[i] = f.IsEnabledi(GL_BLEND, i);
            f.GetIntegeri_v(GL_BLEND_EQUATION_RGB, i, &m_eqRgb[i]);
            f.GetIntegeri_v(GL_BLEND_EQUATION_ALPHA, i, &m_eqAlpha[i]);
            f.ColorMaski(i, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
            if (minBlend) {
                f.Enablei(GL_BLEND, i);
                f.BlendEquationSeparatei(i, GL_MIN, GL_MIN);
            } else {
                f.Disablei(GL_BLEND, i);
            }
        }
        f.GetIntegerv(GL_VIEWPORT, m_viewport);
        f.GetIntegerv(GL_CURRENT_PROGRAM, &m_program);
        f.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &m_vao);
        m_cull = f.IsEnabled(GL_CULL_FACE);
        m_discard = f.IsEnabled(GL_RASTERIZER_DISCARD);
        f.GetIntegerv(GL_POLYGON_MODE, m_polygonMode); // front and back (the same in a core context)
        f.Disable(GL_CULL_FACE);
        f.Disable(GL_RASTERIZER_DISCARD);
        f.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        m_depthTest = f.IsEnabled(GL_DEPTH_TEST);
        f.GetIntegerv(GL_DEPTH_FUNC, &m_depthFunc);
        f.GetBooleanv(GL_DEPTH_WRITEMASK, &m_depthMask);
        if (pass == Pass::Cast) {
            f.Enable(GL_DEPTH_TEST);
            f.DepthFunc(GL_ALWAYS);
            f.DepthMask(GL_TRUE);
        } else {
            f.Disable(GL_DEPTH_TEST);
        }
    }
    ~PipelineState()
    {
        const GlFunctions& f = m_f;
        for (GLuint i = 0; i < kDrawBuffers; ++i) {
            f.ColorMaski(i, m_mask[i][0], m_mask[i][1], m_mask[i][2], m_mask[i][3]);
            f.BlendEquationSeparatei(i, GLenum(m_eqRgb[i]), GLenum(m_eqAlpha[i]));
            if (m_blend[i])
                f.Enablei(GL_BLEND, i);
            else
                f.Disablei(GL_BLEND, i);
        }
        if (m_cull)
            f.Enable(GL_CULL_FACE);
        if (m_discard)
            f.Enable(GL_RASTERIZER_DISCARD);
        f.PolygonMode(GL_FRONT_AND_BACK, GLenum(m_polygonMode[0]));
        f.Viewport(m_viewport[0], m_viewport[1], m_viewport[2], m_viewport[3]);
        f.UseProgram(GLuint(m_program));
        f.BindVertexArray(GLuint(m_vao));
        if (m_depthTest)
            f.Enable(GL_DEPTH_TEST);
        else
            f.Disable(GL_DEPTH_TEST);
        f.DepthFunc(GLenum(m_depthFunc));
        f.DepthMask(m_depthMask);
    }
    PipelineState(const PipelineState&) = delete;
    PipelineState& operator=(const PipelineState&) = delete;

private:
    const GlFunctions& m_f;
    GLboolean m_mask[kDrawBuffers][4] = {};
    GLboolean m_blend[kDrawBuffers] = {};
    GLint m_eqRgb[kDrawBuffers] = {};
    GLint m_eqAlpha[kDrawBuffers] = {};
    GLboolean m_cull = GL_FALSE, m_discard = GL_FALSE;
    GLint m_polygonMode[2] = {GL_FILL, GL_FILL};
    GLint m_viewport[4] = {0, 0, 0, 0};
    GLint m_program = 0, m_vao = 0;
    GLboolean m_depthTest = GL_FALSE, m_depthMask = GL_TRUE;
    GLint m_depthFunc = GL_LESS;
};

} // namespace polyiso::gl
