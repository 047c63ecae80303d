// The ray-casting program (shaders/raycast.vert + raycast.frag) with its uniforms: locations are
// resolved once when the program is built (not looked up by name every frame), the samplers are
// bound once to the named texture units below, and the per-frame values come in groups, one
// setter per group (the pattern of Magnum's Shaders/FlatGL and Inviwo's IsovalueParameters).
// A uniform that a variant does not use (PaperMarch has no pyramid, the dense grid no slot
// table) has location -1, which GL ignores.
#pragma once

#include "gl/globjects.h"
#include "gl/shaderbuilder.h"

#include <glm/glm.hpp>

#include <array>
#include <string>
#include <vector>

namespace polyiso::gl {

/// Transparent isosurfaces per frame at most (compile-time maximum of the shaders).
inline constexpr int kMaxTransparentSurfaces = 6;
/// Slices per frame at most.
inline constexpr int kMaxSlices = 4;
/// Pyramid levels at most (POLYISO_MAX_PYRAMID_LEVELS).
inline constexpr int kMaxPyramidLevels = 16;

/// Texture units of the program; Renderer::draw binds each texture to its unit.
enum class TextureUnit : GLuint {
    Coefficients = 0, ///< uCoeffTex: dense coefficients or the sparse atlas (3D)
    Pyramid = 1,      ///< uPyramid: min/max pyramid, all levels (buffer texture)
    ColorMaps = 2,    ///< uColorMaps: one row per built-in colour map (2D)
    Monomials = 3,    ///< uMonomials: PaperMarch's 27 monomials per cell (buffer texture)
    CellRange = 4,    ///< uCellRange: per-cell Bernstein ranges (3D, sparse: with sub-brick mips)
    BrickSlots = 5,   ///< uBrickSlot: per-brick (slot, constant) of the sparse atlas (3D)
    StartT = 6,       ///< uStartT: per-pixel start of the surface traversal (2D, R32F)
    ProxyBoxes = 7,   ///< uProxyBoxes: the start pass's boxes (buffer texture, RGBA32F)
    CoeffBuffer = 8   ///< uCoeffBuf: dense coefficients as a buffer texture (R32F), see Renderer::setCoefficientBufferEnabled
};
inline GLuint unit(TextureUnit u) { return GLuint(u); }

/// The rays, as affine maps of the integer pixel index (see Renderer::draw), and the host's
/// view-projection for gl_FragDepth.
struct RayUniforms {
    glm::vec2 viewOrigin{0.0f};
    glm::vec2 viewSize{1.0f};
    glm::vec3 origin0GS{0.0f}, originDxGS{0.0f}, originDyGS{0.0f};
    glm::vec3 dir0WS{0.0f}, dirDxWS{0.0f}, dirDyWS{0.0f};
    glm::mat4 viewProj{1.0f};
    /// The same maps in double (Exact mode: the shader recomputes a cell's segment on them when
    /// the float ray's rounding could decide a grazing hit) and the inverse cell size.
    glm::dvec3 originGS64[3]{glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)}; ///< at pixel (0,0), per px, per py
    glm::dvec3 dirWS64[3]{glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
    glm::dvec3 invCellSizeWS64{1.0};
};

/// The grid's frame and the traversed range (domain box intersected with the clip box).
struct GridUniforms {
    glm::ivec3 dims{1};
    glm::vec3 gridLoWS{0.0f}, cellSizeWS{1.0f}, invCellSizeWS{1.0f};
    glm::vec3 rangeLoGS{0.0f}, rangeHiGS{1.0f};
};

/// Blinn-Phong shading and the background colour.
struct ShadingUniforms {
    glm::vec3 lightWS{0.0f, 0.0f, 1.0f};
    float ambient = 0.0f, diffuse = 0.0f, specular = 0.0f, shininess = 1.0f;
    glm::vec3 background{0.0f};
};

/// The isosurfaces of a frame: the opaque one first (when enabled), then the transparent ones.
struct IsovalueParameters {
    static constexpr int kMaxSurfaces = kMaxTransparentSurfaces + 1;
    int count = 0;
    std::array<float, kMaxSurfaces> isovalue{};
    std::array<glm::vec4, kMaxSurfaces> color{}; ///< rgb, opacity
};

/// Slices: plane in grid space (n * cellSize, offset - n . gridLo), value window, colour map row.
struct SliceParameters {
    int count = 0;
    std::array<glm::vec4, kMaxSlices> planeGS{};
    std::array<glm::vec2, kMaxSlices> window{};
    std::array<int, kMaxSlices> colorMap{};
    std::array<float, kMaxSlices> opacity{};
};

/// Exact mode: the pyramid's levels in its buffer texture.
struct PyramidParameters {
    std::vector<glm::ivec3> levelDims;
    std::vector<int> levelOffset;
    std::vector<int> levelBrick;
    /// The level whose bricks the traversal tests first on entering one (finer levels are not
    /// used this frame); per frame, see Renderer::draw.
    int baseLevel = 0;
};

/// PaperMarch: Mmax and the bounding sphere.
struct PaperParameters {
    int maxSteps = 100;
    glm::vec3 sphereCenterGS{0.0f};
    float sphereRadiusWS = 0.0f;
};

/// Sparse grids: atlas slots per axis, cells per brick, sub-brick mip levels of the cell ranges.
struct SparseParameters {
    glm::ivec3 atlasSlots{1};
    int brickCells = 0;
    int subBrickLevel = 0;
};

class RaycastProgram {
public:
    RaycastProgram() = default;
    RaycastProgram(RaycastProgram&&) = default;
    RaycastProgram& operator=(RaycastProgram&&) = default;

