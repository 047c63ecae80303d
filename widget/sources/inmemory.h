// Fields the embedding program hands over in memory: a callable f(x, y, z) and an array of
// samples. The widget's setFunction / setVolume build from these; no Qt.
#pragma once

#include "core/field.h"
#include "core/types.h"

#include <cstddef>
#include <functional>
#include <string>

namespace polyiso {

/// A field from `f` over `boxWS`, defined outside it too. `f` is called from the build thread
/// (its thread-safety is the caller's promise). Throws InputError if `f` is empty or the box is
/// empty or not finite (messages start with `name`).
FieldInput callableInput(std::function<double(double, double, double)> f, const Box3& boxWS, const std::string& name);

/// A sampled volume of `dims` samples (x fastest) with voxel centres at originWS + i * spacingWS.
/// Non-finite samples are replaced (replaceNonFinite); the default isovalue is the middle of the
/// value range. Throws InputError if `count` is not dims.x * dims.y * dims.z or the grid is invalid.
FieldInput volumeInput(const float* values, std::size_t count, const glm::ivec3& dims, const glm::dvec3& spacingWS,
                       const glm::dvec3& originWS);

} // namespace polyiso
