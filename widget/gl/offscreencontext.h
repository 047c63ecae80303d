// An OSMesa offscreen GL context (no display, no Qt GUI): used by polyiso-render, the benchmark
// and the GL tests. Requests a GL 4.5 core profile context via OSMesaCreateContextAttribs.
#pragma once

#include "gl/glfunctions.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace polyiso::gl {

class OffscreenContext {
public:
    OffscreenContext();
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;
    OffscreenContext(OffscreenContext&&) noexcept;
    OffscreenContext& operator=(OffscreenContext&&) noexcept;

    /// Creates a core-profile context of at least `major`.`minor` with a `width` x `height`
    /// RGBA default framebuffer and makes it current on this thread. False + errorString() on
    /// failure (no OSMesa, version not available, bad size).
    bool create(int width = 16, int height = 16, int major = 4, int minor = 5);
    bool isValid() const;
    /// Makes the context current on the calling thread (resizing its default framebuffer).
    bool makeCurrent(int width, int height);
    bool makeCurrent();
    /// Resolver for Renderer::initialize: OSMesaGetProcAddress of this context's library.
    ProcResolver resolver() const;
    /// Reads the default framebuffer as RGBA8, row 0 = top (after glFinish).
    std::vector<std::uint8_t> readDefaultFramebuffer() const;
    int width() const;
    int height() const;
    const std::string& errorString() const { return m_error; }

private:
    struct Impl;
    std::unique_ptr<Impl> d;
    std::string m_error;
};

} // namespace polyiso::gl
