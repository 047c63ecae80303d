// polyiso-bench-reconstruct: speed against error for every reconstruction of a sampled volume
// (core/reconstruct.h). The smoothing is a modelling choice, so its error against the
// samples is shown next to what it buys:
//   rec ms       time the reconstruction adds to the build (reading excluded)
//   build ms     prefilter + bounds of the dense grid afterwards
//   samples max/rms  |g - f| at the voxel centres against the samples, relative to their range
//   truth rms    |g - f_true| at 20000 random points, relative to the range (where a true field is known)
//   normal mean/p95  degrees between the spline's normal and the true one at the first hits of
//                orthographic rays along -z (the part of the surface facing them)
//   bias         mean signed distance of those hits to the true surface (voxels; < 0 = inside)
//   violations   inside voxels outside the isosurface and outside voxels inside it (masks)
// Datasets: voxelised analytic shapes at 64^3 (uint8 0/100 masks: sphere, rotated ellipsoid,
// torus, rounded box, a thin tilted plate), the hydrogen-like 3d_z2 density sampled at 64^3
// (a smooth float volume, where Auto must change nothing), and the shipped volumes ch2bet (MRI,
// iso 46) and liver_labels (label map, iso 0.5) without a true surface (hits, changed pixels).
// Usage: polyiso-bench-reconstruct [--quick] [--out DIR]   (writes reconstruct.md / .json there)
#include "common/options.h"
#include "core/analytic.h"
#include "core/build.h"
#include "core/reconstruct.h"
#include "sources/sources.h"

#include <QCoreApplication>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace polyiso;

