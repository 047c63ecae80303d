#include "gl/renderer.h"

#include "gl/colormaps.h"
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

Slice Slice::axisAligned(int axis, double pos)
{
    Slice s;
    s.normalWS = glm::dvec3(0.0);
    s.normalWS[std::clamp(axis, 0, 2)] = 1.0;
    s.offset = pos;
    return s;
}

namespace {
bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
glm::vec3 f3(const glm::dvec3& v) { return glm::vec3(v); }
} // namespace

ShaderDefines Renderer::Impl::definesFor(RenderMode mode, bool counters) const
{
    ShaderDefines d;
    if (counters)
        d.set("POLYISO_DEBUG_COUNTERS", 1);
    d.set("POLYISO_MODE", mode == RenderMode::PaperMarch ? 1 : 0);
    d.set("POLYISO_MAX_TRANSPARENT", kMaxTransparentSurfaces);
    d.set("POLYISO_MAX_SLICES", kMaxSlices);
    d.set("POLYISO_MAX_PYRAMID_LEVELS", kMaxPyramidLevels);
    d.set("POLYISO_POINT_EVAL_TRILINEAR", sparse ? false : kPointEvalTrilinear);
    if (!sparse && coeffBuffer)
        d.set("POLYISO_COEFF_BUFFER", 1);
    if (sparse) {
        d.set("POLYISO_SPARSE", 1);
        d.set("POLYISO_USE_CELL_BOUNDS", 1); // per-slot RG16F cell ranges
    }
    return d;
}

RaycastProgram* Renderer::Impl::program(RenderMode mode, bool counters)
{
    const ShaderDefines defs = definesFor(mode, counters);
    auto it = programs.find(defs.key());
    if (it != programs.end())
        return &it->second;
    ShaderSourceLoader loader;
    RaycastProgram p;
    if (!RaycastProgram::build(f, loader, defs, p, error))
        return nullptr;
    return &(programs[defs.key()] = std::move(p));
}

void Renderer::Impl::releaseGrid()
{
    pyramidHost.clear();
    startBoxes = {};
    coeffTex.reset();
    coeffBuf.reset();
    coeffBufTex.reset();
    coeffBuffer = false;
    pyramidBuf.reset();
    pyramidTex.reset();
    monoBuf.reset();
    monoTex.reset();
    cellRangeTex.reset();
    brickSlotTex.reset();
    hasGrid = false;
    sparse = false;
    sparseHalf = false;
    mem.coefficients = mem.pyramid = mem.cellBounds = mem.paperMonomials = mem.brickSlots = 0;
}

bool Renderer::Impl::ensureTarget(int w, int h, bool counters)
{
    if (fbo && fboW == w && fboH == h && (!counters || fboCounters)) {
        const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
        f.NamedFramebufferDrawBuffers(fbo.id(), counters ? 3 : 2, bufs);
        return true;
    }
    fbo.reset();
    fboColor.reset();
    fboHitDepth.reset();
    fboDepth.reset();
    fboCounters.reset();
    fboColor = Texture::create(f, GL_TEXTURE_2D);
    f.TextureStorage2D(fboColor.id(), 1, GL_RGBA8, w, h);
    fboHitDepth = Texture::create(f, GL_TEXTURE_2D);
    f.TextureStorage2D(fboHitDepth.id(), 1, GL_R32F, w, h);
    fboDepth = Texture::create(f, GL_TEXTURE_2D);
    f.TextureStorage2D(fboDepth.id(), 1, GL_DEPTH_COMPONENT32F, w, h);
    fbo = Framebuffer::create(f);
    f.NamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, fboColor.id(), 0);
    f.NamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT1, fboHitDepth.id(), 0);
    f.NamedFramebufferTexture(fbo.id(), GL_DEPTH_ATTACHMENT, fboDepth.id(), 0);
    if (counters) {
        fboCounters = Texture::create(f, GL_TEXTURE_2D);
        f.TextureStorage2D(fboCounters.id(), 1, GL_RGBA32F, w, h);
        f.NamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT2, fboCounters.id(), 0);
    }
    const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    f.NamedFramebufferDrawBuffers(fbo.id(), counters ? 3 : 2, bufs);
    const GLenum status = f.CheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER);
    const std::string glErr = f.takeError();
    if (status != GL_FRAMEBUFFER_COMPLETE || !glErr.empty()) {
        error = "cannot create a " + std::to_string(w) + "x" + std::to_string(h) + " offscreen target ("
            + (glErr.empty() ? "framebuffer incomplete" : glErr) + ")";
        fbo.reset();
        fboColor.reset();
        fboHitDepth.reset();
        fboDepth.reset();
        fboCounters.reset();
        fboW = fboH = 0;
        mem.framebuffer = 0;
        return false;
    }
    fboW = w;
    fboH = h;
    mem.framebuffer = std::int64_t(w) * h * (gpu::kFramebufferPixelBytes + (counters ? 16 : 0));
    return true;
}

