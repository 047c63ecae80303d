#include "gl/renderer.h"

#include "core/parallel.h"
#include "gl/colormaps.h"
#include "gl/globjects.h"
#include "gl/shaderbuilder.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <tuple>

namespace polyiso::gl {

// Point evaluation of g (slice colours) uses 27 texelFetch, not 8 trilinear fetches. Measured on
// llvmpipe (Mesa 22.3.6, this 2-core machine under load 3-7): PaperMarch's 100 steps per ray,
// 512x512, hydrogen at N = 128, each step evaluating g from the coefficient texture: 27 texelFetch
// 11.3-13.0 s per frame, 8 trilinear 12.8-15.9 s, identical hit depths (llvmpipe filters in
// full float; GPUs interpolate with 8-bit weights, so the trilinear form is not exact there).
// Exact mode needs the 27 coefficients of a visited cell anyway (bounds and the degree-6 ray
// polynomial) and fetches them once per cell, not per step.
static constexpr bool kPointEvalTrilinear = false;

Slice Slice::axisAligned(int axis, double pos)
{
    Slice s;
    s.normalWS = glm::dvec3(0.0);
    s.normalWS[std::clamp(axis, 0, 2)] = 1.0;
    s.offset = pos;
    return s;
}

namespace {
constexpr int kMaxPyramidLevels = 16; // POLYISO_MAX_PYRAMID_LEVELS
constexpr std::int64_t kDefaultBudget = std::int64_t(4) << 30;

bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
glm::vec3 f3(const glm::dvec3& v) { return glm::vec3(v); }
std::string mib(std::int64_t b)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / 1048576.0);
    return buf;
}

// IEEE half bit patterns.
constexpr std::uint16_t kHalfPosInf = 0x7c00, kHalfNegInf = 0xfc00;
double halfValue(std::uint16_t h) { return double(glm::unpackHalf1x16(h)); }
// The next half towards -inf / +inf (infinities stay).
std::uint16_t halfDown(std::uint16_t h)
{
    if (h == 0x0000)
        return 0x8001;
    if (h & 0x8000)
        return h == kHalfNegInf ? h : std::uint16_t(h + 1);
    return std::uint16_t(h - 1);
}
std::uint16_t halfUp(std::uint16_t h)
{
    if (h == 0x8000)
        return 0x0001;
    if (h & 0x8000)
        return std::uint16_t(h - 1);
    return h == kHalfPosInf ? h : std::uint16_t(h + 1);
}
// Largest half <= v (down) or smallest half >= v (up); NaN stays NaN.
std::uint16_t halfOutward(double v, bool down)
{
    std::uint16_t h = glm::packHalf1x16(float(v));
    if (down)
        while (halfValue(h) > v && h != kHalfNegInf)
            h = halfDown(h);
    else
        while (halfValue(h) < v && h != kHalfPosInf)
            h = halfUp(h);
    return h;
}
// Float rounded outward (lo down, hi up) so that [lo, hi] contains [r.x, r.y].
glm::vec2 floatOutward(const glm::dvec2& r)
{
    float lo = float(r.x), hi = float(r.y);
    if (double(lo) > r.x)
        lo = std::nextafter(lo, -std::numeric_limits<float>::infinity());
    if (double(hi) < r.y)
        hi = std::nextafter(hi, std::numeric_limits<float>::infinity());
    return {lo, hi};
}
} // namespace

struct Renderer::Impl {
    GlFunctions f;
    bool initialized = false;
    std::string error;
    std::string paperError;
    std::map<std::string, Program> programs; // key: defines
    VertexArray vao;
    Texture colorMaps;

    // Grid.
    bool hasGrid = false;
    GridSpec spec;
    Texture coeffTex;
    Buffer pyramidBuf;
    Texture pyramidTex;
    Buffer monoBuf;
    Texture monoTex;
    Texture cellRangeTex;
    std::vector<glm::ivec3> levelDims;
    std::vector<int> levelOffset;
    std::vector<int> levelBrick;
    GpuMemory mem;
    std::int64_t budget = kDefaultBudget;
    bool paperEnabled = true;
    // Sparse grid (setSparseGrid): coeffTex is the atlas.
    bool sparse = false;
    bool sparseHalf = false;
    std::string halfError;
    Texture brickSlotTex;
    glm::ivec3 atlasSlots{0};
    int sparseBrick = 0;
    int sparseSubLevel = 0; // sub-bricks of 2^level cells in the cell-range mip levels

    // Offscreen target.
    Framebuffer fbo;
    Texture fboColor, fboHitDepth, fboDepth;
    int fboW = 0, fboH = 0;
    bool lastOffscreen = false;

    ShaderDefines definesFor(RenderMode mode) const
    {
        ShaderDefines d;
        d.set("POLYISO_MODE", mode == RenderMode::PaperMarch ? 1 : 0);
        d.set("POLYISO_MAX_TRANSPARENT", kMaxTransparentSurfaces);
        d.set("POLYISO_MAX_SLICES", kMaxSlices);
        d.set("POLYISO_MAX_PYRAMID_LEVELS", kMaxPyramidLevels);
        d.set("POLYISO_POINT_EVAL_TRILINEAR", sparse ? false : kPointEvalTrilinear);
        if (sparse) {
            d.set("POLYISO_SPARSE", 1);
            d.set("POLYISO_USE_CELL_BOUNDS", 1); // per-slot RG16F cell ranges
        }
        return d;
    }

    Program* program(RenderMode mode)
    {
        const ShaderDefines defs = definesFor(mode);
        auto it = programs.find(defs.key());
        if (it != programs.end())
            return &it->second;
        ShaderSourceLoader loader;
        Program p;
        if (!buildProgram(f, loader, "raycast.vert", "raycast.frag", defs, p, error))
            return nullptr;
        return &(programs[defs.key()] = std::move(p));
    }

