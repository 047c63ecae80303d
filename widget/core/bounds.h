// Isovalue-independent bounds: per-brick [min, max] of the Bernstein control points, and a
// pyramid of coarser levels. A brick whose range excludes an isovalue cannot contain that
// isosurface, for every isovalue at once, so the pyramid is built once per grid.
#pragma once

#include "core/bspline.h"

#include <glm/glm.hpp>

#include <vector>

namespace polyiso {

class BoundsPyramid {
public:
    struct Level {
        glm::ivec3 dims{0};         ///< bricks per axis
        int brickCells = 0;         ///< cells per brick edge at this level
        std::vector<glm::vec2> minMax; ///< (min, max) per brick, x fastest; float, rounded outward
    };

    /// Level 0 has bricks of `baseBrick` cells; each next level merges 2x2x2 bricks, up to a
    /// single brick. Parallel; stage "bounds".
    static BoundsPyramid build(const CoefficientGrid& grid, int baseBrick = 4, Interrupter* intr = nullptr);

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
