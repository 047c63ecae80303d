#include "offscreen.h"

#include <stdexcept>

namespace polyiso::tool {

void createOffscreenContext(gl::OffscreenContext& ctx, const std::string& hint)
{
    if (!ctx.create(16, 16))
        throw std::runtime_error("no offscreen GL 4.5 context: " + ctx.errorString() + (hint.empty() ? std::string() : " (" + hint + ")"));
}

void initializeRenderer(gl::Renderer& renderer, gl::OffscreenContext& ctx)
{
    if (!renderer.initialize(ctx.resolver()))
        throw std::runtime_error("GL renderer: " + renderer.errorString());
}

} // namespace polyiso::tool
