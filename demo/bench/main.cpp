// polyiso-bench: speed against error. For every dataset x grid size N x camera view x GL mode
// (Exact, PaperMarch with Mmax 100 and 200) it measures build time, GPU bytes, the median frame
// time over K frames, the field error against the exact field (analytic and point-cloud
// inputs) and the image error against the double-precision CPU reference tracer; then the cost
// of an isovalue change (no rebuild) over a sweep of isovalues. Writes results.json
// (docs/bench/schema.md), results.md, summary.md (README's section) and plot.png into --out. Runs headless through OSMesa.
//
// Timing: the modes of one row are interleaved frame by frame (warm-up round excluded), so that
// the load of a shared machine falls on all modes alike; compare modes by their ratios.
#include "bench.h"
#include "common/offscreen.h"
#include "common/options.h"

#include "core/build.h"
#include "core/parallel.h"
#include "gl/offscreencontext.h"
#include "gl/renderer.h"
#include "sources/sources.h"

#include <QCommandLineParser>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QGuiApplication>
#include <QJsonArray>
#include <QJsonDocument>
#include <QTextStream>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>

using namespace polyiso;
using namespace polyiso::bench;

namespace {

using tool::parseInteger;
using tool::UsageError;

struct Options {
    QString preset = QStringLiteral("full");
    QStringList datasets;
    std::vector<int> grids;
    std::vector<ModeSpec> modes;
    std::vector<ViewSpec> views;
    int frames = 5;
    int width = 512, height = 512;
    int isoCount = 20;
    int isoGrid = 128;
    QStringList isoDatasets; // empty = every dataset
    std::int64_t fieldSamples = 1000000;
    std::int64_t pointFieldSamples = 100000; // point-cloud implicits are costly to evaluate
    std::int64_t memoryLimit = std::int64_t(8) << 30;
    QString out = QStringLiteral(".");
    QString summaryLinkPrefix = QStringLiteral("docs/bench/"); // summary.md is read from the repository root (README)
    bool reportOnly = false;
};

const std::vector<ViewSpec>& knownViews()
{
    // Orbit views relative to each dataset's box: the polyiso-render default, a head-on view
    // (rays parallel to cell faces), and a close wide-angle view with many grazing rays.
    static const std::vector<ViewSpec> v = {
        {"oblique", 30.0, 20.0, 1.6, 30.0},
        {"front", 0.0, 0.0, 1.6, 30.0},
        {"close", 60.0, 45.0, 0.75, 50.0},
    };
    return v;
}

QStringList defaultDatasets()
{
    const QString data = QStringLiteral(POLYISO_SOURCE_DIR "/tests/data");
    return {QStringLiteral("analytic:hydrogen"), QStringLiteral("analytic:marschner-lobb"), QStringLiteral("analytic:thin-shell"),
            data + QStringLiteral("/volumes/ch2bet.nii.gz"), data + QStringLiteral("/points/kitten.xyz")};
}

QStringList splitList(const QString& s, const char* what)
{
    QStringList parts = s.split(QLatin1Char(','), Qt::SkipEmptyParts);
    for (QString& p : parts)
        p = p.trimmed();
    if (parts.isEmpty())
        throw UsageError(std::string("empty ") + what);
    return parts;
}

ModeSpec parseMode(const QString& m)
{
    if (m == QLatin1String("exact"))
        return {false, 0};
    bool ok = false;
    const int steps = m.mid(5).toInt(&ok);
    if (m.startsWith(QLatin1String("paper")) && ok && steps >= 1 && steps <= 100000)
        return {true, steps};
    throw UsageError("bad --modes entry '" + m.toStdString() + "' (expected exact or paperM with M in [1, 100000], e.g. paper100)");
}

Options parseOptions(const QCoreApplication& app)
{
    QCommandLineParser p;
    p.setApplicationDescription(QStringLiteral(
        "Speed against error: frame time, build time and GPU bytes of PolyIso's Exact mode and the paper's\n"
        "fixed-step march, next to the field error and the image error against the CPU reference tracer.\n"
        "Writes results.json, results.md and plot.png into --out."));
    p.addHelpOption();
    const QCommandLineOption quick(QStringLiteral("quick"), QStringLiteral("the quick preset (under 3 minutes on 2 idle cores): 160x160, N 16..128, the oblique view, isovalue sweep on hydrogen at N=64; other options override it"));
    const QCommandLineOption datasets(QStringLiteral("datasets"), QStringLiteral("comma-separated inputs: analytic:NAME or files (default: hydrogen, marschner-lobb, thin-shell, ch2bet MRI, kitten points)"), QStringLiteral("LIST"));
    const QCommandLineOption grids(QStringLiteral("grids"), QStringLiteral("cells along the longest axis (default 16,32,64,128,256)"), QStringLiteral("N,..."));
    const QCommandLineOption modes(QStringLiteral("modes"), QStringLiteral("exact and paperM (Mmax = M) (default exact,paper100,paper200)"), QStringLiteral("LIST"));
    const QCommandLineOption views(QStringLiteral("views"), QStringLiteral("camera views: oblique, front, close (default all three)"), QStringLiteral("LIST"));
    const QCommandLineOption frames(QStringLiteral("frames"), QStringLiteral("timed frames per mode after one warm-up frame (default 5)"), QStringLiteral("K"));
    const QCommandLineOption size(QStringLiteral("size"), QStringLiteral("frame size (default 512x512, as in the paper)"), QStringLiteral("WxH"));
    const QCommandLineOption isoCount(QStringLiteral("iso-sweep"), QStringLiteral("isovalues of the isovalue-change sweep (default 20; 0 = none)"), QStringLiteral("COUNT"));
    const QCommandLineOption isoGrid(QStringLiteral("iso-grid"), QStringLiteral("the N at which the sweep runs (default 128, or the largest N measured below it)"), QStringLiteral("N"));
    const QCommandLineOption isoDatasets(QStringLiteral("iso-datasets"), QStringLiteral("datasets (as given to --datasets) that get the isovalue sweep (default: all)"), QStringLiteral("LIST"));
    const QCommandLineOption reportOnly(QStringLiteral("report-only"), QStringLiteral("measure nothing: rewrite results.md, summary.md and plot.png from --out's results.json"));
    const QCommandLineOption fieldSamples(QStringLiteral("field-samples"), QStringLiteral("random points for the field error (default 1000000; point clouds: a tenth)"), QStringLiteral("M"));
    const QCommandLineOption memLimit(QStringLiteral("memory-limit"), QStringLiteral("skip grids whose build needs more host memory (default 8 GiB)"), QStringLiteral("BYTES"));
    const QCommandLineOption out(QStringLiteral("out"), QStringLiteral("output folder (default: the current one)"), QStringLiteral("DIR"));
    const QCommandLineOption link(QStringLiteral("summary-links"), QStringLiteral("prefix of the links in summary.md (default docs/bench/, for README.md)"), QStringLiteral("PREFIX"));
    p.addOptions({quick, datasets, grids, modes, views, frames, size, isoCount, isoGrid, isoDatasets, fieldSamples, memLimit, out, link, reportOnly});
    tool::parseCommandLine(p, app.arguments());
    if (!p.positionalArguments().isEmpty())
        throw UsageError("unexpected argument '" + p.positionalArguments().front().toStdString() + "' (try --help)");

    Options o;
    o.datasets = defaultDatasets();
    o.grids = {16, 32, 64, 128, 256};
    o.modes = {{false, 0}, {true, 100}, {true, 200}};
    o.views = knownViews();
    if (p.isSet(quick)) {
        o.preset = QStringLiteral("quick");
        o.grids = {16, 32, 64, 128};
        o.views = {knownViews()[0]};
        o.width = o.height = 160;
        o.isoGrid = 64;
        o.isoDatasets = {QStringLiteral("analytic:hydrogen")};
        o.fieldSamples = 200000;
        o.pointFieldSamples = 20000;
    }
    if (p.isSet(datasets))
        o.datasets = splitList(p.value(datasets), "--datasets");
    if (p.isSet(grids)) {
        o.grids.clear();
        for (const QString& g : splitList(p.value(grids), "--grids"))
            o.grids.push_back(int(parseInteger(g, "--grids entry", 2, kMaxCellsPerAxis)));
    }
    if (p.isSet(modes)) {
        o.modes.clear();
        for (const QString& m : splitList(p.value(modes), "--modes"))
            o.modes.push_back(parseMode(m));
    }
    if (p.isSet(views)) {
        o.views.clear();
        for (const QString& v : splitList(p.value(views), "--views")) {
            bool found = false;
            for (const ViewSpec& k : knownViews())
                if (v.toStdString() == k.name) {
                    o.views.push_back(k);
                    found = true;
                }
            if (!found)
                throw UsageError("bad --views entry '" + v.toStdString() + "' (expected oblique, front or close)");
        }
    }
    if (p.isSet(frames))
        o.frames = int(parseInteger(p.value(frames), "--frames", 1, 1000));
    if (p.isSet(size)) {
        const tool::FrameSize wh = tool::parseSize(p.value(size), "--size", 8, 8192);
        o.width = wh.width;
        o.height = wh.height;
    }
    if (p.isSet(isoCount))
        o.isoCount = int(parseInteger(p.value(isoCount), "--iso-sweep", 0, 1000));
    if (p.isSet(isoGrid))
        o.isoGrid = int(parseInteger(p.value(isoGrid), "--iso-grid", 2, kMaxCellsPerAxis));
    if (p.isSet(isoDatasets))
        o.isoDatasets = splitList(p.value(isoDatasets), "--iso-datasets");
    o.reportOnly = p.isSet(reportOnly);
    if (p.isSet(fieldSamples)) {
        o.fieldSamples = parseInteger(p.value(fieldSamples), "--field-samples", 1, 100000000);
        o.pointFieldSamples = std::max<std::int64_t>(1, o.fieldSamples / 10);
    }
    if (p.isSet(memLimit))
        o.memoryLimit = parseInteger(p.value(memLimit), "--memory-limit", 1, std::int64_t(1) << 50);
    if (p.isSet(out))
        o.out = p.value(out);
    if (p.isSet(link))
        o.summaryLinkPrefix = p.value(link);
    return o;
}

double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

QString cpuModel()
{
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("model name", 0) == 0) {
            const auto c = line.find(':');
            if (c != std::string::npos)
                return QString::fromStdString(line.substr(c + 1)).trimmed();
        }
    return QStringLiteral("unknown");
}

