// The GLSL ray caster. Renderer::draw(FrameParams) renders one frame of the isosurfaces, slices
// and clip box of a coefficient grid into the currently bound framebuffer (or its own offscreen
// target when hit depth is requested). The same Renderer runs under any GL 4.5 core context: it
// resolves GL through the ProcResolver given to initialize() (OffscreenContext::resolver(),
// QOpenGLContext::getProcAddress, eglGetProcAddress).
//
// Lifetime: construct anywhere; initialize(), setGrid(), draw(), readback() and release() need
// the context current. Call release() (context current) before the context goes away, e.g. from
// QOpenGLContext::aboutToBeDestroyed; the destructor releases too, so a Renderer that was not
// released must be destroyed while its context is current.
#pragma once

#include "core/bounds.h"
#include "core/bspline.h"
#include "core/camera.h"
#include "core/tracer.h"
#include "gl/glfunctions.h"
#include "gl/raycastprogram.h"
#include "sparse/sparsegrid.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace polyiso::gl {

enum class RenderMode {
    Exact,      ///< cell DDA + pyramid skipping + Bernstein root isolation (default)
    PaperMarch  ///< the paper's method: bounding-sphere range, Mmax equal steps, 5 bisections
};

/// Built-in colour maps for slices (sampled at 256 entries, linear between entries).
enum class ColorMap { Grayscale, Viridis, CoolWarm };

struct TransparentSurface {
    double isovalue = 0.0;
    glm::dvec3 color{0.3, 0.6, 1.0};
    double opacity = 0.3; ///< [0,1]
};

/// A plane n . x = offset in world space, colour-mapped from g: value window [lo, hi] maps to
/// [0,1] of the colour map (clamped).
struct Slice {
    glm::dvec3 normalWS{0.0, 0.0, 1.0};
    double offset = 0.0;
    ColorMap colorMap = ColorMap::Viridis;
    glm::dvec2 window{0.0, 1.0};
    double opacity = 1.0; ///< 1 = opaque slice

    /// Axis-aligned slice: axis 0/1/2 = x/y/z at world position `pos`.
    static Slice axisAligned(int axis, double pos);
};

/// Everything one frame needs. Plain data; no GL.
struct FrameParams {
    int width = 512;
    int height = 512;
    Camera camera;
    RenderMode mode = RenderMode::Exact;
    int maxSteps = 100;          ///< PaperMarch: Mmax equal steps over the bounding-sphere range
    bool opaqueEnabled = true;
    double isovalue = 0.0;       ///< the opaque isosurface (colour: shading.surfaceColor)
    std::vector<TransparentSurface> transparent; ///< at most kMaxTransparentSurfaces, any order
    std::vector<Slice> slices;   ///< at most kMaxSlices
    bool clipEnabled = false;
    Box3 clipBox;                ///< world space; intersected with the grid's box
    Shading shading;             ///< same Blinn–Phong as the CPU reference; background colour too
    /// Also render the per-pixel hit distance (t along the unit world ray of the first opaque
    /// hit, +inf = none) into a float attachment of the renderer's own target; readback() then
    /// returns colour and depth.
    bool outputHitDepth = false;
    /// Exact mode: draw with the counting variant of the program (POLYISO_DEBUG_COUNTERS; the
    /// normal variant compiles no counter code) into the renderer's own target, which then has
    /// a third, RGBA32F attachment of per-pixel work counters; readbackCounters() returns them
    /// (readback() the colour and hit depth). The frame's pixels are those of the normal path.
    bool debugCounters = false;
    /// Depth range used for gl_FragDepth of the first opaque hit (the host's projection).
    double nearPlane = 0.01;
    double farPlane = 1000.0;
};

/// Per-pixel work of an Exact frame drawn with FrameParams::debugCounters, row 0 = top.
struct WorkCounters {
    int width = 0;
    int height = 0;
    /// x: cells visited (cells of non-skipped bricks the DDA enters), y: degree-6 ray
    /// polynomials built (cells whose Bernstein range passes the isovalue test; a cell rebuilt
    /// on the double ray for a grazing miss counts twice), z: root
    /// iterations (subdivision nodes + Newton steps), w: pyramid tests (brick range lookups).
    std::vector<glm::vec4> perPixel;
};

/// Bytes the renderer holds on the GPU.
struct GpuMemory {
    /// (N+2)^3 R32F 3D texture, or the sparse brick atlas (whole texture, R32F or R16F)
    std::int64_t coefficients = 0;
    std::int64_t pyramid = 0;      ///< min/max pyramid buffer texture
    /// Exact mode: per-cell Bernstein range, RG32F N^3 (dense) or RG16F B^3 per atlas slot (sparse)
    std::int64_t cellBounds = 0;
    std::int64_t paperMonomials = 0; ///< PaperMarch: 27 floats per cell (0 if not uploaded)
    std::int64_t framebuffer = 0;  ///< own offscreen target
    std::int64_t brickSlots = 0;   ///< sparse grid: RG32F (slot, constant) per brick
    std::int64_t total() const { return coefficients + pyramid + cellBounds + paperMonomials + framebuffer + brickSlots; }
};

/// GL limits the renderer checks.
struct GlLimits {
    int max3DTextureSize = 0;
    std::int64_t maxTextureBufferTexels = 0;
    int maxTextureSize = 0;
};

/// How setSparseGrid() stores the brick atlas.
struct SparseUpload {
    /// Coefficients as IEEE half floats (GL_R16F, round to nearest, glm::packHalf1x16): half the
    /// atlas bytes, |g - g_half| <= SparseGrid::halfFloatError() in stored bricks. Refused (with
    /// Renderer::halfFloatError() set, the atlas then R32F) when a coefficient overflows half.
    bool halfFloat = false;
};

