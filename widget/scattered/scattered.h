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

#include <cstdint>
#include <memory>
#include <string>

namespace polyiso {

enum class ScatteredMethod {
    Auto,             ///< values: ThinPlate up to kAutoThinPlateMax constraints, Wendland above; oriented points:
                      ///< robust MLS and PU are both fitted and the one with the better FitQuality::score() is kept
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
    /// Data band for oriented points, in point spacings h (median nearest-neighbour distance),
    /// scaled locally by the spacing of the scan (applyDataBand): beyond it every oriented
    /// method's field is clamped smoothly to "outside"; 0 = auto (kDefaultBand, or
    /// kMinBandOfDiagonal of the domain diagonal where wider); < 0 = off.
    double band = 0.0;
    /// MLS of oriented points: robust weights (RIMLS, Oztireli et al. 2009), so outliers and
    /// sharp edges do not bend the surface; false = the plain implicit MLS of tangent planes.
    bool robustMls = true;
};

/// How well a fit matches its own data (fitScattered measures it on up to 2000 points).
struct FitQuality {
    double residual = 0.0;  ///< share of points with |g(p)| <= tolerance (values: |g - value|)
    double signShare = 1.0; ///< oriented: share with g(p + 2 tol n) > 0 > g(p - 2 tol n)
    double tolerance = 0.0; ///< world units (oriented) or value units
    double score() const { return residual * signShare; }
};
/// Oriented points: residual within `tolerance` (world units) and sign share across the normals.
FitQuality measureOrientedFit(const FieldSource& fit, const PointSet& set, double tolerance);
/// Values: share of points with |g - value| <= 1e-3 of the value range.
FitQuality measureValueFit(const FieldSource& fit, const PointSet& set);

/// Default data band in point spacings (chosen from the data: at least this, and at least
/// kMinBandOfDiagonal of the domain diagonal, so that the spline grid at its default resolution,
/// cells of ~1.6% of the longest extent, resolves the clamp): a surface may appear up to about
/// one band from the points; holes narrower than about 1.1 bands across close.
inline constexpr double kDefaultBand = 3.0;
inline constexpr double kMinBandOfDiagonal = 0.0125;

/// A fit of oriented points clamped beyond a band around the data (band.cpp explains the
/// smooth, density-independent closeness measure): value(p) = t + s (f(p) / g - t) with g the
/// fit's median gradient length at the points (so the field reads like a distance near the
/// data; the zero set is the fit's), s in [0, 1] a C1 function of the data's closeness (1 within
/// about 0.57 band of the points, 0 beyond one band; f is not evaluated where s = 0), and t the
/// side: +c = band x spacing outside, -c in regions the data enclose (a flood fill on cells of
/// half a band, so a closed scan stays solid while an open scan and holes wider than about two
/// bands are outside).
/// Thread-safe like the fit it wraps.
class BandedSource : public ScatteredSource {
public:
    /// `band` in point spacings (<= 0: the default, max(kDefaultBand, kMinBandOfDiagonal x the
    /// fit's domain diagonal / spacing)). Throws InputError for fewer than 2 points or points
    /// without spacing.
    /// `normals`: the points' unit outward normals (they decide the side near the data).
    BandedSource(std::shared_ptr<const ScatteredSource> fit, std::vector<glm::dvec3> points,
                 std::vector<glm::dvec3> normals, double band, Interrupter* intr = nullptr);
    double value(const glm::dvec3& pWS) const override;
    /// s(p): 1 where the fit is kept unchanged, 0 where the field is clamped to outside.
    double keep(const glm::dvec3& pWS) const;
    double band() const { return m_band; }
    /// Median nearest-neighbour spacing h of the points (world units).
    double spacing() const { return m_spacing; }
    /// The value beyond the band outside (band x spacing, world units); enclosed regions (a
    /// closed scan's interior) take minus that.
    double outsideValue() const { return m_outside; }
    /// Cells of the side grid (half a band each) that are enclosed by the data.
    std::size_t enclosedCells() const { return m_enclosed; }
    const ScatteredSource& fit() const { return *m_fit; }
    /// 1 / the fit's median gradient length at the points (value() uses f x scale).
    double scale() const { return m_scale; }

private:
    std::shared_ptr<const ScatteredSource> m_fit;
    std::vector<glm::dvec3> m_points, m_normals;
    std::vector<double> m_radii, m_psi;
    std::unique_ptr<PointIndex> m_index;
    void buildSides(Interrupter* intr);
    double target(const glm::dvec3& pWS) const;
    double nearSide(const glm::dvec3& pWS) const;
    double m_band = kDefaultBand, m_spacing = 0.0, m_maxRadius = 0.0, m_outside = 0.0, m_scale = 1.0;
    // Which side the field takes beyond the band: cells of half the band, blurred sides x 127.
    glm::dvec3 m_gridLo{0.0};
    double m_cell = 1.0;
    glm::ivec3 m_dims{0};
    std::vector<std::int8_t> m_side;
    std::size_t m_enclosed = 0;
};

/// Wraps an oriented fit in the data band (BandedSource), keeping its domain, isovalue,
/// description and stats (the detail gains "data band K spacings"). fitScattered applies it to
/// every oriented method; a method fitted elsewhere (e.g. a Poisson reconstruction) calls it
/// with the same points and normals to get the same band. Honours cancellation.
std::shared_ptr<ScatteredSource> applyDataBand(std::shared_ptr<const ScatteredSource> fit,
                                               const std::vector<glm::dvec3>& points,
                                               const std::vector<glm::dvec3>& normals, double band = 0.0,
                                               Interrupter* intr = nullptr);
/// Median distance from each point to its nearest other point (0 for fewer than 2 points).
double medianSpacing(const std::vector<glm::dvec3>& points);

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
