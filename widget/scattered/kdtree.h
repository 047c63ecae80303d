// A 3D kd-tree over a vector of points (nanoflann), shared by the scattered-data interpolants.
// Queries are const and thread-safe; the tree keeps a reference to the points, which must
// outlive it and must not change.
#pragma once

#include <glm/glm.hpp>

#include <nanoflann.hpp>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace polyiso {

class PointIndex {
public:
    using Match = std::pair<std::uint32_t, double>; ///< (point index, squared distance)

    explicit PointIndex(const std::vector<glm::dvec3>& points)
        : m_adaptor{&points}, m_tree(std::make_unique<Tree>(3, m_adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)))
    {
    }
    PointIndex(const PointIndex&) = delete;
    PointIndex& operator=(const PointIndex&) = delete;

    std::size_t size() const { return m_adaptor.points->size(); }
    const std::vector<glm::dvec3>& points() const { return *m_adaptor.points; }

    /// The min(k, size()) nearest points to q, nearest first; returns how many were found.
    std::size_t knn(const glm::dvec3& q, std::size_t k, std::uint32_t* indices, double* dist2) const
    {
        const double qq[3] = {q.x, q.y, q.z};
        return m_tree->knnSearch(qq, k, indices, dist2);
    }
    /// All points with |p - q| <= radius (unsorted); `out` is cleared first.
    void radius(const glm::dvec3& q, double radius, std::vector<Match>& out, bool sorted = false) const
    {
        const double qq[3] = {q.x, q.y, q.z};
        out.clear();
        nanoflann::SearchParams params;
        params.sorted = sorted;
        m_tree->radiusSearch(qq, radius * radius, out, params); // the L2 metric works on squared distances
    }
    /// Approximate heap bytes of the index (the vind array and nodes, about 1.3 words a point).
    std::int64_t bytes() const { return std::int64_t(size()) * 12; }

private:
    struct Adaptor {
        const std::vector<glm::dvec3>* points;
        std::size_t kdtree_get_point_count() const { return points->size(); }
        double kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)[i][int(d)]; }
        template <class BBox>
        bool kdtree_get_bbox(BBox&) const
        {
            return false;
        }
    };
    using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3, std::uint32_t>;

    Adaptor m_adaptor;
    std::unique_ptr<Tree> m_tree;
};

} // namespace polyiso