void Renderer::Impl::bindTextures() const
{
    f.BindTextureUnit(unit(TextureUnit::Coefficients), coeffTex ? coeffTex.id() : 0);
    f.BindTextureUnit(unit(TextureUnit::CoeffBuffer), coeffBufTex ? coeffBufTex.id() : 0);
    f.BindTextureUnit(unit(TextureUnit::Pyramid), pyramidTex.id());
    f.BindTextureUnit(unit(TextureUnit::ColorMaps), colorMaps.id());
    f.BindTextureUnit(unit(TextureUnit::Monomials), monoTex ? monoTex.id() : 0);
    f.BindTextureUnit(unit(TextureUnit::CellRange), cellRangeTex.id());
    if (sparse)
        f.BindTextureUnit(unit(TextureUnit::BrickSlots), brickSlotTex.id());
}

Renderer::Renderer() : d(std::make_unique<Impl>()) {}
Renderer::~Renderer()
{
    if (d->initialized)
        release();
}

bool Renderer::initialize(const ProcResolver& resolve)
{
    if (d->initialized)
        release();
    d->error.clear();
    d->initFailure = InitFailure::None;
    if (!d->f.load(resolve, d->error)) {
        d->initFailure = InitFailure::MissingFunctions;
        return false;
    }
    d->vao = VertexArray::create(d->f);
    // Colour maps: one RGBA32F row per built-in map.
    const std::vector<float> table = colorMapTable();
    d->colorMaps = Texture::create(d->f, GL_TEXTURE_2D);
    d->f.TextureStorage2D(d->colorMaps.id(), 1, GL_RGBA32F, kColorMapEntries, colorMapCount());
    d->f.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    d->f.TextureSubImage2D(d->colorMaps.id(), 0, 0, 0, kColorMapEntries, colorMapCount(), GL_RGBA, GL_FLOAT, table.data());
    d->f.TextureParameteri(d->colorMaps.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    d->f.TextureParameteri(d->colorMaps.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    d->f.TextureParameteri(d->colorMaps.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    d->f.TextureParameteri(d->colorMaps.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    d->initialized = true;
    // Build the default (Exact) program now so that shader errors surface at initialisation.
    if (!d->program(RenderMode::Exact)) {
        const std::string err = d->error;
        release();
        d->error = err;
        d->initFailure = InitFailure::Shaders;
        return false;
    }
    const std::string glErr = d->f.takeError();
    if (!glErr.empty()) {
        release();
        d->error = "GL error during initialisation: " + glErr;
        d->initFailure = InitFailure::GlError;
        return false;
    }
    return true;
}

Renderer::InitFailure Renderer::initFailure() const { return d->initFailure; }

bool Renderer::isInitialized() const { return d->initialized; }

void Renderer::release()
{
    d->programs.clear();
    d->vao.reset();
    d->colorMaps.reset();
    d->releaseGrid();
    d->fbo.reset();
    d->fboColor.reset();
    d->fboHitDepth.reset();
    d->fboDepth.reset();
    d->fboCounters.reset();
    d->proxyProg.reset();
    d->proxyBuf.reset();
    d->proxyTex.reset();
    d->startFbo.reset();
    d->startTex.reset();
    d->startW = d->startH = 0;
    d->fboW = d->fboH = 0;
    d->mem = GpuMemory{};
    d->initialized = false;
    d->lastOffscreen = false;
    d->lastCounters = false;
}

bool Renderer::isSparse() const { return d->sparse; }
bool Renderer::isSparseHalfFloat() const { return d->sparseHalf; }
const std::string& Renderer::halfFloatError() const { return d->halfError; }
bool Renderer::hasGrid() const { return d->hasGrid; }
void Renderer::setMemoryBudget(std::int64_t bytes) { d->budget = std::max<std::int64_t>(0, bytes); }
void Renderer::setPaperMarchEnabled(bool enabled) { d->paperEnabled = enabled; }

void Renderer::setStartPassEnabled(bool enabled) { d->startPassEnabled = enabled; }

void Renderer::setPyramidBaseLevel(int level) { d->baseLevelOverride = level < 0 ? -1 : level; }
void Renderer::setCoefficientBufferEnabled(bool enabled) { d->coeffBufferEnabled = enabled; }
bool Renderer::usesCoefficientBuffer() const { return d->hasGrid && !d->sparse && d->coeffBuffer; }
bool Renderer::startPassEnabled() const { return d->startPassEnabled; }

bool Renderer::draw(const FrameParams& p)
{
    Impl& m = *d;
    if (!m.initialized) {
        m.error = "draw: the renderer is not initialised";
        return false;
    }
    if (!m.hasGrid) {
        m.error = "draw: no grid has been set";
        return false;
    }
    const GlLimits lim = limits();
    if (p.width < 1 || p.height < 1 || p.width > lim.maxTextureSize || p.height > lim.maxTextureSize) {
        m.error = "draw: frame size " + std::to_string(p.width) + "x" + std::to_string(p.height) + " is outside 1.."
            + std::to_string(lim.maxTextureSize);
        return false;
    }
    if (int(p.transparent.size()) > kMaxTransparentSurfaces) {
        m.error = "draw: " + std::to_string(p.transparent.size()) + " transparent isosurfaces, at most "
            + std::to_string(kMaxTransparentSurfaces) + " are supported";
        return false;
    }
    if (int(p.slices.size()) > kMaxSlices) {
        m.error = "draw: " + std::to_string(p.slices.size()) + " slices, at most " + std::to_string(kMaxSlices)
            + " are supported";
        return false;
    }
    if (p.mode == RenderMode::PaperMarch && (p.maxSteps < 1 || p.maxSteps > 100000)) {
        m.error = "draw: PaperMarch maxSteps " + std::to_string(p.maxSteps) + " is outside 1..100000";
        return false;
    }
    if (p.mode == RenderMode::PaperMarch && !m.monoTex) {
        m.error = "draw: PaperMarch is not available for this grid: " + m.paperError;
        return false;
    }
    const Camera& cam = p.camera;
    if (!finite3(cam.eye) || !finite3(cam.target) || !finite3(cam.up) || glm::length(cam.target - cam.eye) <= 0.0
        || glm::length(glm::cross(cam.target - cam.eye, cam.up)) <= 0.0
        || (cam.projection == Camera::Projection::Perspective && !(cam.fovYDeg > 0.0 && cam.fovYDeg < 180.0))
        || (cam.projection == Camera::Projection::Orthographic && !(cam.orthoHalfHeight > 0.0))) {
        m.error = "draw: invalid camera (eye, target and up must be finite and not collinear; fov in (0,180))";
        return false;
    }
    if (!std::isfinite(p.isovalue)) {
        m.error = "draw: the isovalue is not finite";
        return false;
    }
    if (!(p.nearPlane > 0.0 && p.farPlane > p.nearPlane && std::isfinite(p.farPlane))) {
        m.error = "draw: need 0 < nearPlane < farPlane";
        return false;
    }

    if (p.debugCounters && p.mode != RenderMode::Exact) {
        m.error = "draw: work counters (debugCounters) exist in Exact mode only";
        return false;
    }
    RaycastProgram* prog = m.program(p.mode, p.debugCounters);
    if (!prog)
        return false;

    // Surfaces: the opaque one first, then the transparent ones in a canonical order (so the
    // frame does not depend on the order of the input list; compositing follows hit order).
    struct Surf {
        double iso;
        glm::dvec3 color;
        double opacity;
    };
    std::vector<Surf> surfs;
    if (p.opaqueEnabled)
        surfs.push_back({p.isovalue, p.shading.surfaceColor, 1.0});
    std::vector<Surf> trans;
    for (const auto& t : p.transparent) {
        if (!std::isfinite(t.isovalue) || !finite3(t.color) || !std::isfinite(t.opacity)) {
            m.error = "draw: a transparent isosurface has a non-finite isovalue, colour or opacity";
            return false;
        }
        trans.push_back({t.isovalue, glm::clamp(t.color, 0.0, 1.0), std::clamp(t.opacity, 0.0, 1.0)});
    }
    std::sort(trans.begin(), trans.end(), [](const Surf& a, const Surf& b) {
        return std::tie(a.iso, a.opacity, a.color.r, a.color.g, a.color.b) < std::tie(b.iso, b.opacity, b.color.r, b.color.g, b.color.b);
    });
    surfs.insert(surfs.end(), trans.begin(), trans.end());
    IsovalueParameters iso;
    iso.count = int(surfs.size());
    for (std::size_t i = 0; i < surfs.size(); ++i) {
        iso.isovalue[i] = float(surfs[i].iso);
        // An opacity that rounds to 1 in float but is not the opaque surface stays translucent.
        const float a = i == 0 && p.opaqueEnabled ? 1.0f : std::min(float(surfs[i].opacity), 0.99999f);
        iso.color[i] = glm::vec4(f3(surfs[i].color), a);
    }

    const GridSpec& spec = m.spec;
    const glm::dvec3 lo = spec.box.lo, cs = spec.cellSizeWS();
    // Rays: exactly those of Camera::rayForPixel, as affine maps of the integer pixel index.
    const int W = p.width, H = p.height;
    const Ray r00 = cam.rayForPixel(0, 0, W, H), r10 = cam.rayForPixel(1, 0, W, H), r01 = cam.rayForPixel(0, 1, W, H);
    const glm::dvec3 fwd = cam.basis().forward;
    glm::dvec3 o0, ox(0.0), oy(0.0), d0, dx(0.0), dy(0.0);
    if (cam.projection == Camera::Projection::Perspective) {
        // Points where the rays meet the plane at unit distance along the view axis are affine.
        auto onPlane = [&](const Ray& r) { return r.dir / glm::dot(r.dir, fwd); };
        o0 = cam.eye;
        d0 = onPlane(r00);
        dx = onPlane(r10) - d0;
        dy = onPlane(r01) - d0;
    } else {
        o0 = r00.origin;
        ox = r10.origin - r00.origin;
        oy = r01.origin - r00.origin;
        d0 = r00.dir;
    }
    RayUniforms rays;
    rays.viewOrigin = glm::vec2(0.0f);
    rays.viewSize = glm::vec2(float(W), float(H));
    rays.origin0GS = f3((o0 - lo) / cs);
    rays.originDxGS = f3(ox / cs);
    rays.originDyGS = f3(oy / cs);
    rays.dir0WS = f3(d0);
    rays.dirDxWS = f3(dx);
    rays.dirDyWS = f3(dy);
    rays.originGS64[0] = (o0 - lo) / cs;
    rays.originGS64[1] = ox / cs;
    rays.originGS64[2] = oy / cs;
    rays.dirWS64[0] = d0;
    rays.dirWS64[1] = dx;
    rays.dirWS64[2] = dy;
    rays.invCellSizeWS64 = 1.0 / cs;

    glm::dvec3 rlo(0.0), rhi = glm::dvec3(spec.dims);
    if (p.clipEnabled) {
        if (!finite3(p.clipBox.lo) || !finite3(p.clipBox.hi)) {
            m.error = "draw: the clip box is not finite";
            return false;
        }
        rlo = glm::max(rlo, (p.clipBox.lo - lo) / cs);
        rhi = glm::min(rhi, (p.clipBox.hi - lo) / cs);
    }
    const GridUniforms gridU{spec.dims, f3(lo), f3(cs), f3(1.0 / cs), f3(rlo), f3(rhi)};

    // Shading: the light as core shadeBlinnPhong builds it from the camera frame.
    const glm::dvec3 L = cam.lightToWorld(p.shading.lightDirView);
    const ShadingUniforms shading{f3(L),
                                  float(p.shading.ambient),
                                  float(p.shading.diffuse),
                                  float(p.shading.specular),
                                  float(p.shading.shininess),
                                  f3(glm::clamp(p.shading.backgroundColor, 0.0, 1.0))};

    SliceParameters slices;
    slices.count = int(p.slices.size());
    for (std::size_t i = 0; i < p.slices.size(); ++i) {
        const Slice& s = p.slices[i];
        if (!finite3(s.normalWS) || glm::length(s.normalWS) == 0.0 || !std::isfinite(s.offset)
            || !std::isfinite(s.window.x) || !std::isfinite(s.window.y) || !std::isfinite(s.opacity)) {
            m.error = "draw: slice " + std::to_string(i) + " needs a finite non-zero normal, offset, window and opacity";
            return false;
        }
        const glm::dvec3 n = glm::normalize(s.normalWS);
        slices.planeGS[i] = glm::vec4(f3(n * cs), float(s.offset - glm::dot(n, lo)));
        slices.window[i] = glm::vec2(s.window);
        slices.colorMap[i] = std::clamp(int(s.colorMap), 0, colorMapCount() - 1);
        slices.opacity[i] = float(std::clamp(s.opacity, 0.0, 1.0));
    }

    // gl_FragDepth: the host's view-projection with the requested depth range.
    const double aspect = double(W) / double(H);
    glm::dmat4 proj;
    if (cam.projection == Camera::Projection::Perspective) {
        proj = glm::perspective(glm::radians(cam.fovYDeg), aspect, p.nearPlane, p.farPlane);
    } else {
        const double hh = cam.orthoHalfHeight;
        const double hw = cam.orthoHalfWidth > 0.0 ? cam.orthoHalfWidth : hh * aspect;
        proj = glm::ortho(-hw, hw, -hh, hh, p.nearPlane, p.farPlane);
    }
    rays.viewProj = glm::mat4(proj * glm::lookAt(cam.eye, cam.target, cam.up));

    // Exact: the start pass first (it binds its target as uStartT).
    bool startPass = false;
    glm::ivec4 startRect(0, 0, W, H);
    std::vector<glm::ivec4> runs;
    if (p.mode == RenderMode::Exact && iso.count > 0 && m.startPassEnabled) {
        startPass = m.drawStartPass(p, rays, iso, startRect, runs);
        if (!startPass && !m.f.takeError().empty()) {
            m.error = "draw: GL error in the start pass";
            return false;
        }
    }
    prog->setStartPass(startPass ? kStartPassScale : 0);
    prog->setRays(rays);
    prog->setGrid(gridU);
    prog->setShading(shading);
    prog->setIsovalues(iso);
    prog->setSlices(slices);
    if (p.mode == RenderMode::Exact) {
        // Dense grids: the finest bricks (2 cells) pay where a pixel spans less than about a cell,
        // else their extra test per brick costs more than the cells it skips, and the traversal
        // starts at the 4-cell level (llvmpipe, N = 128: hydrogen at 512 x 512, 0.45 cells per
        // pixel, 32-34 ms with 2-cell bricks against 37-48 with 4; Marschner-Lobb at 160 x 160,
        // 1.2 cells per pixel, 32-33 against 29-30).
        m.pyramid.baseLevel = 0;
        const std::vector<int>& lb = m.pyramid.levelBrick;
        if (!m.sparse && lb.size() > 1 && lb[1] == 2 * lb[0]) {
            const double cell = std::min(std::min(cs.x, cs.y), cs.z);
            double pixel;
            if (cam.projection == Camera::Projection::Perspective)
                pixel = 2.0 * std::tan(glm::radians(cam.fovYDeg) * 0.5) * glm::length(spec.box.center() - cam.eye) / double(H);
            else
                pixel = 2.0 * cam.orthoHalfHeight / double(H);
            if (pixel >= kFinestBrickPixelFraction * double(lb[0]) * cell)
                m.pyramid.baseLevel = 1;
        }
        if (!m.sparse && m.baseLevelOverride >= 0)
            m.pyramid.baseLevel = std::min(m.baseLevelOverride, int(lb.size()) - 1);
        prog->setPyramid(m.pyramid);
    }
    else
        prog->setPaper({p.maxSteps, f3((spec.box.center() - lo) / cs), float(0.5 * spec.box.diagonal())});
    if (m.sparse)
        prog->setSparse(m.sparseParams);
    m.bindTextures();

    // Target.
    GLint prevDraw = 0;
    m.f.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &prevDraw);
    const bool offscreen = p.outputHitDepth || p.debugCounters;
    if (offscreen) {
        if (!m.ensureTarget(W, H, p.debugCounters))
            return false;
        m.f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, m.fbo.id());
    }
    // Colour writes on, no culling or blending, filled polygons, every fragment's depth written
    // (the host's state back on every return): the frame is the ray caster's whatever the host
    // left set.
    const PipelineState state(m.f, PipelineState::Pass::Cast);
    m.f.Viewport(0, 0, W, H);
    // With the start pass and no slice, a pixel outside startRect is the background (its ray
    // meets no candidate brick): clear the frame, then cast rays inside the rectangle only.
    const bool scissor = startPass && slices.count == 0;
    const GLboolean hostScissor = m.f.IsEnabled(GL_SCISSOR_TEST);
    GLint hostBox[4] = {0, 0, W, H};
    m.f.GetIntegerv(GL_SCISSOR_BOX, hostBox);
    if (scissor) {
        const float bg[4] = {shading.background.x, shading.background.y, shading.background.z, 1.0f};
        m.f.ClearNamedFramebufferfv(offscreen ? m.fbo.id() : GLuint(prevDraw), GL_COLOR, 0, bg);
        if (offscreen) {
            const float inf[4] = {std::numeric_limits<float>::infinity(), 0.0f, 0.0f, 0.0f};
            m.f.ClearNamedFramebufferfv(m.fbo.id(), GL_COLOR, 1, inf);
            if (p.debugCounters) {
                const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
                m.f.ClearNamedFramebufferfv(m.fbo.id(), GL_COLOR, 2, zero);
            }
        }
        const float one = 1.0f;
        m.f.ClearNamedFramebufferfv(offscreen ? m.fbo.id() : GLuint(prevDraw), GL_DEPTH, 0, &one);
        m.f.Enable(GL_SCISSOR_TEST);
    }
    m.f.UseProgram(prog->id());
    m.f.BindVertexArray(m.vao.id());
    if (!scissor) {
        m.f.DrawArrays(GL_TRIANGLES, 0, 3);
    } else {
        // One scissored draw per run of tiles (within the candidates' rectangle and the host's
        // scissor box): every other pixel stays the cleared background.
        for (glm::ivec4 r : runs) {
            r = glm::ivec4(glm::max(r.x, startRect.x), glm::max(r.y, startRect.y), glm::min(r.z, startRect.z), glm::min(r.w, startRect.w));
            if (hostScissor)
                r = glm::ivec4(glm::max(r.x, hostBox[0]), glm::max(r.y, hostBox[1]), glm::min(r.z, hostBox[0] + hostBox[2]),
                               glm::min(r.w, hostBox[1] + hostBox[3]));
            if (r.z <= r.x || r.w <= r.y)
                continue;
            m.f.Scissor(r.x, r.y, r.z - r.x, r.w - r.y);
            m.f.DrawArrays(GL_TRIANGLES, 0, 3);
        }
    }
    if (scissor) {
        m.f.Scissor(hostBox[0], hostBox[1], hostBox[2], hostBox[3]);
        if (!hostScissor)
            m.f.Disable(GL_SCISSOR_TEST);
    }
    if (offscreen) {
        // Show the frame in the host's framebuffer too.
        m.f.BlitNamedFramebuffer(m.fbo.id(), GLuint(prevDraw), 0, 0, W, H, 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        m.f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(prevDraw));
    }
    m.lastOffscreen = offscreen;
    m.lastCounters = p.debugCounters;
    const std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "draw: GL error " + glErr;
        return false;
    }
    return true;
}

void Renderer::finish()
{
    if (d->initialized)
        d->f.Finish();
}

namespace {
// Reads one plane of the offscreen target (colour attachment `attachment`, or the depth buffer
// for GL_DEPTH_ATTACHMENT) into `out`, rows flipped so that row 0 is the top; `comps` T values
// per pixel. The read framebuffer binding is restored.
template <class T>
void readTarget(GlFunctions& f, GLuint fbo, int W, int H, GLenum attachment, GLenum format, GLenum type, int comps,
                std::vector<T>& out)
{
    const std::size_t row = std::size_t(W) * std::size_t(comps);
    std::vector<T> raw(row * std::size_t(H));
    GLint prevRead = 0;
    f.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &prevRead);
    f.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    f.PixelStorei(GL_PACK_ALIGNMENT, 1);
    if (attachment != GL_DEPTH_ATTACHMENT)
        f.NamedFramebufferReadBuffer(fbo, attachment);
    f.ReadPixels(0, 0, W, H, format, type, raw.data());
    if (attachment != GL_DEPTH_ATTACHMENT)
        f.NamedFramebufferReadBuffer(fbo, GL_COLOR_ATTACHMENT0);
    f.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(prevRead));
    out.resize(raw.size());
    for (int y = 0; y < H; ++y)
        std::memcpy(out.data() + std::size_t(y) * row, raw.data() + std::size_t(H - 1 - y) * row, row * sizeof(T));
}
} // namespace

