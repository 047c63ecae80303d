// Reproducible random sample points for the tests that probe a field at many places.
#pragma once

#include <glm/glm.hpp>

#include <random>
#include <vector>

namespace polyiso::test {

/// `count` points whose coordinates are each scale * u, u uniform in [lo, hi), drawn from an
/// mt19937 seeded with `seed` (the same points on every run).
inline std::vector<glm::dvec3> randomPoints(unsigned seed, int count, double lo, double hi, double scale)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(lo, hi);
    std::vector<glm::dvec3> points;
    points.reserve(std::size_t(count));
    for (int i = 0; i < count; ++i)
        points.push_back(glm::dvec3(u(rng) * scale, u(rng) * scale, u(rng) * scale));
    return points;
}

} // namespace polyiso::test
