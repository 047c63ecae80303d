// polyiso-render: render an isosurface of a field to PNG/PFM without a display, or print the
// field error of the spline against the exact field. Errors in the arguments or the input exit
// with status 2 and a one-line message; nothing here may crash on bad input.
#include "common/offscreen.h"
#include "common/options.h"
#include "render/imageio.h"
#include "render/inputs.h"

#include "core/build.h"
#include "core/fielderror.h"
#include "core/mesher.h"
#include "core/meshio.h"
#include "core/parallel.h"
#include "core/reconstruct.h"
#include "core/tracer.h"
#include "gl/heatmap.h"
#include "gl/offscreencontext.h"
#include "gl/renderer.h"
#include "sparse/resolution.h"
#include "sparse/sparsebuild.h"
#include "sparse/sparsegrid.h"
#include "sparse/sparsemesh.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTextStream>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <random>

#ifdef __GLIBC__
#include <malloc.h>
#endif

using namespace polyiso;

namespace {

using tool::parseInteger;
using tool::parseNumber;
using tool::UsageError;

/// One --iso V[:#rrggbb[:opacity]]: opacity 1 (or none) = the opaque surface.
struct IsoSpec {
    double value = 0.0;
    std::optional<glm::dvec3> color;
    double opacity = 1.0;
};

struct Options {
    QString input;
    std::optional<double> iso;       // the opaque isovalue, if given
    std::vector<IsoSpec> transparent; // --iso entries with opacity < 1
    std::optional<glm::dvec3> opaqueColor;
    gl::RenderMode mode = gl::RenderMode::Exact;
    int maxSteps = 100;
    std::vector<gl::Slice> slices;
    std::optional<Box3> clip;
    int frames = 1;
    int grid = 0; // 0 = default (64 for analytic sources, native for volumes)
    int width = 512, height = 512;
    bool ortho = false;
    double azimuth = 30.0, elevation = 20.0, distance = 1.6, fov = 30.0;
    QString out, depth;
    bool json = false;
    std::optional<gl::WorkCounter> heatmap; ///< --heatmap: --out gets this counter's heat map
    double heatmapMax = 0.0;                ///< its top of scale (0: the frame's largest count)
    bool reference = false;
    bool fieldError = false;
    std::int64_t samples = 1000000;
    unsigned seed = 1;
    std::int64_t memoryLimit = std::int64_t(8) << 30;
    SourceOptions sources; // reader / interpolant options (render/inputs.h)
    bool info = false;
    bool sparse = false;              // --sparse: bricked grid; default dense
    bool compareDense = false;        // --compare-dense: also time the dense grid in this run
    std::optional<glm::dvec2> isoRange; // --iso-range LO:HI (range of interest of --sparse)
    SparseBuildOptions::Method sparseBuild = SparseBuildOptions::Method::Auto; // --sparse-build
    bool half = false;                // --half: the sparse atlas in half floats
    std::int64_t memoryBudget = 0;    // --memory-budget: GPU bytes (0 = the renderer's default)
    double errorTarget = 0.0;         // --error-target: choose N from a relative field error (0 = off)
    ReconstructOptions reconstruct;   // --reconstruct, --label (sampled volumes)
    QString exportMesh;               // --export-mesh FILE.{ply,obj,stl}: write the mesh, no rendering
    MeshInside meshInside = MeshInside::Auto; // --inside
    int meshRefine = 0;               // --mesh-refine (0 = automatic)
    double meshTolerance = 0.0;       // --mesh-tolerance (world units; 0 = off)
    bool meshToleranceCells = false;  // given as "Dcells": D grid cells
};

Options parseOptions(const QCoreApplication& app)
{
    QCommandLineParser p;
    p.setApplicationDescription(QStringLiteral(
        "Render an isosurface of a smooth field (quadratic B-spline ray casting) to an image.\n"
        "INPUT: analytic:sphere|torus|tangle|marschner-lobb|hydrogen|thin-shell, expr:..., or a volume file."));
    p.addHelpOption();
    p.addPositionalArgument(QStringLiteral("INPUT"), QStringLiteral("field to render"));
    const QCommandLineOption iso(QStringLiteral("iso"), QStringLiteral("isovalue, repeatable: V[:#rrggbb[:opacity]]; opacity < 1 adds a transparent isosurface, otherwise V is the opaque one (default: the field's)"), QStringLiteral("V"));
    const QCommandLineOption mode(QStringLiteral("mode"), QStringLiteral("GL ray casting mode: exact (default) or paper"), QStringLiteral("exact|paper"));
    const QCommandLineOption maxSteps(QStringLiteral("max-steps"), QStringLiteral("PaperMarch: at most M equal steps per ray (default 100)"), QStringLiteral("M"));
    const QCommandLineOption slice(QStringLiteral("slice"), QStringLiteral("axis-aligned slice at world position POS, repeatable (viridis over the sample range)"), QStringLiteral("x|y|z:POS"));
    const QCommandLineOption slicePlane(QStringLiteral("slice-plane"), QStringLiteral("slice on the plane nx*x+ny*y+nz*z = d, repeatable"), QStringLiteral("nx,ny,nz,d"));
    const QCommandLineOption clip(QStringLiteral("clip"), QStringLiteral("clip box in world coordinates"), QStringLiteral("xmin,ymin,zmin,xmax,ymax,zmax"));
    const QCommandLineOption frames(QStringLiteral("frames"), QStringLiteral("GL: render K frames and report the median frame time (default 1)"), QStringLiteral("K"));
    const QCommandLineOption grid(QStringLiteral("grid"), QStringLiteral("cells along the longest axis (default 64; volumes: native)"), QStringLiteral("N"));
    const QCommandLineOption size(QStringLiteral("size"), QStringLiteral("image size (default 512x512)"), QStringLiteral("WxH"));
    const QCommandLineOption ortho(QStringLiteral("ortho"), QStringLiteral("orthographic view along -z covering the domain's x-y extent"));
    const QCommandLineOption camera(QStringLiteral("camera"), QStringLiteral("perspective orbit camera: degrees, degrees, box diagonals, degrees (default 30,20,1.6,30)"), QStringLiteral("AZ,EL,DIST[,FOV]"));
    const QCommandLineOption out(QStringLiteral("out"), QStringLiteral("write the image as PNG"), QStringLiteral("FILE.png"));
    const QCommandLineOption depth(QStringLiteral("depth"), QStringLiteral("write hit distances as a 1-channel PFM (+inf = no hit)"), QStringLiteral("FILE.pfm"));
    const QCommandLineOption json(QStringLiteral("json"), QStringLiteral("print one JSON object describing the run"));
    const QCommandLineOption reference(QStringLiteral("reference"), QStringLiteral("render with the double-precision CPU reference tracer"));
    const QCommandLineOption fieldError(QStringLiteral("field-error"), QStringLiteral("print max/mean relative field error |f-g|/(max f - min f) at random points"));
    const QCommandLineOption samples(QStringLiteral("samples"), QStringLiteral("random points for --field-error (default 1000000)"), QStringLiteral("M"));
    const QCommandLineOption seed(QStringLiteral("seed"), QStringLiteral("random seed for --field-error (default 1)"), QStringLiteral("S"));
    const QCommandLineOption memLimit(QStringLiteral("memory-limit"), QStringLiteral("refuse builds needing more host memory (default 8 GiB)"), QStringLiteral("BYTES"));
    const QCommandLineOption sparse(QStringLiteral("sparse"), QStringLiteral("upload a sparse bricked grid: only the 8^3-cell bricks whose bounds reach the isovalues, --iso-range or a slice (Exact mode)"));
    const QCommandLineOption dense(QStringLiteral("dense"), QStringLiteral("upload the dense (N+2)^3 coefficient grid (default)"));
    const QCommandLineOption compareDense(QStringLiteral("compare-dense"), QStringLiteral("with --sparse: also render the dense grid in the same run and report its GPU bytes and frame time"));
    const QCommandLineOption sparseBuild(QStringLiteral("sparse-build"), QStringLiteral("with --sparse: how the bricks are made: auto (dense grid, then bricked, when it fits in 512 MiB and --memory-limit; tiles otherwise and for OpenVDB files), tiled (never the dense grid) or dense"), QStringLiteral("auto|tiled|dense"));
    const QCommandLineOption halfOpt(QStringLiteral("half"), QStringLiteral("with --sparse: store the brick atlas in half floats (the JSON reports the error bound |g - g_half|; refused with a message if a coefficient overflows half)"));
    const QCommandLineOption isoRange(QStringLiteral("iso-range"), QStringLiteral("with --sparse: isovalue range the kept bricks must cover, besides the isovalues"), QStringLiteral("LO:HI"));
    const QCommandLineOption errorTarget(QStringLiteral("error-target"), QStringLiteral("choose the smallest N whose estimated relative field error (N vs 2N at random points) is at most E, instead of --grid"), QStringLiteral("E"));
    const QCommandLineOption reconstructOpt(QStringLiteral("reconstruct"), QStringLiteral("volumes: the field the spline represents: auto (default: labels for masks and label maps of at most 16 integer values, interpolate otherwise), interpolate (exact at the samples), approximate (B-spline approximation), smooth[:S] (Gaussian of S voxels, default 1, without shrinking shapes), labels (smooth surface that keeps inside voxels inside and outside voxels outside)"), QStringLiteral("MODE"));
    const QCommandLineOption labelOpt(QStringLiteral("label"), QStringLiteral("label maps: render label K alone (its indicator, isovalue 0.5)"), QStringLiteral("K"));
    const QCommandLineOption memBudget(QStringLiteral("memory-budget"), QStringLiteral("GPU bytes the grid may take (default 4 GiB); refused with the numbers when it does not fit"), QStringLiteral("BYTES"));
    const QCommandLineOption exportMeshOpt(QStringLiteral("export-mesh"), QStringLiteral("write the isosurface of the opaque --iso as a mesh on the spline (binary PLY with normals, OBJ or binary STL, by extension; cut at --clip) instead of rendering; needs no GL"), QStringLiteral("FILE"));
    const QCommandLineOption insideOpt(QStringLiteral("inside"), QStringLiteral("--export-mesh: the side the normals face away from: auto (default: the side away from the domain boundary), above (g > iso) or below (g < iso)"), QStringLiteral("auto|above|below"));
    const QCommandLineOption meshToleranceOpt(QStringLiteral("mesh-tolerance"), QStringLiteral("--export-mesh: split every edge whose chord strays from the surface by more than D (world units, or grid cells as Dcells) with a vertex on the surface"), QStringLiteral("D"));
    const QCommandLineOption meshRefineOpt(QStringLiteral("mesh-refine"), QStringLiteral("--export-mesh: lattice steps per cell edge, 1-8 (default: automatic, 1 refined to 2 and 4 while cubes disagree with the exact surface in topology)"), QStringLiteral("K"));
    const QCommandLineOption heatmapOpt(QStringLiteral("heatmap"), QStringLiteral("Exact mode: render a second frame that counts the work of every pixel (cells visited, degree-6 polynomials built, root iterations, pyramid tests); --out gets the heat map of KIND (viridis from 0 to MAX, default the frame's largest; black = 0) and --json the totals, per-pixel means and the cost of divergence in 4x4 blocks"), QStringLiteral("cells|polys|roots|pyramid[:MAX]"));
    p.addOptions({iso, grid, size, ortho, camera, out, depth, json, reference, fieldError, samples, seed, memLimit, mode, maxSteps,
                  slice, slicePlane, clip, frames, sparse, dense, compareDense, isoRange, memBudget, errorTarget, sparseBuild, halfOpt,
                  reconstructOpt, labelOpt, exportMeshOpt, insideOpt, meshRefineOpt, meshToleranceOpt, heatmapOpt});
    p.addOptions(tool::sourceOptionList());
    const QCommandLineOption info(QStringLiteral("info"), QStringLiteral("print what INPUT is (dimensions, spacing, value type and range, VDB grid names) and exit"));
    p.addOption(info);
    tool::parseCommandLine(p, app.arguments());
    const QStringList pos = p.positionalArguments();
    if (pos.size() != 1)
        throw UsageError(pos.isEmpty() ? "missing INPUT (try --help)" : "exactly one INPUT expected");
    Options o;
    o.input = pos.front();
    o.info = p.isSet(info);
    o.sources = tool::parseSourceOptions(p);
    if (p.isSet(reconstructOpt)) {
        try {
            parseReconstruction(p.value(reconstructOpt).toStdString(), o.reconstruct);
        } catch (const InputError& e) {
            throw UsageError(e.what());
        }
    }
    if (p.isSet(labelOpt))
        o.reconstruct.label = parseNumber(p.value(labelOpt), "--label");
    for (const QString& v : p.values(iso)) {
        const QStringList parts = v.split(QLatin1Char(':'));
        if (parts.size() > 3)
            throw UsageError("bad --iso '" + v.toStdString() + "' (expected V[:#rrggbb[:opacity]])");
        IsoSpec spec;
        spec.value = parseNumber(parts[0], "--iso");
        if (parts.size() >= 2 && !parts[1].isEmpty()) {
            const QString c = parts[1];
            bool ok = c.size() == 7 && c.startsWith(QLatin1Char('#'));
            const uint rgb = ok ? c.mid(1).toUInt(&ok, 16) : 0;
            if (!ok)
                throw UsageError("bad --iso colour '" + c.toStdString() + "' (expected #rrggbb)");
            spec.color = glm::dvec3((rgb >> 16) & 0xff, (rgb >> 8) & 0xff, rgb & 0xff) / 255.0;
        }
        if (parts.size() == 3) {
            spec.opacity = parseNumber(parts[2], "--iso opacity");
            if (spec.opacity <= 0.0 || spec.opacity > 1.0)
                throw UsageError("bad --iso opacity '" + parts[2].toStdString() + "' (expected (0, 1])");
        }
        if (spec.opacity < 1.0) {
            o.transparent.push_back(spec);
        } else {
            if (o.iso)
                throw UsageError("only one opaque --iso (opacity 1) is allowed; give the others an opacity < 1");
            o.iso = spec.value;
            o.opaqueColor = spec.color;
        }
    }
    if (int(o.transparent.size()) > gl::kMaxTransparentSurfaces)
        throw UsageError("at most " + std::to_string(gl::kMaxTransparentSurfaces) + " transparent --iso surfaces are supported");
    if (p.isSet(mode)) {
        const QString m = p.value(mode);
        if (m == QLatin1String("exact"))
            o.mode = gl::RenderMode::Exact;
        else if (m == QLatin1String("paper"))
            o.mode = gl::RenderMode::PaperMarch;
        else
            throw UsageError("bad --mode '" + m.toStdString() + "' (expected exact or paper)");
    }
    if (p.isSet(maxSteps))
        o.maxSteps = int(parseInteger(p.value(maxSteps), "--max-steps", 1, 100000));
    for (const QString& v : p.values(slice)) {
        const QStringList parts = v.split(QLatin1Char(':'));
        const int axis = parts.size() == 2 ? QStringLiteral("xyz").indexOf(parts[0].toLower()) : -1;
        if (axis < 0 || parts[0].size() != 1)
            throw UsageError("bad --slice '" + v.toStdString() + "' (expected x|y|z:POS)");
        o.slices.push_back(gl::Slice::axisAligned(axis, parseNumber(parts[1], "--slice position")));
    }
    for (const QString& v : p.values(slicePlane)) {
        const QStringList parts = v.split(QLatin1Char(','));
        if (parts.size() != 4)
            throw UsageError("bad --slice-plane '" + v.toStdString() + "' (expected nx,ny,nz,d)");
        gl::Slice s;
        s.normalWS = glm::dvec3(parseNumber(parts[0], "--slice-plane nx"), parseNumber(parts[1], "--slice-plane ny"),
                                parseNumber(parts[2], "--slice-plane nz"));
        s.offset = parseNumber(parts[3], "--slice-plane d");
        if (glm::length(s.normalWS) == 0.0)
            throw UsageError("bad --slice-plane '" + v.toStdString() + "': the normal is zero");
        o.slices.push_back(s);
    }
    if (int(o.slices.size()) > gl::kMaxSlices)
        throw UsageError("at most " + std::to_string(gl::kMaxSlices) + " slices are supported");
    if (p.isSet(clip)) {
        const QStringList v = p.value(clip).split(QLatin1Char(','));
        if (v.size() != 6)
            throw UsageError("bad --clip '" + p.value(clip).toStdString() + "' (expected xmin,ymin,zmin,xmax,ymax,zmax)");
        Box3 b;
        for (int i = 0; i < 3; ++i) {
            b.lo[i] = parseNumber(v[i], "--clip");
            b.hi[i] = parseNumber(v[i + 3], "--clip");
        }
        if (!b.valid())
            throw UsageError("bad --clip: each min must be below its max");
        o.clip = b;
    }
    if (p.isSet(frames))
        o.frames = int(parseInteger(p.value(frames), "--frames", 1, 10000));
    if (p.isSet(grid))
        o.grid = int(parseInteger(p.value(grid), "--grid", 1, kMaxCellsPerAxis));
    if (p.isSet(size)) {
        const tool::FrameSize wh = tool::parseSize(p.value(size), "--size", 1, 16384);
        o.width = wh.width;
        o.height = wh.height;
    }
    o.ortho = p.isSet(ortho);
    if (p.isSet(camera)) {
        const QStringList v = p.value(camera).split(QLatin1Char(','));
        if (v.size() < 3 || v.size() > 4)
            throw UsageError("bad --camera '" + p.value(camera).toStdString() + "' (expected AZ,EL,DIST[,FOV])");
        o.azimuth = parseNumber(v[0], "--camera azimuth");
        o.elevation = parseNumber(v[1], "--camera elevation");
        o.distance = parseNumber(v[2], "--camera distance");
        if (v.size() == 4)
            o.fov = parseNumber(v[3], "--camera fov");
        if (o.distance <= 0.0 || o.fov <= 0.0 || o.fov >= 180.0)
            throw UsageError("bad --camera: distance must be > 0 and fov in (0, 180)");
    }
    o.out = p.value(out);
    o.depth = p.value(depth);
    o.json = p.isSet(json);
    o.reference = p.isSet(reference);
    if (o.reference && (!o.transparent.empty() || !o.slices.empty() || o.clip || p.isSet(mode) || p.isSet(maxSteps)))
        throw UsageError("--reference renders one opaque isosurface; transparent --iso, --slice, --slice-plane, --clip, "
                         "--mode and --max-steps need the GL renderer");
    o.fieldError = p.isSet(fieldError);
    if (p.isSet(samples))
        o.samples = parseInteger(p.value(samples), "--samples", 1, 100000000);
    if (p.isSet(seed))
        o.seed = unsigned(parseInteger(p.value(seed), "--seed", 0, 4294967295LL));
    if (p.isSet(memLimit))
        o.memoryLimit = parseInteger(p.value(memLimit), "--memory-limit", 1, std::int64_t(1) << 50);
    if (p.isSet(sparse) && p.isSet(dense))
        throw UsageError("--sparse and --dense exclude each other");
    o.sparse = p.isSet(sparse);
    o.compareDense = p.isSet(compareDense);
    if (p.isSet(isoRange)) {
        const QStringList v = p.value(isoRange).split(QLatin1Char(':'));
        if (v.size() != 2)
            throw UsageError("bad --iso-range '" + p.value(isoRange).toStdString() + "' (expected LO:HI)");
        const glm::dvec2 r(parseNumber(v[0], "--iso-range LO"), parseNumber(v[1], "--iso-range HI"));
        if (r.x > r.y)
            throw UsageError("bad --iso-range '" + p.value(isoRange).toStdString() + "': LO is above HI");
        o.isoRange = r;
    }
    if (p.isSet(memBudget))
        o.memoryBudget = parseInteger(p.value(memBudget), "--memory-budget", 1, std::int64_t(1) << 50);
    if (p.isSet(errorTarget)) {
        o.errorTarget = parseNumber(p.value(errorTarget), "--error-target");
        if (!(o.errorTarget > 0.0 && o.errorTarget < 1.0))
            throw UsageError("bad --error-target '" + p.value(errorTarget).toStdString() + "' (expected a relative error in (0, 1))");
        if (p.isSet(grid))
            throw UsageError("--error-target chooses N; it excludes --grid");
    }
    if (p.isSet(sparseBuild)) {
        const QString m = p.value(sparseBuild);
        if (m == QLatin1String("auto"))
            o.sparseBuild = SparseBuildOptions::Method::Auto;
        else if (m == QLatin1String("tiled"))
            o.sparseBuild = SparseBuildOptions::Method::Tiled;
        else if (m == QLatin1String("dense"))
            o.sparseBuild = SparseBuildOptions::Method::Dense;
        else
            throw UsageError("bad --sparse-build '" + m.toStdString() + "' (expected auto, tiled or dense)");
    }
    o.half = p.isSet(halfOpt);
    if ((o.isoRange || o.compareDense || p.isSet(sparseBuild) || o.half) && !o.sparse)
        throw UsageError("--iso-range, --compare-dense, --sparse-build and --half need --sparse");
    if (o.sparse && (o.reference || o.mode == gl::RenderMode::PaperMarch || o.fieldError))
        throw UsageError("--sparse renders with the GL Exact mode; it excludes --reference, --mode paper and --field-error");
    o.exportMesh = p.value(exportMeshOpt);
    if (!o.exportMesh.isEmpty()) {
        try {
            meshFormatForPath(o.exportMesh.toStdString());
        } catch (const InputError& e) {
            throw UsageError(e.what());
        }
        if (o.reference || o.fieldError || !o.out.isEmpty() || !o.depth.isEmpty() || !o.transparent.empty() || !o.slices.empty()
            || o.compareDense || o.half)
            throw UsageError("--export-mesh writes one opaque isosurface; it excludes --reference, --field-error, --out, --depth, "
                             "transparent --iso, --slice, --slice-plane, --compare-dense and --half");
    }
    if (p.isSet(insideOpt)) {
        const QString v = p.value(insideOpt);
        if (v == QLatin1String("auto"))
            o.meshInside = MeshInside::Auto;
        else if (v == QLatin1String("above"))
            o.meshInside = MeshInside::Above;
        else if (v == QLatin1String("below"))
            o.meshInside = MeshInside::Below;
        else
            throw UsageError("bad --inside '" + v.toStdString() + "' (expected auto, above or below)");
    }
    if (p.isSet(meshRefineOpt))
        o.meshRefine = int(parseInteger(p.value(meshRefineOpt), "--mesh-refine", 1, 8));
    if (p.isSet(meshToleranceOpt)) {
        QString v = p.value(meshToleranceOpt);
        o.meshToleranceCells = v.endsWith(QLatin1String("cells"));
        if (o.meshToleranceCells)
            v.chop(5);
        o.meshTolerance = parseNumber(v, "--mesh-tolerance");
        if (!(o.meshTolerance > 0.0))
            throw UsageError("--mesh-tolerance must be a positive length");
    }
    if ((p.isSet(insideOpt) || p.isSet(meshRefineOpt) || p.isSet(meshToleranceOpt)) && o.exportMesh.isEmpty())
        throw UsageError("--inside, --mesh-refine and --mesh-tolerance need --export-mesh");
    if (p.isSet(heatmapOpt)) {
        const QStringList hv = p.value(heatmapOpt).split(QLatin1Char(':'));
        static const std::pair<const char*, gl::WorkCounter> kinds[] = {{"cells", gl::WorkCounter::CellsVisited},
                                                                        {"polys", gl::WorkCounter::PolynomialsBuilt},
                                                                        {"roots", gl::WorkCounter::RootIterations},
                                                                        {"pyramid", gl::WorkCounter::PyramidTests}};
        for (const auto& [name, kind] : kinds)
            if (hv[0] == QLatin1String(name))
                o.heatmap = kind;
        if (!o.heatmap || hv.size() > 2)
            throw UsageError("--heatmap must be cells, polys, roots or pyramid, optionally :MAX (got \"" + p.value(heatmapOpt).toStdString() + "\")");
        if (hv.size() == 2) {
            o.heatmapMax = parseNumber(hv[1], "--heatmap MAX");
            if (!(o.heatmapMax > 0))
                throw UsageError("--heatmap MAX must be > 0");
        }
        if (o.mode != gl::RenderMode::Exact || o.reference)
            throw UsageError("--heatmap counts the work of the Exact GL ray caster: it needs --mode exact and no --reference");
    }
    return o;
}

QJsonArray toJson(const glm::dvec3& v) { return QJsonArray{v.x, v.y, v.z}; }

double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int run(const Options& o)
{
#ifdef __GLIBC__
    if (!o.exportMesh.isEmpty()) {
        // An export builds the grid, frees its temporaries (hundreds of MB at 256^3) and then
        // meshes. glibc hands allocations over 32 MB to mmap and returns them on free, so the
        // mesher would fault in fresh pages where freed ones are at hand (on these VMs a fault
        // costs microseconds: 30-40 % of a 256^3 export). One job per process: keep the heap.
        mallopt(M_MMAP_THRESHOLD, 1 << 30);
        mallopt(M_TRIM_THRESHOLD, 1 << 30);
    }
#endif
    if (o.info) {
        QTextStream out(stdout);
        out << QString::fromStdString(formatInfo(inspectInput(o.input.toStdString(), o.sources.open)));
        // Which reconstruction a build would use, and why (reads the volume, builds nothing).
        const FieldInput opened = tool::openRenderInput(o.input.toStdString(), o.sources);
        out << "reconstruction: " << QString::fromStdString(planReconstruction(opened, o.reconstruct).summary()) << "\n";
        return 0;
    }
    ReconstructReport reconstructed;
    const FieldInput input = reconstructInput(tool::openRenderInput(o.input.toStdString(), o.sources), o.reconstruct, &reconstructed);
    BuildOptions bopt;
    bopt.cellsLongest = o.grid > 0 ? o.grid : (input.isVolume() ? 0 : 64);
    std::optional<ResolutionChoice> chosen;
    if (o.errorTarget > 0.0) {
        chosen = chooseResolution(input, o.errorTarget, 8, 512);
        bopt.cellsLongest = chosen->cellsLongest;
    }
    const glm::ivec3 dims = bopt.cellsLongest > 0
        ? GridSpec::fromLongestAxis(input.domain(), bopt.cellsLongest, o.sparse && !o.compareDense ? kMaxSparseCells : kMaxTotalCells).dims
                                                  : input.nativeGrid().dims;
    // --sparse alone never builds the dense grid (tiles, see sparsebuild.h); --compare-dense
    // builds both.
    const bool needDense = !o.sparse || o.compareDense;
    const std::int64_t need = estimateBuildBytes(dims);
    if (needDense && need > o.memoryLimit)
        throw InputError("a " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z) +
                         " grid needs about " + std::to_string(need >> 20) + " MiB, over the memory limit of " +
                         std::to_string(o.memoryLimit >> 20) + " MiB (see --memory-limit; --sparse builds without the dense grid)");