namespace {

using Shape = std::function<double(const glm::dvec3&)>; // grid space, < 0 inside, ~ distance

double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

glm::dmat3 tiltInverse()
{
    const double a = 0.5, b = 0.7;
    const glm::dmat3 rz(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
    const glm::dmat3 rx(1, 0, 0, 0, std::cos(b), std::sin(b), 0, -std::sin(b), std::cos(b));
    return glm::transpose(rz * rx);
}

struct Dataset {
    std::string name;
    FieldInput input;
    double iso = 0.0;
    Shape truthSurface;                        ///< grid space; empty = no known surface
    std::function<double(const glm::dvec3&)> truthField; ///< world space; empty = none
    bool mask = false;                         ///< voxel constraints are counted
};

Dataset voxelised(const std::string& name, const Shape& f, int n = 64)
{
    auto v = std::make_shared<SampledField>();
    v->grid.dims = glm::ivec3(n);
    v->grid.box = Box3{glm::dvec3(0.0), glm::dvec3(n)};
    v->values.resize(std::size_t(n) * n * n);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                v->values[std::size_t(i) + std::size_t(n) * (std::size_t(j) + std::size_t(n) * k)] = f(glm::dvec3(i, j, k) + 0.5) < 0 ? 100.0f : 0.0f;
    v->description = name;
    Dataset d;
    d.name = name;
    d.input.volume = v;
    d.input.description = name;
    d.input.defaultIsovalue = 50.0;
    d.iso = 50.0;
    d.truthSurface = f;
    d.mask = true;
    return d;
}

std::vector<Dataset> datasets(bool quick)
{
    const glm::dmat3 R = tiltInverse();
    const glm::dvec3 c(32.3, 31.8, 32.1);
    std::vector<Dataset> out;
    out.push_back(voxelised("sphere R=20.3", [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(32.0)) - 20.3; }));
    out.push_back(voxelised("ellipsoid (rotated)", [=](const glm::dvec3& p) {
        return (glm::length(R * (p - c) / glm::dvec3(24, 15, 10)) - 1.0) * 14.0;
    }));
    if (!quick) {
        out.push_back(voxelised("torus (rotated)", [=](const glm::dvec3& p) {
            const glm::dvec3 q = R * (p - c);
            return glm::length(glm::dvec2(glm::length(glm::dvec2(q.x, q.y)) - 17.0, q.z)) - 7.0;
        }));
        out.push_back(voxelised("rounded box (rotated)", [=](const glm::dvec3& p) {
            return glm::length(glm::max(glm::abs(R * (p - c)) - glm::dvec3(14, 10, 8), 0.0)) - 5.0;
        }));
        out.push_back(voxelised("thin plate 1.1 voxels", [=](const glm::dvec3& p) {
            const glm::dvec3 q = R * (p - c);
            return std::max(std::abs(q.z) - 0.55, glm::length(glm::dvec2(q.x, q.y)) - 24.0);
        }));
    }
    {
        // A smooth float volume: Auto leaves it as it is.
        std::shared_ptr<const FieldSource> h(makeAnalytic("hydrogen"));
        Dataset d;
        d.name = "hydrogen 3d_z2 64^3 float";
        d.input.volume = std::make_shared<SampledField>(sampleSource(*h, GridSpec::fromLongestAxis(h->domain(), 64)));
        d.input.description = d.name;
        d.iso = h->defaultIsovalue();
        d.input.defaultIsovalue = d.iso;
        d.truthField = [h](const glm::dvec3& p) { return h->value(p); };
        out.push_back(d);
    }
    if (!quick) {
        for (const auto& [file, iso] : {std::pair<const char*, double>{"ch2bet.nii.gz", 46.0}, {"liver_labels.nrrd", 0.5}}) {
            Dataset d;
            d.name = file;
            d.input = openSource(std::string(POLYISO_SOURCE_DIR) + "/tests/data/volumes/" + file);
            d.iso = iso;
            d.mask = std::string(file).find("labels") != std::string::npos;
            out.push_back(d);
        }
    }
    return out;
}

struct Row {
    std::string dataset, recon, summary;
    double recMs = 0, buildMs = 0, sampleMax = 0, sampleRms = 0, truthRms = -1;
    double normalMean = -1, normalP95 = -1, bias = 0;
    std::int64_t hits = 0, changed = -1, violations = -1;
};

/// First crossings of orthographic rays along -z (grid space, 96x96 rays over the x-y extent):
/// hit flags, positions and normals.
struct Hits {
    std::vector<char> hit;
    std::vector<glm::dvec3> pos, normal;
};
Hits castRays(const CoefficientGrid& g, double iso)
{
    const glm::ivec3 d = g.dims();
    constexpr int kRays = 96;
    Hits h;
    h.hit.assign(kRays * kRays, 0);
    h.pos.assign(kRays * kRays, glm::dvec3(0.0));
    h.normal = h.pos;
    for (int b = 0; b < kRays; ++b)
        for (int a = 0; a < kRays; ++a) {
            const double x = d.x * (a + 0.5) / kRays, y = d.y * (b + 0.5) / kRays;
            double z0 = d.z - 1e-3;
            const double s0 = g.evalGS({x, y, z0}) - iso;
            const double sign = s0 < 0 ? 1.0 : -1.0; // crossing from the side the ray starts on
            for (double z1 = z0 - 0.05; z1 > 1e-3; z1 -= 0.05) {
                if (sign * (g.evalGS({x, y, z1}) - iso) >= 0) {
                    double lo = z1, hi = z0;
                    while (hi - lo > 1e-9) {
                        const double m = 0.5 * (lo + hi);
                        (sign * (g.evalGS({x, y, m}) - iso) >= 0 ? lo : hi) = m;
                    }
                    const std::size_t i = std::size_t(a + kRays * b);
                    h.hit[i] = 1;
                    h.pos[i] = glm::dvec3(x, y, 0.5 * (lo + hi));
                    h.normal[i] = glm::normalize(g.gradGS(h.pos[i]));
                    break;
                }
                z0 = z1;
            }
        }
    return h;
}

Row measure(const Dataset& ds, const std::string& recon, const Hits* reference)
{
    Row r;
    r.dataset = ds.name;
    r.recon = recon;
    ReconstructOptions o;
    parseReconstruction(recon, o);
    ReconstructReport rep;
    const FieldInput in = reconstructInput(ds.input, o, &rep);
    r.recMs = rep.ms;
    r.summary = rep.summary();
    auto t0 = std::chrono::steady_clock::now();
    const BuiltGrid built = buildGrid(in, {});
    r.buildMs = msSince(t0);
    const CoefficientGrid& g = *built.grid;
    const SampledField& s = *ds.input.volume;
    const glm::dvec2 range = s.valueRange();
    const double span = std::max(range.y - range.x, 1e-300);
    const glm::ivec3 d = s.grid.dims;
    double sum2 = 0.0;
    std::int64_t bad = 0;
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i) {
                const double f = s.at(i, j, k), v = g.evalGS(glm::dvec3(i, j, k) + 0.5);
                r.sampleMax = std::max(r.sampleMax, std::abs(v - f) / span);
                sum2 += (v - f) * (v - f);
                if (ds.mask)
                    bad += f > ds.iso ? !(v > ds.iso) : !(v < ds.iso);
            }
    r.sampleRms = std::sqrt(sum2 / double(s.grid.cellCount())) / span;
    if (ds.mask)
        r.violations = bad;
    if (ds.truthField) {
        std::mt19937 rng(1);
        double e2 = 0.0;
        const Box3 box = s.grid.box;
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int q = 0; q < 20000; ++q) {
            const glm::dvec3 p = box.lo + glm::dvec3(u(rng), u(rng), u(rng)) * box.extent();
            const double e = g.evalWS(p) - ds.truthField(p);
            e2 += e * e;
        }
        r.truthRms = std::sqrt(e2 / 20000.0) / span;
    }
    const Hits h = castRays(g, ds.iso);
    std::vector<double> angles;
    double biasSum = 0.0;
    for (std::size_t i = 0; i < h.hit.size(); ++i) {
        if (!h.hit[i])
            continue;
        ++r.hits;
        const glm::dvec3 p = h.pos[i];
        glm::dvec3 truth(0.0);
        double dist = 0.0;
        if (ds.truthSurface) {
            for (int a = 0; a < 3; ++a) {
                glm::dvec3 e(0.0);
                e[a] = 1e-4;
                truth[a] = (ds.truthSurface(p + e) - ds.truthSurface(p - e)) / 2e-4;
            }
            dist = ds.truthSurface(p) / glm::length(truth);
        } else if (ds.truthField) {
            const GridSpec& gs = s.grid;
            const glm::dvec3 w = gs.gridToWorld(p), cell = gs.cellSizeWS();
            for (int a = 0; a < 3; ++a) {
                glm::dvec3 e(0.0);
                e[a] = 1e-4 * cell[a];
                truth[a] = (ds.truthField(w + e) - ds.truthField(w - e)) / 2e-4; // per grid unit
            }
            dist = (ds.truthField(w) - ds.iso) / glm::length(truth);
        } else {
            continue;
        }
        truth = glm::normalize(truth);
        if (std::abs(truth.z) <= 0.2)
            continue;
        angles.push_back(glm::degrees(std::acos(std::min(1.0, std::abs(glm::dot(truth, h.normal[i]))))));
        biasSum += ds.truthSurface ? dist : 0.0;
    }
    if (!angles.empty()) {
        double sum = 0.0;
        for (double a : angles)
            sum += a;
        r.normalMean = sum / double(angles.size());
        std::sort(angles.begin(), angles.end());
        r.normalP95 = angles[std::size_t(0.95 * double(angles.size() - 1))];
        r.bias = biasSum / double(angles.size());
    }
    if (reference) {
        r.changed = 0;
        for (std::size_t i = 0; i < h.hit.size(); ++i)
            r.changed += h.hit[i] != reference->hit[i]
                || (h.hit[i] && std::abs(h.pos[i].z - reference->pos[i].z) > 0.5); // half a voxel
    }
    return r;
}