QJsonArray loadAverage()
{
    double l[3] = {0, 0, 0};
    if (getloadavg(l, 3) != 3)
        return {};
    return QJsonArray{l[0], l[1], l[2]};
}

struct Dataset {
    QString spec, name, kind; // kind: analytic, volume, points
    FieldInput input;
    double openMs = 0.0;
};

QString datasetName(const QString& spec)
{
    if (spec.startsWith(QLatin1String("analytic:")) || spec.startsWith(QLatin1String("expr:")))
        return spec;
    return QFileInfo(spec.section(QLatin1Char('|'), -1)).fileName();
}

QJsonValue numberOrNull(const std::optional<double>& v) { return v ? QJsonValue(*v) : QJsonValue(QJsonValue::Null); }

struct ModeFrames {
    std::vector<double> ms;
    RenderImage image;
};

/// Renders the modes of one row interleaved: a warm-up round (read back, untimed), then
/// `frames` timed rounds. Throws on a GL failure.
std::vector<ModeFrames> timeModes(gl::Renderer& r, gl::FrameParams fp, const std::vector<ModeSpec>& modes, int frames)
{
    std::vector<ModeFrames> res(modes.size());
    for (int round = 0; round <= frames; ++round)
        for (std::size_t m = 0; m < modes.size(); ++m) {
            fp.mode = modes[m].paper ? gl::RenderMode::PaperMarch : gl::RenderMode::Exact;
            fp.maxSteps = modes[m].paper ? modes[m].maxSteps : 100;
            const auto t0 = std::chrono::steady_clock::now();
            if (!r.draw(fp))
                throw std::runtime_error(modes[m].label() + " frame failed: " + r.errorString());
            r.finish();
            const double ms = msSince(t0);
            if (round == 0) {
                if (!r.readback(res[m].image))
                    throw std::runtime_error("readback failed: " + r.errorString());
            } else {
                res[m].ms.push_back(ms);
            }
        }
    return res;
}