    const bool anyIso = o.iso || !o.transparent.empty();
    const bool opaque = o.iso || !anyIso; // no --iso at all: the field's default, opaque
    const double iso = o.iso ? *o.iso : input.defaultIsovalue;
    QJsonArray isoList;
    if (opaque)
        isoList.append(iso);
    for (const IsoSpec& t : o.transparent)
        isoList.append(t.value);

    BuiltGrid built;
    double buildMs = 0.0;
    if (needDense) {
        const auto tBuild = std::chrono::steady_clock::now();
        built = buildGrid(input, bopt);
        buildMs = msSince(tBuild);
    }
    BuiltSparse sparseBuilt;
    if (o.sparse) {
        RangeOfInterest roi;
        for (const QJsonValue& v : isoList)
            roi.isovalues.push_back(v.toDouble());
        if (o.isoRange)
            roi.isoRange = *o.isoRange;
        for (const gl::Slice& s : o.slices)
            roi.slices.push_back(SlicePlaneWS{s.normalWS, s.offset});
        SparseOptions sopt;
        sopt.memoryBudget = o.memoryBudget;
        SparseBuildOptions sbo;
        sbo.method = o.sparseBuild;
        sbo.denseLimitBytes = std::min<std::int64_t>(sbo.denseLimitBytes, o.memoryLimit);
        sparseBuilt = buildSparse(input, bopt, roi, sopt, sbo);
    }
    const GridSpec spec = needDense ? built.grid->grid() : sparseBuilt.grid->grid();
    const glm::dvec2 sampleRange = needDense ? built.sampleRange : sparseBuilt.sampleRange;

