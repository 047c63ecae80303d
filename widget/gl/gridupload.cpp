// Renderer::setGrid and Renderer::setSparseGrid: checks against the GL limits and the memory
// budget (sparse/gpulayout's model), then allocation and upload of the texel arrays that
// core/bounds and sparse/gpulayout prepare without GL.
#include "core/parallel.h"
#include "gl/renderer_p.h"

#include <algorithm>
#include <cmath>

namespace polyiso::gl {

namespace {
std::string cellsText(const glm::ivec3& d)
{
    return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

// PaperMarch: 27 local monomial coefficients per cell, as floats.
std::vector<float> paperMonomials(const CoefficientGrid& grid)
{
    const GridSpec& spec = grid.grid();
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
    return mono;
}

// The pyramid as a buffer texture of RG32F texels.
void uploadPyramid(const GlFunctions& f, const std::vector<glm::vec2>& texels, Buffer& buf, Texture& tex)
{
    buf = Buffer::create(f);
    f.NamedBufferStorage(buf.id(), GLsizeiptr(std::int64_t(texels.size()) * gpu::kPyramidTexelBytes), texels.data(), 0);
    tex = Texture::create(f, GL_TEXTURE_BUFFER);
    f.TextureBuffer(tex.id(), GL_RG32F, buf.id());
}

void setNearest(const GlFunctions& f, const Texture& t)
{
    f.TextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    f.TextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}
} // namespace

std::int64_t Renderer::paperMonomialBytes(const glm::ivec3& dims) { return gpu::paperMonomialBytes(dims); }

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
        m.error = "grid of " + cellsText(spec.dims) + " cells needs a " + cellsText(cd) + " coefficient texture, but GL_MAX_3D_TEXTURE_SIZE is "
            + std::to_string(lim.max3DTextureSize) + "; use fewer cells";
        return false;
    }
    if (int(pyramid.levels().size()) > kMaxPyramidLevels) {
        m.error = "bounds pyramid has " + std::to_string(pyramid.levels().size()) + " levels, more than the shader's "
            + std::to_string(kMaxPyramidLevels);
        return false;
    }
    gpu::PyramidTexels pyr = gpu::flattenPyramid(pyramid);
    const std::int64_t coeffBytes = gpu::denseCoefficientBytes(spec.dims);
    const std::int64_t pyrBytes = std::int64_t(pyr.texels.size()) * gpu::kPyramidTexelBytes;
    if (std::int64_t(pyr.texels.size()) > lim.maxTextureBufferTexels) {
        m.error = "bounds pyramid of " + std::to_string(pyr.texels.size()) + " bricks exceeds GL_MAX_TEXTURE_BUFFER_SIZE "
            + std::to_string(lim.maxTextureBufferTexels);
        return false;
    }
    const std::int64_t fbBytes = m.mem.framebuffer;
    const std::int64_t cellBytes = spec.cellCount() * gpu::kDenseCellRangeBytes;
    if (m.budget > 0 && coeffBytes + pyrBytes + cellBytes + fbBytes > m.budget) {
        m.error = "grid of " + cellsText(spec.dims) + " cells needs " + mib(coeffBytes + pyrBytes + cellBytes)
            + " of GPU memory, over the renderer's budget of " + mib(m.budget);
        return false;
    }

