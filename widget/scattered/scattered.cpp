#include "scattered/scattered.h"

#include "scattered/ply.h"

#include "core/parallel.h"
#include "scattered/poisson.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <sstream>

namespace polyiso {

namespace {

std::string baseName(const std::string& path)
{
    const auto slash = path.find_last_of("/\\");
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

const char* dimensionWords(int dim)
{
    switch (dim) {
    case 0: return "coincide (a single point)";
    case 1: return "lie on one line";
    default: return "lie in one plane";
    }
}

} // namespace

bool isScatteredPath(const std::string& path)
{
    const auto slash = path.find_last_of("/\\");
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return false;
    const std::string ext = toLowerAscii(path.substr(dot + 1));
    for (const char* e : {"xyz", "pwn", "ply", "csv", "txt", "pts", "asc", "xyzn"})
        if (ext == e)
            return true;
    return false;
}

const char* methodName(ScatteredMethod m)
{
    switch (m) {
    case ScatteredMethod::Auto: return "auto";
    case ScatteredMethod::RbfWendland: return "wendland";
    case ScatteredMethod::RbfThinPlate: return "thin-plate";
    case ScatteredMethod::Mls: return "mls";
    case ScatteredMethod::PartitionOfUnity: return "pu";
    case ScatteredMethod::Poisson: return "poisson";
    }
    return "auto";
}

ScatteredMethod parseScatteredMethod(const std::string& name)
{
    const std::string n = toLowerAscii(name);
    if (n == "auto")
        return ScatteredMethod::Auto;
    if (n == "wendland" || n == "rbf-wendland" || n == "rbfwendland" || n == "csrbf")
        return ScatteredMethod::RbfWendland;
    if (n == "thin-plate" || n == "thinplate" || n == "rbf-thin-plate" || n == "rbfthinplate" || n == "polyharmonic")
        return ScatteredMethod::RbfThinPlate;
    if (n == "mls")
        return ScatteredMethod::Mls;
    if (n == "pu" || n == "mpu" || n == "partition-of-unity" || n == "partitionofunity")
        return ScatteredMethod::PartitionOfUnity;
    if (n == "poisson" || n == "cgal-poisson")
        return ScatteredMethod::Poisson;
    throw InputError("unknown scattered-data method '" + name + "' (known: auto, wendland, thin-plate, mls, pu, poisson)");
}

FitQuality measureOrientedFit(const FieldSource& fit, const PointSet& set, double tolerance)
{
    FitQuality q;
    q.tolerance = tolerance;
    const std::size_t n = set.size(), m = std::min<std::size_t>(n, 2000);
    if (m == 0)
        return q;
    std::vector<char> near(m), sign(m);
    parallelFor(std::int64_t(m), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t s = b; s < e; ++s) {
            const std::size_t i = std::size_t(s) * n / m;
            const glm::dvec3& p = set.positions[i];
            const glm::dvec3 d = 2.0 * tolerance * set.normals[i];
            near[std::size_t(s)] = std::abs(fit.value(p)) <= tolerance;
            sign[std::size_t(s)] = fit.value(p + d) > 0.0 && fit.value(p - d) < 0.0;
        }
    }, nullptr, "", 16);
    q.residual = double(std::count(near.begin(), near.end(), 1)) / double(m);
    q.signShare = double(std::count(sign.begin(), sign.end(), 1)) / double(m);
    return q;
}

FitQuality measureValueFit(const FieldSource& fit, const PointSet& set)
{
    FitQuality q;
    const std::size_t n = set.size(), m = std::min<std::size_t>(n, 2000);
    if (m == 0)
        return q;
    const auto mm = std::minmax_element(set.values.begin(), set.values.end());
    q.tolerance = 1e-3 * std::max(*mm.second - *mm.first, 1e-300);
    std::vector<char> ok(m);
    parallelFor(std::int64_t(m), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t s = b; s < e; ++s) {
            const std::size_t i = std::size_t(s) * n / m;
            ok[std::size_t(s)] = std::abs(fit.value(set.positions[i]) - set.values[i]) <= q.tolerance;
        }
    }, nullptr, "", 16);
    q.residual = double(std::count(ok.begin(), ok.end(), 1)) / double(m);
    return q;
}

