#include "gl/colormaps.h"

#include <algorithm>
#include <cmath>

namespace polyiso::gl {

namespace {
// Evenly spaced control points.
const std::vector<glm::dvec3>& controlPoints(ColorMap map)
{
    static const std::vector<glm::dvec3> gray = {{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}};
    // matplotlib's viridis at v = 0, 1/8, ..., 1.
    static const std::vector<glm::dvec3> viridis = {
        {0.267004, 0.004874, 0.329415}, {0.282623, 0.140926, 0.457517}, {0.253935, 0.265254, 0.529983},
        {0.206756, 0.371758, 0.553117}, {0.163625, 0.471133, 0.558148}, {0.127568, 0.566949, 0.550556},
        {0.134692, 0.658636, 0.517649}, {0.266941, 0.748751, 0.440573}, {0.993248, 0.906157, 0.143936}};
    // Moreland's diverging cool-warm: blue, neutral grey, red.
    static const std::vector<glm::dvec3> coolWarm = {{0.230, 0.299, 0.754}, {0.865, 0.865, 0.865}, {0.706, 0.016, 0.150}};
    switch (map) {
    case ColorMap::Grayscale: return gray;
    case ColorMap::Viridis: return viridis;
    case ColorMap::CoolWarm: return coolWarm;
    }
    return gray;
}
} // namespace

glm::dvec3 colorMapValue(ColorMap map, double v)
{
    const auto& cp = controlPoints(map);
    v = std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0);
    const double x = v * double(cp.size() - 1);
    const std::size_t i = std::min(std::size_t(x), cp.size() - 2);
    const double f = x - double(i);
    return glm::mix(cp[i], cp[i + 1], f);
}

int colorMapCount() { return 3; }

std::vector<float> colorMapTable()
{
    std::vector<float> t;
    t.reserve(std::size_t(colorMapCount()) * kColorMapEntries * 4);
    for (int m = 0; m < colorMapCount(); ++m)
        for (int i = 0; i < kColorMapEntries; ++i) {
            const glm::dvec3 c = colorMapValue(ColorMap(m), double(i) / double(kColorMapEntries - 1));
            t.insert(t.end(), {float(c.r), float(c.g), float(c.b), 1.0f});
        }
    return t;
}

} // namespace polyiso::gl
