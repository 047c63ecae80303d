// Reconstruction: which field the spline of a sampled volume represents.
//
// The prefilter (bspline.h) makes the spline interpolate the samples it is given. For smooth
// data that is the right field; for a mask or a label map it reproduces the voxel staircase
// exactly, and the exact normals show every step. A reconstruction rewrites the samples before
// the prefilter, so that every build path (dense, tiled, sparse, re-brick) starts from the same
// samples and gives the same coefficients:
//
//  Interpolate  the samples as they are: the spline interpolates them (the paper's).
//  Approximate  the B-spline approximation: coefficients equal to the samples. Done as samples
//               f' = [1 6 1]/8 per axis (the spline's own values at the cell centres when c = f),
//               which the interpolating prefilter turns back into c = f away from the faces.
//  Smooth       a Gaussian of S voxels, then one step of backward mean-curvature flow of
//               duration S^2/2 (Delta u minus the second derivative along the gradient): the
//               Gaussian moves a level set inward by about its curvature times S^2/2, the step
//               moves it back, so a shape's isosurface does not shrink. The step is limited to
//               S voxels of displacement.
//  Labels       for masks and label maps (a few integer values): per boundary between
//               consecutive values, the signed indicator (+1 inside, -1 outside) is smoothed as
//               in Smooth (a Gaussian of 2 voxels, then three of 1.5), and after each smoothing the voxel
//               constraints are restored -- every inside voxel stays inside the isosurface, every
//               outside voxel outside, as in Whitaker's constrained anti-aliasing (ITK's
//               AntiAliasBinaryImageFilter) -- by smooth Gaussian bumps (1.5 voxels) at the
//               voxels that cross, damped Jacobi steps; a voxel still on the wrong side after
//               them is clamped. The value scale is kept: on a 0/100 mask the smoothed boundary
//               is at 50, between values a and b at (a + b)/2. With three or more values the
//               boundaries are nested thresholds; where values that are not neighbours touch
//               (0 next to 4) all of them lie on one voxel face: the lowest isosurface keeps
//               its constraints there and the ones above give way inwards by under a voxel.
//  Auto         Labels for a volume of at least kAutoLabelMinVoxels voxels whose values are at
//               most kAutoLabelMaxValues distinct integers, Interpolate otherwise.
//
// Everything works in voxel index space (S is in voxels on every axis, whatever the spacing):
// the staircase of a mask is one voxel high on every axis.
#pragma once

#include "core/field.h"

#include <optional>
#include <string>
#include <vector>

