// Scattered samples and the point-set operations that come before any fit: reading (text, CSV,
// PLY), validation, merging duplicates, shape analysis (coplanar, collinear, one point), normal
// orientation, and the off-surface constraints that turn oriented points into values.
#pragma once

#include "core/types.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace polyiso {

/// Positions with either one scalar value per point (Kind::Values) or one normal per point
/// (Kind::Oriented: samples of a surface, the normal pointing outwards).
struct PointSet {
    enum class Kind { Values, Oriented };
    Kind kind = Kind::Values;
    std::vector<glm::dvec3> positions;
    std::vector<double> values;      ///< Kind::Values: one per position
    std::vector<glm::dvec3> normals; ///< Kind::Oriented: one per position
    std::string source;              ///< file name or description; every error message names it

    std::size_t size() const { return positions.size(); }
    /// Tight bounding box of the positions (may be flat; lo = hi = 0 when empty).
    Box3 bounds() const;
    /// Throws InputError naming `source` and the first bad point (1-based) if the arrays do not
    /// match, a coordinate, value or normal is not finite, or a normal has zero length.
    /// Normalises the normals.
    void validate();
};

/// Reads `x y z value` or `x y z nx ny nz` lines (.xyz .pwn .txt .pts .asc ...): whitespace or
/// comma separated, '#' and '//' comments and blank lines ignored, an optional first line with
/// the point count alone (.pts convention; it must match). The column count of the first data
/// line decides: 4 = values, 6 = oriented; every line must have the same count.
/// Throws InputError naming the file and the line.
PointSet readPointText(const std::string& path);
PointSet parsePointText(const std::string& text, const std::string& source);

/// Reads a CSV file with a header line naming the columns (case-insensitive, quotes allowed):
/// x, y, z and either nx, ny, nz (oriented) or a value column: `valueColumn` if given, else
/// one named value/scalar/f/v/density, else the only other column.
PointSet readPointCsv(const std::string& path, const std::string& valueColumn = {});
PointSet parsePointCsv(const std::string& text, const std::string& source, const std::string& valueColumn = {});

/// Dispatches on the extension: .ply (see ply.h), .csv, everything else as text.
PointSet readPointSet(const std::string& path, const std::string& valueName = {});

/// Principal-component shape of a point cloud.
struct ShapeInfo {
    int dimension = 0;         ///< 0 one point, 1 collinear, 2 coplanar, 3 volumetric
    glm::dvec3 centroid{0.0};
    glm::dvec3 spread{0.0};    ///< standard deviations along the principal axes, largest first
    glm::dvec3 normal{0.0};    ///< axis of least spread
};
/// An axis counts when its spread exceeds `relTol` times the largest spread.
ShapeInfo analyseShape(const std::vector<glm::dvec3>& points, double relTol = 1e-7);

/// Noise level of a sampled surface: the median, over up to 2000 evenly spread points, of the
/// RMS distance of each point's k nearest neighbours to their least-squares plane.
double estimateSurfaceNoise(const std::vector<glm::dvec3>& points, int k = 16);

/// Merges points closer than `radius` to an earlier point into that point (values averaged,
/// normals summed and renormalised; a sum that cancels keeps the first normal). Keeps the
/// first point's position. Returns the number of points removed.
std::size_t mergeDuplicates(PointSet& set, double radius);

/// Consistency of normals over the k-nearest-neighbour graph.
struct OrientationCheck {
    std::size_t pairs = 0;    ///< neighbour pairs looked at
    std::size_t opposed = 0;  ///< pairs with n_i . n_j < -0.5 (clearly opposite orientations)
    double opposedFraction() const { return pairs ? double(opposed) / double(pairs) : 0.0; }
};
OrientationCheck checkOrientation(const PointSet& set, int k = 10);

/// Re-orients normals consistently (Hoppe et al. 1992): a minimum spanning tree over the
/// symmetric k-nearest-neighbour graph with edge cost 1 - |n_i . n_j|, walked from the highest
/// point (largest z) of each connected component, whose normal is turned to point up (+z: on
/// a closed surface the topmost point's outward normal points up); each tree edge flips the
/// child's normal if it opposes the parent's: for normals within about 73 degrees of parallel
/// or anti-parallel by the sign of n_i . n_j, for nearly orthogonal ones (sharp edges, where
/// that sign is noise) by requiring each point to lie on the same side of the other's tangent
/// plane (a convex edge looks convex from both faces). Returns how many normals were flipped.
std::size_t orientNormals(PointSet& set, int k = 10, Interrupter* intr = nullptr);

/// What repairGlobalOrientation found and did.
struct GlobalOrientation {
    std::size_t patches = 0;        ///< smooth patches (normals within 45 degrees of their neighbours')
    std::size_t tested = 0;         ///< patches large enough to test (at least 30 points)
    std::size_t flippedPatches = 0; ///< patches whose rays said "inward" and were flipped
    std::size_t flippedPoints = 0;
    /// "faces/patches flipped" summary for descriptions: the largest flipped patches with their
    /// point count and mean normal after the flip; empty when nothing was flipped.
    std::string summary;
};
/// Global orientation by ray parity: normals that agree locally can still all point inward
/// over a whole face (cube.pwn: three faces). The cloud is split into smooth patches (region
/// growing over the kNN graph, neighbours whose normals differ by less than 45 degrees); from
/// up to 48 points of every patch of at least 30 points, rays leave along +n and along -n (each
/// tilted by up to 20 degrees to avoid grazing a face) and count how often they cross the
/// cloud (points within 1.5 spacings of the ray, grouped along it). On a closed surface an
/// outward normal's ray crosses an even number of times, the opposite ray an odd number. A
/// patch is flipped when at least 70% of its decided rays say inward, so open sheets (both rays
/// even) and rays escaping through holes leave it alone. Honours cancellation.
GlobalOrientation repairGlobalOrientation(PointSet& set, Interrupter* intr = nullptr);

/// Value constraints of an implicit surface (Carr et al. 2001): 0 at every point, +d at
/// p + d n and -d at p - d n (positive outside). d starts at `offset` and is halved (at most
/// 6 times) until the point's nearest data point is p itself, so that offsets never cross
/// another sheet of the surface; an offset point that never qualifies is left out.
struct Constraints {
    std::vector<glm::dvec3> positions;
    std::vector<double> values;
    std::size_t onSurface = 0; ///< the first onSurface constraints are the data points
};
Constraints implicitConstraints(const PointSet& set, double offset, Interrupter* intr = nullptr);
/// Values as constraints (a copy).
Constraints valueConstraints(const PointSet& set);

} // namespace polyiso
