// Error measures of polyiso-bench: image error against the reference tracer, field error
// against the exact field.
#include "bench.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace polyiso::bench {

namespace {
double angleDeg(const glm::dvec3& a, const glm::dvec3& b)
{
    const double la = glm::length(a), lb = glm::length(b);
    if (!(la > 0.0) || !(lb > 0.0))
        return 0.0;
    const double c = std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0);
    return glm::degrees(std::acos(c));
}
} // namespace

ImageError compareImages(const RenderImage& gl, const RenderImage& ref, const CoefficientGrid& grid, const Camera& cam)
{
    ImageError e;
    const int W = ref.width, H = ref.height;
    e.pixels = std::int64_t(W) * H;
    if (gl.width != W || gl.height != H || gl.depth.size() != ref.depth.size())
        throw std::runtime_error("GL frame and reference differ in size");
    auto hitRef = [&](int x, int y) { return std::isfinite(ref.depth[std::size_t(y) * std::size_t(W) + std::size_t(x)]); };
    double depthSum = 0.0, normalSum = 0.0, colorSum = 0.0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(W) + std::size_t(x);
            const bool hr = std::isfinite(ref.depth[i]), hg = std::isfinite(gl.depth[i]);
            e.refHits += hr;
            e.glHits += hg;
            if (hr != hg) {
                if (hg) {
                    ++e.extra;
                    continue;
                }
                ++e.missed;
                bool band = false;
                for (int dy = -1; dy <= 1 && !band; ++dy)
                    for (int dx = -1; dx <= 1 && !band; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if (xx >= 0 && yy >= 0 && xx < W && yy < H && !hitRef(xx, yy))
                            band = true;
                    }
                e.missedOutsideBand += !band;
                continue;
            }
            if (!hr)
                continue;
            ++e.commonHits;
            const double tg = double(gl.depth[i]), tr = double(ref.depth[i]);
            const double dd = std::abs(tg - tr);
            e.depthMax = std::max(e.depthMax, dd);
            depthSum += dd;
            const Ray ray = cam.rayForPixel(x, y, W, H);
            const double a = angleDeg(grid.gradWS(ray.at(tg)), grid.gradWS(ray.at(tr)));
            e.normalMaxDeg = std::max(e.normalMaxDeg, a);
            normalSum += a;
            double cd = 0.0;
            for (int c = 0; c < 3; ++c)
                cd = std::max(cd, std::abs(double(gl.rgba[i * 4 + std::size_t(c)]) - double(ref.rgba[i * 4 + std::size_t(c)])) / 255.0);
            colorSum += cd;
        }
    if (e.commonHits > 0) {
        e.depthMean = depthSum / double(e.commonHits);
        e.normalMeanDeg = normalSum / double(e.commonHits);
        e.colorMean = colorSum / double(e.commonHits);
    }
    return e;
}

double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

} // namespace polyiso::bench