bool Renderer::readback(RenderImage& out)
{
    Impl& m = *d;
    if (!m.initialized || !m.lastOffscreen || !m.fbo) {
        m.error = "readback: the last frame was not drawn with outputHitDepth";
        return false;
    }
    out.width = m.fboW;
    out.height = m.fboH;
    readTarget(m.f, m.fbo.id(), m.fboW, m.fboH, GL_COLOR_ATTACHMENT0, GL_RGBA, GL_UNSIGNED_BYTE, 4, out.rgba);
    readTarget(m.f, m.fbo.id(), m.fboW, m.fboH, GL_COLOR_ATTACHMENT1, GL_RED, GL_FLOAT, 1, out.depth);
    const std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "readback: GL error " + glErr;
        return false;
    }
    return true;
}

bool Renderer::readbackCounters(WorkCounters& out)
{
    Impl& m = *d;
    if (!m.initialized || !m.lastOffscreen || !m.lastCounters || !m.fbo || !m.fboCounters) {
        m.error = "readbackCounters: the last frame was not drawn with debugCounters";
        return false;
    }
    out.width = m.fboW;
    out.height = m.fboH;
    readTarget(m.f, m.fbo.id(), m.fboW, m.fboH, GL_COLOR_ATTACHMENT2, GL_RGBA, GL_FLOAT, 1, out.perPixel);
    const std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "readbackCounters: GL error " + glErr;
        return false;
    }
    return true;
}

