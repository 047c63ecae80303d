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

inline std::string mib(std::int64_t b)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / 1048576.0);
    return buf;
}

struct Renderer::Impl {
    GlFunctions f;
    bool initialized = false;
    std::string error;
    std::string paperError;
    std::map<std::string, RaycastProgram> programs; // key: defines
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

    // Offscreen target.
    Framebuffer fbo;
    Texture fboColor, fboHitDepth, fboDepth;
    int fboW = 0, fboH = 0;
    bool lastOffscreen = false;

    ShaderDefines definesFor(RenderMode mode) const;
    RaycastProgram* program(RenderMode mode);
    void releaseGrid();
    bool ensureTarget(int w, int h);
    void bindTextures() const;
};

} // namespace polyiso::gl
