// The start pass of Exact frames: the candidate bricks of one pyramid level (those whose range
// holds an isovalue), merged into boxes, inflated, and drawn as window rectangles into a target of
// one texel per kStartPassScale^2 pixels that keeps the nearest entry of a ray into a box; each ray
// starts its traversal there, and rays that meet no box are not cast.
//
// What the pass costs on llvmpipe (2 cores, N = 128): the old form, every candidate brick drawn as
// an instanced 36-vertex cube at full resolution, took 5-7 ms of a 24 ms frame at 160 x 160 on
// hydrogen. The brick count does not matter much once the bricks are merged (hydrogen's 4-cell
// bricks at N = 128 become 512 boxes, ch2bet's 953); what remains is per rasterised block of
// pixels, so the target's resolution is what sets the cost: ch2bet at 512 x 512 took 8.5 ms for
// its 953 boxes at scale 2, and its 160 x 160 frames cost 60-67 ms of CPU at scale 2, 52-54 ms at
// scale 4 (the base: 67-68 ms).
#include "gl/renderer.h"

#include "gl/pipelinestate.h"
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
// Candidate boxes (merged bricks) the start pass draws at most; the finest pyramid level whose
// candidates merge into fewer is used. The budget follows the frame's size: each box costs the
// rasteriser two triangles and the blocks of its rectangle, while what a finer level saves (the
// steps from a coarser box to the surface) is per pixel. One box per kPixelsPerStartBox pixels,
// within [kMinStartBoxes, kMaxStartBoxes].
constexpr std::size_t kMaxStartBoxes = 16384;
constexpr std::size_t kMinStartBoxes = 1024;
constexpr std::size_t kPixelsPerStartBox = 6;
// The finest bricks the pass draws: 2-cell bricks (the pyramid's finest level) merge into several
// times more boxes than 4-cell ones, and drawing them cost more than the tighter start saved
// (llvmpipe, N = 128, 160 x 160, the pass alone: Marschner-Lobb 10 ms against 3, hydrogen 5
// against 3).
constexpr int kMinStartBrickCells = 4;
// Bricks of a level the host scans at most when the isovalues change (finer levels are not
// considered).
constexpr std::int64_t kMaxStartScan = std::int64_t(1) << 18;
} // namespace

