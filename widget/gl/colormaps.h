// Built-in colour maps for slices: control points, sampled into the table the shader reads.
#pragma once

#include "gl/renderer.h"

#include <glm/glm.hpp>

#include <vector>

namespace polyiso::gl {

/// Entries per colour map in the GPU table.
inline constexpr int kColorMapEntries = 256;

/// Colour of `map` at v in [0,1] (piecewise linear between its control points).
glm::dvec3 colorMapValue(ColorMap map, double v);
/// All built-in maps as rows of kColorMapEntries RGBA floats (row = int(ColorMap)).
std::vector<float> colorMapTable();
/// Number of built-in maps.
int colorMapCount();

} // namespace polyiso::gl