void writeOutputs(const Results& res, const Options& o, bool withJson);

/// --report-only: the tables and the plot again from a stored results.json.
int rewriteReport(const Options& o)
{
    const QString path = QDir(o.out).absoluteFilePath(QStringLiteral("results.json"));
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        throw InputError("cannot read " + path.toStdString() + ": " + f.errorString().toStdString());
    QJsonParseError pe;
    const QJsonObject j = QJsonDocument::fromJson(f.readAll(), &pe).object();
    if (pe.error != QJsonParseError::NoError || j.value(QLatin1String("schema")).toString() != QLatin1String("polyiso-bench/1"))
        throw InputError(path.toStdString() + " is not a polyiso-bench/1 results file" +
                         (pe.error != QJsonParseError::NoError ? " (" + pe.errorString().toStdString() + ")" : std::string()));
    Results res;
    res.machine = j.value(QLatin1String("machine")).toObject();
    res.settings = j.value(QLatin1String("settings")).toObject();
    res.wallSeconds = j.value(QLatin1String("wall_s")).toDouble();
    res.cpuSeconds = j.value(QLatin1String("cpu_s")).toDouble();
    for (const QJsonValue& v : j.value(QLatin1String("rows")).toArray())
        res.rows.push_back(v.toObject());
    for (const QJsonValue& v : j.value(QLatin1String("iso_sweep")).toArray())
        res.isoSweep.push_back(v.toObject());
    for (const QJsonValue& v : j.value(QLatin1String("skipped")).toArray())
        res.skipped.push_back(v.toObject());
    if (res.rows.empty())
        throw InputError(path.toStdString() + " has no rows");
    writeOutputs(res, o, false);
    return 0;
}

