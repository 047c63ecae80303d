#include "gl/heatmap.h"

#include "gl/colormaps.h"

#include <algorithm>
#include <cmath>

namespace polyiso::gl {

std::vector<std::uint8_t> counterHeatmap(const WorkCounters& c, WorkCounter which, double maxValue)
{
    const int ch = int(which);
    if (!(maxValue > 0.0)) {
        maxValue = 0.0;
        for (const glm::vec4& v : c.perPixel)
            maxValue = std::max(maxValue, double(v[ch]));
    }
    std::vector<std::uint8_t> out(c.perPixel.size() * 4);
    for (std::size_t i = 0; i < c.perPixel.size(); ++i) {
        const double v = c.perPixel[i][ch];
        glm::dvec3 rgb(0.0);
        if (v > 0.0)
            rgb = colorMapValue(ColorMap::Viridis, std::clamp(maxValue > 0.0 ? v / maxValue : 0.0, 0.0, 1.0));
        for (int k = 0; k < 3; ++k)
            out[4 * i + std::size_t(k)] = std::uint8_t(std::lround(std::clamp(rgb[k], 0.0, 1.0) * 255.0));
        out[4 * i + 3] = 255;
    }
    return out;
}

WorkSummary summarizeCounters(const WorkCounters& c, int block)
{
    WorkSummary s;
    s.pixels = std::int64_t(c.perPixel.size());
    block = std::max(1, block);
    for (const glm::vec4& v : c.perPixel)
        for (int k = 0; k < 4; ++k) {
            s.sum[std::size_t(k)] += v[k];
            s.max[std::size_t(k)] = std::max(s.max[std::size_t(k)], double(v[k]));
        }
    for (int by = 0; by < c.height; by += block)
        for (int bx = 0; bx < c.width; bx += block) {
            std::array<double, 4> mx{};
            int n = 0;
            for (int y = by; y < std::min(by + block, c.height); ++y)
                for (int x = bx; x < std::min(bx + block, c.width); ++x, ++n) {
                    const glm::vec4& v = c.perPixel[std::size_t(y) * std::size_t(c.width) + std::size_t(x)];
                    for (int k = 0; k < 4; ++k)
                        mx[std::size_t(k)] = std::max(mx[std::size_t(k)], double(v[k]));
                }
            for (int k = 0; k < 4; ++k)
                s.blockMaxSum[std::size_t(k)] += mx[std::size_t(k)] * n;
        }
    return s;
}

} // namespace polyiso::gl