namespace {
// Window rectangle (x0, y0, x1, y1) of the points' projections on a W x H frame, grown by two
// pixels and clamped to CW x CH (the frame, or the start target's pixels: whole 4 x 4 blocks); all
// of that if a point is not in front of the eye.
glm::ivec4 windowRect(const glm::dmat4& vp, const std::vector<glm::dvec3>& pts, int W, int H, int CW, int CH)
{
    const glm::ivec4 full(0, 0, CW, CH);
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
    return glm::ivec4(int(std::clamp(std::floor(x0) - 2.0, 0.0, double(CW))), int(std::clamp(std::floor(y0) - 2.0, 0.0, double(CH))),
                      int(std::clamp(std::ceil(x1) + 2.0, 0.0, double(CW))), int(std::clamp(std::ceil(y1) + 2.0, 0.0, double(CH))));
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

namespace {
// Greedy box cover of the flagged bricks of a level (dims ld, flags cleared as bricks are taken):
// each box grows along x, then y, then z while every brick it would take in is flagged. The
// boxes' union is the bricks' union, and so is the union of their inflations (inflating by a
// margin distributes over a union), so the start distances are those of the single bricks; only
// the number of faces to rasterise falls. False when more than maxBoxes boxes would be needed.
bool mergeBricks(std::vector<char>& flag, const glm::ivec3& ld, std::size_t maxBoxes, std::vector<BrickBox>& out)
{
    out.clear();
    auto at = [&](int x, int y, int z) -> char& {
        return flag[std::size_t(x) + std::size_t(ld.x) * (std::size_t(y) + std::size_t(ld.y) * std::size_t(z))];
    };
    auto rowSet = [&](int x0, int x1, int y, int z) {
        for (int x = x0; x < x1; ++x)
            if (!at(x, y, z))
                return false;
        return true;
    };
    for (int z = 0; z < ld.z; ++z)
        for (int y = 0; y < ld.y; ++y)
            for (int x = 0; x < ld.x; ++x) {
                if (!at(x, y, z))
                    continue;
                int x1 = x + 1;
                while (x1 < ld.x && at(x1, y, z))
                    ++x1;
                int y1 = y + 1;
                while (y1 < ld.y && rowSet(x, x1, y1, z))
                    ++y1;
                auto layerSet = [&](int zz) {
                    for (int yy = y; yy < y1; ++yy)
                        if (!rowSet(x, x1, yy, zz))
                            return false;
                    return true;
                };
                int z1 = z + 1;
                while (z1 < ld.z && layerSet(z1))
                    ++z1;
                for (int zz = z; zz < z1; ++zz)
                    for (int yy = y; yy < y1; ++yy)
                        for (int xx = x; xx < x1; ++xx)
                            at(xx, yy, zz) = 0;
                out.push_back({glm::ivec3(x, y, z), glm::ivec3(x1, y1, z1)});
                if (out.size() > maxBoxes)
                    return false;
            }
    return true;
}
} // namespace

void Renderer::Impl::pickStartBoxes(const std::vector<float>& isovalues, std::size_t maxBoxes)
{
    startBoxes = {};
    startBoxes.valid = true;
    startBoxes.isovalues = isovalues;
    startBoxes.budget = maxBoxes;
    auto holds = [&](const glm::vec2& r) {
        for (float v : isovalues)
            if (r.x <= v && v <= r.y)
                return true;
        return false;
    };
    // The finest level whose candidate bricks merge into few enough boxes.
    std::vector<char> flag;
    for (std::size_t level = 0; level < pyramid.levelDims.size(); ++level) {
        const glm::ivec3 ld = pyramid.levelDims[level];
        const std::int64_t n = std::int64_t(ld.x) * ld.y * ld.z;
        if ((n > kMaxStartScan || pyramid.levelBrick[level] < kMinStartBrickCells) && level + 1 < pyramid.levelDims.size())
            continue;
        const std::size_t off = std::size_t(pyramid.levelOffset[level]);
        flag.assign(std::size_t(n), 0);
        for (std::size_t i = 0; i < std::size_t(n); ++i)
            flag[i] = holds(pyramidHost[off + i]) ? 1 : 0;
        if (mergeBricks(flag, ld, maxBoxes, startBoxes.boxes)) {
            startBoxes.level = int(level);
            return;
        }
    }
    startBoxes.boxes.clear();
}

bool Renderer::Impl::drawStartPass(const FrameParams& p, const RayUniforms& rays, const IsovalueParameters& iso,
                                   glm::ivec4& rect, std::vector<glm::ivec4>& runs)
{
    runs.clear();
    const int W = p.width, H = p.height;
    const std::size_t levels = pyramid.levelDims.size();
    if (levels == 0 || pyramidHost.empty())
        return false;
    const std::size_t maxBoxes =
        std::clamp(std::size_t(W) * std::size_t(H) / kPixelsPerStartBox, kMinStartBoxes, kMaxStartBoxes);
    const std::vector<float> isos(iso.isovalue.begin(), iso.isovalue.begin() + iso.count);
    if (!startBoxes.valid || startBoxes.isovalues != isos || startBoxes.budget != maxBoxes)
        pickStartBoxes(isos, maxBoxes);
    if (startBoxes.level < 0)
        return false;
    const std::vector<BrickBox>& cand = startBoxes.boxes;
    const Camera& cam = p.camera;
    const bool ortho = cam.projection == Camera::Projection::Orthographic;
    const glm::dvec3 fwd = cam.basis().forward;
    const glm::dvec3 lo = spec.box.lo, cs = spec.cellSizeWS();
    // Margin, in pixel footprints at the far end of the domain (every brick is nearer; below),
    // plus a float slack relative to the scene's size.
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
    // A start texel serves kStartPassScale^2 pixels and is computed on the ray through the block's
    // centre, which lies within (s - 1) / sqrt 2 pixel footprints of each of their rays; the box
    // inflated by that holds, at every t where a pixel's ray is in the brick, the centre ray too,
    // so the centre ray enters the box no later than any pixel's ray enters the brick. Coverage
    // needs no margin of its own: the box's window rectangle is grown by two pixels and the
    // fragment intersects the box exactly. A quarter footprint more absorbs the pixel
    // coordinates' rounding.
    const double margin = (0.25 + 0.7072 * double(kStartPassScale - 1)) * footprint + slack;
    const int SW = (W + kStartPassScale - 1) / kStartPassScale, SH = (H + kStartPassScale - 1) / kStartPassScale;
    std::vector<glm::dvec3> boxes;
    boxes.reserve(cand.size() * 2);
    const int bs = pyramid.levelBrick[std::size_t(startBoxes.level)];
    double nearest = std::numeric_limits<double>::infinity(), farthest = 0.0;
    for (const BrickBox& b : cand) {
        const glm::dvec3 c0 = glm::dvec3(b.lo * bs), c1 = glm::dvec3(glm::min(b.hi * bs, spec.dims));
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
        boxes.push_back(blo);
        boxes.push_back(bhi);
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
        auto loc = [&](const char* name) { return f.GetUniformLocation(id, name); };
        proxyLoc = {loc("uViewSize"), loc("uOrigin0GS"), loc("uOriginDxGS"), loc("uOriginDyGS"), loc("uDir0WS"),
                    loc("uDirDxWS"),  loc("uDirDyWS"),   loc("uInvCellSizeWS"), loc("uMarginT"),
                    loc("uScale")};
        f.ProgramUniform1i(id, loc("uProxyBoxes"), GLint(unit(TextureUnit::ProxyBoxes)));
    }
    if (!startFbo || startW != SW || startH != SH) {
        startFbo.reset();
        startTex = Texture::create(f, GL_TEXTURE_2D);
        f.TextureStorage2D(startTex.id(), 1, GL_R32F, SW, SH);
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
        startW = SW;
        startH = SH;
    }
    rect = glm::ivec4(0);
    // Colour writes on, no culling or depth test, filled polygons, blending GL_MIN (the nearest
    // entry), the host's state back on every return: its clear and draw must write every texel.
    const PipelineState state(f, PipelineState::Pass::Start);
    // The host's scissor box is in frame pixels; the start target is smaller, and its clear and
    // draw must cover all of it.
    const GLboolean hostScissor = f.IsEnabled(GL_SCISSOR_TEST);
    if (hostScissor)
        f.Disable(GL_SCISSOR_TEST);
    const float never[4] = {3.0e38f, 0.0f, 0.0f, 0.0f};
    f.ClearNamedFramebufferfv(startFbo.id(), GL_COLOR, 0, never);
    if (!cand.empty()) {
        const glm::dmat4 vpd = frameViewProj(cam, W, H, 0.5 * nearest, 2.0 * farthest + 1.0);
        // Per box its window rectangle (the bounding rectangle of its corners' projections, grown
        // by two pixels) and its corners in grid space: the pass draws the rectangle, two
        // triangles, and each fragment intersects its pixel's ray with the box (proxy.frag), so a
        // box costs the rasteriser two triangles whatever its shape, not the six of its front faces.
        std::vector<glm::vec4> texels;
        texels.reserve(boxes.size() / 2 * 3);
        constexpr int kTile = 16;
        const int tx = (W + kTile - 1) / kTile, ty = (H + kTile - 1) / kTile;
        std::vector<char> touched(std::size_t(tx) * std::size_t(ty), 0);
        std::vector<glm::dvec3> one;
        rect = glm::ivec4(W, H, 0, 0);
        for (std::size_t i = 0; i < boxes.size(); i += 2) {
            one.clear();
            boxCorners(boxes[i], boxes[i + 1], one);
            // Drawn clamped to the target's whole blocks (SW x SH texels of kStartPassScale^2
            // pixels), not to the frame: where W or H is not a multiple of the scale, the last
            // texel's centre ray lies beyond the frame's edge and a rectangle clamped to the frame
            // would not cover it, leaving that texel's pixels without a start.
            const glm::ivec4 r = windowRect(vpd, one, W, H, SW * kStartPassScale, SH * kStartPassScale);
            const glm::ivec4 rf(std::min(r.x, W), std::min(r.y, H), std::min(r.z, W), std::min(r.w, H));
            if (rf.x >= rf.z || rf.y >= rf.w)
                continue;
            rect = glm::ivec4(std::min(rect.x, rf.x), std::min(rect.y, rf.y), std::max(rect.z, rf.z), std::max(rect.w, rf.w));
            texels.emplace_back(r);
            texels.emplace_back(glm::vec3((boxes[i] - lo) / cs), 0.0f);
            texels.emplace_back(glm::vec3((boxes[i + 1] - lo) / cs), 0.0f);
            // Tiles touched by some box's window rectangle; rows of them merged into runs.
            for (int y = rf.y / kTile; y < std::min(ty, (rf.w + kTile - 1) / kTile); ++y)
                for (int x = rf.x / kTile; x < std::min(tx, (rf.z + kTile - 1) / kTile); ++x)
                    touched[std::size_t(y) * std::size_t(tx) + std::size_t(x)] = 1;
        }
        if (texels.empty())
            rect = glm::ivec4(0);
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
        if (texels.empty()) {
            if (hostScissor)
                f.Enable(GL_SCISSOR_TEST);
            f.BindTextureUnit(unit(TextureUnit::StartT), startTex.id());
            return true;
        }
        proxyBuf = Buffer::create(f);
        f.NamedBufferStorage(proxyBuf.id(), GLsizeiptr(texels.size() * sizeof(glm::vec4)), texels.data(), 0);
        proxyTex = Texture::create(f, GL_TEXTURE_BUFFER);
        f.TextureBuffer(proxyTex.id(), GL_RGBA32F, proxyBuf.id());
        const GLuint id = proxyProg.id();
        f.ProgramUniform2fv(id, proxyLoc.viewSize, 1, &rays.viewSize.x);
        f.ProgramUniform1i(id, proxyLoc.scale, kStartPassScale);
        f.ProgramUniform3fv(id, proxyLoc.origin0GS, 1, &rays.origin0GS.x);
        f.ProgramUniform3fv(id, proxyLoc.originDxGS, 1, &rays.originDxGS.x);
        f.ProgramUniform3fv(id, proxyLoc.originDyGS, 1, &rays.originDyGS.x);
        f.ProgramUniform3fv(id, proxyLoc.dir0WS, 1, &rays.dir0WS.x);
        f.ProgramUniform3fv(id, proxyLoc.dirDxWS, 1, &rays.dirDxWS.x);
        f.ProgramUniform3fv(id, proxyLoc.dirDyWS, 1, &rays.dirDyWS.x);
        const glm::vec3 invCs(1.0 / cs);
        f.ProgramUniform3fv(id, proxyLoc.invCellSizeWS, 1, &invCs.x);
        // The fragment's entry is exact up to float rounding (the box is already inflated): only
        // the slack is taken off (the face-interpolating pass took off the whole margin again).
        f.ProgramUniform1f(id, proxyLoc.marginT, float(slack));
        GLint prevDraw = 0;
        f.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &prevDraw);
        f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, startFbo.id());
        f.Viewport(0, 0, SW, SH);
        f.BindTextureUnit(unit(TextureUnit::ProxyBoxes), proxyTex.id());
        f.UseProgram(id);
        f.BindVertexArray(vao.id());
        f.DrawArrays(GL_TRIANGLES, 0, GLsizei(texels.size() / 3 * 6));
        f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(prevDraw));
    }
    if (hostScissor)
        f.Enable(GL_SCISSOR_TEST);
    f.BindTextureUnit(unit(TextureUnit::StartT), startTex.id());
    return true;
}

} // namespace polyiso::gl