QString fmt(double v, int prec = 3) { return v < 0 ? QStringLiteral("—") : QString::number(v, 'g', prec); }

struct Options {
    bool quick = false;
    QString out; ///< empty: the table on stdout only
};

Options parseOptions(const QCoreApplication& app)
{
    QCommandLineParser p;
    p.setApplicationDescription(QStringLiteral("Every reconstruction of a sampled volume: speed against error (CPU only)."));
    p.addHelpOption();
    const QCommandLineOption quick(QStringLiteral("quick"), QStringLiteral("the small datasets only"));
    const QCommandLineOption out(QStringLiteral("out"), QStringLiteral("also write reconstruct.md and reconstruct.json into DIR"), QStringLiteral("DIR"));
    p.addOptions({quick, out});
    tool::parseCommandLine(p, app.arguments());
    if (!p.positionalArguments().isEmpty())
        throw tool::UsageError("unexpected argument '" + p.positionalArguments().front().toStdString() + "' (try --help)");
    return Options{p.isSet(quick), p.value(out)};
}

int run(const Options& o)
{
    const bool quick = o.quick;
    const QString& out = o.out;
    {
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<Row> rows;
        for (const Dataset& ds : datasets(quick)) {
            std::vector<std::string> recons = {"interpolate", "approximate", "smooth:1", "smooth:2", "auto"};
            if (ds.mask)
                recons.push_back("labels");
            Hits ref;
            {
                const BuiltGrid b = buildGrid(ds.input, {});
                ref = castRays(*b.grid, ds.iso);
            }
            for (const std::string& rc : recons) {
                rows.push_back(measure(ds, rc, &ref));
                const Row& r = rows.back();
                std::fprintf(stderr, "%-26s %-12s rec %7.1f ms  normal %6s / %6s  bias %+.3f  viol %lld\n", r.dataset.c_str(), rc.c_str(), r.recMs,
                             qPrintable(fmt(r.normalMean)), qPrintable(fmt(r.normalP95)), r.bias, (long long)r.violations);
            }
        }
        QString md;
        md += "# Reconstructions: speed against error\n\n";
        md += "Made by `polyiso-bench-reconstruct" + QString(quick ? " --quick" : "") + "` (CPU only, " + QString::number(msSince(t0) / 1000.0, 'f', 0)
            + " s). The smoothing is a modelling choice: its distance to the samples is shown, not hidden. "
              "Normal errors and bias are measured against the true surface at the first hits of 96x96 orthographic rays "
              "along -z (the part facing them); *changed* counts rays whose hit appears, vanishes or moves by more than half "
              "a voxel against the interpolating spline of the same samples; *violations* counts mask voxels on the wrong "
              "side of the isosurface. Times are on this shared 2-core machine; compare within a dataset.\n\n";
        md += "| dataset | reconstruction | rec ms | build ms | vs samples max / rms | vs true field rms | normal mean / p95 (deg) | bias (voxels) | changed rays | violations |\n";
        md += "|---|---|---|---|---|---|---|---|---|---|\n";
        QJsonArray jr;
        for (const Row& r : rows) {
            md += QString("| %1 | %2 | %3 | %4 | %5 / %6 | %7 | %8 / %9 | %10 | %11 | %12 |\n")
                      .arg(QString::fromStdString(r.dataset), QString::fromStdString(r.recon == "auto" ? "auto → " + r.summary.substr(0, r.summary.find(' ')) : r.recon))
                      .arg(r.recMs, 0, 'f', 1)
                      .arg(r.buildMs, 0, 'f', 1)
                      .arg(fmt(r.sampleMax), fmt(r.sampleRms), fmt(r.truthRms), fmt(r.normalMean), fmt(r.normalP95))
                      .arg(r.normalMean < 0 || !(r.dataset.find("hydrogen") == std::string::npos) ? QStringLiteral("—") : QString::number(r.bias, 'f', 3))
                      .arg(r.changed)
                      .arg(r.violations < 0 ? QStringLiteral("—") : QString::number(r.violations));
            jr.append(QJsonObject{{"dataset", QString::fromStdString(r.dataset)}, {"reconstruction", QString::fromStdString(r.recon)},
                                  {"summary", QString::fromStdString(r.summary)}, {"reconstruct_ms", r.recMs}, {"build_ms", r.buildMs},
                                  {"sample_error_max", r.sampleMax}, {"sample_error_rms", r.sampleRms}, {"truth_error_rms", r.truthRms},
                                  {"normal_mean_deg", r.normalMean}, {"normal_p95_deg", r.normalP95}, {"bias_voxels", r.bias},
                                  {"hits", double(r.hits)}, {"changed_rays", double(r.changed)}, {"violations", double(r.violations)}});
        }
        std::fputs(qPrintable(md), stdout);
        if (!out.isEmpty()) {
            QFile m(out + "/reconstruct.md"), j(out + "/reconstruct.json");
            if (!m.open(QIODevice::WriteOnly) || !j.open(QIODevice::WriteOnly))
                throw std::runtime_error("cannot write into " + out.toStdString());
            m.write(md.toUtf8());
            j.write(QJsonDocument(QJsonObject{{"rows", jr}, {"quick", quick}}).toJson());
        }
    }
    return 0;
}

} // namespace

int main(int argc, char** argv)
{
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("polyiso-bench-reconstruct"));
    return tool::runTool("polyiso-bench-reconstruct", [&] { return run(parseOptions(app)); });
}
