#include "core/tracer.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>

namespace polyiso {

std::optional<Hit> traceFirstHit(const CoefficientGrid& grid, const BoundsPyramid* pyramid, const Ray& rayWS, double iso,
                                 double tMin, double tMax, const RootOptions& opt)
{
    return traceFirstHitCells(grid.grid(), rayWS, iso, tMin, tMax, opt, [&](const glm::ivec3& cell, double c[27]) {
        if (pyramid && !BoundsPyramid::mayContain(pyramid->brickRangeOfCell(0, cell), iso))
            return false;
        grid.cellCoefficients(cell, c);
        return true;
    });
}

glm::dvec3 shadeBlinnPhong(const Shading& s, const Camera& cam, const glm::dvec3& normalWS, const glm::dvec3& viewDirWS)
{
    const glm::dvec3 L = cam.lightToWorld(s.lightDirView);
    const glm::dvec3 V = -glm::normalize(viewDirWS);
    glm::dvec3 N = normalWS;
    if (glm::dot(N, V) < 0.0)
        N = -N; // two-sided
    const double diff = std::max(glm::dot(N, L), 0.0);
    const glm::dvec3 H = glm::normalize(L + V);
    const double spec = diff > 0.0 ? std::pow(std::max(glm::dot(N, H), 0.0), s.shininess) : 0.0;
    const glm::dvec3 col = s.surfaceColor * (s.ambient + s.diffuse * diff) + glm::dvec3(s.specular * spec);
    return glm::clamp(col, 0.0, 1.0);
}

std::int64_t RenderImage::hitCount() const
{
    return std::count_if(depth.begin(), depth.end(), [](float d) { return std::isfinite(d); });
}

RenderImage renderReference(const CoefficientGrid& grid, const BoundsPyramid* pyramid, const Camera& cam, int width,
                            int height, double iso, const Shading& shading, Interrupter* intr)
{
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        throw InputError("image size must be between 1x1 and 16384x16384");
    RenderImage img;
    img.width = width;
    img.height = height;
    img.rgba.assign(std::size_t(width) * height * 4, 255);
    img.depth.assign(std::size_t(width) * height, std::numeric_limits<float>::infinity());
    parallelFor(
        height,
        [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t y = b; y < e; ++y)
                for (int x = 0; x < width; ++x) {
                    const Ray ray = cam.rayForPixel(x, double(y), width, height);
                    const auto hit = traceFirstHit(grid, pyramid, ray, iso);
                    const std::size_t idx = std::size_t(y) * std::size_t(width) + std::size_t(x);
                    glm::dvec3 col = shading.backgroundColor;
                    if (hit) {
                        img.depth[idx] = float(hit->t);
                        col = shadeBlinnPhong(shading, cam, hit->normalWS, ray.dir);
                    }
                    for (int ch = 0; ch < 3; ++ch)
                        img.rgba[idx * 4 + std::size_t(ch)] = std::uint8_t(std::lround(std::clamp(col[ch], 0.0, 1.0) * 255.0));
                }
        },
        intr, "reference");
    return img;
}

} // namespace polyiso