namespace polyiso {

enum class Reconstruction { Auto, Interpolate, Approximate, Smooth, Labels };

/// Auto picks Labels for volumes of at least this many voxels (8^3) ...
inline constexpr std::int64_t kAutoLabelMinVoxels = 512;
/// ... whose values are at most this many distinct integers.
inline constexpr int kAutoLabelMaxValues = 16;
/// Smooth's default Gaussian sigma, voxels.
inline constexpr double kDefaultSmoothing = 1.0;
/// Largest smoothing accepted, voxels.
inline constexpr double kMaxSmoothing = 16.0;
/// Labels: sigma of the first smoothing, of the kLabelExtraRounds smoothings after it, and of
/// the constraint bumps (voxels). Each smoothing is followed by the curvature step and the
/// constraint restoration. Chosen on voxelised spheres, ellipsoids, tori and rounded boxes
/// (mean normal error 0.9-1.8 degrees, p95 1.9-4.6, against 1.5-2.5 / 3-6.7 for one Gaussian
/// of 1.5 voxels, which also shrinks them by 0.1 voxel).
inline constexpr double kLabelSigma = 2.0;
inline constexpr double kLabelSecondSigma = 1.5;
inline constexpr int kLabelExtraRounds = 3;
inline constexpr double kLabelBumpSigma = 1.5;
/// Labels on maps of three or more values: the boundaries above the lowest count only where
/// the lowest one's indicator (-1 outside .. 1 inside) is above 0, fully from this value on.
inline constexpr double kLabelGate = 0.4;
/// Labels: margin (in units of the half step between two values) by which a constrained voxel is
/// kept on its side of the isovalue.
inline constexpr double kLabelMargin = 0.005;

struct ReconstructOptions {
    Reconstruction mode = Reconstruction::Auto;
    /// Smooth's sigma in voxels, in (0, kMaxSmoothing].
    double smoothing = kDefaultSmoothing;
    /// Set: render the indicator of this one label value (1 on the label, 0 elsewhere, isovalue
    /// 0.5), reconstructed as Labels whatever `mode` says (Interpolate excepted).
    std::optional<double> label;
};

/// What a reconstruction did, for --json, --info and the demo's status bar.
struct ReconstructReport {
    Reconstruction requested = Reconstruction::Auto;
    Reconstruction used = Reconstruction::Interpolate;
    double smoothing = 0.0;          ///< sigma used (Smooth), 0 otherwise
    std::string reason;              ///< why `used` (auto's choice, "not a sampled volume" ...)
    std::vector<double> levels;      ///< Labels: the distinct values, ascending
    std::optional<double> label;     ///< the label rendered alone, if any
    std::int64_t constrainedVoxels = 0; ///< Labels: voxels the constraint stage moved back (-1: a plan, not run)
    double ms = 0.0;                 ///< time it took
    /// One line, e.g. "labels (2 values: 0, 100; 37 voxels constrained)".
    std::string summary() const;
};

/// "auto", "interpolate", "approximate", "smooth", "labels".
const char* reconstructionName(Reconstruction r);
/// Parses "auto", "interpolate", "approximate", "smooth", "smooth:S", "labels" (case-insensitive).
/// "smooth:S" sets opt.smoothing. Throws InputError naming the text and what is accepted.
void parseReconstruction(const std::string& text, ReconstructOptions& opt);

/// Labels asked for explicitly accept at most this many distinct values (integers or not).
inline constexpr int kMaxLabelValues = 256;

/// The distinct values of `values` if there are at most maxLevels (and, with integersOnly, all
/// are integers); nothing otherwise. Ascending.
std::optional<std::vector<double>> labelLevels(const std::vector<float>& values, int maxLevels = kAutoLabelMaxValues,
                                               bool integersOnly = true);

/// Rewrites the samples of `in` as `mode` says (mode is not Auto; Interpolate returns a copy).
/// `levels` are the label values for Labels (from labelLevels; empty = find them, and throw
/// InputError if there are more than kMaxLabelValues). Parallel; cancellable;
/// progress stage "reconstruct". `constrained` receives Labels' constrained voxel count.
SampledField reconstructSamples(const SampledField& in, Reconstruction mode, double smoothing,
                                std::vector<double> levels = {}, Interrupter* intr = nullptr,
                                std::int64_t* constrained = nullptr);

/// The input a build should use: `in` itself for fields that are not sampled volumes (analytic,
/// expressions, scattered data: Interpolate, reason "not a sampled volume") and for
/// Interpolate; otherwise a FieldInput over the reconstructed samples (its description says
/// which reconstruction). A block volume (OpenVDB) is read whole first when a reconstruction
/// other than Interpolate applies. With opt.label the default isovalue becomes 0.5.
/// Throws InputError (a label that does not occur, a smoothing out of range), BuildCancelled.
FieldInput reconstructInput(const FieldInput& in, const ReconstructOptions& opt, ReconstructReport* report = nullptr,
                            Interrupter* intr = nullptr);

/// What reconstructInput would do (the choice, its reason, the label values), without doing it;
/// for --info. Block volumes are not read: they report Interpolate for Auto.
ReconstructReport planReconstruction(const FieldInput& in, const ReconstructOptions& opt);

} // namespace polyiso
