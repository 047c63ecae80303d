// Properties of a triangle mesh for the mesher's tests: its edges (boundary, non-manifold,
// misoriented), enclosed volume and connected components.
#pragma once

#include "core/mesher.h"

#include <cstdint>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

namespace polyiso::test {

struct EdgeStats {
    std::int64_t boundary = 0;    // undirected edges used by one triangle
    std::int64_t nonManifold = 0; // used by more than two
    std::int64_t misoriented = 0; // a directed edge used twice (neighbours disagree)
    std::vector<std::pair<std::uint32_t, std::uint32_t>> boundaryEdges;
};

inline EdgeStats edgeStats(const Mesh& m)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
        for (int k = 0; k < 3; ++k)
            ++directed[{m.indices[3 * t + std::size_t(k)], m.indices[3 * t + std::size_t((k + 1) % 3)]}];
    EdgeStats s;
    for (const auto& [e, n] : directed) {
        const auto rev = directed.find({e.second, e.first});
        const int r = rev == directed.end() ? 0 : rev->second;
        if (n > 1)
            ++s.misoriented;
        if (e.first < e.second || r == 0) {
            const int total = n + r;
            if (total == 1) {
                ++s.boundary;
                s.boundaryEdges.push_back(e);
            } else if (total > 2) {
                ++s.nonManifold;
            }
        }
    }
    return s;
}

inline double signedVolume(const Mesh& m)
{
    double v = 0.0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const glm::dvec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                         c = m.positions[m.indices[3 * t + 2]];
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

inline int components(const Mesh& m)
{
    std::vector<std::uint32_t> parent(m.vertexCount());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    };
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
        for (int k = 1; k < 3; ++k)
            parent[find(m.indices[3 * t + std::size_t(k)])] = find(m.indices[3 * t]);
    int n = 0;
    for (std::uint32_t v = 0; v < parent.size(); ++v)
        n += find(v) == v;
    return n;
}

} // namespace polyiso::test
