#include "core/reconstruct.h"

#include "core/parallel.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace polyiso {

namespace {

std::string number(double v)
{
    std::ostringstream os;
    os << v;
    return os.str();
}

/// A volume of doubles in voxel index space (x fastest), with the neighbour arithmetic the
/// filters share.
struct Volume {
    glm::ivec3 d{1};
    std::vector<double> v;
    std::int64_t count() const { return std::int64_t(d.x) * d.y * d.z; }
    std::size_t at(int i, int j, int k) const { return std::size_t(i) + std::size_t(d.x) * (std::size_t(j) + std::size_t(d.y) * std::size_t(k)); }
};

/// Normalised Gaussian of `sigma` voxels, truncated at `cut` sigmas (at least one tap each side).
std::vector<double> gaussianKernel(double sigma, double cut)
{
    const int r = std::max(1, int(std::ceil(cut * sigma)));
    std::vector<double> k(std::size_t(2 * r + 1));
    double sum = 0.0;
    for (int i = -r; i <= r; ++i)
        sum += k[std::size_t(i + r)] = std::exp(-0.5 * (i / sigma) * (i / sigma));
    for (double& w : k)
        w /= sum;
    return k;
}

/// Convolves every line along `axis` with the odd-length centred `kernel`; samples beyond the
/// volume repeat the last one (clamp), so a constant stays that constant.
void filterAxis(Volume& a, int axis, const std::vector<double>& kernel, Interrupter* intr)
{
    const glm::ivec3 d = a.d;
    const int len = d[axis];
    const int r = int(kernel.size() / 2);
    const std::size_t stride = axis == 0 ? 1 : axis == 1 ? std::size_t(d.x) : std::size_t(d.x) * std::size_t(d.y);
    const int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2; // the other two axes
    const std::int64_t lines = std::int64_t(d[o1]) * d[o2];
    parallelFor(
        lines,
        [&](std::int64_t b, std::int64_t e) {
            // The line padded by r copies of its end values (clamped borders), so that the
            // convolution's inner loop is a plain dot product.
            std::vector<double> line(static_cast<std::size_t>(len + 2 * r));
            const double* k = kernel.data();
            const int taps = 2 * r + 1;
            for (std::int64_t l = b; l < e; ++l) {
                glm::ivec3 p(0);
                p[o1] = int(l % d[o1]);
                p[o2] = int(l / d[o1]);
                double* base = a.v.data() + a.at(p.x, p.y, p.z);
                double* padded = line.data();
                for (int i = 0; i < len; ++i)
                    padded[r + i] = base[std::size_t(i) * stride];
                for (int i = 0; i < r; ++i) {
                    padded[i] = padded[r];
                    padded[r + len + i] = padded[r + len - 1];
                }
                for (int i = 0; i < len; ++i) {
                    const double* src = padded + i;
                    double s = 0.0;
                    for (int t = 0; t < taps; ++t)
                        s += k[t] * src[t];
                    base[std::size_t(i) * stride] = s;
                }
            }
        },
        intr, "reconstruct", 16);
}

void filterAll(Volume& a, const std::vector<double>& kernel, Interrupter* intr)
{
    for (int axis = 0; axis < 3; ++axis)
        if (a.d[axis] > 1)
            filterAxis(a, axis, kernel, intr);
}

/// One step of backward mean-curvature flow of duration t: u - t (Delta u - u_nn), where u_nn
/// is the second derivative along the gradient, i.e. t |grad u| kappa with kappa the level
/// set's mean curvature (sum of the principal curvatures). Central differences (one-sided
/// at the faces). The change is limited to maxDisp voxels of level-set displacement
/// (maxDisp |grad u|), so flat, noisy regions are left alone. `eps2` regularises u_nn where the
/// gradient vanishes (u is scaled to about [-1, 1]).
void compensateCurvature(Volume& u, double t, double maxDisp, Interrupter* intr)
{
    constexpr double eps2 = 1e-10;
    const glm::ivec3 d = u.d;
    std::vector<double> out(u.v.size());
    parallelFor(
        d.z,
        [&](std::int64_t kb, std::int64_t ke) {
            for (int k = int(kb); k < int(ke); ++k)
                for (int j = 0; j < d.y; ++j)
                    for (int i = 0; i < d.x; ++i) {
                        const int ip = std::min(i + 1, d.x - 1), im = std::max(i - 1, 0);
                        const int jp = std::min(j + 1, d.y - 1), jm = std::max(j - 1, 0);
                        const int kp = std::min(k + 1, d.z - 1), km = std::max(k - 1, 0);
                        const double c = u.v[u.at(i, j, k)];
                        auto V = [&](int a, int b, int cc) { return u.v[u.at(a, b, cc)]; };
                        // Spacing of the differences (2 inside, 1 at a face, 0 on a 1-voxel axis).
                        const double sx = ip - im, sy = jp - jm, sz = kp - km;
                        const glm::dvec3 g(sx > 0 ? (V(ip, j, k) - V(im, j, k)) / sx : 0.0, sy > 0 ? (V(i, jp, k) - V(i, jm, k)) / sy : 0.0,
                                           sz > 0 ? (V(i, j, kp) - V(i, j, km)) / sz : 0.0);
                        const double gg = glm::dot(g, g);
                        double res = c;
                        if (gg > 0.0) {
                            const double hxx = sx > 1 ? V(ip, j, k) - 2.0 * c + V(im, j, k) : 0.0;
                            const double hyy = sy > 1 ? V(i, jp, k) - 2.0 * c + V(i, jm, k) : 0.0;
                            const double hzz = sz > 1 ? V(i, j, kp) - 2.0 * c + V(i, j, km) : 0.0;
                            const double hxy = sx > 0 && sy > 0 ? (V(ip, jp, k) - V(ip, jm, k) - V(im, jp, k) + V(im, jm, k)) / (sx * sy) : 0.0;
                            const double hxz = sx > 0 && sz > 0 ? (V(ip, j, kp) - V(ip, j, km) - V(im, j, kp) + V(im, j, km)) / (sx * sz) : 0.0;
                            const double hyz = sy > 0 && sz > 0 ? (V(i, jp, kp) - V(i, jp, km) - V(i, jm, kp) + V(i, jm, km)) / (sy * sz) : 0.0;
                            const double lap = hxx + hyy + hzz;
                            const double nhn = (g.x * g.x * hxx + g.y * g.y * hyy + g.z * g.z * hzz
                                                + 2.0 * (g.x * g.y * hxy + g.x * g.z * hxz + g.y * g.z * hyz))
                                / (gg + eps2);
                            const double limit = maxDisp * std::sqrt(gg);
                            res = c - std::clamp(t * (lap - nhn), -limit, limit);
                        }
                        out[u.at(i, j, k)] = res;
                    }
        },
        intr, "reconstruct", 1);
    u.v.swap(out);
}

/// Restores the voxel constraints of a smoothed signed indicator u (inside > 0): damped Jacobi
/// steps that add Gaussian bumps (kLabelBumpSigma) at every voxel on the wrong side of +-margin,
/// each sized to bring its voxel to 2 margin on its side, divided by the overlap of the bumps
/// around it so that neighbouring bumps do not add up to an overshoot. Returns how many
/// distinct voxels it moved; `moved` marks them.
void restoreConstraints(Volume& u, const std::vector<char>& inside, double margin, int steps, std::vector<char>& moved,
                        Interrupter* intr, double maxFix = HUGE_VAL)
{
    const glm::ivec3 d = u.d;
    const std::vector<double> k = gaussianKernel(kLabelBumpSigma, 3.0);
    const int r = int(k.size() / 2);
    const std::size_t sliceSize = std::size_t(d.x) * std::size_t(d.y);
    std::vector<char> mark(u.v.size(), 0);
    std::vector<std::vector<std::size_t>> perSlice(std::size_t(d.z));
    std::vector<std::size_t> bad;
    std::vector<double> amp;
    for (int step = 0; step < steps; ++step) {
        if (intr && intr->cancelled())
            throw BuildCancelled();
        // The voxels on the wrong side, in index order (per slice in parallel, then joined).
        parallelFor(d.z, [&](std::int64_t zb, std::int64_t ze) {
            for (std::int64_t z = zb; z < ze; ++z) {
                std::vector<std::size_t>& out = perSlice[std::size_t(z)];
                out.clear();
                for (std::size_t p = std::size_t(z) * sliceSize, e = p + sliceSize; p < e; ++p)
                    if ((inside[p] ? u.v[p] < margin : u.v[p] > -margin) && std::abs(u.v[p]) <= maxFix)
                        out.push_back(p);
            }
        });
        bad.clear();
        for (const auto& sl : perSlice)
            bad.insert(bad.end(), sl.begin(), sl.end());
        if (bad.empty())
            return;
        for (std::size_t p : bad)
            mark[p] = moved[p] = 1;
        amp.resize(bad.size());
        parallelFor(std::int64_t(bad.size()), [&](std::int64_t bb0, std::int64_t bb1) {
            for (std::int64_t b = bb0; b < bb1; ++b) {
                const std::size_t p = bad[std::size_t(b)];
                const int i = int(p % std::size_t(d.x)), j = int((p / std::size_t(d.x)) % std::size_t(d.y)), kk = int(p / sliceSize);
                double overlap = 0.0;
                for (int c = std::max(kk - r, 0); c <= std::min(kk + r, d.z - 1); ++c)
                    for (int bb = std::max(j - r, 0); bb <= std::min(j + r, d.y - 1); ++bb) {
                        const double wyz = k[std::size_t(bb - j + r)] * k[std::size_t(c - kk + r)];
                        const char* row = mark.data() + u.at(0, bb, c);
                        for (int a = std::max(i - r, 0); a <= std::min(i + r, d.x - 1); ++a)
                            if (row[a])
                                overlap += wyz * k[std::size_t(a - i + r)];
                    }
                // A voxel far on the wrong side (a part thinner than the smoothing) goes back as
                // far on its own side, halved, so that thin parts keep about their thickness
                // instead of shrinking onto their voxel centres; one near the isovalue just
                // crosses it.
                const double depth = std::max(2.0 * margin, 0.5 * std::abs(u.v[p]));
                const double target = inside[p] ? depth : -depth;
                amp[std::size_t(b)] = (target - u.v[p]) / overlap; // overlap >= k0 > 0 (the voxel itself)
            }
        }, nullptr, "", 64);
        for (std::size_t p : bad)
            mark[p] = 0;
        // The bumps, added in index order to every voxel (each thread owns whole z slices, so
        // the sums are the same whatever the threads), hence deterministic.
        parallelFor(d.z, [&](std::int64_t zb, std::int64_t ze) {
            const std::size_t first = std::size_t(std::lower_bound(bad.begin(), bad.end(), std::size_t(std::max<std::int64_t>(zb - r, 0)) * sliceSize) - bad.begin());
            for (std::size_t b = first; b < bad.size(); ++b) {
                const std::size_t p = bad[b];
                const int kk = int(p / sliceSize);
                if (kk - r >= ze)
                    break;
                const int i = int(p % std::size_t(d.x)), j = int((p / std::size_t(d.x)) % std::size_t(d.y));
                for (int c = std::max<int>(kk - r, int(zb)); c <= std::min<int>(kk + r, int(ze) - 1); ++c)
                    for (int bb = std::max(j - r, 0); bb <= std::min(j + r, d.y - 1); ++bb) {
                        const double wyz = amp[b] * k[std::size_t(bb - j + r)] * k[std::size_t(c - kk + r)];
                        double* row = u.v.data() + u.at(0, bb, c);
                        for (int a = std::max(i - r, 0); a <= std::min(i + r, d.x - 1); ++a)
                            row[a] += wyz * k[std::size_t(a - i + r)];
                    }
            }
        });
    }
}

/// Labels for one boundary: the smoothed, constrained signed indicator of `inside`, about -1
/// outside and +1 inside, > 0 exactly on the inside voxels.
Volume constrainedIndicator(const std::vector<char>& inside, const glm::ivec3& dims, Interrupter* intr, std::int64_t& moved)
{
    Volume u;
    u.d = dims;
    u.v.resize(inside.size());
    for (std::size_t p = 0; p < inside.size(); ++p)
        u.v[p] = inside[p] ? 1.0 : -1.0;
    std::vector<char> touched(inside.size(), 0);
    constexpr int kSteps = 12;
    for (int round = 0; round <= kLabelExtraRounds; ++round) {
        const double s = round == 0 ? kLabelSigma : kLabelSecondSigma;
        filterAll(u, gaussianKernel(s, 3.5), intr);
        compensateCurvature(u, 0.5 * s * s, 1.0, intr);
        restoreConstraints(u, inside, kLabelMargin, kSteps, touched, intr);
    }
    for (std::size_t p = 0; p < u.v.size(); ++p) {
        if (inside[p] && !(u.v[p] > 0.0)) {
            u.v[p] = kLabelMargin;
            touched[p] = 1;
        } else if (!inside[p] && !(u.v[p] < 0.0)) {
            u.v[p] = -kLabelMargin;
            touched[p] = 1;
        }
    }
    for (char t : touched)
        moved += t;
    return u;
}

/// With three or more values each boundary was restored on its own; where two boundaries come
/// near each other the tail of one indicator can push a voxel of the other across. Restores
/// each boundary again on the summed field (scaled so that the margin means the same), for
/// voxels that are less than half a step across, the lowest boundary last and then clamped. Where two values that are not neighbours
/// touch (0 next to 4) every boundary between them lies on the same voxel face, and keeping all
/// of them would need a cliff of several steps within one voxel, whose spline rings: there the
/// sum of the smooth indicators is kept, and the middle isovalues may put such a voxel across.
void restoreAllBoundaries(Volume& acc, const std::vector<float>& values, const std::vector<double>& levels, std::int64_t& moved)
{
    std::vector<char> touched(acc.v.size(), 0);
    // The lowest boundary last: it is the one that must not move (see the gate above).
    for (int pass = 0; pass < 1; ++pass)
        for (std::size_t j = levels.size() - 1; j-- > 0;) {
            const double cut = 0.5 * (levels[j] + levels[j + 1]), half = 0.5 * (levels[j + 1] - levels[j]);
            std::vector<char> inside(acc.v.size());
            for (std::size_t p = 0; p < inside.size(); ++p)
                inside[p] = values[p] > cut;
            for (double& v : acc.v)
                v = (v - cut) / half;
            restoreConstraints(acc, inside, kLabelMargin, 12, touched, nullptr, 0.5);
            for (double& v : acc.v)
                v = cut + half * v;
        }
    // What the bumps left on the wrong side of the lowest boundary is clamped onto its side.
    const double cut0 = 0.5 * (levels[0] + levels[1]), m0 = kLabelMargin * 0.5 * (levels[1] - levels[0]);
    for (std::size_t p = 0; p < acc.v.size(); ++p) {
        const bool in0 = values[p] > cut0;
        if (in0 ? acc.v[p] < cut0 + m0 : acc.v[p] > cut0 - m0) {
            acc.v[p] = in0 ? std::max(acc.v[p], cut0 + m0) : std::min(acc.v[p], cut0 - m0);
            touched[p] = 1;
        }
    }
    for (char t : touched)
        moved += t;
}

/// Labels: how much of the boundaries above one counts at its indicator value u (0 outside,
/// rising smoothly to 1 at u = kLabelGate).
double gate(double u)
{
    const double t = std::clamp(u / kLabelGate, 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

Volume toVolume(const SampledField& in)
{
    Volume a;
    a.d = in.grid.dims;
    a.v.assign(in.values.begin(), in.values.end());
    return a;
}

SampledField withValues(const SampledField& in, const Volume& a)
{
    SampledField out;
    out.grid = in.grid;
    out.description = in.description;
    out.values.resize(a.v.size());
    for (std::size_t p = 0; p < a.v.size(); ++p)
        out.values[p] = float(a.v[p]);
    return out;
}

} // namespace

const char* reconstructionName(Reconstruction r)
{
    switch (r) {
    case Reconstruction::Auto: return "auto";
    case Reconstruction::Interpolate: return "interpolate";
    case Reconstruction::Approximate: return "approximate";
    case Reconstruction::Smooth: return "smooth";
    case Reconstruction::Labels: return "labels";
    }
    return "auto";
}

void parseReconstruction(const std::string& text, ReconstructOptions& opt)
{
    const std::string t = toLowerAscii(text);
    const auto colon = t.find(':');
    const std::string name = t.substr(0, colon);
    if (name == "smooth") {
        opt.mode = Reconstruction::Smooth;
        if (colon != std::string::npos) {
            const std::string arg = t.substr(colon + 1);
            char* end = nullptr;
            const double s = std::strtod(arg.c_str(), &end);
            if (arg.empty() || end != arg.c_str() + arg.size() || !(s > 0.0) || s > kMaxSmoothing)
                throw InputError("reconstruction '" + text + "': the smoothing must be a number of voxels in (0, "
                                 + number(kMaxSmoothing) + "]");
            opt.smoothing = s;
        }
        return;
    }
    if (colon == std::string::npos) {
        for (Reconstruction r : {Reconstruction::Auto, Reconstruction::Interpolate, Reconstruction::Approximate, Reconstruction::Labels})
            if (name == reconstructionName(r)) {
                opt.mode = r;
                return;
            }
    }
    throw InputError("unknown reconstruction '" + text + "' (known: auto, interpolate, approximate, smooth, smooth:S, labels)");
}

std::string ReconstructReport::summary() const
{
    std::ostringstream os;
    os << reconstructionName(used);
    if (used == Reconstruction::Smooth)
        os << ":" << smoothing;
    std::vector<std::string> parts;
    if (label)
        parts.push_back("label " + number(*label) + " alone");
    if (used == Reconstruction::Labels && !levels.empty()) {
        std::ostringstream l;
        l << levels.size() << " value" << (levels.size() == 1 ? "" : "s") << ": ";
        for (std::size_t i = 0; i < levels.size() && i < 8; ++i)
            l << (i ? ", " : "") << levels[i];
        if (levels.size() > 8)
            l << ", ...";
        parts.push_back(l.str());
        if (constrainedVoxels >= 0)
            parts.push_back(std::to_string(constrainedVoxels) + " voxels constrained");
    }
    if (!reason.empty())
        parts.push_back(reason);
    if (!parts.empty()) {
        os << " (";
        for (std::size_t i = 0; i < parts.size(); ++i)
            os << (i ? "; " : "") << parts[i];
        os << ")";
    }
    return os.str();
}

std::optional<std::vector<double>> labelLevels(const std::vector<float>& values, int maxLevels, bool integersOnly)
{
    std::vector<double> levels;
    for (float f : values) {
        const double v = f;
        if (!std::isfinite(v) || (integersOnly && v != std::round(v)))
            return std::nullopt;
        if (std::find(levels.begin(), levels.end(), v) == levels.end()) {
            if (int(levels.size()) >= maxLevels)
                return std::nullopt;
            levels.push_back(v);
        }
    }
    std::sort(levels.begin(), levels.end());
    return levels;
}

SampledField reconstructSamples(const SampledField& in, Reconstruction mode, double smoothing, std::vector<double> levels,
                                Interrupter* intr, std::int64_t* constrained)
{
    if (intr)
        intr->progress("reconstruct", 0.0);
    std::int64_t moved = 0;
    SampledField out;
    switch (mode) {
    case Reconstruction::Auto:
    case Reconstruction::Interpolate:
        out = in;
        out.extendedValues.clear();
        break;
    case Reconstruction::Approximate: {
        Volume a = toVolume(in);
        filterAll(a, {1.0 / 8.0, 6.0 / 8.0, 1.0 / 8.0}, intr);
        out = withValues(in, a);
        break;
    }
    case Reconstruction::Smooth: {
        if (!(smoothing > 0.0) || smoothing > kMaxSmoothing)
            throw InputError("smoothing of " + number(smoothing) + " voxels is out of range (0, " + number(kMaxSmoothing) + "]");
        const glm::dvec2 range = in.valueRange();
        const double mid = 0.5 * (range.x + range.y), half = 0.5 * (range.y - range.x);
        if (!(half > 0.0)) {
            out = in;
            out.extendedValues.clear();
            break;
        }
        // Scaled to [-1, 1] so that the curvature step's regularisation means the same for 1e-30
        // and 1e30 data.
        Volume a = toVolume(in);
        for (double& v : a.v)
            v = (v - mid) / half;
        filterAll(a, gaussianKernel(smoothing, 3.5), intr);
        compensateCurvature(a, 0.5 * smoothing * smoothing, smoothing, intr);
        for (double& v : a.v)
            v = mid + half * v;
        out = withValues(in, a);
        break;
    }
    case Reconstruction::Labels: {
        if (levels.empty()) {
            auto found = labelLevels(in.values, kMaxLabelValues, false);
            if (!found)
                throw InputError(in.description + ": labels need a volume of at most " + std::to_string(kMaxLabelValues) + " distinct values");
            levels = *found;
        }
        // field = v_0 + step_0 s_0 + gate(u_0) sum_{j >= 1} step_j s_j, with s_j = (u_j + 1)/2
        // from boundary j's constrained indicator u_j. The boundaries above the lowest count
        // only where u_0 is clearly inside (gate: smoothstep of u_0 over [0, kLabelGate]): where
        // values that are not neighbours touch (0 next to 4) all boundaries lie on one voxel
        // face, and summing their smooth steps there would move the lowest (outermost)
        // isosurface out by a voxel; gated, it stays on its own boundary, and the ones above
        // give way inwards instead, by under a voxel.
        Volume acc;
        acc.d = in.grid.dims;
        acc.v.assign(in.values.size(), 0.0);
        for (std::size_t j = levels.size() - 1; j-- > 0;) {
            // The boundary between levels j and j+1: inside = values above their midpoint.
            const double cut = 0.5 * (levels[j] + levels[j + 1]), step = levels[j + 1] - levels[j];
            std::vector<char> inside(in.values.size());
            std::size_t count = 0;
            for (std::size_t p = 0; p < inside.size(); ++p)
                count += std::size_t(inside[p] = in.values[p] > cut);
            if (count == 0 || count == inside.size()) {
                const double sj = count ? 1.0 : 0.0;
                for (double& v : acc.v)
                    v = step * sj + (j == 0 ? sj : 1.0) * v;
                continue;
            }
            const Volume u = constrainedIndicator(inside, in.grid.dims, intr, moved);
            for (std::size_t p = 0; p < acc.v.size(); ++p)
                acc.v[p] = step * 0.5 * (u.v[p] + 1.0) + (j == 0 ? gate(u.v[p]) : 1.0) * acc.v[p];
            if (intr)
                intr->progress("reconstruct", double(levels.size() - 1 - j) / double(levels.size() - 1));
        }
        for (double& v : acc.v)
            v += levels.front();
        if (levels.size() > 2)
            restoreAllBoundaries(acc, in.values, levels, moved);
        out = withValues(in, acc);
        break;
    }
    }
    if (constrained)
        *constrained = moved;
    if (intr)
        intr->progress("reconstruct", 1.0);
    return out;
}

namespace {

/// The decision of reconstructInput, without the work: which reconstruction, why, the levels.
/// `src` is the volume the reconstruction applies to (the label indicator with opt.label).
void decide(const SampledField& src, const ReconstructOptions& opt, const std::string& name, ReconstructReport& rep)
{
    Reconstruction mode = opt.mode;
    if (opt.label) {
        rep.levels = {0.0, 1.0};
        if (mode == Reconstruction::Auto)
            mode = Reconstruction::Labels;
        rep.reason = "indicator of label " + number(*opt.label);
    } else if (mode == Reconstruction::Auto || mode == Reconstruction::Labels) {
        const std::int64_t voxels = src.grid.cellCount();
        auto lv = mode == Reconstruction::Auto ? labelLevels(src.values) : labelLevels(src.values, kMaxLabelValues, false);
        if (mode == Reconstruction::Labels) {
            if (!lv)
                throw InputError(name + ": labels need a volume of at most " + std::to_string(kMaxLabelValues)
                                 + " distinct values (a mask or a label map)");
            rep.reason = "as asked";
        } else if (voxels < kAutoLabelMinVoxels) {
            mode = Reconstruction::Interpolate;
            rep.reason = "fewer than 8^3 voxels";
        } else if (!lv) {
            mode = Reconstruction::Interpolate;
            rep.reason = "more than " + std::to_string(kAutoLabelMaxValues) + " distinct values, or values that are not integers";
        } else if (lv->size() < 2) {
            mode = Reconstruction::Interpolate;
            rep.reason = "a constant volume";
        } else {
            mode = Reconstruction::Labels;
            rep.reason = "label map: " + std::to_string(lv->size()) + " integer values";
        }
        if (lv && mode == Reconstruction::Labels)
            rep.levels = *lv;
    } else {
        rep.reason = "as asked";
    }
    rep.used = mode;
    if (mode == Reconstruction::Smooth)
        rep.smoothing = opt.smoothing;
    if (mode != Reconstruction::Labels)
        rep.levels.clear();
}

/// The indicator of label K (1 on it, 0 elsewhere); throws if K does not occur.
SampledField labelIndicator(const SampledField& vol, double K, const std::string& name)
{
    SampledField base;
    base.grid = vol.grid;
    base.description = vol.description;
    base.values.resize(vol.values.size());
    std::size_t hits = 0;
    for (std::size_t p = 0; p < base.values.size(); ++p) {
        const bool on = std::abs(double(vol.values[p]) - K) < 0.5;
        base.values[p] = on ? 1.0f : 0.0f;
        hits += on;
    }
    if (hits == 0) {
        std::string known;
        if (auto lv = labelLevels(vol.values, 32)) {
            for (std::size_t i = 0; i < lv->size(); ++i)
                known += (i ? ", " : "") + number((*lv)[i]);
            known = " (its values: " + known + ")";
        }
        throw InputError(name + ": label " + number(K) + " does not occur in the volume" + known);
    }
    return base;
}

} // namespace

FieldInput reconstructInput(const FieldInput& in, const ReconstructOptions& opt, ReconstructReport* report, Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    ReconstructReport rep;
    rep.requested = opt.mode;
    rep.label = opt.label;
    auto finish = [&](FieldInput result) {
        rep.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (report)
            *report = rep;
        return result;
    };
    if (opt.mode == Reconstruction::Smooth && (!(opt.smoothing > 0.0) || opt.smoothing > kMaxSmoothing))
        throw InputError("smoothing of " + number(opt.smoothing) + " voxels is out of range (0, " + number(kMaxSmoothing) + "]");
    if (!in.isVolume()) {
        if (opt.label)
            throw InputError(in.description + ": a label can only be chosen in a sampled volume (a label map)");
        rep.used = Reconstruction::Interpolate;
        rep.reason = "not a sampled volume";
        return finish(in);
    }
    // Auto on a block volume (OpenVDB) would have to read every block to count its values: it
    // keeps the volume as it is (VDB grids are level sets and fog volumes, rarely label maps).
    if (in.blocks && !in.volume && opt.mode == Reconstruction::Auto && !opt.label) {
        rep.used = Reconstruction::Interpolate;
        rep.reason = "block volume read as it is (ask for a reconstruction to smooth it)";
        return finish(in);
    }
    if (opt.mode == Reconstruction::Interpolate && !opt.label) {
        rep.used = Reconstruction::Interpolate;
        rep.reason = "as asked";
        return finish(in);
    }
    SampledField read;
    const SampledField* vol = in.volume.get();
    if (!vol) {
        read = readAllBlocks(*in.blocks, intr);
        vol = &read;
    }
    FieldInput out = in;
    out.blocks.reset();
    SampledField indicator;
    const SampledField* src = vol;
    if (opt.label) {
        indicator = labelIndicator(*vol, *opt.label, in.description);
        src = &indicator;
        out.defaultIsovalue = 0.5;
    }
    decide(*src, opt, in.description, rep);
    if (rep.used == Reconstruction::Interpolate && !opt.label)
        return finish(in);
    auto rec = std::make_shared<SampledField>(
        reconstructSamples(*src, rep.used, opt.smoothing, rep.levels, intr, &rep.constrainedVoxels));
    out.volume = rec;
    // A label map's default isovalue goes to the midpoint of the two values around the reader's
    // guess, where the smoothed boundary lies.
    const std::vector<double>& lv = rep.levels;
    if (rep.used == Reconstruction::Labels && !opt.label && lv.size() >= 2) {
        std::size_t j = 0;
        while (j + 2 < lv.size() && lv[j + 1] < out.defaultIsovalue)
            ++j;
        out.defaultIsovalue = 0.5 * (lv[j] + lv[j + 1]);
    }
    std::string tag = reconstructionName(rep.used);
    if (rep.used == Reconstruction::Smooth)
        tag += ":" + number(rep.smoothing);
    if (opt.label)
        tag = "label " + number(*opt.label) + ", " + tag;
    out.description = in.description + " [" + tag + "]";
    rec->description = out.description;
    return finish(out);
}

ReconstructReport planReconstruction(const FieldInput& in, const ReconstructOptions& opt)
{
    ReconstructReport rep;
    rep.constrainedVoxels = -1; // not run
    rep.requested = opt.mode;
    rep.label = opt.label;
    if (!in.volume) {
        // Sources, and block volumes that only an explicit request reads whole.
        if (!in.isVolume()) {
            rep.used = Reconstruction::Interpolate;
            rep.reason = "not a sampled volume";
        } else {
            rep.used = opt.mode == Reconstruction::Auto && !opt.label ? Reconstruction::Interpolate : opt.mode;
            rep.reason = "block volume";
        }
        return rep;
    }
    if (opt.mode == Reconstruction::Interpolate && !opt.label) {
        rep.used = Reconstruction::Interpolate;
        rep.reason = "as asked";
        return rep;
    }
    if (opt.label) {
        const SampledField ind = labelIndicator(*in.volume, *opt.label, in.description);
        decide(ind, opt, in.description, rep);
    } else {
        decide(*in.volume, opt, in.description, rep);
    }
    return rep;
}

} // namespace polyiso