    QJsonObject j;
    j[QStringLiteral("input")] = o.input;
    j[QStringLiteral("domain")] = QJsonObject{{QStringLiteral("lo"), toJson(spec.box.lo)}, {QStringLiteral("hi"), toJson(spec.box.hi)}};
    j[QStringLiteral("grid")] = QJsonArray{spec.dims.x, spec.dims.y, spec.dims.z};
    if (needDense) {
        j[QStringLiteral("coefficient_bytes")] = double(built.grid->floatBytes());
        j[QStringLiteral("bounds_bytes")] = double(built.pyramid->bytes());
        j[QStringLiteral("build_ms")] = buildMs;
        j[QStringLiteral("sample_ms")] = built.sampleMs;
        j[QStringLiteral("prefilter_ms")] = built.prefilterMs;
        j[QStringLiteral("bounds_ms")] = built.boundsMs;
    }
    if (o.sparse) {
        const SparseGrid& sg = *sparseBuilt.grid;
        j[QStringLiteral("sparse_build_ms")] = sparseBuilt.buildMs;
        j[QStringLiteral("sparse_build")] = sparseBuilt.tiled ? QStringLiteral("tiled") : QStringLiteral("dense");
        j[QStringLiteral("tiles_sampled")] = double(sparseBuilt.tilesSampled);
        j[QStringLiteral("tiles_uniform")] = double(sparseBuilt.tilesUniform);
        j[QStringLiteral("brick_cells")] = sg.brickCells();
        j[QStringLiteral("bricks_stored")] = double(sg.storedCount());
        j[QStringLiteral("bricks_constant")] = double(sg.constantCount());
        j[QStringLiteral("bricks_total")] = double(sg.brickCount());
        j[QStringLiteral("iso_range")] = QJsonArray{sg.valueRange().x, sg.valueRange().y};
        // What the Exact renderer holds for each representation (SparseGrid::gpuBytes and
        // denseGpuBytes), and the coefficient textures alone.
        j[QStringLiteral("sparse_bytes")] = double(o.half ? sg.gpuBytesHalf() : sg.gpuBytes());
        j[QStringLiteral("dense_bytes")] = double(sg.denseGpuBytes());
        j[QStringLiteral("sparse_coefficient_bytes")] = double(sg.coefficientBytes() / (o.half ? 2 : 1));
        j[QStringLiteral("dense_coefficient_bytes")] = double(sg.denseCoefficientBytes());
        j[QStringLiteral("half_float_error_bound")] = sg.halfFloatError();
    }
    j[QStringLiteral("threads")] = workerCount();
    {
        QJsonObject r{{QStringLiteral("requested"), QString::fromLatin1(reconstructionName(reconstructed.requested))},
                      {QStringLiteral("used"), QString::fromLatin1(reconstructionName(reconstructed.used))},
                      {QStringLiteral("reason"), QString::fromStdString(reconstructed.reason)},
                      {QStringLiteral("summary"), QString::fromStdString(reconstructed.summary())},
                      {QStringLiteral("ms"), reconstructed.ms}};
        if (reconstructed.used == Reconstruction::Smooth)
            r[QStringLiteral("smoothing")] = reconstructed.smoothing;
        if (reconstructed.label)
            r[QStringLiteral("label")] = *reconstructed.label;
        if (reconstructed.used == Reconstruction::Labels) {
            QJsonArray lv;
            for (double v : reconstructed.levels)
                lv.append(v);
            r[QStringLiteral("levels")] = lv;
            r[QStringLiteral("constrained_voxels")] = double(reconstructed.constrainedVoxels);
        }
        j[QStringLiteral("reconstruction")] = r;
    }
    if (const auto* sc = dynamic_cast<const ScatteredSource*>(input.source.get())) {
        // Which scattered-data method ran (auto's choice), its parameters and its own residual.
        const FitStats& st = sc->stats();
        QJsonObject params;
        for (const auto& kv : st.parameters)
            params[QString::fromStdString(kv.first)] = kv.second;
        QJsonObject s{{QStringLiteral("method"), QString::fromStdString(st.method)},
                      {QStringLiteral("parameters"), params},
                      {QStringLiteral("detail"), QString::fromStdString(st.detail)},
                      {QStringLiteral("constraints"), double(st.constraints)},
                      {QStringLiteral("fit_ms"), st.fitMs}};
        if (st.residual >= 0.0) {
            s[QStringLiteral("residual")] = st.residual;
            s[QStringLiteral("residual_tolerance")] = st.residualTolerance;
        }
        j[QStringLiteral("scattered")] = s;
    }
    if (chosen) {
        j[QStringLiteral("error_target")] = o.errorTarget;
        j[QStringLiteral("chosen_n")] = chosen->cellsLongest;
        j[QStringLiteral("error_estimate")] = chosen->estimatedError;
    }