class Renderer {
public:
    Renderer();
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// Loads GL through `resolve` (context current), checks GL 4.5 and builds the default
    /// programs. False + errorString() on failure.
    bool initialize(const ProcResolver& resolve);
    bool isInitialized() const;
    /// Why the last initialize() failed: the context lacks GL 4.5 functions, or it has them but
    /// the ray-casting shaders did not compile or link (a driver's GLSL compiler), or the GL
    /// reported an error while the resources were made.
    enum class InitFailure { None, MissingFunctions, Shaders, GlError };
    InitFailure initFailure() const;
    /// Deletes every GL object (context current). initialize() may be called again afterwards.
    void release();

    /// Uploads the padded coefficient grid and its bounds pyramid. Checks the 3D texture size
    /// limit and the memory budget; on failure returns false, sets errorString() and keeps the
    /// previous grid. PaperMarch monomials (27 floats per cell) are uploaded too when they fit;
    /// when they do not, the grid is still accepted and PaperMarch frames fail with a message.
    bool setGrid(const CoefficientGrid& grid, const BoundsPyramid& pyramid);
    /// Uploads a sparse bricked grid (brick atlas + per-brick slot texture + a pyramid whose
    /// level 0 is the grid's bricks, empty bricks marked empty so the traversal skips them).
    /// Exact mode only (PaperMarch frames fail with a message); frames equal the dense path's
    /// for isovalues that grid.covers(). A slice that is not part of the grid's range of interest
    /// is drawn only over stored and constant bricks.
    /// Same failure rules as setGrid (texture limits, budget; the previous grid is kept).
    /// Each stored brick also gets its cells' Bernstein ranges (RG16F, rounded outward, from the
    /// coefficients as uploaded) so that the traversal rejects a cell with one fetch, as the
    /// dense path does. Empty bricks show no slice; constant bricks show the constant's colour.
    bool setSparseGrid(const SparseGrid& grid, const SparseUpload& upload = {});
    /// True when the current grid is sparse with a half-float atlas.
    bool isSparseHalfFloat() const;
    /// Why the last setSparseGrid() with SparseUpload::halfFloat kept the atlas in float ("" if
    /// it did not: half was used, or not asked for).
    const std::string& halfFloatError() const;
    /// True when the current grid came from setSparseGrid().
    bool isSparse() const;
    bool hasGrid() const;
    /// Upper bound of GPU bytes the renderer may allocate for one grid (default
    /// kDefaultGpuBudget, 4 GiB; 0 = no limit other than the driver's).
    void setMemoryBudget(std::int64_t bytes);
    /// If false, setGrid() does not build the PaperMarch monomials (saves 27 floats per cell).
    void setPaperMarchEnabled(bool enabled);

    /// Exact mode's start pass (default on): before the ray casting pass, the bricks of one
    /// pyramid level whose range holds an isovalue are merged into boxes, inflated by a few pixel
    /// footprints and rasterised into a target of one texel per 4 x 4 pixels, and each ray's
    /// surface traversal starts at the nearest box (rays that meet none skip it). Exact: no
    /// candidate brick lies before that start. Off: rays start at the domain box (the switch
    /// exists for measurements and tests).
    void setStartPassEnabled(bool enabled);
    bool startPassEnabled() const;
    /// Exact mode, dense grids: the pyramid level the traversal tests first on entering one of
    /// its bricks. -1 (default): per frame, the finest level while a pixel spans less than 3/8
    /// of its bricks' edge (0.75 cells for the default 2-cell bricks), else the next one; k >= 0: level k (clamped to the pyramid), for
    /// measurements and tests. Every choice gives the same pixels.
    void setPyramidBaseLevel(int level);
    /// Where a dense grid's (N+2)^3 coefficients fit GL_MAX_TEXTURE_BUFFER_SIZE, setGrid() stores
    /// them as a buffer texture (one index per fetch) instead of a 3D texture: the same floats, so
    /// the same pixels, and on llvmpipe a third less time per Exact frame. Default on; off keeps
    /// the 3D texture (the switch exists for measurements and tests). Takes effect at the next
    /// setGrid().
    void setCoefficientBufferEnabled(bool enabled);
    /// True when the current grid is dense and its coefficients are in a buffer texture.
    bool usesCoefficientBuffer() const;
    /// Renders one frame. False + errorString() on invalid parameters or GL failure.
    bool draw(const FrameParams& params);
    /// Waits until every GL command issued so far has completed (glFinish), for frame timing.
    void finish();
    /// After a draw with outputHitDepth: colour (RGBA8) and hit depth, row 0 = top.
    bool readback(RenderImage& out);
    /// After a draw with debugCounters: the per-pixel work counters.
    bool readbackCounters(WorkCounters& out);
    /// Window depth ([0,1], gl_FragDepth) of the last offscreen frame, row 0 = top.
    bool readbackWindowDepth(std::vector<float>& out);

    /// Re-reads the shader files (POLYISO_SHADER_DIR or the embedded ones) and rebuilds every
    /// program. On failure keeps the last good programs and reports "file:line" in errorString().
    bool reloadShaders();

    const std::string& errorString() const;
    /// GL_RENDERER and GL_VERSION of the context.
    std::string rendererString() const;
    GpuMemory gpuMemory() const;
    GlLimits limits() const;
    /// PaperMarch bytes for a grid of `dims` cells (27 floats per cell, gpu::paperMonomialBytes).
    static std::int64_t paperMonomialBytes(const glm::ivec3& dims);
    /// Error of the PaperMarch upload of the current grid ("" if it is available).
    const std::string& paperMarchError() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

} // namespace polyiso::gl