bool Renderer::readbackWindowDepth(std::vector<float>& out)
{
    Impl& m = *d;
    if (!m.initialized || !m.lastOffscreen || !m.fbo) {
        m.error = "readbackWindowDepth: the last frame was not drawn with outputHitDepth";
        return false;
    }
    readTarget(m.f, m.fbo.id(), m.fboW, m.fboH, GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT, GL_FLOAT, 1, out);
    const std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "readbackWindowDepth: GL error " + glErr;
        return false;
    }
    return true;
}

bool Renderer::reloadShaders()
{
    Impl& m = *d;
    if (!m.initialized) {
        m.error = "reloadShaders: the renderer is not initialised";
        return false;
    }
    // Rebuild every cached variant into a new map; only replace the programs if all succeed.
    std::map<std::string, RaycastProgram> rebuilt;
    ShaderSourceLoader loader;
    for (const auto& [mode, counters] : {std::pair{RenderMode::Exact, false}, std::pair{RenderMode::PaperMarch, false},
                                          std::pair{RenderMode::Exact, true}}) {
        const ShaderDefines defs = m.definesFor(mode, counters);
        if (!m.programs.count(defs.key()))
            continue;
        RaycastProgram p;
        if (!RaycastProgram::build(m.f, loader, defs, p, m.error)) {
            m.error = "shader reload failed, keeping the last good program: " + m.error;
            return false;
        }
        rebuilt[defs.key()] = std::move(p);
    }
    for (auto& kv : rebuilt)
        m.programs[kv.first] = std::move(kv.second);
    return true;
}

const std::string& Renderer::errorString() const { return d->error; }

std::string Renderer::rendererString() const
{
    if (!d->initialized)
        return {};
    return d->f.renderer() + " / " + d->f.version();
}

GpuMemory Renderer::gpuMemory() const { return d->mem; }

GlLimits Renderer::limits() const
{
    GlLimits l;
    if (!d->f.loaded())
        return l;
    GLint v = 0;
    d->f.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &v);
    l.max3DTextureSize = v;
    v = 0;
    d->f.GetIntegerv(GL_MAX_TEXTURE_SIZE, &v);
    l.maxTextureSize = v;
    GLint64 tb = 0;
    d->f.GetInteger64v(GL_MAX_TEXTURE_BUFFER_SIZE, &tb);
    l.maxTextureBufferTexels = tb;
    return l;
}

const std::string& Renderer::paperMarchError() const { return d->paperError; }

} // namespace polyiso::gl
