#include "gl/presenter.h"

namespace polyiso::gl {

bool Presenter::initialize(const ProcResolver& resolve)
{
    m_ready = false;
    if (!m_f.load(resolve, m_error))
        return false;
    m_clear = reinterpret_cast<PFNGLCLEARNAMEDFRAMEBUFFERFVPROC>(resolve("glClearNamedFramebufferfv"));
    if (!m_clear) {
        m_error = "OpenGL function glClearNamedFramebufferfv is missing";
        return false;
    }
    m_ready = true;
    return true;
}

void Presenter::release()
{
    m_fbo.reset();
    m_color.reset();
    m_depth.reset();
    m_w = m_h = 0;
    m_imageFbo.reset();
    m_image.reset();
    m_iw = m_ih = 0;
    m_ready = false;
}

void Presenter::clear(GLuint fbo, int w, int h, const glm::vec3& color)
{
    if (!m_ready)
        return;
    m_f.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    m_f.Viewport(0, 0, w, h);
    const float c[4] = {color.r, color.g, color.b, 1.0f};
    const float depth = 1.0f;
    m_clear(fbo, GL_COLOR, 0, c);
    m_clear(fbo, GL_DEPTH, 0, &depth);
}

bool Presenter::bindLowRes(int w, int h)
{
    if (!m_ready)
        return false;
    if (w != m_w || h != m_h || !m_fbo) {
        m_fbo = GlObject<ObjectKind::Framebuffer>::create(m_f);
        m_color = GlObject<ObjectKind::Texture>::create(m_f, GL_TEXTURE_2D);
        m_depth = GlObject<ObjectKind::Texture>::create(m_f, GL_TEXTURE_2D);
        m_f.TextureStorage2D(m_color.id(), 1, GL_RGBA8, w, h);
        m_f.TextureStorage2D(m_depth.id(), 1, GL_DEPTH_COMPONENT24, w, h);
        m_f.NamedFramebufferTexture(m_fbo.id(), GL_COLOR_ATTACHMENT0, m_color.id(), 0);
        m_f.NamedFramebufferTexture(m_fbo.id(), GL_DEPTH_ATTACHMENT, m_depth.id(), 0);
        if (m_f.CheckNamedFramebufferStatus(m_fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            m_error = "the low-resolution framebuffer is incomplete";
            m_fbo.reset();
            return false;
        }
        m_w = w;
        m_h = h;
    }
    m_f.BindFramebuffer(GL_FRAMEBUFFER, m_fbo.id());
    m_f.Viewport(0, 0, w, h);
    return true;
}

void Presenter::present(GLuint fbo, int w, int h)
{
    if (!m_ready || !m_fbo)
        return;
    m_f.BlitNamedFramebuffer(m_fbo.id(), fbo, 0, 0, m_w, m_h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    m_f.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    m_f.Viewport(0, 0, w, h);
}

bool Presenter::showImage(GLuint fbo, int w, int h, const std::uint8_t* rgba, int iw, int ih)
{
    if (!m_ready || iw < 1 || ih < 1 || !rgba) {
        m_error = "showImage: no GL or an empty image";
        return false;
    }
    if (iw != m_iw || ih != m_ih || !m_imageFbo) {
        m_imageFbo = GlObject<ObjectKind::Framebuffer>::create(m_f);
        m_image = GlObject<ObjectKind::Texture>::create(m_f, GL_TEXTURE_2D);
        m_f.TextureStorage2D(m_image.id(), 1, GL_RGBA8, iw, ih);
        m_f.NamedFramebufferTexture(m_imageFbo.id(), GL_COLOR_ATTACHMENT0, m_image.id(), 0);
        if (m_f.CheckNamedFramebufferStatus(m_imageFbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            m_error = "the image framebuffer is incomplete";
            m_imageFbo.reset();
            m_iw = m_ih = 0;
            return false;
        }
        m_iw = iw;
        m_ih = ih;
    }
    m_f.PixelStorei(GL_UNPACK_ALIGNMENT, 4); // RGBA8 rows are always 4-byte aligned
    m_f.TextureSubImage2D(m_image.id(), 0, 0, 0, iw, ih, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    // Texture row 0 holds the image's top row: flip while blitting (GL's row 0 is the bottom).
    m_f.BlitNamedFramebuffer(m_imageFbo.id(), fbo, 0, 0, iw, ih, 0, h, w, 0, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    m_f.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    m_f.Viewport(0, 0, w, h);
    return true;
}

void Presenter::finish()
{
    if (m_ready)
        m_f.Finish();
}

} // namespace polyiso::gl