int run(const Options& o)
{
    if (o.reportOnly)
        return rewriteReport(o);
    const auto tRun = std::chrono::steady_clock::now();
    if (!QDir().mkpath(o.out))
        throw UsageError("cannot create the output folder '" + o.out.toStdString() + "'");
    Results res;
    res.machine[QStringLiteral("cpu")] = cpuModel();
    res.machine[QStringLiteral("hardware_threads")] = int(std::thread::hardware_concurrency());
    res.machine[QStringLiteral("core_threads")] = workerCount();
    res.machine[QStringLiteral("load_average_start")] = loadAverage();
    res.machine[QStringLiteral("date")] = QDateTime::currentDateTimeUtc().toString(Qt::ISODate);
    res.machine[QStringLiteral("qt")] = QString::fromLatin1(qVersion());
    res.machine[QStringLiteral("llvmpipe_threads")] = qEnvironmentVariable("LP_NUM_THREADS", QStringLiteral("default"));

    QJsonObject s;
    s[QStringLiteral("preset")] = o.preset;
    s[QStringLiteral("datasets")] = QJsonArray::fromStringList(o.datasets);
    QJsonArray ga, ma, va;
    for (int g : o.grids)
        ga.append(g);
    for (const ModeSpec& m : o.modes)
        ma.append(QString::fromStdString(m.label()));
    for (const ViewSpec& v : o.views)
        va.append(QJsonObject{{QStringLiteral("name"), QString::fromStdString(v.name)}, {QStringLiteral("azimuth_deg"), v.azimuthDeg},
                              {QStringLiteral("elevation_deg"), v.elevationDeg}, {QStringLiteral("distance_diagonals"), v.distanceDiagonals},
                              {QStringLiteral("fov_y_deg"), v.fovYDeg}});
    s[QStringLiteral("grids")] = ga;
    s[QStringLiteral("modes")] = ma;
    s[QStringLiteral("views")] = va;
    s[QStringLiteral("frames")] = o.frames;
    s[QStringLiteral("size")] = QJsonArray{o.width, o.height};
    s[QStringLiteral("iso_sweep_count")] = o.isoCount;
    s[QStringLiteral("field_samples")] = double(o.fieldSamples);
    s[QStringLiteral("point_field_samples")] = double(o.pointFieldSamples);
    res.settings = s;

    // Open every input first, so that a bad file stops the run before anything is measured.
    std::vector<Dataset> data;
    for (const QString& spec : o.datasets) {
        Dataset d;
        d.spec = spec;
        d.name = datasetName(spec);
        const auto t0 = std::chrono::steady_clock::now();
        d.input = openSource(spec.toStdString());
        d.openMs = msSince(t0);
        d.kind = d.input.isVolume() ? QStringLiteral("volume")
                                : (spec.startsWith(QLatin1String("analytic:")) || spec.startsWith(QLatin1String("expr:")) ? QStringLiteral("analytic")
                                                                                                                        : QStringLiteral("points"));
        std::fprintf(stderr, "polyiso-bench: opened %s (%s) in %.0f ms\n", qPrintable(d.name), qPrintable(d.kind), d.openMs);
        data.push_back(std::move(d));
    }

    tool::OffscreenRenderer offscreen;
    gl::OffscreenContext& ctx = offscreen.context;
    gl::Renderer& renderer = offscreen.renderer;
    res.machine[QStringLiteral("gl_renderer")] = QString::fromStdString(renderer.rendererString());
    const gl::GlLimits lim = renderer.limits();
    res.machine[QStringLiteral("gl_max_3d_texture_size")] = lim.max3DTextureSize;
    res.machine[QStringLiteral("gl_max_texture_buffer_texels")] = double(lim.maxTextureBufferTexels);

    for (const Dataset& d : data) {
        // The isovalue sweep runs at the largest measured N not above o.isoGrid.
        int sweepN = 0;
        for (int n : o.grids)
            if (n <= o.isoGrid)
                sweepN = std::max(sweepN, n);
        for (int n : o.grids) {
            BuildOptions bopt;
            bopt.cellsLongest = n;
            const glm::ivec3 dims = GridSpec::fromLongestAxis(d.input.domain(), n).dims;
            const std::int64_t need = estimateBuildBytes(dims);
            auto skip = [&](const std::string& why) {
                std::fprintf(stderr, "polyiso-bench: %s N=%d skipped: %s\n", qPrintable(d.name), n, why.c_str());
                res.skipped.push_back(QJsonObject{{QStringLiteral("dataset"), d.name}, {QStringLiteral("n"), n},
                                                  {QStringLiteral("mode"), QStringLiteral("all")},
                                                  {QStringLiteral("reason"), QString::fromStdString(why)}});
            };
            if (need > o.memoryLimit) {
                skip("the build needs about " + std::to_string(need >> 20) + " MiB of host memory, over --memory-limit");
                continue;
            }
            const auto tb = std::chrono::steady_clock::now();
            const BuiltGrid built = buildGrid(d.input, bopt);
            const double buildMs = msSince(tb);
            std::optional<double> feMax, feMean;
            std::int64_t fePoints = 0;
            if (d.input.source) {
                const FieldError fe = measureFieldError(*d.input.source, *built.grid, d.kind == QLatin1String("points") ? o.pointFieldSamples : o.fieldSamples, 1);
                feMax = fe.maxRel;
                feMean = fe.meanRel;
                fePoints = fe.points;
            }
            ctx.makeCurrent();
            const auto tu = std::chrono::steady_clock::now();
            if (!renderer.setGrid(*built.grid, *built.pyramid)) {
                skip("GL upload refused: " + renderer.errorString());
                continue;
            }
            renderer.finish();
            const double uploadMs = msSince(tu);
            const gl::GpuMemory mem = renderer.gpuMemory();
            std::vector<ModeSpec> modes;
            for (const ModeSpec& m : o.modes) {
                if (m.paper && !renderer.paperMarchError().empty()) {
                    res.skipped.push_back(QJsonObject{{QStringLiteral("dataset"), d.name}, {QStringLiteral("n"), n},
                                                      {QStringLiteral("mode"), QString::fromStdString(m.label())},
                                                      {QStringLiteral("reason"), QString::fromStdString(renderer.paperMarchError())}});
                    std::fprintf(stderr, "polyiso-bench: %s N=%d %s skipped: %s\n", qPrintable(d.name), n, m.label().c_str(),
                                 renderer.paperMarchError().c_str());
                    continue;
                }
                modes.push_back(m);
            }
            const GridSpec& spec = built.grid->grid();
            const double iso = d.input.defaultIsovalue;
            const double cell = glm::length(spec.cellSizeWS()) / std::sqrt(3.0);
            for (std::size_t vi = 0; vi < o.views.size(); ++vi) {
                const ViewSpec& v = o.views[vi];
                const Camera cam = Camera::orbit(spec.box, v.azimuthDeg, v.elevationDeg, v.distanceDiagonals, v.fovYDeg);
                gl::FrameParams fp;
                fp.width = o.width;
                fp.height = o.height;
                fp.camera = cam;
                fp.isovalue = iso;
                fp.outputHitDepth = true;
                const auto tr = std::chrono::steady_clock::now();
                const RenderImage ref = renderReference(*built.grid, built.pyramid.get(), cam, o.width, o.height, iso, fp.shading);
                const double refMs = msSince(tr);
                ctx.makeCurrent();
                const std::vector<ModeFrames> frames = timeModes(renderer, fp, modes, o.frames);
                double exactMs = 0.0;
                for (std::size_t m = 0; m < modes.size(); ++m)
                    if (!modes[m].paper)
                        exactMs = median(frames[m].ms);
                for (std::size_t m = 0; m < modes.size(); ++m) {
                    const ModeSpec& ms = modes[m];
                    const ImageError e = compareImages(frames[m].image, ref, *built.grid, cam);
                    const std::int64_t bytes = ms.paper ? mem.paperMonomials : mem.coefficients + mem.pyramid + mem.cellBounds;
                    const double frameMs = median(frames[m].ms);
                    QJsonObject row;
                    row[QStringLiteral("dataset")] = d.name;
                    row[QStringLiteral("kind")] = d.kind;
                    row[QStringLiteral("n")] = n;
                    row[QStringLiteral("grid")] = QJsonArray{spec.dims.x, spec.dims.y, spec.dims.z};
                    row[QStringLiteral("cells")] = double(spec.cellCount());
                    row[QStringLiteral("view")] = QString::fromStdString(v.name);
                    row[QStringLiteral("mode")] = QString::fromStdString(ms.label());
                    row[QStringLiteral("max_steps")] = ms.paper ? QJsonValue(ms.maxSteps) : QJsonValue(QJsonValue::Null);
                    row[QStringLiteral("isovalue")] = iso;
                    row[QStringLiteral("width")] = o.width;
                    row[QStringLiteral("height")] = o.height;
                    row[QStringLiteral("open_ms")] = d.openMs;
                    row[QStringLiteral("sample_ms")] = built.sampleMs;
                    row[QStringLiteral("prefilter_ms")] = built.prefilterMs;
                    row[QStringLiteral("bounds_ms")] = built.boundsMs;
                    row[QStringLiteral("build_ms")] = buildMs;
                    row[QStringLiteral("upload_ms")] = uploadMs;
                    row[QStringLiteral("gpu_bytes")] = double(bytes);
                    row[QStringLiteral("gpu_bytes_per_cell")] = double(bytes) / double(spec.cellCount());
                    row[QStringLiteral("frames")] = int(frames[m].ms.size());
                    row[QStringLiteral("frame_ms_median")] = frameMs;
                    row[QStringLiteral("frame_ms_min")] = *std::min_element(frames[m].ms.begin(), frames[m].ms.end());
                    row[QStringLiteral("frame_ms_max")] = *std::max_element(frames[m].ms.begin(), frames[m].ms.end());
                    row[QStringLiteral("frame_ratio_to_exact")] = exactMs > 0.0 ? QJsonValue(frameMs / exactMs) : QJsonValue(QJsonValue::Null);
                    row[QStringLiteral("reference_ms")] = refMs;
                    row[QStringLiteral("field_error_max")] = numberOrNull(feMax);
                    row[QStringLiteral("field_error_mean")] = numberOrNull(feMean);
                    row[QStringLiteral("field_error_points")] = double(fePoints);
                    row[QStringLiteral("reference_hits")] = double(e.refHits);
                    row[QStringLiteral("gl_hits")] = double(e.glHits);
                    row[QStringLiteral("missed_pixels")] = double(e.missed);
                    row[QStringLiteral("missed_outside_band")] = double(e.missedOutsideBand);
                    row[QStringLiteral("extra_pixels")] = double(e.extra);
                    row[QStringLiteral("depth_error_mean")] = e.depthMean;
                    row[QStringLiteral("depth_error_max")] = e.depthMax;
                    row[QStringLiteral("depth_error_mean_cells")] = e.depthMean / cell;
                    row[QStringLiteral("depth_error_max_cells")] = e.depthMax / cell;
                    row[QStringLiteral("normal_error_mean_deg")] = e.normalMeanDeg;
                    row[QStringLiteral("normal_error_max_deg")] = e.normalMaxDeg;
                    row[QStringLiteral("color_error_mean")] = e.colorMean;
                    res.rows.push_back(row);
                    std::fprintf(stderr, "polyiso-bench: %-22s N=%-4d %-8s %-16s %8.1f ms  missed %6lld  extra %6lld  depth %.2e cells\n",
                                 qPrintable(d.name), n, v.name.c_str(), ms.label().c_str(), frameMs, (long long)e.missed,
                                 (long long)e.extra, e.depthMean / cell);
                }
                // The isovalue change: set a new isovalue, time to the finished frame (no rebuild).
                if (vi == 0 && n == sweepN && o.isoCount > 0 && (o.isoDatasets.isEmpty() || o.isoDatasets.contains(d.spec))) {
                    const double lo = built.sampleRange.x, hi = built.sampleRange.y;
                    for (const ModeSpec& ms : modes) {
                        gl::FrameParams q = fp;
                        q.mode = ms.paper ? gl::RenderMode::PaperMarch : gl::RenderMode::Exact;
                        q.maxSteps = ms.paper ? ms.maxSteps : 100;
                        std::vector<double> t;
                        for (int k = 0; k < o.isoCount; ++k) {
                            q.isovalue = lo + (hi - lo) * (0.02 + 0.48 * double(k) / double(std::max(1, o.isoCount - 1)));
                            const auto t0 = std::chrono::steady_clock::now();
                            if (!renderer.draw(q))
                                throw std::runtime_error(ms.label() + " frame failed: " + renderer.errorString());
                            renderer.finish();
                            t.push_back(msSince(t0));
                        }
                        res.isoSweep.push_back(QJsonObject{
                            {QStringLiteral("dataset"), d.name}, {QStringLiteral("n"), n}, {QStringLiteral("view"), QString::fromStdString(v.name)},
                            {QStringLiteral("mode"), QString::fromStdString(ms.label())}, {QStringLiteral("isovalues"), int(t.size())},
                            {QStringLiteral("iso_first"), lo + 0.02 * (hi - lo)}, {QStringLiteral("iso_last"), lo + 0.5 * (hi - lo)},
                            {QStringLiteral("iso_change_ms_median"), median(t)},
                            {QStringLiteral("iso_change_ms_max"), *std::max_element(t.begin(), t.end())},
                            {QStringLiteral("rebuild_ms_avoided"), buildMs + uploadMs}});
                    }
                }
            }
        }
    }
    ctx.makeCurrent();
    renderer.release();
    res.machine[QStringLiteral("load_average_end")] = loadAverage();
    res.wallSeconds = msSince(tRun) / 1000.0;
    struct rusage ru {};
    if (getrusage(RUSAGE_SELF, &ru) == 0)
        res.cpuSeconds = double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);

    writeOutputs(res, o, true);
    return 0;
}

