// The offscreen GL context and renderer set-up that polyiso-render and the benchmarks share
// (OSMesa, no display). Failures throw std::runtime_error: exit status 1 through runTool.
#pragma once

#include "gl/offscreencontext.h"
#include "gl/renderer.h"

#include <string>

namespace polyiso::tool {

/// Creates a GL 4.5 context (the frame buffers are the renderer's; the context's own is tiny).
/// `hint` is added to the message when there is none ("use --reference ...").
void createOffscreenContext(gl::OffscreenContext& ctx, const std::string& hint = {});
/// Initializes `renderer` in `ctx` (current since create()).
void initializeRenderer(gl::Renderer& renderer, gl::OffscreenContext& ctx);

/// A context with one renderer, the usual case.
struct OffscreenRenderer {
    gl::OffscreenContext context;
    gl::Renderer renderer;
    explicit OffscreenRenderer(const std::string& hint = {})
    {
        createOffscreenContext(context, hint);
        initializeRenderer(renderer, context);
    }
};

} // namespace polyiso::tool
