// Renderer's private state, shared by renderer.cpp (programs, frames, readback) and
// gridupload.cpp (setGrid / setSparseGrid: allocation and upload of what sparse/gpulayout and
// core/bounds prepared).
#pragma once

#include "gl/globjects.h"
#include "gl/raycastprogram.h"
#include "gl/renderer.h"
#include "gl/shaderbuilder.h"
#include "sparse/gpulayout.h"

#include <cstdio>
#include <map>
#include <string>

namespace polyiso::gl {

// Point evaluation of g (slice colours) uses 27 texelFetch, not 8 trilinear fetches. Measured on
// llvmpipe (Mesa 22.3.6, this 2-core machine under load 3-7): PaperMarch's 100 steps per ray,
// 512x512, hydrogen at N = 128, each step evaluating g from the coefficient texture: 27 texelFetch
// 11.3-13.0 s per frame, 8 trilinear 12.8-15.9 s, identical hit depths (llvmpipe filters in
// full float; GPUs interpolate with 8-bit weights, so the trilinear form is not exact there).
// Exact mode needs the 27 coefficients of a visited cell anyway (bounds and the degree-6 ray
// polynomial) and fetches them once per cell, not per step.
inline constexpr bool kPointEvalTrilinear = false;

/// The start pass's target has one texel per kStartPassScale x kStartPassScale pixels (startpass.cpp:
/// its cost on llvmpipe is per rasterised block of the target, so fewer texels cost less; each
/// texel's ray is the centre ray of its block, the boxes inflated to cover the block's other rays).
inline constexpr int kStartPassScale = 4;

/// Exact, dense grids: the pyramid's finest level is tested first while a pixel (at the grid's
/// centre) spans less than this fraction of its bricks' edge (0.75 cells for 2-cell bricks),
/// else the next level.
inline constexpr double kFinestBrickPixelFraction = 0.375;

/// Bricks [lo, hi) of one pyramid level (brick units).
struct BrickBox {
    glm::ivec3 lo, hi;
};

inline std::string mib(std::int64_t b)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / 1048576.0);
    return buf;
}

struct Renderer::Impl {
    GlFunctions f;
    bool initialized = false;
    Renderer::InitFailure initFailure = Renderer::InitFailure::None;
    std::string error;
    std::string paperError;
    std::map<std::string, RaycastProgram> programs; // key: defines
    VertexArray vao;
    Texture colorMaps;

    // Grid.
    bool hasGrid = false;
    GridSpec spec;
    Texture coeffTex;
    // Dense grids whose (N+2)^3 coefficients fit GL_MAX_TEXTURE_BUFFER_SIZE: the coefficients as a
    // buffer texture instead of coeffTex (POLYISO_COEFF_BUFFER 1). On llvmpipe a buffer texel
    // fetch is far cheaper than a 3D one (no per-lane level offsets, one index): the default scene
    // at 512^2 took 37-38 ms a frame instead of 51-58 ms.
    Buffer coeffBuf;
    Texture coeffBufTex;
    bool coeffBuffer = false;        // the current dense grid is in coeffBufTex
    bool coeffBufferEnabled = true;  // setCoefficientBufferEnabled
    Buffer pyramidBuf;
    Texture pyramidTex;
    Buffer monoBuf;
    Texture monoTex;
    Texture cellRangeTex;
    PyramidParameters pyramid; // levels of pyramidTex
    GpuMemory mem;
    std::int64_t budget = kDefaultGpuBudget;
    bool paperEnabled = true;
    // Sparse grid (setSparseGrid): coeffTex is the atlas.
    bool sparse = false;
    bool sparseHalf = false;
    std::string halfError;
    Texture brickSlotTex;
    SparseParameters sparseParams; // sub-bricks of 2^level cells in the cell-range mip levels

    // Start pass (Exact): the pyramid's texels on the host (the candidate bricks are picked per
    // frame), its program, boxes and per-pixel start target.
    std::vector<glm::vec2> pyramidHost;
    /// The candidate boxes of the last isovalue set: bricks of `level` (-1: none fits the
    /// budget) whose range holds an isovalue, merged into boxes (view-independent; dropped with
    /// the grid).
    struct StartBoxes {
        bool valid = false;
        std::vector<float> isovalues;
        std::size_t budget = 0;
        int level = -1;
        std::vector<BrickBox> boxes;
    } startBoxes;
    void pickStartBoxes(const std::vector<float>& isovalues, std::size_t maxBoxes);
    Program proxyProg;
    struct {
        GLint viewSize = -1, origin0GS = -1, originDxGS = -1, originDyGS = -1, dir0WS = -1, dirDxWS = -1, dirDyWS = -1,
              invCellSizeWS = -1, marginT = -1, scale = -1;
    } proxyLoc;
    Buffer proxyBuf;
    Texture proxyTex;
    Texture startTex;
    Framebuffer startFbo;
    int startW = 0, startH = 0;
    bool startPassEnabled = true;
    int baseLevelOverride = -1; // setPyramidBaseLevel
    /// Draws the start target for this frame; false (and nothing drawn) where the pass cannot be
    /// exact (eye inside or at a candidate box), then the rays start at the domain box.
    /// On success `rect` is the window rectangle (x0, y0, x1, y1, y up) outside which no ray
    /// meets a candidate brick (empty when x0 >= x1); the ray casting pass is scissored to it.
    /// `runs` are disjoint window rectangles covering every pixel whose ray may meet a candidate
    /// (rows of kStartTile-pixel tiles touched by a box's projection, merged along x).
    bool drawStartPass(const FrameParams& p, const RayUniforms& rays, const IsovalueParameters& iso, glm::ivec4& rect,
                       std::vector<glm::ivec4>& runs);

    // Offscreen target.
    Framebuffer fbo;
    Texture fboColor, fboHitDepth, fboDepth;
    Texture fboCounters; // RGBA32F work counters (only when a counting frame asked for it)
    int fboW = 0, fboH = 0;
    bool lastOffscreen = false;
    bool lastCounters = false;

    ShaderDefines definesFor(RenderMode mode, bool counters = false) const;
    RaycastProgram* program(RenderMode mode, bool counters = false);
    void releaseGrid();
    bool ensureTarget(int w, int h, bool counters = false);
    void bindTextures() const;
};

} // namespace polyiso::gl