void writeOutputs(const Results& res, const Options& o, bool withJson)
{
    const QString dir = QDir(o.out).absolutePath();
    const QString jsonPath = dir + QStringLiteral("/results.json"), mdPath = dir + QStringLiteral("/results.md"),
                  pngPath = dir + QStringLiteral("/plot.png");
    QFile jf(jsonPath);
    if (withJson && (!jf.open(QIODevice::WriteOnly | QIODevice::Truncate) || jf.write(QJsonDocument(toJson(res)).toJson(QJsonDocument::Indented)) < 0))
        throw std::runtime_error("cannot write " + jsonPath.toStdString() + ": " + jf.errorString().toStdString());
    jf.close();
    QFile mf(mdPath);
    if (!mf.open(QIODevice::WriteOnly | QIODevice::Truncate) || mf.write(toMarkdown(res, QString(), false).toUtf8()) < 0)
        throw std::runtime_error("cannot write " + mdPath.toStdString() + ": " + mf.errorString().toStdString());
    mf.close();
    QFile sf(dir + QStringLiteral("/summary.md"));
    if (!sf.open(QIODevice::WriteOnly | QIODevice::Truncate) || sf.write(toMarkdown(res, o.summaryLinkPrefix, true).toUtf8()) < 0)
        throw std::runtime_error("cannot write " + sf.fileName().toStdString() + ": " + sf.errorString().toStdString());
    sf.close();
    QString err;
    if (!writePlot(res, pngPath, &err))
        throw std::runtime_error("cannot write " + pngPath.toStdString() + ": " + err.toStdString());
    std::fprintf(stderr, "polyiso-bench: %zu rows in %.0f s; wrote %s, %s, %s\n", res.rows.size(), res.wallSeconds,
                 qPrintable(jsonPath), qPrintable(mdPath), qPrintable(pngPath));
}

} // namespace