    void releaseGrid()
    {
        coeffTex.reset();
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

    bool ensureTarget(int w, int h)
    {
        if (fbo && fboW == w && fboH == h)
            return true;
        fbo.reset();
        fboColor.reset();
        fboHitDepth.reset();
        fboDepth.reset();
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
        const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
        f.NamedFramebufferDrawBuffers(fbo.id(), 2, bufs);
        const GLenum status = f.CheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER);
        const std::string glErr = f.takeError();
        if (status != GL_FRAMEBUFFER_COMPLETE || !glErr.empty()) {
            error = "cannot create a " + std::to_string(w) + "x" + std::to_string(h) + " offscreen target ("
                + (glErr.empty() ? "framebuffer incomplete" : glErr) + ")";
            fbo.reset();
            fboColor.reset();
            fboHitDepth.reset();
            fboDepth.reset();
            fboW = fboH = 0;
            mem.framebuffer = 0;
            return false;
        }
        fboW = w;
        fboH = h;
        mem.framebuffer = std::int64_t(w) * h * (4 + 4 + 4);
        return true;
    }

    void uni(GLuint p, const char* name, int v) { f.ProgramUniform1i(p, f.GetUniformLocation(p, name), v); }
    void uni(GLuint p, const char* name, float v) { f.ProgramUniform1f(p, f.GetUniformLocation(p, name), v); }
    void uni(GLuint p, const char* name, const glm::vec2& v) { f.ProgramUniform2fv(p, f.GetUniformLocation(p, name), 1, &v.x); }
    void uni(GLuint p, const char* name, const glm::vec3& v) { f.ProgramUniform3fv(p, f.GetUniformLocation(p, name), 1, &v.x); }
    void uni(GLuint p, const char* name, const glm::ivec3& v) { f.ProgramUniform3iv(p, f.GetUniformLocation(p, name), 1, &v.x); }
};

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
    if (!d->f.load(resolve, d->error))
        return false;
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
        return false;
    }
    const std::string glErr = d->f.takeError();
    if (!glErr.empty()) {
        release();
        d->error = "GL error during initialisation: " + glErr;
        return false;
    }
    return true;
}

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
    d->fboW = d->fboH = 0;
    d->mem = GpuMemory{};
    d->initialized = false;
    d->lastOffscreen = false;
}

std::int64_t Renderer::paperMonomialBytes(const glm::ivec3& dims)
{
    return std::int64_t(dims.x) * dims.y * dims.z * 27 * 4;
}