std::shared_ptr<ScatteredSource> fitScattered(PointSet& set, const ScatteredOptions& opt, Interrupter* intr)
{
    const auto t0 = std::chrono::steady_clock::now();
    const std::string& src = set.source;
    set.validate();
    const bool oriented = set.kind == PointSet::Kind::Oriented;
    if (set.size() < kMinScatteredPoints)
        throw InputError(src + ": " + std::to_string(set.size()) + " point" + (set.size() == 1 ? "" : "s")
                         + " cannot define a 3D field (at least " + std::to_string(kMinScatteredPoints) + " are needed)");
    const Box3 tight = set.bounds();
    const double diag0 = tight.diagonal();
    std::ostringstream notes;
    const std::size_t merged = mergeDuplicates(set, opt.mergeDistance * diag0);
    if (merged > 0)
        notes << ", merged " << merged << " duplicate point" << (merged == 1 ? "" : "s");
    if (set.size() < kMinScatteredPoints)
        throw InputError(src + ": only " + std::to_string(set.size()) + " distinct point" + (set.size() == 1 ? "" : "s")
                         + " after merging duplicates; at least " + std::to_string(kMinScatteredPoints) + " are needed");
    const ShapeInfo shape = analyseShape(set.positions);
    if (!oriented && shape.dimension < 3)
        throw InputError(src + ": all " + std::to_string(set.size()) + " points " + dimensionWords(shape.dimension)
                         + ", so their values do not determine a 3D field");
    if (oriented && shape.dimension < 2)
        throw InputError(src + ": all " + std::to_string(set.size()) + " oriented points " + dimensionWords(shape.dimension)
                         + ", which does not determine a surface");

    // Domain: bounding box padded by the margin (of the largest extent, so flat sets get depth).
    const Box3 box = set.bounds();
    const glm::dvec3 ext = box.extent();
    const double largest = std::max({ext.x, ext.y, ext.z});
    const double margin = (opt.margin >= 0 ? opt.margin : (oriented ? 0.1 : 0.02)) * largest;
    Box3 domain;
    domain.lo = box.lo - glm::dvec3(margin);
    domain.hi = box.hi + glm::dvec3(margin);
    for (int a = 0; a < 3; ++a)
        if (!(domain.hi[a] > domain.lo[a])) { // zero margin and a flat axis
            domain.lo[a] -= 0.05 * largest;
            domain.hi[a] += 0.05 * largest;
        }
    const double diag = domain.diagonal();

    Constraints cons;
    if (oriented) {
        const OrientationCheck check = checkOrientation(set, 10);
        const bool reorient = opt.orientation == NormalOrientation::Reorient
            || (opt.orientation == NormalOrientation::Auto && check.opposedFraction() > 0.01);
        if (reorient) {
            const std::size_t flipped = orientNormals(set, 10, intr);
            const OrientationCheck after = checkOrientation(set, 10);
            notes << ", normals re-oriented (" << flipped << " flipped; opposed neighbour pairs "
                  << 100.0 * check.opposedFraction() << "% -> " << 100.0 * after.opposedFraction() << "%)";
        } else if (check.opposedFraction() > 0.01) {
            notes << ", warning: " << 100.0 * check.opposedFraction() << "% of neighbouring normals are opposed";
        }
        if (opt.orientation != NormalOrientation::Keep) {
            const GlobalOrientation global = repairGlobalOrientation(set, intr);
            if (global.flippedPatches > 0)
                notes << ", normals re-oriented globally (ray parity: " << global.summary << ")";
        }
        cons = implicitConstraints(set, opt.offSurface * diag0, intr);
    } else {
        cons = valueConstraints(set);
    }

    // Oriented points: the tolerance the fit is judged by (and PU subdivides to), world units.
    const double orientedTol = oriented ? (opt.tolerance > 0 ? opt.tolerance * diag
                                                             : std::max(1.5e-3 * diag, 1.5 * estimateSurfaceNoise(set.positions)))
                                        : 0.0;
    auto fitWith = [&](ScatteredMethod method) -> std::shared_ptr<ScatteredSource> {
        switch (method) {
        case ScatteredMethod::RbfThinPlate:
            return std::make_shared<ThinPlateRbf>(cons.positions, cons.values, intr);
        case ScatteredMethod::RbfWendland: {
            WendlandRbf::Options o;
            o.supportRadius = opt.supportRadius;
            if (opt.k > 0)
                o.neighbours = opt.k;
            o.tolerance = opt.tolerance > 0 ? opt.tolerance : 1e-12;
            if (oriented) {
                // A compactly supported correction needs a base that is signed correctly far
                // from the surface: the implicit MLS of the tangent planes.
                o.base = std::make_shared<MlsSource>(set.positions, set.normals, MlsSource::Options{}, nullptr);
            }
            return std::make_shared<WendlandRbf>(cons.positions, cons.values, o, intr);
        }
        case ScatteredMethod::Mls: {
            MlsSource::Options o;
            o.basis = opt.mlsBasis;
            o.weight = opt.mlsWeight;
            o.k = opt.k;
            o.robust = opt.robustMls;
            if (oriented)
                return std::make_shared<MlsSource>(set.positions, set.normals, o, intr);
            return std::make_shared<MlsSource>(cons.positions, cons.values, o, intr);
        }
        case ScatteredMethod::PartitionOfUnity:
        case ScatteredMethod::Auto: {
            PartitionOfUnity::Options o;
            o.minPoints = opt.k;
            double lo = cons.values[0], hi = cons.values[0];
            for (double v : cons.values) {
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
            if (oriented) {
                o.tolerance = orientedTol; // noisy scans must not be fitted down to their noise
                o.normals = &set.normals;
                o.surfacePoints = &set.positions;
            } else {
                o.tolerance = (opt.tolerance > 0 ? opt.tolerance : 1e-3) * std::max(hi - lo, 1e-300);
            }
            return std::make_shared<PartitionOfUnity>(cons.positions, cons.values, domain, o, intr);
        }
        case ScatteredMethod::Poisson:
            if (!oriented)
                throw InputError("Poisson reconstruction needs oriented points (x y z nx ny nz), not values");
            return std::make_shared<PoissonSource>(set.positions, set.normals, intr);
        }
        return nullptr;
    };

    std::shared_ptr<ScatteredSource> result;
    FitQuality quality;
    std::ostringstream autoNote;
    try {
        if (opt.method != ScatteredMethod::Auto) {
            result = fitWith(opt.method);
            quality = oriented ? measureOrientedFit(*result, set, orientedTol) : measureValueFit(*result, set);
            result->setStats([&] { FitStats st = result->stats(); st.method = methodName(opt.method); return st; }());
        } else if (!oriented) {
            const ScatteredMethod m =
                cons.positions.size() <= kAutoThinPlateMax ? ScatteredMethod::RbfThinPlate : ScatteredMethod::RbfWendland;
            result = fitWith(m);
            quality = measureValueFit(*result, set);
            FitStats st = result->stats();
            st.method = methodName(m);
            result->setStats(st);
        } else {
            // Oriented points: fit the candidates and keep the one whose own fit is best (the
            // share of points on the zero set within the tolerance and with the right sign
            // across their normal); ties (within 1%) go to the earlier, cheaper candidate.
            std::vector<ScatteredMethod> candidates{ScatteredMethod::Mls, ScatteredMethod::PartitionOfUnity};
            double best = -1.0;
            for (ScatteredMethod m : candidates) {
                std::shared_ptr<ScatteredSource> fit = fitWith(m);
                const FitQuality q = measureOrientedFit(*fit, set, orientedTol);
                autoNote << (autoNote.tellp() > 0 ? ", " : "") << methodName(m) << ' ' << std::llround(1000.0 * q.score()) / 10.0
                         << '%';
                if (q.score() > best + 0.01) {
                    best = q.score();
                    result = fit;
                    quality = q;
                    FitStats st = result->stats();
                    st.method = methodName(m);
                    result->setStats(st);
                }
                if (intr && intr->cancelled())
                    throw BuildCancelled();
            }
        }
        if (oriented && opt.band >= 0.0) {
            result->setDomain(domain); // the band's side grid covers it
            result = applyDataBand(result, set.positions, set.normals, opt.band, intr);
            const auto* banded = static_cast<const BandedSource*>(result.get());
            FitStats st = result->stats();
            st.parameters.emplace_back("band", banded->band());
            st.parameters.emplace_back("spacing", banded->spacing());
            result->setStats(st);
        }
    } catch (const InputError& e) {
        throw InputError(src + ": " + e.what());
    }
    {
        FitStats st = result->stats();
        st.residual = quality.residual;
        st.residualTolerance = quality.tolerance;
        if (oriented)
            st.parameters.emplace_back("sign_share", quality.signShare);
        st.parameters.emplace_back("tolerance", oriented ? orientedTol : quality.tolerance);
        if (opt.k > 0)
            st.parameters.emplace_back("neighbours", double(opt.k));
        result->setStats(st);
    }
    if (autoNote.tellp() > 0)
        notes << ", auto chose " << result->stats().method << " by fit quality (" << autoNote.str() << ")";
    notes << ", residual " << std::llround(1000.0 * quality.residual) / 10.0 << "% of points within " << quality.tolerance;
    result->setDomain(domain);
    double iso = 0.0;
    if (!oriented) {
        const auto mm = std::minmax_element(set.values.begin(), set.values.end());
        iso = 0.5 * (*mm.first + *mm.second);
    }
    result->setDefaultIsovalue(iso);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::ostringstream desc;
    desc << "scattered:" << baseName(src) << " (" << set.size() << (oriented ? " oriented points" : " points with values")
         << ", " << result->stats().detail << notes.str() << ", fit " << std::llround(ms) << " ms)";
    result->setDescription(desc.str());
    return result;
}

FieldInput openScattered(const std::string& path, const ScatteredOptions& opt, Interrupter* intr)
{
    if (intr)
        intr->progress("reading points", 0.0);
    PointSet set = readPointSet(path, opt.valueName);
    if (intr) {
        if (intr->cancelled())
            throw BuildCancelled();
        intr->progress("reading points", 1.0);
    }
    std::shared_ptr<ScatteredSource> src = fitScattered(set, opt, intr);
    FieldInput in;
    in.defaultIsovalue = src->defaultIsovalue();
    in.description = src->description();
    in.source = std::move(src);
    return in;
}

} // namespace polyiso