int main(int argc, char** argv)
{
    // --interactive drives a real widget on a display: polyiso-bench-interactive, beside this
    // executable, in a process of its own (this one links OSMesa).
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--interactive") {
            char self[4096];
            const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
            std::string exe = n > 0 ? std::string(self, std::size_t(n)) : std::string(argv[0]);
            exe = exe.substr(0, exe.find_last_of('/') + 1) + "polyiso-bench-interactive";
            argv[0] = exe.data();
            execv(exe.c_str(), argv);
            std::fprintf(stderr, "polyiso-bench: cannot start %s: %s\n", exe.c_str(), std::strerror(errno));
            return polyiso::tool::kExitFailure;
        }
    // QPainter text needs a QGuiApplication; the offscreen platform needs no display. GL comes
    // from OSMesa, not from Qt.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "offscreen");
    if (qEnvironmentVariableIsEmpty("XDG_RUNTIME_DIR")) {
        // Qt warns on every start without one; give it a private folder (mode 0700).
        const std::string dir = "/tmp/polyiso-runtime-" + std::to_string(getuid());
        if ((mkdir(dir.c_str(), 0700) == 0 || errno == EEXIST) && chmod(dir.c_str(), 0700) == 0)
            qputenv("XDG_RUNTIME_DIR", QByteArray::fromStdString(dir));
    }
    QGuiApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("polyiso-bench"));
    return tool::runTool("polyiso-bench", [&] { return run(parseOptions(app)); });
}