bool Renderer::setGrid(const CoefficientGrid& grid, const BoundsPyramid& pyramid)
{
    Impl& m = *d;
    if (!m.initialized) {
        m.error = "setGrid: the renderer is not initialised";
        return false;
    }
    const GridSpec& spec = grid.grid();
    const glm::ivec3 cd = grid.coeffDims();
    if (grid.coefficients().size() != std::size_t(cd.x) * cd.y * cd.z || spec.cellCount() < 1) {
        m.error = "setGrid: the coefficient grid is empty or inconsistent";
        return false;
    }
    if (pyramid.levels().empty() || pyramid.levels()[0].dims != (spec.dims + pyramid.baseBrick() - 1) / pyramid.baseBrick()) {
        m.error = "setGrid: the bounds pyramid does not belong to this grid";
        return false;
    }
    const GlLimits lim = limits();
    const int maxAxis = std::max(cd.x, std::max(cd.y, cd.z));
    if (maxAxis > lim.max3DTextureSize) {
        m.error = "grid of " + std::to_string(spec.dims.x) + "x" + std::to_string(spec.dims.y) + "x"
            + std::to_string(spec.dims.z) + " cells needs a " + std::to_string(cd.x) + "x" + std::to_string(cd.y) + "x"
            + std::to_string(cd.z) + " coefficient texture, but GL_MAX_3D_TEXTURE_SIZE is "
            + std::to_string(lim.max3DTextureSize) + "; use fewer cells";
        return false;
    }
    if (int(pyramid.levels().size()) > kMaxPyramidLevels) {
        m.error = "bounds pyramid has " + std::to_string(pyramid.levels().size()) + " levels, more than the shader's "
            + std::to_string(kMaxPyramidLevels);
        return false;
    }
    std::vector<glm::vec2> pyr;
    std::vector<glm::ivec3> levelDims;
    std::vector<int> levelOffset, levelBrick;
    for (const auto& l : pyramid.levels()) {
        levelDims.push_back(l.dims);
        levelOffset.push_back(int(pyr.size()));
        levelBrick.push_back(l.brickCells);
        pyr.insert(pyr.end(), l.minMax.begin(), l.minMax.end());
    }
    const std::int64_t coeffBytes = grid.floatBytes();
    const std::int64_t pyrBytes = std::int64_t(pyr.size()) * 8;
    if (std::int64_t(pyr.size()) > lim.maxTextureBufferTexels) {
        m.error = "bounds pyramid of " + std::to_string(pyr.size()) + " bricks exceeds GL_MAX_TEXTURE_BUFFER_SIZE "
            + std::to_string(lim.maxTextureBufferTexels);
        return false;
    }
    const std::int64_t fbBytes = m.mem.framebuffer;
    const std::int64_t cellBytes = spec.cellCount() * 8;
    if (m.budget > 0 && coeffBytes + pyrBytes + cellBytes + fbBytes > m.budget) {
        m.error = "grid of " + std::to_string(spec.dims.x) + "x" + std::to_string(spec.dims.y) + "x"
            + std::to_string(spec.dims.z) + " cells needs " + mib(coeffBytes + pyrBytes + cellBytes)
            + " of GPU memory, over the renderer's budget of " + mib(m.budget);
        return false;
    }

    m.f.takeError(); // start from a clean error state
    const std::vector<float> cf = grid.toFloat();
    Texture coeff = Texture::create(m.f, GL_TEXTURE_3D);
    m.f.TextureStorage3D(coeff.id(), 1, GL_R32F, cd.x, cd.y, cd.z);
    m.f.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    m.f.TextureSubImage3D(coeff.id(), 0, 0, 0, 0, cd.x, cd.y, cd.z, GL_RED, GL_FLOAT, cf.data());
    // Per-cell Bernstein range of the float coefficients the shader evaluates, rounded outward.
    Texture cellRange = Texture::create(m.f, GL_TEXTURE_3D);
    {
        const glm::ivec3 dims = spec.dims;
        std::vector<glm::vec2> ranges(std::size_t(spec.cellCount()));
        parallelFor(spec.cellCount(), [&](std::int64_t b, std::int64_t e) {
            double c[27], bz[27];
            for (std::int64_t i = b; i < e; ++i) {
                const int x = int(i % dims.x), y = int((i / dims.x) % dims.y), z = int(i / (std::int64_t(dims.x) * dims.y));
                for (int k = 0; k < 3; ++k)
                    for (int j = 0; j < 3; ++j)
                        for (int a = 0; a < 3; ++a)
                            c[a + 3 * j + 9 * k] = double(cf[grid.index(x + a, y + j, z + k)]);
                cellBernstein27(c, bz);
                const auto mm = std::minmax_element(bz, bz + 27);
                float lo = float(*mm.first), hi = float(*mm.second);
                if (double(lo) > *mm.first)
                    lo = std::nextafter(lo, -std::numeric_limits<float>::infinity());
                if (double(hi) < *mm.second)
                    hi = std::nextafter(hi, std::numeric_limits<float>::infinity());
                ranges[std::size_t(i)] = glm::vec2(lo, hi);
            }
        });
        m.f.TextureStorage3D(cellRange.id(), 1, GL_RG32F, dims.x, dims.y, dims.z);
        m.f.TextureSubImage3D(cellRange.id(), 0, 0, 0, 0, dims.x, dims.y, dims.z, GL_RG, GL_FLOAT, ranges.data());
        m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    m.f.TextureParameteri(coeff.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    m.f.TextureParameteri(coeff.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        m.f.TextureParameteri(coeff.id(), w, GL_CLAMP_TO_EDGE);
    Buffer pbuf = Buffer::create(m.f);
    m.f.NamedBufferStorage(pbuf.id(), GLsizeiptr(pyrBytes), pyr.data(), 0);
    Texture ptex = Texture::create(m.f, GL_TEXTURE_BUFFER);
    m.f.TextureBuffer(ptex.id(), GL_RG32F, pbuf.id());
    std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "uploading the " + mib(coeffBytes + pyrBytes) + " grid failed (" + glErr + "); the previous grid is kept";
        return false;
    }

    // PaperMarch: 27 local monomial coefficients per cell.
    Buffer mbuf;
    Texture mtex;
    std::string paperError;
    const std::int64_t monoBytes = paperMonomialBytes(spec.dims);
    if (!m.paperEnabled) {
        paperError = "PaperMarch data was not built (disabled with setPaperMarchEnabled(false))";
    } else if (monoBytes / 4 > lim.maxTextureBufferTexels) {
        paperError = "PaperMarch needs 27 floats per cell = " + mib(monoBytes) + " for " + std::to_string(spec.cellCount())
            + " cells, more than GL_MAX_TEXTURE_BUFFER_SIZE (" + std::to_string(lim.maxTextureBufferTexels) + " texels)";
    } else if (m.budget > 0 && coeffBytes + pyrBytes + cellBytes + fbBytes + monoBytes > m.budget) {
        paperError = "PaperMarch needs 27 floats per cell = " + mib(monoBytes) + ", over the renderer's GPU budget of "
            + mib(m.budget) + " with the grid's " + mib(coeffBytes + pyrBytes);
    } else {
        std::vector<float> mono(std::size_t(spec.cellCount()) * 27);
        const glm::ivec3 dims = spec.dims;
        parallelFor(spec.cellCount(), [&](std::int64_t b, std::int64_t e) {
            double c[27], mm[27];
            for (std::int64_t i = b; i < e; ++i) {
                const glm::ivec3 cell(int(i % dims.x), int((i / dims.x) % dims.y), int(i / (std::int64_t(dims.x) * dims.y)));
                grid.cellCoefficients(cell, c);
                cellMonomials27(c, mm);
                for (int k = 0; k < 27; ++k)
                    mono[std::size_t(i) * 27 + std::size_t(k)] = float(mm[k]);
            }
        });
        mbuf = Buffer::create(m.f);
        m.f.NamedBufferStorage(mbuf.id(), GLsizeiptr(monoBytes), mono.data(), 0);
        mtex = Texture::create(m.f, GL_TEXTURE_BUFFER);
        m.f.TextureBuffer(mtex.id(), GL_R32F, mbuf.id());
        glErr = m.f.takeError();
        if (!glErr.empty()) {
            paperError = "uploading the PaperMarch monomials (" + mib(monoBytes) + ") failed: " + glErr;
            mtex.reset();
            mbuf.reset();
        }
    }

    m.coeffTex = std::move(coeff);
    m.pyramidBuf = std::move(pbuf);
    m.pyramidTex = std::move(ptex);
    m.monoBuf = std::move(mbuf);
    m.monoTex = std::move(mtex);
    m.cellRangeTex = std::move(cellRange);
    m.brickSlotTex.reset();
    m.sparse = false;
    m.sparseHalf = false;
    m.halfError.clear();
    m.mem.brickSlots = 0;
    m.levelDims = std::move(levelDims);
    m.levelOffset = std::move(levelOffset);
    m.levelBrick = std::move(levelBrick);
    m.spec = spec;
    m.mem.coefficients = coeffBytes;
    m.mem.pyramid = pyrBytes;
    m.mem.cellBounds = cellBytes;
    m.mem.paperMonomials = m.monoTex ? monoBytes : 0;
    m.paperError = paperError;
    m.hasGrid = true;
    return true;
}

bool Renderer::setSparseGrid(const SparseGrid& grid, const SparseUpload& upload)
{
    Impl& m = *d;
    m.halfError.clear();
    if (!m.initialized) {
        m.error = "setSparseGrid: the renderer is not initialised";
        return false;
    }
    const GridSpec& spec = grid.grid();
    const int B = grid.brickCells();
    const int e = grid.slotEdge();
    const glm::ivec3 bd = grid.brickDims();
    if (spec.cellCount() < 1 || grid.brickCount() < 1) {
        m.error = "setSparseGrid: the sparse grid is empty";
        return false;
    }
    const GlLimits lim = limits();
    // Atlas: slots laid out close to a cube, each axis within GL_MAX_3D_TEXTURE_SIZE.
    const std::int64_t S = std::max<std::int64_t>(1, grid.storedCount());
    const int maxSlots = lim.max3DTextureSize / e;
    glm::ivec3 as(1);
    as.x = int(std::min<std::int64_t>(maxSlots, std::int64_t(std::ceil(std::cbrt(double(S))))));
    as.y = int(std::min<std::int64_t>(maxSlots, (S + as.x - 1) / as.x));
    as.y = int(std::min<std::int64_t>(as.y, std::int64_t(std::ceil(std::sqrt(double((S + as.x - 1) / as.x))))));
    as.z = int((S + std::int64_t(as.x) * as.y - 1) / (std::int64_t(as.x) * as.y));
    if (maxSlots < 1 || as.z > maxSlots || glm::any(glm::greaterThan(bd, glm::ivec3(lim.max3DTextureSize)))) {
        m.error = "sparse grid of " + std::to_string(S) + " bricks of " + std::to_string(e) + "^3 coefficients does not fit a 3D texture of "
            + std::to_string(lim.max3DTextureSize) + "^3 (GL_MAX_3D_TEXTURE_SIZE); use fewer cells or a narrower isovalue range";
        return false;
    }
    const glm::ivec3 ad = as * e;
    // Half floats: refused when a coefficient overflows (the atlas then stays R32F). The half
    // spline differs from the exact one by at most halfErr, so the stored bricks' pyramid
    // ranges are widened by it (constant bricks keep their exact float value).
    bool useHalf = false;
    double halfErr = 0.0;
    if (upload.halfFloat) {
        halfErr = grid.halfFloatError();
        if (std::isfinite(halfErr)) {
            useHalf = true;
        } else {
            m.halfError = "half-float atlas refused: a stored coefficient exceeds the half-float range (|c| > 65504); "
                          "the atlas is uploaded as 32-bit floats";
            halfErr = 0.0;
        }
    }

    // Pyramid: level 0 = the sparse bricks, empty bricks as an empty range, then 2x2x2 merges.
    std::vector<glm::vec2> l0(std::size_t(grid.brickCount()));
    std::vector<glm::vec2> slotVals(std::size_t(grid.brickCount()));
    const float big = std::numeric_limits<float>::max();
    for (std::int64_t i = 0; i < grid.brickCount(); ++i) {
        const glm::ivec3 bi(int(i % bd.x), int((i / bd.x) % bd.y), int(i / (std::int64_t(bd.x) * bd.y)));
        const glm::dvec2 r = grid.brickBounds(bi);
        const std::int32_t slot = grid.indirection()[std::size_t(i)];
        if (slot == SparseGrid::kEmptySlot) {
            l0[std::size_t(i)] = glm::vec2(big, -big);
            slotVals[std::size_t(i)] = glm::vec2(-1.0f, std::numeric_limits<float>::quiet_NaN());
            continue;
        }
        const bool constant = slot == SparseGrid::kConstantSlot;
        l0[std::size_t(i)] = floatOutward(constant ? r : r + glm::dvec2(-halfErr, halfErr));
        slotVals[std::size_t(i)] = slot == SparseGrid::kConstantSlot ? glm::vec2(-2.0f, float(r.x)) : glm::vec2(float(slot), 0.0f);
    }
    std::vector<glm::vec2> pyr;
    std::vector<glm::ivec3> levelDims;
    std::vector<int> levelOffset, levelBrick;
    {
        std::vector<glm::vec2> cur = std::move(l0);
        glm::ivec3 dims = bd;
        int brick = B;
        for (;;) {
            levelDims.push_back(dims);
            levelOffset.push_back(int(pyr.size()));
            levelBrick.push_back(brick);
            pyr.insert(pyr.end(), cur.begin(), cur.end());
            if (!glm::any(glm::greaterThan(dims, glm::ivec3(1))))
                break;
            const glm::ivec3 nd = (dims + 1) / 2;
            std::vector<glm::vec2> next(std::size_t(nd.x) * nd.y * nd.z, glm::vec2(big, -big));
            for (int k = 0; k < dims.z; ++k)
                for (int j = 0; j < dims.y; ++j)
                    for (int i = 0; i < dims.x; ++i) {
                        const glm::vec2 r = cur[std::size_t(i) + std::size_t(dims.x) * (std::size_t(j) + std::size_t(dims.y) * k)];
                        glm::vec2& t = next[std::size_t(i / 2) + std::size_t(nd.x) * (std::size_t(j / 2) + std::size_t(nd.y) * (k / 2))];
                        t.x = std::min(t.x, r.x);
                        t.y = std::max(t.y, r.y);
                    }
            cur = std::move(next);
            dims = nd;
            brick *= 2;
        }
    }
    if (int(levelDims.size()) > kMaxPyramidLevels) {
        m.error = "sparse bounds pyramid has " + std::to_string(levelDims.size()) + " levels, more than the shader's "
            + std::to_string(kMaxPyramidLevels);
        return false;
    }
    const glm::ivec3 rd = as * B; // cell-range texture: B^3 cells per slot, same slot layout
    // Its mip levels 1..subLevel hold the ranges of sub-bricks of 2^level cells (up to 4^3, the
    // dense pyramid's base brick), which the traversal skips inside stored bricks.
    int subLevel = 0;
    while (subLevel < 2 && B % (2 << subLevel) == 0)
        ++subLevel;
    const std::int64_t atlasBytes = std::int64_t(ad.x) * ad.y * ad.z * (useHalf ? 2 : 4);
    std::int64_t cellBytes = 0;
    for (int l = 0; l <= subLevel; ++l)
        cellBytes += std::int64_t(rd.x >> l) * (rd.y >> l) * (rd.z >> l) * 4;
    const std::int64_t pyrBytes = std::int64_t(pyr.size()) * 8;
    const std::int64_t slotBytes = grid.brickCount() * 8;
    const std::int64_t fbBytes = m.mem.framebuffer;
    const std::int64_t gridBytes = atlasBytes + cellBytes + pyrBytes + slotBytes;
    if (m.budget > 0 && gridBytes + fbBytes > m.budget) {
        m.error = "sparse grid of " + std::to_string(spec.dims.x) + "x" + std::to_string(spec.dims.y) + "x"
            + std::to_string(spec.dims.z) + " cells (" + std::to_string(grid.storedCount()) + " of "
            + std::to_string(grid.brickCount()) + " bricks stored) needs " + mib(gridBytes)
            + " of GPU memory, over the renderer's budget of " + mib(m.budget);
        return false;
    }

    // Atlas texels (as the shader reads them) and, from those values, each stored cell's
    // Bernstein range rounded outward to half, so that the one-fetch cell test stays exact.
    m.f.takeError();
    const std::size_t atlasTexels = std::size_t(ad.x) * ad.y * ad.z;
    std::vector<float> atlasF(useHalf ? 0 : atlasTexels, 0.0f);
    std::vector<std::uint16_t> atlasH(useHalf ? atlasTexels : 0, std::uint16_t(0));
    std::vector<std::uint16_t> ranges(std::size_t(rd.x) * rd.y * rd.z * 2);
    for (std::size_t i = 0; i < ranges.size(); i += 2) {
        ranges[i] = kHalfPosInf; // cells outside the grid (edge bricks, unused slots): empty range
        ranges[i + 1] = kHalfNegInf;
    }
    const std::vector<double>& src = grid.atlas();
    const std::size_t slotSize = std::size_t(e) * e * e;
    const glm::ivec3 dims = spec.dims;
    parallelFor(grid.storedCount(), [&](std::int64_t s0, std::int64_t s1) {
        std::vector<double> v(slotSize);
        double c[27], bz[27];
        for (std::int64_t s = s0; s < s1; ++s) {
            const glm::ivec3 so(int(s % as.x), int((s / as.x) % as.y), int(s / (std::int64_t(as.x) * as.y)));
            const glm::ivec3 o = so * e;
            for (int k = 0; k < e; ++k)
                for (int j = 0; j < e; ++j)
                    for (int i = 0; i < e; ++i) {
                        const std::size_t li = std::size_t(i + e * (j + e * k));
                        const std::size_t ai = std::size_t(o.x + i) + std::size_t(ad.x) * (std::size_t(o.y + j) + std::size_t(ad.y) * std::size_t(o.z + k));
                        const float f = float(src[std::size_t(s) * slotSize + li]);
                        if (useHalf) {
                            atlasH[ai] = glm::packHalf1x16(f);
                            v[li] = halfValue(atlasH[ai]);
                        } else {
                            atlasF[ai] = f;
                            v[li] = double(f);
                        }
                    }
            const std::int64_t b = grid.slotBricks()[std::size_t(s)];
            const glm::ivec3 bi(int(b % bd.x), int((b / bd.x) % bd.y), int(b / (std::int64_t(bd.x) * bd.y)));
            const glm::ivec3 c0 = bi * B, n = glm::min(glm::ivec3(B), dims - c0);
            const glm::ivec3 ro = so * B;
            for (int z = 0; z < n.z; ++z)
                for (int y = 0; y < n.y; ++y)
                    for (int x = 0; x < n.x; ++x) {
                        for (int k = 0; k < 3; ++k)
                            for (int j = 0; j < 3; ++j)
                                for (int i = 0; i < 3; ++i)
                                    c[i + 3 * j + 9 * k] = v[std::size_t((x + i) + e * ((y + j) + e * (z + k)))];
                        cellBernstein27(c, bz);
                        const auto mm = std::minmax_element(bz, bz + 27);
                        const std::size_t ri = 2 * (std::size_t(ro.x + x) + std::size_t(rd.x) * (std::size_t(ro.y + y) + std::size_t(rd.y) * std::size_t(ro.z + z)));
                        ranges[ri] = halfOutward(*mm.first, true);
                        ranges[ri + 1] = halfOutward(*mm.second, false);
                    }
        }
    });
    Texture coeff = Texture::create(m.f, GL_TEXTURE_3D);
    m.f.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (useHalf) {
        m.f.TextureStorage3D(coeff.id(), 1, GL_R16F, ad.x, ad.y, ad.z);
        m.f.TextureSubImage3D(coeff.id(), 0, 0, 0, 0, ad.x, ad.y, ad.z, GL_RED, GL_HALF_FLOAT, atlasH.data());
    } else {
        m.f.TextureStorage3D(coeff.id(), 1, GL_R32F, ad.x, ad.y, ad.z);
        m.f.TextureSubImage3D(coeff.id(), 0, 0, 0, 0, ad.x, ad.y, ad.z, GL_RED, GL_FLOAT, atlasF.data());
    }
    m.f.TextureParameteri(coeff.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    m.f.TextureParameteri(coeff.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    Texture cellRange = Texture::create(m.f, GL_TEXTURE_3D);
    m.f.TextureStorage3D(cellRange.id(), subLevel + 1, GL_RG16F, rd.x, rd.y, rd.z);
    m.f.TextureSubImage3D(cellRange.id(), 0, 0, 0, 0, rd.x, rd.y, rd.z, GL_RG, GL_HALF_FLOAT, ranges.data());
    {
        // Sub-brick ranges: min of the mins, max of the maxes (exact on half values).
        std::vector<std::uint16_t> prev = std::move(ranges);
        glm::ivec3 pd = rd;
        for (int l = 1; l <= subLevel; ++l) {
            const glm::ivec3 ld = pd / 2;
            std::vector<std::uint16_t> cur(std::size_t(ld.x) * ld.y * ld.z * 2);
            for (int z = 0; z < ld.z; ++z)
                for (int y = 0; y < ld.y; ++y)
                    for (int x = 0; x < ld.x; ++x) {
                        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
                        std::uint16_t hlo = kHalfPosInf, hhi = kHalfNegInf;
                        for (int q = 0; q < 8; ++q) {
                            const std::size_t pi = 2 * (std::size_t(2 * x + (q & 1)) + std::size_t(pd.x) * (std::size_t(2 * y + ((q >> 1) & 1)) + std::size_t(pd.y) * std::size_t(2 * z + (q >> 2))));
                            const double a = halfValue(prev[pi]), b = halfValue(prev[pi + 1]);
                            if (a < lo) {
                                lo = a;
                                hlo = prev[pi];
                            }
                            if (b > hi) {
                                hi = b;
                                hhi = prev[pi + 1];
                            }
                        }
                        const std::size_t ci = 2 * (std::size_t(x) + std::size_t(ld.x) * (std::size_t(y) + std::size_t(ld.y) * std::size_t(z)));
                        cur[ci] = hlo;
                        cur[ci + 1] = hhi;
                    }
            m.f.TextureSubImage3D(cellRange.id(), l, 0, 0, 0, ld.x, ld.y, ld.z, GL_RG, GL_HALF_FLOAT, cur.data());
            prev = std::move(cur);
            pd = ld;
        }
    }
    m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MAX_LEVEL, subLevel);
    m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    Texture slots = Texture::create(m.f, GL_TEXTURE_3D);
    m.f.TextureStorage3D(slots.id(), 1, GL_RG32F, bd.x, bd.y, bd.z);
    m.f.TextureSubImage3D(slots.id(), 0, 0, 0, 0, bd.x, bd.y, bd.z, GL_RG, GL_FLOAT, slotVals.data());
    m.f.TextureParameteri(slots.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    m.f.TextureParameteri(slots.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    Buffer pbuf = Buffer::create(m.f);
    m.f.NamedBufferStorage(pbuf.id(), GLsizeiptr(pyrBytes), pyr.data(), 0);
    Texture ptex = Texture::create(m.f, GL_TEXTURE_BUFFER);
    m.f.TextureBuffer(ptex.id(), GL_RG32F, pbuf.id());
    const std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "uploading the " + mib(gridBytes) + " sparse grid failed (" + glErr
            + "); the previous grid is kept";
        return false;
    }
    m.releaseGrid();
    m.coeffTex = std::move(coeff);
    m.brickSlotTex = std::move(slots);
    m.cellRangeTex = std::move(cellRange);
    m.pyramidBuf = std::move(pbuf);
    m.pyramidTex = std::move(ptex);
    m.levelDims = std::move(levelDims);
    m.levelOffset = std::move(levelOffset);
    m.levelBrick = std::move(levelBrick);
    m.atlasSlots = as;
    m.sparseBrick = B;
    m.sparseSubLevel = subLevel;
    m.spec = spec;
    m.mem.coefficients = atlasBytes;
    m.mem.cellBounds = cellBytes;
    m.mem.pyramid = pyrBytes;
    m.mem.brickSlots = slotBytes;
    m.paperError = "PaperMarch needs the dense grid (27 monomials per cell); this grid is sparse";
    m.sparse = true;
    m.sparseHalf = useHalf;
    m.hasGrid = true;
    return true;
}

bool Renderer::isSparse() const { return d->sparse; }
bool Renderer::isSparseHalfFloat() const { return d->sparseHalf; }
const std::string& Renderer::halfFloatError() const { return d->halfError; }
bool Renderer::hasGrid() const { return d->hasGrid; }
void Renderer::setMemoryBudget(std::int64_t bytes) { d->budget = std::max<std::int64_t>(0, bytes); }
void Renderer::setPaperMarchEnabled(bool enabled) { d->paperEnabled = enabled; }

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

    Program* prog = m.program(p.mode);
    if (!prog)
        return false;
    const GLuint pr = prog->id();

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
    std::vector<float> isoU(kMaxTransparentSurfaces + 1, 0.0f);
    std::vector<glm::vec4> colU(kMaxTransparentSurfaces + 1, glm::vec4(0.0f));
    for (std::size_t i = 0; i < surfs.size(); ++i) {
        isoU[i] = float(surfs[i].iso);
        // An opacity that rounds to 1 in float but is not the opaque surface stays translucent.
        const float a = i == 0 && p.opaqueEnabled ? 1.0f : std::min(float(surfs[i].opacity), 0.99999f);
        colU[i] = glm::vec4(f3(surfs[i].color), a);
    }

    const GridSpec& spec = m.spec;
    const glm::dvec3 lo = spec.box.lo, cs = spec.cellSizeWS();
    // Rays: exactly those of Camera::rayForPixel, as affine maps of the integer pixel index.
    const int W = p.width, H = p.height;
    const Ray r00 = cam.rayForPixel(0, 0, W, H), r10 = cam.rayForPixel(1, 0, W, H), r01 = cam.rayForPixel(0, 1, W, H);
    const glm::dvec3 fwd = glm::normalize(cam.target - cam.eye);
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
    m.uni(pr, "uViewOrigin", glm::vec2(0.0f));
    m.uni(pr, "uViewSize", glm::vec2(float(W), float(H)));
    m.uni(pr, "uOrigin0GS", f3((o0 - lo) / cs));
    m.uni(pr, "uOriginDxGS", f3(ox / cs));
    m.uni(pr, "uOriginDyGS", f3(oy / cs));
    m.uni(pr, "uDir0WS", f3(d0));
    m.uni(pr, "uDirDxWS", f3(dx));
    m.uni(pr, "uDirDyWS", f3(dy));

    glm::dvec3 rlo(0.0), rhi = glm::dvec3(spec.dims);
    if (p.clipEnabled) {
        if (!finite3(p.clipBox.lo) || !finite3(p.clipBox.hi)) {
            m.error = "draw: the clip box is not finite";
            return false;
        }
        rlo = glm::max(rlo, (p.clipBox.lo - lo) / cs);
        rhi = glm::min(rhi, (p.clipBox.hi - lo) / cs);
    }
    m.uni(pr, "uDims", spec.dims);
    m.uni(pr, "uGridLoWS", f3(lo));
    m.uni(pr, "uCellSizeWS", f3(cs));
    m.uni(pr, "uInvCellSizeWS", f3(1.0 / cs));
    m.uni(pr, "uRangeLoGS", f3(rlo));
    m.uni(pr, "uRangeHiGS", f3(rhi));
    m.uni(pr, "uBackground", f3(glm::clamp(p.shading.backgroundColor, 0.0, 1.0)));

    // Shading: the light as core shadeBlinnPhong builds it from the camera frame.
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, cam.up));
    const glm::dvec3 upv = glm::cross(right, fwd);
    const glm::dvec3 ld = p.shading.lightDirView;
    const glm::dvec3 L = glm::normalize(ld.x * right + ld.y * upv - ld.z * fwd);
    m.uni(pr, "uLightWS", f3(L));
    m.uni(pr, "uAmbient", float(p.shading.ambient));
    m.uni(pr, "uDiffuse", float(p.shading.diffuse));
    m.uni(pr, "uSpecular", float(p.shading.specular));
    m.uni(pr, "uShininess", float(p.shading.shininess));

    m.uni(pr, "uSurfaceCount", int(surfs.size()));
    m.f.ProgramUniform1fv(pr, m.f.GetUniformLocation(pr, "uSurfaceIso"), GLsizei(isoU.size()), isoU.data());
    m.f.ProgramUniform4fv(pr, m.f.GetUniformLocation(pr, "uSurfaceColor"), GLsizei(colU.size()), &colU[0].x);

    std::vector<glm::vec4> planes(kMaxSlices, glm::vec4(0.0f));
    std::vector<glm::vec2> windows(kMaxSlices, glm::vec2(0.0f));
    std::vector<int> maps(kMaxSlices, 0);
    std::vector<float> opac(kMaxSlices, 0.0f);
    for (std::size_t i = 0; i < p.slices.size(); ++i) {
        const Slice& s = p.slices[i];
        if (!finite3(s.normalWS) || glm::length(s.normalWS) == 0.0 || !std::isfinite(s.offset)
            || !std::isfinite(s.window.x) || !std::isfinite(s.window.y) || !std::isfinite(s.opacity)) {
            m.error = "draw: slice " + std::to_string(i) + " needs a finite non-zero normal, offset, window and opacity";
            return false;
        }
        const glm::dvec3 n = glm::normalize(s.normalWS);
        planes[i] = glm::vec4(f3(n * cs), float(s.offset - glm::dot(n, lo)));
        windows[i] = glm::vec2(s.window);
        maps[i] = std::clamp(int(s.colorMap), 0, colorMapCount() - 1);
        opac[i] = float(std::clamp(s.opacity, 0.0, 1.0));
    }
    m.uni(pr, "uSliceCount", int(p.slices.size()));
    m.f.ProgramUniform4fv(pr, m.f.GetUniformLocation(pr, "uSlicePlaneGS"), kMaxSlices, &planes[0].x);
    m.f.ProgramUniform2fv(pr, m.f.GetUniformLocation(pr, "uSliceWindow"), kMaxSlices, &windows[0].x);
    m.f.ProgramUniform1iv(pr, m.f.GetUniformLocation(pr, "uSliceMap"), kMaxSlices, maps.data());
    m.f.ProgramUniform1fv(pr, m.f.GetUniformLocation(pr, "uSliceOpacity"), kMaxSlices, opac.data());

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
    const glm::mat4 viewProj = glm::mat4(proj * glm::lookAt(cam.eye, cam.target, cam.up));
    m.f.ProgramUniformMatrix4fv(pr, m.f.GetUniformLocation(pr, "uViewProj"), 1, GL_FALSE, glm::value_ptr(viewProj));

    // Textures: 0 coefficients, 1 pyramid, 2 colour maps, 3 monomials, 4 cell ranges.
    m.uni(pr, "uCoeffTex", 0);
    m.uni(pr, "uColorMaps", 2);
    if (p.mode == RenderMode::Exact) {
        m.uni(pr, "uPyramid", 1);
        m.uni(pr, "uCellRange", 4);
        const int nl = int(m.levelDims.size());
        m.uni(pr, "uLevelCount", nl);
        m.f.ProgramUniform3iv(pr, m.f.GetUniformLocation(pr, "uLevelDims"), nl, &m.levelDims[0].x);
        m.f.ProgramUniform1iv(pr, m.f.GetUniformLocation(pr, "uLevelOffset"), nl, m.levelOffset.data());
        m.f.ProgramUniform1iv(pr, m.f.GetUniformLocation(pr, "uLevelBrick"), nl, m.levelBrick.data());
    } else {
        m.uni(pr, "uMonomials", 3);
        m.uni(pr, "uMaxSteps", p.maxSteps);
        m.uni(pr, "uSphereCenterGS", f3((spec.box.center() - lo) / cs));
        m.uni(pr, "uSphereRadiusWS", float(0.5 * spec.box.diagonal()));
    }
    m.f.BindTextureUnit(0, m.coeffTex.id());
    m.f.BindTextureUnit(1, m.pyramidTex.id());
    m.f.BindTextureUnit(2, m.colorMaps.id());
    m.f.BindTextureUnit(3, m.monoTex ? m.monoTex.id() : 0);
    m.f.BindTextureUnit(4, m.cellRangeTex.id());
    if (m.sparse) {
        // 5: per-brick slot texture of the sparse atlas.
        m.uni(pr, "uBrickSlot", 5);
        m.f.ProgramUniform3iv(pr, m.f.GetUniformLocation(pr, "uAtlasSlots"), 1, &m.atlasSlots.x);
        m.uni(pr, "uSparseBrick", m.sparseBrick);
        m.uni(pr, "uSubBrickLevel", m.sparseSubLevel);
        m.f.BindTextureUnit(5, m.brickSlotTex.id());
    }

    // Target.
    GLint prevDraw = 0;
    m.f.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &prevDraw);
    if (p.outputHitDepth) {
        if (!m.ensureTarget(W, H))
            return false;
        m.f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, m.fbo.id());
    }
    const GLboolean depthTest = m.f.IsEnabled(GL_DEPTH_TEST);
    GLint depthFunc = GL_LESS, depthMask = GL_TRUE;
    m.f.GetIntegerv(GL_DEPTH_FUNC, &depthFunc);
    m.f.GetIntegerv(GL_DEPTH_WRITEMASK, &depthMask);
    m.f.Enable(GL_DEPTH_TEST); // depth writes (gl_FragDepth) need the test enabled
    m.f.DepthFunc(GL_ALWAYS);
    m.f.DepthMask(GL_TRUE);
    m.f.Viewport(0, 0, W, H);
    m.f.UseProgram(pr);
    m.f.BindVertexArray(m.vao.id());
    m.f.DrawArrays(GL_TRIANGLES, 0, 3);
    m.f.BindVertexArray(0);
    m.f.UseProgram(0);
    if (p.outputHitDepth) {
        // Show the frame in the host's framebuffer too.
        m.f.BlitNamedFramebuffer(m.fbo.id(), GLuint(prevDraw), 0, 0, W, H, 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        m.f.BindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(prevDraw));
    }
    m.f.DepthFunc(GLenum(depthFunc));
    m.f.DepthMask(GLboolean(depthMask));
    if (!depthTest)
        m.f.Disable(GL_DEPTH_TEST);
    m.lastOffscreen = p.outputHitDepth;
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