    if (!o.exportMesh.isEmpty()) {
        // The mesh on the spline: CPU only, no GL context.
        MeshOptions mo;
        mo.isovalue = iso;
        mo.regionWS = o.clip;
        mo.inside = o.meshInside;
        mo.refine = o.meshRefine;
        const glm::dvec3 h = o.sparse ? sparseBuilt.grid->grid().cellSizeWS() : built.grid->grid().cellSizeWS();
        mo.chordTolerance = o.meshTolerance * (o.meshToleranceCells ? std::min({h.x, h.y, h.z}) : 1.0);
        const auto tMesh = std::chrono::steady_clock::now();
        const MeshResult mr = o.sparse ? extractMesh(*sparseBuilt.grid, mo) : extractMesh(*built.grid, mo);
        const double meshMs = msSince(tMesh);
        const auto tWrite = std::chrono::steady_clock::now();
        writeMesh(mr.mesh, o.exportMesh.toStdString());
        const double writeMs = msSince(tWrite);
        const double range = sampleRange.y - sampleRange.x;
        const double relResidual = range > 0.0 ? mr.report.maxResidual / range : mr.report.maxResidual;
        QJsonArray cells;
        for (const glm::ivec3& c : mr.report.topologyCells)
            cells.append(QJsonArray{c.x, c.y, c.z});
        QJsonObject m{{QStringLiteral("file"), o.exportMesh},
                      {QStringLiteral("format"), QString::fromLatin1(meshFormatName(meshFormatForPath(o.exportMesh.toStdString())))},
                      {QStringLiteral("isovalue"), iso},
                      {QStringLiteral("vertices"), double(mr.mesh.vertexCount())},
                      {QStringLiteral("triangles"), double(mr.mesh.triangleCount())},
                      {QStringLiteral("max_residual"), mr.report.maxResidual},
                      {QStringLiteral("max_residual_rel"), relResidual},
                      {QStringLiteral("inside"), mr.report.insideAbove ? QStringLiteral("above") : QStringLiteral("below")},
                      {QStringLiteral("refine"), mr.report.refine},
                      {QStringLiteral("topology_cubes"), double(mr.report.topologyCubes)},
                      {QStringLiteral("topology_cells"), cells},
                      {QStringLiteral("unresolved_cubes"), double(mr.report.unresolvedCubes)},
                      {QStringLiteral("mesh_ms"), meshMs},
                      {QStringLiteral("write_ms"), writeMs},
                      {QStringLiteral("export_ms"), meshMs + writeMs}};
        if (mo.chordTolerance > 0.0)
            m[QStringLiteral("chords")] = QJsonObject{{QStringLiteral("tolerance"), mo.chordTolerance},
                                                      {QStringLiteral("split_edges"), double(mr.report.chords.splitEdges)},
                                                      {QStringLiteral("kept_edges"), double(mr.report.chords.keptEdges)},
                                                      {QStringLiteral("limited_edges"), double(mr.report.chords.limitedEdges)},
                                                      {QStringLiteral("converged"), mr.report.chords.converged()}};
        if (mr.report.topologyCubesAtRefine1 >= 0)
            m[QStringLiteral("topology_cubes_at_refine_1")] = double(mr.report.topologyCubesAtRefine1);
        j[QStringLiteral("mesh")] = m;
        if (o.json)
            QTextStream(stdout) << QJsonDocument(j).toJson(QJsonDocument::Compact) << '\n';
        else
            QTextStream(stdout) << QStringLiteral("%1: %2 vertices, %3 triangles, max residual %4 of the value range, %5 ms\n")
                                       .arg(o.exportMesh)
                                       .arg(mr.mesh.vertexCount())
                                       .arg(mr.mesh.triangleCount())
                                       .arg(relResidual, 0, 'e', 2)
                                       .arg(meshMs + writeMs, 0, 'f', 1);
        return 0;
    }

