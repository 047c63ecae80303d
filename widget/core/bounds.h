// Isovalue-independent bounds: per-brick [min, max] of the Bernstein control points, and a
// pyramid of coarser levels. A brick whose range excludes an isovalue cannot contain that
// isosurface, for every isovalue at once, so the pyramid is built once per grid.
#pragma once

#include "core/bspline.h"

#include <glm/glm.hpp>

#include <vector>

namespace polyiso {

/// Largest float <= v (NaN stays NaN): a lower bound that still holds after rounding to float.
float floatBelow(double v);
/// Smallest float >= v (NaN stays NaN).
float floatAbove(double v);
/// [floatBelow(r.x), floatAbove(r.y)]: a float range that contains the double range r.
glm::vec2 floatOutward(const glm::dvec2& r);

/// Per-cell Bernstein range [min, max] of the spline with the coefficients `coeffs` (laid out as
/// grid.coefficients(), e.g. grid.toFloat(): the values the GPU evaluates), rounded outward to
/// float; one per cell, x fastest. Parallel.
std::vector<glm::vec2> cellRangesOutward(const CoefficientGrid& grid, const std::vector<float>& coeffs);

class BoundsPyramid {
public:
    struct Level {
        glm::ivec3 dims{0};         ///< bricks per axis
        int brickCells = 0;         ///< cells per brick edge at this level
        std::vector<glm::vec2> minMax; ///< (min, max) per brick, x fastest; float, rounded outward
    };

    /// Level 0 has bricks of `baseBrick` cells; each next level merges 2x2x2 bricks, up to a
    /// single brick. Parallel; stage "bounds".
    static BoundsPyramid build(const CoefficientGrid& grid, int baseBrick = 2, Interrupter* intr = nullptr);
    /// The pyramid over a given level 0 (a sparse grid's bricks, say, with empty bricks as an
    /// empty range): each next level merges 2x2x2 bricks (min of the mins, max of the maxes),
    /// up to a single brick.
    static BoundsPyramid fromLevel0(Level level0);
    /// Brick dims of every level of a pyramid whose level 0 has `level0Dims` bricks.
    static std::vector<glm::ivec3> levelDims(const glm::ivec3& level0Dims);

    const std::vector<Level>& levels() const { return m_levels; }
    int baseBrick() const { return m_levels.empty() ? 0 : m_levels[0].brickCells; }
    /// Range of level `level` brick containing cell (i,j,k).
    glm::vec2 brickRangeOfCell(int level, const glm::ivec3& cell) const;
    /// True if some brick of `level` at brick index b may contain `iso`.
    static bool mayContain(const glm::vec2& r, double iso) { return double(r.x) <= iso && iso <= double(r.y); }
    std::int64_t bytes() const;

private:
    std::vector<Level> m_levels;
};

} // namespace polyiso
