// The start pass of Exact frames: the candidate bricks of one pyramid level, rasterised as
// inflated boxes into a target that keeps the nearest ray parameter, so each ray starts its
// traversal at its first candidate brick and rays that meet none are not cast.
#include "gl/renderer.h"

#include "gl/renderer_p.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>
#include <utility>

namespace polyiso::gl {

namespace {
// Candidate boxes the start pass draws at most; the finest pyramid level with fewer is used.
// The budget also follows the frame's size: each box costs the rasteriser its 12 triangles
// whatever the pixel count, while what it saves (the steps from a coarser box to the surface) is
// per pixel. One box per kPixelsPerStartBox pixels, within [kMinStartBoxes, kMaxStartBoxes]
// (llvmpipe, N = 128, 160 x 160: 4096 boxes instead of 16384 cut ch2bet's frame from 35 to 29 ms
// and Marschner-Lobb's from 47 to 41; at 512 x 512 both budgets gave the same time).
constexpr std::size_t kMaxStartBoxes = 16384;
constexpr std::size_t kMinStartBoxes = 1024;
constexpr std::size_t kPixelsPerStartBox = 6;
// Bricks of a level the host scans at most per frame (finer levels are not considered).
constexpr std::int64_t kMaxStartScan = std::int64_t(1) << 18;
} // namespace

namespace {
// Window rectangle (x0, y0, x1, y1) of the points' projections, grown by two pixels and clamped to
// W x H; the whole frame if a point is not in front of the eye.
glm::ivec4 windowRect(const glm::dmat4& vp, const std::vector<glm::dvec3>& pts, int W, int H)
{
    const glm::ivec4 full(0, 0, W, H);
    if (pts.empty())
        return glm::ivec4(0);
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const glm::dvec3& q : pts) {
        const glm::dvec4 c = vp * glm::dvec4(q, 1.0);
        if (!(c.w > 1e-12))
            return full;
        const double x = (c.x / c.w * 0.5 + 0.5) * W, y = (c.y / c.w * 0.5 + 0.5) * H;
        if (!std::isfinite(x) || !std::isfinite(y))
            return full;
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
    }
    return glm::ivec4(int(std::clamp(std::floor(x0) - 2.0, 0.0, double(W))), int(std::clamp(std::floor(y0) - 2.0, 0.0, double(H))),
                      int(std::clamp(std::ceil(x1) + 2.0, 0.0, double(W))), int(std::clamp(std::ceil(y1) + 2.0, 0.0, double(H))));
}

glm::dmat4 frameViewProj(const Camera& cam, int W, int H, double nearPlane, double farPlane)
{
    const double aspect = double(W) / double(H);
    glm::dmat4 proj;
    if (cam.projection == Camera::Projection::Orthographic) {
        const double hh = cam.orthoHalfHeight;
        const double hw = cam.orthoHalfWidth > 0.0 ? cam.orthoHalfWidth : hh * aspect;
        proj = glm::ortho(-hw, hw, -hh, hh, nearPlane, farPlane);
    } else {
        proj = glm::perspective(glm::radians(cam.fovYDeg), aspect, nearPlane, farPlane);
    }
    return proj * glm::lookAt(cam.eye, cam.target, cam.up);
}

void boxCorners(const glm::dvec3& lo, const glm::dvec3& hi, std::vector<glm::dvec3>& out)
{
    for (int c = 0; c < 8; ++c)
        out.emplace_back((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
}
} // namespace

bool Renderer::Impl::drawStartPass(const FrameParams& p, const IsovalueParameters& iso, glm::ivec4& rect,
                                   std::vector<glm::ivec4>& runs)
{
    runs.clear();
    const int W = p.width, H = p.height;
    const std::size_t levels = pyramid.levelDims.size();
    if (levels == 0 || pyramidHost.empty())
        return false;
    auto holds = [&](const glm::vec2& r) {
        for (int s = 0; s < iso.count; ++s)
            if (r.x <= iso.isovalue[std::size_t(s)] && iso.isovalue[std::size_t(s)] <= r.y)
                return true;
        return false;
    };
    // The finest level whose candidate bricks are few enough.
    const std::size_t maxBoxes =
        std::clamp(std::size_t(W) * std::size_t(H) / kPixelsPerStartBox, kMinStartBoxes, kMaxStartBoxes);
    std::size_t level = 0;
    std::vector<glm::ivec3> cand;
    for (; level < levels; ++level) {
        const glm::ivec3 ld = pyramid.levelDims[level];
        if (std::int64_t(ld.x) * ld.y * ld.z > kMaxStartScan && level + 1 < levels)
            continue;
        cand.clear();
        const std::size_t off = std::size_t(pyramid.levelOffset[level]);
        bool tooMany = false;
        for (int z = 0; z < ld.z && !tooMany; ++z)
            for (int y = 0; y < ld.y && !tooMany; ++y)
                for (int x = 0; x < ld.x; ++x)
                    if (holds(pyramidHost[off + std::size_t(x) + std::size_t(ld.x) * (std::size_t(y) + std::size_t(ld.y) * std::size_t(z))])) {
                        cand.emplace_back(x, y, z);
                        if (cand.size() > maxBoxes) {
                            tooMany = true;
                            break;
                        }
                    }
        if (!tooMany)
            break;
    }
    if (level >= levels)
        return false;
    const Camera& cam = p.camera;
    const bool ortho = cam.projection == Camera::Projection::Orthographic;
    const glm::dvec3 fwd = cam.basis().forward;
    const glm::dvec3 lo = spec.box.lo, cs = spec.cellSizeWS();
    // Margin: two pixel footprints at the far end of the domain (every brick is nearer), so the
    // rasterised inflated box covers every pixel whose ray meets the brick, whatever the
    // rasteriser's sub-pixel snapping; plus a float slack relative to the scene's size.
    double far = 0.0;
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 q((c & 1) ? spec.box.hi.x : spec.box.lo.x, (c & 2) ? spec.box.hi.y : spec.box.lo.y,
                           (c & 4) ? spec.box.hi.z : spec.box.lo.z);
        far = std::max(far, ortho ? glm::dot(q - cam.eye, fwd) : glm::length(q - cam.eye));
    }
    const double aspect = double(W) / double(H);
    double footprint;
    if (ortho) {
        const double hh = cam.orthoHalfHeight;
        const double hw = cam.orthoHalfWidth > 0.0 ? cam.orthoHalfWidth : hh * aspect;
        footprint = std::max(2.0 * hh / H, 2.0 * hw / W);
    } else {
        const double th = std::tan(glm::radians(cam.fovYDeg) * 0.5);
        footprint = std::max(2.0 * th / H, 2.0 * th * aspect / W) * std::max(far, 0.0);
    }
    const double slack = 1e-5 * (glm::length(spec.box.hi - spec.box.lo) + glm::length(cam.eye - spec.box.center()));
    const double margin = 2.0 * footprint + slack;
    std::vector<glm::vec4> boxes;
    boxes.reserve(cand.size() * 2);
    const int bs = pyramid.levelBrick[level];
    double nearest = std::numeric_limits<double>::infinity(), farthest = 0.0;
    for (const glm::ivec3& b : cand) {
        const glm::dvec3 c0 = glm::dvec3(b * bs), c1 = glm::dvec3(glm::min((b + 1) * bs, spec.dims));
        const glm::dvec3 blo = lo + c0 * cs - margin, bhi = lo + c1 * cs + margin;
        // Distance of the eye (ortho: its plane) to the inflated box; at or inside it the
        // box's faces are clipped by the near plane: no start pass for this frame.
        double dist;
        if (ortho) {
            dist = std::numeric_limits<double>::infinity();
            for (int c = 0; c < 8; ++c) {
                const glm::dvec3 q((c & 1) ? bhi.x : blo.x, (c & 2) ? bhi.y : blo.y, (c & 4) ? bhi.z : blo.z);
                const double t = glm::dot(q - cam.eye, fwd);
                dist = std::min(dist, t);
                farthest = std::max(farthest, t);
            }
        } else {
            dist = glm::length(glm::max(glm::max(blo - cam.eye, cam.eye - bhi), glm::dvec3(0.0)));
            for (int c = 0; c < 8; ++c) {
                const glm::dvec3 q((c & 1) ? bhi.x : blo.x, (c & 2) ? bhi.y : blo.y, (c & 4) ? bhi.z : blo.z);
                farthest = std::max(farthest, glm::length(q - cam.eye));
            }
        }
        nearest = std::min(nearest, dist);
        boxes.emplace_back(glm::vec3(blo), 0.0f);
        boxes.emplace_back(glm::vec3(bhi), 0.0f);
    }
    if (!cand.empty() && !(nearest > slack))
        return false;

    if (!proxyProg) {
        ShaderSourceLoader loader;
        Program prog;
        if (!buildProgram(f, loader, "proxy.vert", "proxy.frag", ShaderDefines{}, prog, error))
            return false;
        proxyProg = std::move(prog);
        const GLuint id = proxyProg.id();
        proxyViewProj = f.GetUniformLocation(id, "uViewProj");
        proxyEye = f.GetUniformLocation(id, "uEyeWS");
        proxyForward = f.GetUniformLocation(id, "uForwardWS");
        proxyOrtho = f.GetUniformLocation(id, "uOrtho");
        proxyMargin = f.GetUniformLocation(id, "uMarginT");
        f.ProgramUniform1i(id, f.GetUniformLocation(id, "uProxyBoxes"), GLint(unit(TextureUnit::ProxyBoxes)));
    }
    if (!startFbo || startW != W || startH != H) {
        startFbo.reset();
        startTex = Texture::create(f, GL_TEXTURE_2D);
        f.TextureStorage2D(startTex.id(), 1, GL_R32F, W, H);
        f.TextureParameteri(startTex.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        f.TextureParameteri(startTex.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        startFbo = Framebuffer::create(f);
        f.NamedFramebufferTexture(startFbo.id(), GL_COLOR_ATTACHMENT0, startTex.id(), 0);
        const GLenum buf0 = GL_COLOR_ATTACHMENT0;
        f.NamedFramebufferDrawBuffers(startFbo.id(), 1, &buf0);
        if (f.CheckNamedFramebufferStatus(startFbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            startFbo.reset();
            startTex.reset();
            startW = startH = 0;
            f.takeError();
            return false;
        }
        startW = W;
        startH = H;
    }
    rect = glm::ivec4(0);
    const float never[4] = {3.0e38f, 0.0f, 0.0f, 0.0f};
    f.ClearNamedFramebufferfv(startFbo.id(), GL_COLOR, 0, never);
    if (!cand.empty()) {
        proxyBuf = Buffer::create(f);
        f.NamedBufferStorage(proxyBuf.id(), GLsizeiptr(boxes.size() * sizeof(glm::vec4)), boxes.data(), 0);
        proxyTex = Texture::create(f, GL_TEXTURE_BUFFER);
        f.TextureBuffer(proxyTex.id(), GL_RGBA32F, proxyBuf.id());
        const glm::dmat4 vpd = frameViewProj(cam, W, H, 0.5 * nearest, 2.0 * farthest + 1.0);
        const glm::mat4 vp(vpd);
        std::vector<glm::dvec3> corners;
        corners.reserve(boxes.size() * 4);
        for (std::size_t i = 0; i < boxes.size(); i += 2)
            boxCorners(glm::dvec3(boxes[i]), glm::dvec3(boxes[i + 1]), corners);
        rect = windowRect(vpd, corners, W, H);
        // Tiles touched by some box's window rectangle; rows of them merged into runs.
        constexpr int kTile = 16;
        const int tx = (W + kTile - 1) / kTile, ty = (H + kTile - 1) / kTile;
        std::vector<char> touched(std::size_t(tx) * std::size_t(ty), 0);
        std::vector<glm::dvec3> one;
        for (std::size_t i = 0; i < corners.size(); i += 8) {
            one.assign(corners.begin() + std::ptrdiff_t(i), corners.begin() + std::ptrdiff_t(i + 8));
            const glm::ivec4 r = windowRect(vpd, one, W, H);
            for (int y = r.y / kTile; y < std::min(ty, (r.w + kTile - 1) / kTile); ++y)
                for (int x = r.x / kTile; x < std::min(tx, (r.z + kTile - 1) / kTile); ++x)
                    touched[std::size_t(y) * std::size_t(tx) + std::size_t(x)] = 1;
        }
        for (int y = 0; y < ty; ++y)
            for (int x = 0; x < tx;) {
                if (!touched[std::size_t(y) * std::size_t(tx) + std::size_t(x)]) {
                    ++x;
                    continue;
                }
                const int x0 = x;
                while (x < tx && touched[std::size_t(y) * std::size_t(tx) + std::size_t(x)])
                    ++x;
                runs.emplace_back(x0 * kTile, y * kTile, std::min(W, x * kTile), std::min(H, (y + 1) * kTile));
            }
        const GLuint id = proxyProg.id();
        f.ProgramUniformMatrix4fv(id, proxyViewProj, 1, GL_FALSE, glm::value_ptr(vp));
        const glm::vec3 eye(cam.eye), fw(fwd);
        f.ProgramUniform3fv(id, proxyEye, 1, &eye.x);
        f.ProgramUniform3fv(id, proxyForward, 1, &fw.x);
        f.ProgramUniform1i(id, proxyOrtho, ortho ? 1 : 0);
        f.ProgramUniform1f(id, proxyMargin, float(margin));
        GLint prevDraw = 0, blendEq = GL_FUNC_ADD, cullMode = GL_BACK;
        f.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &prevDraw);
        f.GetIntegerv(GL_BLEND_EQUATION_RGB, &blendEq);
        f.GetIntegerv(GL_CULL_FACE_MODE, &cullMode);
        const GLboolean blend = f.IsEnabled(GL_BLEND), cull = f.IsEnabled(GL_CULL_FACE), depth = f.IsEnabled(GL_DEPTH_TEST);
        f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, startFbo.id());
        f.Viewport(0, 0, W, H);
        f.Disable(GL_DEPTH_TEST);
        f.Enable(GL_BLEND);
        f.BlendEquation(GL_MIN);
        f.Enable(GL_CULL_FACE);
        f.CullFace(GL_BACK);
        f.BindTextureUnit(unit(TextureUnit::ProxyBoxes), proxyTex.id());
        f.UseProgram(id);
        f.BindVertexArray(vao.id());
        f.DrawArraysInstanced(GL_TRIANGLES, 0, 36, GLsizei(cand.size()));
        f.BindVertexArray(0);
        f.UseProgram(0);
        f.BlendEquation(GLenum(blendEq));
        f.CullFace(GLenum(cullMode));
        if (!blend)
            f.Disable(GL_BLEND);
        if (!cull)
            f.Disable(GL_CULL_FACE);
        if (depth)
            f.Enable(GL_DEPTH_TEST);
        f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(prevDraw));
    }
    f.BindTextureUnit(unit(TextureUnit::StartT), startTex.id());
    return true;
}

} // namespace polyiso::gl
