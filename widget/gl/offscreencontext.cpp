#include "gl/offscreencontext.h"

// osmesa.h pulls in GL/gl.h; keep it out of every other translation unit (they use glcorearb.h).
#include <GL/osmesa.h>

#include <algorithm>
#include <cstring>

namespace polyiso::gl {

struct OffscreenContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<std::uint8_t> buffer;
    int width = 0;
    int height = 0;
    ~Impl()
    {
        if (ctx)
            OSMesaDestroyContext(ctx);
    }
};

OffscreenContext::OffscreenContext() = default;
OffscreenContext::~OffscreenContext() = default;
OffscreenContext::OffscreenContext(OffscreenContext&&) noexcept = default;
OffscreenContext& OffscreenContext::operator=(OffscreenContext&&) noexcept = default;

bool OffscreenContext::create(int width, int height, int major, int minor)
{
    d.reset();
    m_error.clear();
    if (width < 1 || height < 1 || width > 16384 || height > 16384) {
        m_error = "offscreen context: framebuffer size " + std::to_string(width) + "x" + std::to_string(height)
            + " is outside 1..16384";
        return false;
    }
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, major, OSMESA_CONTEXT_MINOR_VERSION, minor, 0};
    auto impl = std::make_unique<Impl>();
    impl->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!impl->ctx) {
        m_error = "OSMesa could not create a GL " + std::to_string(major) + "." + std::to_string(minor)
            + " core profile context (OSMesaCreateContextAttribs failed)";
        return false;
    }
    d = std::move(impl);
    return makeCurrent(width, height);
}

bool OffscreenContext::isValid() const { return d && d->ctx; }

bool OffscreenContext::makeCurrent(int width, int height)
{
    if (!isValid()) {
        m_error = "offscreen context: not created";
        return false;
    }
    if (width < 1 || height < 1 || width > 16384 || height > 16384) {
        m_error = "offscreen context: framebuffer size " + std::to_string(width) + "x" + std::to_string(height)
            + " is outside 1..16384";
        return false;
    }
    d->buffer.assign(std::size_t(width) * std::size_t(height) * 4, 0);
    if (!OSMesaMakeCurrent(d->ctx, d->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
        m_error = "OSMesaMakeCurrent failed";
        return false;
    }
    d->width = width;
    d->height = height;
    return true;
}

bool OffscreenContext::makeCurrent()
{
    if (!isValid()) {
        m_error = "offscreen context: not created";
        return false;
    }
    if (!OSMesaMakeCurrent(d->ctx, d->buffer.data(), GL_UNSIGNED_BYTE, d->width, d->height)) {
        m_error = "OSMesaMakeCurrent failed";
        return false;
    }
    return true;
}

ProcResolver OffscreenContext::resolver() const
{
    return [](const char* name) -> void* { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); };
}

std::vector<std::uint8_t> OffscreenContext::readDefaultFramebuffer() const
{
    if (!isValid())
        return {};
    auto finish = reinterpret_cast<void (*)()>(OSMesaGetProcAddress("glFinish"));
    if (finish)
        finish();
    // OSMesa's buffer has row 0 at the bottom (Y up); flip to row 0 = top.
    const std::size_t row = std::size_t(d->width) * 4;
    std::vector<std::uint8_t> out(d->buffer.size());
    for (int y = 0; y < d->height; ++y)
        std::memcpy(out.data() + std::size_t(y) * row, d->buffer.data() + std::size_t(d->height - 1 - y) * row, row);
    return out;
}

int OffscreenContext::width() const { return d ? d->width : 0; }
int OffscreenContext::height() const { return d ? d->height : 0; }

} // namespace polyiso::gl