    /// Compiles and links raycast.vert + raycast.frag with `defines`, resolves every uniform and
    /// binds the samplers to their TextureUnit. False + error ("file:line") on failure; `out` is
    /// untouched then.
    static bool build(const GlFunctions& f, const ShaderSourceLoader& loader, const ShaderDefines& defines,
                      RaycastProgram& out, std::string& error);

    GLuint id() const { return m_program.id(); }
    explicit operator bool() const { return bool(m_program); }

    void setRays(const RayUniforms& u) const;
    void setGrid(const GridUniforms& u) const;
    void setShading(const ShadingUniforms& u) const;
    void setIsovalues(const IsovalueParameters& u) const;
    void setSlices(const SliceParameters& u) const;
    void setPyramid(const PyramidParameters& u) const;
    void setPaper(const PaperParameters& u) const;
    void setSparse(const SparseParameters& u) const;
    /// Exact mode: scale s > 0 = start each ray's surface traversal at the uStartT texel of its
    /// pixel, one texel per s x s pixels (at or before the nearest candidate brick of every ray
    /// of the block; 3e38 = none), 0 = at the domain box.
    void setStartPass(int scale) const;

private:
    struct Locations {
        GLint viewOrigin = -1, viewSize = -1, origin0GS = -1, originDxGS = -1, originDyGS = -1;
        GLint dir0WS = -1, dirDxWS = -1, dirDyWS = -1, viewProj = -1;
        GLint originGS64 = -1, dirWS64 = -1, invCellSizeWS64 = -1;
        GLint dims = -1, gridLoWS = -1, cellSizeWS = -1, invCellSizeWS = -1, rangeLoGS = -1, rangeHiGS = -1;
        GLint lightWS = -1, ambient = -1, diffuse = -1, specular = -1, shininess = -1, background = -1;
        GLint surfaceCount = -1, surfaceIso = -1, surfaceColor = -1;
        GLint sliceCount = -1, slicePlaneGS = -1, sliceWindow = -1, sliceMap = -1, sliceOpacity = -1;
        GLint levelCount = -1, levelDims = -1, levelOffset = -1, levelBrick = -1, baseLevel = -1;
        GLint maxSteps = -1, sphereCenterGS = -1, sphereRadiusWS = -1;
        GLint atlasSlots = -1, sparseBrick = -1, subBrickLevel = -1;
        GLint useStartT = -1;
    };

    const GlFunctions* m_f = nullptr;
    Program m_program;
    Locations m_loc;
};

} // namespace polyiso::gl
