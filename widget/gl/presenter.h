// Presenter: the few framebuffer operations the widget needs around Renderer::draw —
// clearing to the background before a grid exists, an offscreen low-resolution target for
// progressive rendering and its linear upscale into the widget's framebuffer, showing a CPU
// image (the debug view's heat map), and a finish for honest frame timing. Same rules as the Renderer: every call needs the context current.
#pragma once

#include "gl/glfunctions.h"
#include "gl/globjects.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <string>

namespace polyiso::gl {

class Presenter {
public:
    /// Loads GL through `resolve` (context current). False + errorString() on failure.
    bool initialize(const ProcResolver& resolve);
    bool isInitialized() const { return m_ready; }
    /// Deletes the GL objects (context current).
    void release();

    /// Clears framebuffer `fbo` (0 = default) of size w x h to `color` (depth to 1).
    void clear(GLuint fbo, int w, int h, const glm::vec3& color);
    /// Binds an offscreen RGBA8 + depth target of w x h (re-allocated when the size changes) as
    /// the draw framebuffer, so that a following Renderer::draw renders into it.
    bool bindLowRes(int w, int h);
    /// Linear upscale of the low-resolution target into `fbo` (w x h), then binds `fbo`.
    void present(GLuint fbo, int w, int h);
    /// Shows an RGBA8 image of iw x ih pixels (row 0 = top, as counterHeatmap() writes it) over
    /// all of `fbo` (w x h), scaled with nearest filtering so counts are never blended; then
    /// binds `fbo`. False + errorString() on a wrong size or GL failure.
    bool showImage(GLuint fbo, int w, int h, const std::uint8_t* rgba, int iw, int ih);
    /// Waits until the GL has finished all commands (frame timing).
    void finish();
    const std::string& errorString() const { return m_error; }

private:
    GlFunctions m_f;
    PFNGLCLEARNAMEDFRAMEBUFFERFVPROC m_clear = nullptr;
    bool m_ready = false;
    GlObject<ObjectKind::Framebuffer> m_fbo;
    GlObject<ObjectKind::Texture> m_color;
    GlObject<ObjectKind::Texture> m_depth;
    int m_w = 0, m_h = 0;
    GlObject<ObjectKind::Framebuffer> m_imageFbo; ///< showImage()'s source
    GlObject<ObjectKind::Texture> m_image;
    int m_iw = 0, m_ih = 0;
    std::string m_error;
};

} // namespace polyiso::gl
