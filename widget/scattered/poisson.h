// CGAL's Poisson surface reconstruction (Kazhdan et al. 2006, as CGAL 5.5 implements it:
// CGAL::Poisson_reconstruction_function) behind the ScatteredSource interface: the field-standard
// peer that the other oriented-point methods are measured against. This header has no CGAL in it;
// CGAL and its heavy templates live in poisson.cpp alone.
#pragma once

#include "scattered/interpolants.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace polyiso {

/// The indicator function that CGAL solves for on a refined Delaunay triangulation of the points
/// (piecewise linear over its tetrahedra, C0), shifted so that it is 0 at the median input point
/// and negative inside (CGAL's own convention, the same as PolyIso's), then divided by its median
/// slope along the normals at the points, so that near the surface it reads like a signed
/// distance (world units) as the other methods do.
///
/// value() and gradient() are thread-safe and lock-free: each thread walks the triangulation from
/// its own last cell (a thread-local hint tagged with this object's serial number) instead of
/// CGAL's one shared atomic hint, which several sampling threads would keep moving across the
/// domain, and computes barycentric coordinates itself instead of CGAL's lazily filled cache.
class PoissonSource : public ScatteredSource {
public:
    /// Unit normals pointing outwards, one per point. Throws InputError for fewer than 4 points,
    /// points that do not span 3D, counts that differ, or a solve that fails; BuildCancelled
    /// (checked between CGAL's refinement passes and after the solve).
    PoissonSource(const std::vector<glm::dvec3>& points, const std::vector<glm::dvec3>& normals,
                  Interrupter* intr = nullptr);
    ~PoissonSource() override;
    PoissonSource(const PoissonSource&) = delete;
    PoissonSource& operator=(const PoissonSource&) = delete;

    double value(const glm::dvec3& pWS) const override;
    /// Gradient of the tetrahedron that holds pWS (constant per tetrahedron; 0 outside the hull).
    glm::dvec3 gradient(const glm::dvec3& pWS) const override;
    bool hasAnalyticGradient() const override { return true; }

    /// Vertices of the refined triangulation (input points plus CGAL's Steiner points).
    std::size_t vertexCount() const;
    /// The factor the CGAL function was multiplied by (1 / its median normal slope).
    double scale() const { return m_scale; }

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    double m_scale = 1.0;
};

} // namespace polyiso
