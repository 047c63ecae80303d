// Scattered data and point clouds as smooth fields: the entry point that readers and tools use.
//
// openScattered reads a point file, cleans it (validation, duplicate merging, shape checks,
// normal orientation), turns oriented points into value constraints, fits the chosen
// interpolant (interpolants.h) and returns it as a FieldInput whose `source` the core samples
// on the N^3 grid in parallel (sampleSource / buildGrid: progress stage "sampling",
// cancellable). For large point sets that sampling dominates the build; the fit time is in
// the description and in ScatteredSource::stats().
#pragma once

#include "core/field.h"
#include "scattered/interpolants.h"
#include "scattered/pointset.h"

#include <memory>
#include <string>

namespace polyiso {

enum class ScatteredMethod {
    Auto,             ///< ThinPlate up to kAutoThinPlateMax constraints; above: Wendland for values, PU for oriented points
    RbfWendland,
    RbfThinPlate,
    Mls,
    PartitionOfUnity,
    Poisson,          ///< CGAL's Poisson reconstruction (oriented points only; poisson.h), the peer method
};

enum class NormalOrientation {
    Auto,     ///< re-orient (orientNormals) when more than 1% of neighbour pairs are opposed; say so in the description
    Keep,     ///< trust the file's normals
    Reorient, ///< always re-orient
};

struct ScatteredOptions {
    ScatteredMethod method = ScatteredMethod::Auto;
    /// Wendland support radius of the finest level in world units; 0 = auto (median distance to
    /// the 50th neighbour).
    double supportRadius = 0.0;
    /// Neighbours: MLS k (0 = 20 linear / 40 quadratic / 30 oriented), PU points per local fit (0 = 30),
    /// Wendland neighbours per support when supportRadius is auto (0 = 50).
    int k = 0;
    /// Fit tolerance. PU: weighted RMS local fit error above which a cell is subdivided,
    /// relative to the domain diagonal (oriented points) or to the value range (values);
    /// 0 = auto: 1e-3 of the value range, or for oriented points the larger of 2e-3 of the
    /// diagonal and twice the estimated noise (estimateSurfaceNoise). Wendland CG: relative
    /// residual; 0 = 1e-12.
    double tolerance = 0.0;
    MlsSource::Basis mlsBasis = MlsSource::Basis::Linear;
    MlsSource::Weight mlsWeight = MlsSource::Weight::Wendland;
    NormalOrientation orientation = NormalOrientation::Auto;
    /// Off-surface constraint distance for oriented points, relative to the domain diagonal
    /// (Carr et al.: 1%); halved per point where it would reach another sheet.
    double offSurface = 0.01;
    /// Margin added on every side of the points' bounding box, as a fraction of its largest
    /// extent; < 0 = auto: 0.1 for oriented points (the surface stays off the domain faces),
    /// 0.02 for values.
    double margin = -1.0;
    /// Points closer than this fraction of the bounding-box diagonal are merged (values
    /// averaged, normals combined) before fitting: duplicates would make RBF systems singular.
    double mergeDistance = 1e-9;
    /// PLY/CSV: the scalar property or column to read as values (empty = guess, see ply.h).
    std::string valueName;
};

/// Up to this many constraints Auto picks the exact global thin-plate spline.
inline constexpr std::size_t kAutoThinPlateMax = 2000;
/// Fewest points accepted (after merging duplicates).
inline constexpr std::size_t kMinScatteredPoints = 4;

/// True for extensions that openScattered reads: .xyz .pwn .ply .csv .txt .pts .asc .xyzn
/// (case-insensitive).
bool isScatteredPath(const std::string& path);

const char* methodName(ScatteredMethod m);
/// Parses "auto", "wendland", "thin-plate", "mls", "pu", "poisson" (and the enum names); throws InputError.
ScatteredMethod parseScatteredMethod(const std::string& name);

/// Fits `set` (which is validated, merged and, if oriented, checked and maybe re-oriented in
/// place). The result's domain is the bounding box padded by opt.margin; its default isovalue
/// is 0 for oriented points (negative inside) and the midpoint of the value range otherwise.
/// Throws InputError naming set.source and the problem; BuildCancelled on cancellation.
std::shared_ptr<ScatteredSource> fitScattered(PointSet& set, const ScatteredOptions& opt = {}, Interrupter* intr = nullptr);

/// Reads the points (values or oriented points), fits the interpolant, returns a FieldInput
/// whose `source` is the interpolant. Throws InputError naming the file and the problem.
/// Reports progress (stages "reading points", "orienting normals", "constraints", "fitting")
/// and honours cancellation.
FieldInput openScattered(const std::string& path, const ScatteredOptions& opt = {}, Interrupter* intr = nullptr);

} // namespace polyiso
