// The analytic test shapes of polyiso-bench-scattered --fidelity: closed triangle meshes made
// here (no downloads), star-shaped solids on a cube-sphere grid and tubes around closed curves,
// each turned by a fixed rotation so that no face is axis-aligned, and the area-weighted sampler
// of oriented points on them (the external tool mesh_points.py's).
#pragma once

#include "core/types.h"

#include <array>
#include <cstdint>
#include <cstddef>
#include <functional>
#include <vector>

namespace polyiso::fidelity {

struct Mesh {
    std::vector<glm::dvec3> v;
    std::vector<std::array<std::uint32_t, 3>> t;
};

struct Shape {
    const char* name;
    const char* set; // "tune" or "judge"
    const char* what;
    std::function<Mesh(int detail)> make; // detail 1 = full resolution, 2 = quick
};

/// The tune shapes (a method may be tuned on them) and the judge shapes (it is judged by them).
std::vector<Shape> shapes();

/// `n` area-weighted points on `m` (seeded), with the outward face normals if `nrm` is given.
void sampleMesh(const Mesh& m, std::size_t n, std::uint64_t seed, std::vector<glm::dvec3>& pos, std::vector<glm::dvec3>* nrm);

/// The bounding box of non-empty `p`.
Box3 boundsOf(const std::vector<glm::dvec3>& p);

} // namespace polyiso::fidelity