bool Renderer::readback(RenderImage& out)
{
    Impl& m = *d;
    if (!m.initialized || !m.lastOffscreen || !m.fbo) {
        m.error = "readback: the last frame was not drawn with outputHitDepth";
        return false;
    }
    const int W = m.fboW, H = m.fboH;
    out.width = W;
    out.height = H;
    std::vector<std::uint8_t> rgba(std::size_t(W) * H * 4);
    std::vector<float> depth(std::size_t(W) * H);
    GLint prevRead = 0;
    m.f.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &prevRead);
    m.f.BindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo.id());
    m.f.PixelStorei(GL_PACK_ALIGNMENT, 1);
    m.f.NamedFramebufferReadBuffer(m.fbo.id(), GL_COLOR_ATTACHMENT0);
    m.f.ReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    m.f.NamedFramebufferReadBuffer(m.fbo.id(), GL_COLOR_ATTACHMENT1);
    m.f.ReadPixels(0, 0, W, H, GL_RED, GL_FLOAT, depth.data());
    m.f.NamedFramebufferReadBuffer(m.fbo.id(), GL_COLOR_ATTACHMENT0);
    m.f.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(prevRead));
    out.rgba.resize(rgba.size());
    out.depth.resize(depth.size());
    const std::size_t row = std::size_t(W);
    for (int y = 0; y < H; ++y) {
        const std::size_t src = std::size_t(H - 1 - y) * row, dst = std::size_t(y) * row;
        std::memcpy(out.rgba.data() + dst * 4, rgba.data() + src * 4, row * 4);
        std::memcpy(out.depth.data() + dst, depth.data() + src, row * sizeof(float));
    }
    const std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "readback: GL error " + glErr;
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
    const int W = m.fboW, H = m.fboH;
    std::vector<float> depth(std::size_t(W) * H);
    GLint prevRead = 0;
    m.f.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &prevRead);
    m.f.BindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo.id());
    m.f.PixelStorei(GL_PACK_ALIGNMENT, 1);
    m.f.ReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
    m.f.BindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(prevRead));
    out.resize(depth.size());
    for (int y = 0; y < H; ++y)
        std::memcpy(out.data() + std::size_t(y) * W, depth.data() + std::size_t(H - 1 - y) * W, std::size_t(W) * sizeof(float));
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
    std::map<std::string, Program> rebuilt;
    ShaderSourceLoader loader;
    for (RenderMode mode : {RenderMode::Exact, RenderMode::PaperMarch}) {
        const ShaderDefines defs = m.definesFor(mode);
        if (!m.programs.count(defs.key()))
            continue;
        Program p;
        if (!buildProgram(m.f, loader, "raycast.vert", "raycast.frag", defs, p, m.error)) {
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