    if (o.fieldError) {
        if (!input.source)
            throw InputError("--field-error needs an analytic input (the exact field), not a volume");
        const FieldError fe = measureFieldError(*input.source, *built.grid, o.samples, o.seed);
        j[QStringLiteral("field_error_max")] = fe.maxRel;
        j[QStringLiteral("field_error_mean")] = fe.meanRel;
        j[QStringLiteral("field_error_points")] = double(o.samples);
        if (o.json) {
            QTextStream(stdout) << QJsonDocument(j).toJson(QJsonDocument::Compact) << '\n';
        } else {
            QTextStream(stdout) << QStringLiteral("%1  N=%2x%3x%4  max rel error %5  mean rel error %6  build %7 ms  %8 bytes\n")
                                       .arg(o.input)
                                       .arg(spec.dims.x)
                                       .arg(spec.dims.y)
                                       .arg(spec.dims.z)
                                       .arg(fe.maxRel, 0, 'e', 3)
                                       .arg(fe.meanRel, 0, 'e', 3)
                                       .arg(buildMs, 0, 'f', 1)
                                       .arg(double(built.grid->floatBytes()), 0, 'f', 0);
        }
        return 0;
    }

    const Camera cam = o.ortho ? Camera::orthoFront(spec.box) : Camera::orbit(spec.box, o.azimuth, o.elevation, o.distance, o.fov);
    j[QStringLiteral("isovalues")] = isoList;
    j[QStringLiteral("size")] = QJsonArray{o.width, o.height};