    m.f.takeError(); // start from a clean error state
    const std::vector<float> cf = grid.toFloat();
    // The coefficients as a buffer texture where they fit one, else as a 3D texture.
    const bool useBuffer = m.coeffBufferEnabled && std::int64_t(cf.size()) <= lim.maxTextureBufferTexels;
    Texture coeff;
    Buffer cbuf;
    Texture cbufTex;
    if (useBuffer) {
        cbuf = Buffer::create(m.f);
        m.f.NamedBufferStorage(cbuf.id(), GLsizeiptr(coeffBytes), cf.data(), 0);
        cbufTex = Texture::create(m.f, GL_TEXTURE_BUFFER);
        m.f.TextureBuffer(cbufTex.id(), GL_R32F, cbuf.id());
    } else {
        coeff = Texture::create(m.f, GL_TEXTURE_3D);
        m.f.TextureStorage3D(coeff.id(), 1, GL_R32F, cd.x, cd.y, cd.z);
        m.f.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        m.f.TextureSubImage3D(coeff.id(), 0, 0, 0, 0, cd.x, cd.y, cd.z, GL_RED, GL_FLOAT, cf.data());
        m.f.TextureParameteri(coeff.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        m.f.TextureParameteri(coeff.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
            m.f.TextureParameteri(coeff.id(), w, GL_CLAMP_TO_EDGE);
    }
    // Per-cell Bernstein range of the float coefficients the shader evaluates, rounded outward.
    Texture cellRange = Texture::create(m.f, GL_TEXTURE_3D);
    {
        const std::vector<glm::vec2> ranges = cellRangesOutward(grid, cf);
        const glm::ivec3 dims = spec.dims;
        m.f.TextureStorage3D(cellRange.id(), 1, GL_RG32F, dims.x, dims.y, dims.z);
        m.f.TextureSubImage3D(cellRange.id(), 0, 0, 0, 0, dims.x, dims.y, dims.z, GL_RG, GL_FLOAT, ranges.data());
        setNearest(m.f, cellRange);
    }
    Buffer pbuf;
    Texture ptex;
    uploadPyramid(m.f, pyr.texels, pbuf, ptex);
    std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "uploading the " + mib(coeffBytes + pyrBytes) + " grid failed (" + glErr + "); the previous grid is kept";
        return false;
    }

    // PaperMarch: 27 local monomial coefficients per cell.
    Buffer mbuf;
    Texture mtex;
    std::string paperError;
    const std::int64_t monoBytes = gpu::paperMonomialBytes(spec.dims);
    if (!m.paperEnabled) {
        paperError = "PaperMarch data was not built (disabled with setPaperMarchEnabled(false))";
    } else if (monoBytes / 4 > lim.maxTextureBufferTexels) {
        paperError = "PaperMarch needs 27 floats per cell = " + mib(monoBytes) + " for " + std::to_string(spec.cellCount())
            + " cells, more than GL_MAX_TEXTURE_BUFFER_SIZE (" + std::to_string(lim.maxTextureBufferTexels) + " texels)";
    } else if (m.budget > 0 && coeffBytes + pyrBytes + cellBytes + fbBytes + monoBytes > m.budget) {
        paperError = "PaperMarch needs 27 floats per cell = " + mib(monoBytes) + ", over the renderer's GPU budget of "
            + mib(m.budget) + " with the grid's " + mib(coeffBytes + pyrBytes);
    } else {
        const std::vector<float> mono = paperMonomials(grid);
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
    m.coeffBuf = std::move(cbuf);
    m.coeffBufTex = std::move(cbufTex);
    m.coeffBuffer = useBuffer;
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
    m.pyramidHost = pyr.texels;
    m.startBoxes = {};
    m.pyramid = {std::move(pyr.levelDims), std::move(pyr.levelOffset), std::move(pyr.levelBrick)};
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
    const gpu::AtlasLayout layout = gpu::atlasLayout(grid.storedCount(), e, lim.max3DTextureSize);
    if (!layout.fits || glm::any(glm::greaterThan(bd, glm::ivec3(lim.max3DTextureSize)))) {
        m.error = "sparse grid of " + std::to_string(std::max<std::int64_t>(1, grid.storedCount())) + " bricks of " + std::to_string(e)
            + "^3 coefficients does not fit a 3D texture of " + std::to_string(lim.max3DTextureSize)
            + "^3 (GL_MAX_3D_TEXTURE_SIZE); use fewer cells or a narrower isovalue range";
        return false;
    }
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
    gpu::PyramidTexels pyr = gpu::flattenPyramid(gpu::sparsePyramid(grid, halfErr));
    if (int(pyr.levelDims.size()) > kMaxPyramidLevels) {
        m.error = "sparse bounds pyramid has " + std::to_string(pyr.levelDims.size()) + " levels, more than the shader's "
            + std::to_string(kMaxPyramidLevels);
        return false;
    }
    // The cell-range texture's mip levels 1..subLevel hold the ranges of sub-bricks of 2^level
    // cells (up to 4^3, the dense pyramid's base brick), which the traversal skips inside stored
    // bricks.
    const int subLevel = gpu::subBrickLevels(B);
    const gpu::SparseGpuBytes bytes = gpu::sparseGpuBytes(layout.slotCount(), B, bd, useHalf);
    const std::int64_t fbBytes = m.mem.framebuffer;
    const std::int64_t gridBytes = bytes.total();
    if (m.budget > 0 && gridBytes + fbBytes > m.budget) {
        m.error = "sparse grid of " + cellsText(spec.dims) + " cells (" + std::to_string(grid.storedCount()) + " of "
            + std::to_string(grid.brickCount()) + " bricks stored) needs " + mib(gridBytes)
            + " of GPU memory, over the renderer's budget of " + mib(m.budget);
        return false;
    }

    m.f.takeError();
    const gpu::SparseAtlasTexels texels = gpu::sparseAtlasTexels(grid, layout, useHalf);
    const glm::ivec3 ad = layout.texels();
    Texture coeff = Texture::create(m.f, GL_TEXTURE_3D);
    m.f.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (useHalf) {
        m.f.TextureStorage3D(coeff.id(), 1, GL_R16F, ad.x, ad.y, ad.z);
        m.f.TextureSubImage3D(coeff.id(), 0, 0, 0, 0, ad.x, ad.y, ad.z, GL_RED, GL_HALF_FLOAT, texels.atlasHalf.data());
    } else {
        m.f.TextureStorage3D(coeff.id(), 1, GL_R32F, ad.x, ad.y, ad.z);
        m.f.TextureSubImage3D(coeff.id(), 0, 0, 0, 0, ad.x, ad.y, ad.z, GL_RED, GL_FLOAT, texels.atlasFloat.data());
    }
    setNearest(m.f, coeff);
    Texture cellRange = Texture::create(m.f, GL_TEXTURE_3D);
    const glm::ivec3 rd = texels.cellRangeDims[0];
    m.f.TextureStorage3D(cellRange.id(), subLevel + 1, GL_RG16F, rd.x, rd.y, rd.z);
    for (int l = 0; l <= subLevel; ++l) {
        const glm::ivec3 ld = texels.cellRangeDims[std::size_t(l)];
        m.f.TextureSubImage3D(cellRange.id(), l, 0, 0, 0, ld.x, ld.y, ld.z, GL_RG, GL_HALF_FLOAT, texels.cellRanges[std::size_t(l)].data());
    }
    m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MAX_LEVEL, subLevel);
    m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
    m.f.TextureParameteri(cellRange.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    const std::vector<glm::vec2> slotVals = gpu::brickSlotTexels(grid);
    Texture slotTex = Texture::create(m.f, GL_TEXTURE_3D);
    m.f.TextureStorage3D(slotTex.id(), 1, GL_RG32F, bd.x, bd.y, bd.z);
    m.f.TextureSubImage3D(slotTex.id(), 0, 0, 0, 0, bd.x, bd.y, bd.z, GL_RG, GL_FLOAT, slotVals.data());
    setNearest(m.f, slotTex);
    Buffer pbuf;
    Texture ptex;
    uploadPyramid(m.f, pyr.texels, pbuf, ptex);
    const std::string glErr = m.f.takeError();
    if (!glErr.empty()) {
        m.error = "uploading the " + mib(gridBytes) + " sparse grid failed (" + glErr + "); the previous grid is kept";
        return false;
    }
    m.releaseGrid();
    m.coeffTex = std::move(coeff);
    m.coeffBuf.reset();
    m.coeffBufTex.reset();
    m.coeffBuffer = false;
    m.brickSlotTex = std::move(slotTex);
    m.cellRangeTex = std::move(cellRange);
    m.pyramidBuf = std::move(pbuf);
    m.pyramidTex = std::move(ptex);
    m.pyramidHost = pyr.texels;
    m.startBoxes = {};
    m.pyramid = {std::move(pyr.levelDims), std::move(pyr.levelOffset), std::move(pyr.levelBrick)};
    m.sparseParams = {layout.slotsPerAxis, B, subLevel};
    m.spec = spec;
    m.mem.coefficients = bytes.atlas;
    m.mem.cellBounds = bytes.cellBounds;
    m.mem.pyramid = bytes.pyramid;
    m.mem.brickSlots = bytes.brickSlots;
    m.paperError = "PaperMarch needs the dense grid (27 monomials per cell); this grid is sparse";
    m.sparse = true;
    m.sparseHalf = useHalf;
    m.hasGrid = true;
    return true;
}

} // namespace polyiso::gl