    RenderImage img;
    if (o.reference) {
        const auto tRender = std::chrono::steady_clock::now();
        img = renderReference(*built.grid, built.pyramid.get(), cam, o.width, o.height, iso);
        j[QStringLiteral("render_ms")] = msSince(tRender);
        j[QStringLiteral("renderer")] = QStringLiteral("reference");
    } else {
        gl::FrameParams fp;
        fp.width = o.width;
        fp.height = o.height;
        fp.camera = cam;
        fp.mode = o.mode;
        fp.maxSteps = o.maxSteps;
        fp.opaqueEnabled = opaque;
        fp.isovalue = iso;
        if (o.opaqueColor)
            fp.shading.surfaceColor = *o.opaqueColor;
        const glm::dvec3 palette[] = {{0.25, 0.55, 0.95}, {0.95, 0.35, 0.3}, {0.3, 0.85, 0.4}, {0.9, 0.8, 0.25}, {0.7, 0.4, 0.9}, {0.3, 0.85, 0.85}};
        for (std::size_t i = 0; i < o.transparent.size(); ++i)
            fp.transparent.push_back({o.transparent[i].value, o.transparent[i].color.value_or(palette[i % 6]), o.transparent[i].opacity});
        for (gl::Slice s : o.slices) {
            s.window = sampleRange;
            fp.slices.push_back(s);
        }
        if (o.clip) {
            fp.clipEnabled = true;
            fp.clipBox = *o.clip;
        }
        fp.outputHitDepth = true;
        tool::OffscreenRenderer offscreen("use --reference for the CPU tracer");
        gl::OffscreenContext& ctx = offscreen.context;
        gl::Renderer& renderer = offscreen.renderer;
        if (o.memoryBudget > 0)
            renderer.setMemoryBudget(o.memoryBudget);
        const auto timeFrames = [&](std::vector<double>& frameMs) {
            for (int f = 0; f < o.frames; ++f) {
                const auto t0 = std::chrono::steady_clock::now();
                if (!renderer.draw(fp))
                    throw InputError(renderer.errorString());
                renderer.finish();
                frameMs.push_back(msSince(t0));
            }
            std::vector<double> sorted = frameMs;
            std::sort(sorted.begin(), sorted.end());
            return sorted.size() % 2 ? sorted[sorted.size() / 2] : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
        };
        j[QStringLiteral("sparse")] = o.sparse;
        if (o.sparse && o.compareDense) {
            // Dense first, in the same process and context, so the two frame times compare
            // (without PaperMarch's monomials: Exact mode does not use them).
            renderer.setPaperMarchEnabled(false);
            if (!renderer.setGrid(*built.grid, *built.pyramid))
                throw InputError(renderer.errorString());
            std::vector<double> denseMs;
            j[QStringLiteral("dense_frame_ms_median")] = timeFrames(denseMs);
            j[QStringLiteral("dense_gpu_bytes")] = double(renderer.gpuMemory().total());
        }
        if (o.sparse) {
            if (!renderer.setSparseGrid(*sparseBuilt.grid, gl::SparseUpload{o.half}))
                throw InputError(renderer.errorString());
            if (o.half && !renderer.isSparseHalfFloat()) { // refused (overflow): the float atlas is what was uploaded
                j[QStringLiteral("sparse_bytes")] = double(sparseBuilt.grid->gpuBytes());
                j[QStringLiteral("sparse_coefficient_bytes")] = double(sparseBuilt.grid->coefficientBytes());
            }
        } else if (!renderer.setGrid(*built.grid, *built.pyramid)) {
            throw InputError(renderer.errorString());
        }
        std::vector<double> frameMs;
        const double median = timeFrames(frameMs);
        if (!renderer.readback(img))
            throw std::runtime_error(renderer.errorString());
        const gl::GpuMemory mem = renderer.gpuMemory();
        j[QStringLiteral("renderer")] = QStringLiteral("gl");
        j[QStringLiteral("gl_renderer")] = QString::fromStdString(renderer.rendererString());
        j[QStringLiteral("mode")] = o.mode == gl::RenderMode::Exact ? QStringLiteral("exact") : QStringLiteral("paper");
        if (o.mode == gl::RenderMode::PaperMarch)
            j[QStringLiteral("max_steps")] = o.maxSteps;
        j[QStringLiteral("gpu_bytes")] = double(mem.total());
        if (o.sparse) {
            j[QStringLiteral("half_float")] = renderer.isSparseHalfFloat();
            if (!renderer.halfFloatError().empty())
                j[QStringLiteral("half_float_refused")] = QString::fromStdString(renderer.halfFloatError());
        }
        j[QStringLiteral("gpu_bytes_coefficients")] = double(mem.coefficients);
        j[QStringLiteral("gpu_bytes_pyramid")] = double(mem.pyramid);
        j[QStringLiteral("gpu_bytes_cell_bounds")] = double(mem.cellBounds);
        j[QStringLiteral("gpu_bytes_paper_monomials")] = double(mem.paperMonomials);
        j[QStringLiteral("gpu_bytes_brick_slots")] = double(mem.brickSlots);
        j[QStringLiteral("frames")] = o.frames;
        j[QStringLiteral("frame_ms_median")] = median;
        j[QStringLiteral("render_ms")] = std::accumulate(frameMs.begin(), frameMs.end(), 0.0);
        if (o.heatmap) {
            // A second frame of the counting shader variant (its pixels equal the frame's).
            fp.debugCounters = true;
            gl::WorkCounters wc;
            if (!renderer.draw(fp) || !renderer.readbackCounters(wc))
                throw std::runtime_error(renderer.errorString());
            const gl::WorkSummary ws = gl::summarizeCounters(wc);
            static const char* names[] = {"cells", "polys", "roots", "pyramid"};
            QJsonObject work;
            const double hits = std::max(1.0, double(img.hitCount()));
            for (int k = 0; k < 4; ++k) {
                const auto i = std::size_t(k);
                work[QLatin1String(names[k])] = QJsonObject{{QStringLiteral("total"), ws.sum[i]},
                                                            {QStringLiteral("per_pixel"), ws.sum[i] / double(std::max<std::int64_t>(1, ws.pixels))},
                                                            {QStringLiteral("per_hit_pixel"), ws.sum[i] / hits},
                                                            {QStringLiteral("max"), ws.max[i]},
                                                            {QStringLiteral("block_spread"), ws.sum[i] > 0 ? ws.blockMaxSum[i] / ws.sum[i] : 1.0}};
            }
            j[QStringLiteral("work")] = work;
            img.rgba = gl::counterHeatmap(wc, *o.heatmap, o.heatmapMax);
        }
        ctx.makeCurrent();
        renderer.release();
    }
    j[QStringLiteral("hit_pixels")] = double(img.hitCount());

    QString err;
    if (!o.out.isEmpty() && !tool::writePng(o.out, img.width, img.height, img.rgba, &err))
        throw InputError(err.toStdString());
    if (!o.depth.isEmpty() && !tool::writePfm(o.depth, img.width, img.height, img.depth, &err))
        throw InputError(err.toStdString());
    if (o.json)
        QTextStream(stdout) << QJsonDocument(j).toJson(QJsonDocument::Compact) << '\n';
    return 0;
}

} // namespace

int main(int argc, char** argv)
{
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("polyiso-render"));
    return tool::runTool("polyiso-render", [&] { return run(parseOptions(app)); });
}
