// polyiso-bench-sparse: what sparse bricked grids cost and save, next to their error.
// For each case (the MRI brain at a typical iso range, the thin analytic shell at several N, a
// narrow-band OpenVDB level set made here with OpenVDB's own tools, and with --full a thin
// shell at N = 1024 whose dense grid does not fit the memory limit) it builds the sparse grid
// (tiles when the dense grid is too large, and always for the VDB file), the dense grid where
// it fits, uploads both to two renderers in one GL context, and renders them interleaved frame
// by frame so that machine load falls on both alike. Reported: bricks stored / total, GPU bytes
// (renderer totals, coefficient textures, half-float estimate with its error bound), build and
// frame times with their ratio, and the sparse frame's difference to the dense frame (hit-mask
// mismatches, largest depth difference in cells). Writes sparse.json and sparse.md into --out.
#include "core/build.h"
#include "core/parallel.h"
#include "gl/offscreencontext.h"
#include "gl/renderer.h"
#include "sources/sources.h"
#include "sparse/sparsebuild.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

// After OpenVDB: TBB must not see Qt's keyword macros.
#include "common/offscreen.h"
#include "common/options.h"

#include <QCommandLineParser>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QGuiApplication>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTextStream>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

using namespace polyiso;

namespace {

struct Case {
    QString id;              ///< --cases name
    QString name;
    QString spec;            ///< openSource spec; empty for the generated level set
    int n = 0;               ///< cells along the longest axis (0 = native)
    std::optional<double> iso;  ///< default: the input's
    double rangeHalfWidth = 0.0; ///< iso range = iso +- this
    double levelSetVoxel = 0.0;  ///< > 0: generate a unit-radius level set sphere with this voxel size
};

double msSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

QString mib(double bytes) { return QString::number(bytes / (1024.0 * 1024.0), 'f', 1); }

std::string writeLevelSet(const QString& dir, double voxel)
{
    openvdb::initialize();
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), float(voxel), 3.0f);
    g->setName("sphere");
    const std::string path = QDir(dir).absoluteFilePath(QStringLiteral("levelset-sphere-%1.vdb").arg(qRound(1.0 / voxel))).toStdString();
    openvdb::io::File(path).write({g});
    return path;
}

struct Options {
    bool full = false;
    QString outDir;
    int frames = 5;
    int size = 384;          ///< frames are size x size
    std::int64_t memoryLimit = 0;
    QString data;
    std::vector<Case> cases;
};

Options parseOptions(const QCoreApplication& app)
{
    QCommandLineParser p;
    p.setApplicationDescription(QStringLiteral("Sparse bricked grids against dense ones: GPU bytes, build and frame time, and the difference of the frames."));
    p.addHelpOption();
    const QCommandLineOption full(QStringLiteral("full"), QStringLiteral("also the larger cases: level set of radius 400 voxels, thin shell at N=512 and N=1024 (sparse only: its dense build is over the memory limit)"));
    const QCommandLineOption out(QStringLiteral("out"), QStringLiteral("output folder (default docs/bench)"), QStringLiteral("DIR"), QStringLiteral("docs/bench"));
    const QCommandLineOption frames(QStringLiteral("frames"), QStringLiteral("timed frames per grid (default 5)"), QStringLiteral("K"), QStringLiteral("5"));
    const QCommandLineOption size(QStringLiteral("size"), QStringLiteral("frame size (default 384)"), QStringLiteral("PIXELS"), QStringLiteral("384"));
    const QCommandLineOption memLimit(QStringLiteral("memory-limit"), QStringLiteral("host bytes a dense build may take (default 2 GiB)"), QStringLiteral("BYTES"), QString::number(2LL << 30));
    const QCommandLineOption data(QStringLiteral("data"), QStringLiteral("folder with volumes/ch2bet.nii.gz (default tests/data)"), QStringLiteral("DIR"), QStringLiteral(POLYISO_SOURCE_DIR "/tests/data"));
    const QCommandLineOption casesOpt(QStringLiteral("cases"), QStringLiteral("comma-separated cases instead of the preset: mri, mri-iso, shell128, shell256, hydrogen64, hydrogen128, levelset, levelset400, shell512, shell1024"), QStringLiteral("LIST"));
    p.addOptions({full, out, frames, size, memLimit, data, casesOpt});
    tool::parseCommandLine(p, app.arguments());
    if (!p.positionalArguments().isEmpty())
        throw tool::UsageError("unexpected argument '" + p.positionalArguments().front().toStdString() + "' (try --help)");
    Options o;
    o.frames = int(tool::parseInteger(p.value(frames), "--frames", 1, 1000000));
    o.size = int(tool::parseInteger(p.value(size), "--size", 16, 4096));
    o.memoryLimit = tool::parseInteger(p.value(memLimit), "--memory-limit", 1, std::int64_t(1) << 50);
    o.outDir = p.value(out);
    o.full = p.isSet(full);
    o.data = p.value(data);

    const bool isFull = o.full;
    const QString mri = o.data + QStringLiteral("/volumes/ch2bet.nii.gz");
    const QString shell = QStringLiteral("analytic:thin-shell");
    const std::vector<Case> all = {
        {QStringLiteral("mri"), QStringLiteral("MRI ch2bet, iso 46 +- 5"), mri, 0, 46.0, 5.0, 0.0},
        {QStringLiteral("mri-iso"), QStringLiteral("MRI ch2bet, iso 46 (no range)"), mri, 0, 46.0, 0.0, 0.0},
        {QStringLiteral("shell128"), QStringLiteral("thin shell N=128"), shell, 128, std::nullopt, 0.0, 0.0},
        {QStringLiteral("shell256"), QStringLiteral("thin shell N=256"), shell, 256, std::nullopt, 0.0, 0.0},
        {QStringLiteral("hydrogen64"), QStringLiteral("hydrogen N=64"), QStringLiteral("analytic:hydrogen"), 64, std::nullopt, 0.0, 0.0},
        {QStringLiteral("hydrogen128"), QStringLiteral("hydrogen N=128"), QStringLiteral("analytic:hydrogen"), 128, std::nullopt, 0.0, 0.0},
        {QStringLiteral("levelset"), QStringLiteral("VDB level set, radius 200 voxels"), QString(), 0, 0.0, 0.0, 0.005},
        {QStringLiteral("levelset400"), QStringLiteral("VDB level set, radius 400 voxels"), QString(), 0, 0.0, 0.0, 0.0025},
        {QStringLiteral("shell512"), QStringLiteral("thin shell N=512"), shell, 512, std::nullopt, 0.0, 0.0},
        {QStringLiteral("shell1024"), QStringLiteral("thin shell N=1024"), shell, 1024, std::nullopt, 0.0, 0.0},
    };
    QStringList ids = isFull ? QStringList{"mri", "mri-iso", "shell128", "shell256", "hydrogen64", "hydrogen128", "levelset", "levelset400", "shell512", "shell1024"}
                             : QStringList{"mri", "mri-iso", "shell128", "shell256", "hydrogen64", "hydrogen128", "levelset"};
    if (p.isSet(casesOpt))
        ids = p.value(casesOpt).split(QLatin1Char(','), Qt::SkipEmptyParts);
    for (const QString& id : ids) {
        const auto it = std::find_if(all.begin(), all.end(), [&](const Case& c) { return c.id == id; });
        if (it == all.end())
            throw tool::UsageError("unknown case '" + id.toStdString() + "' (known: mri, mri-iso, shell128, shell256, hydrogen64, hydrogen128, levelset, levelset400, shell512, shell1024)");
        o.cases.push_back(*it);
    }
    return o;
}

int run(const Options& o)
{
    const QString& outDir = o.outDir;
    if (!QDir().mkpath(outDir))
        throw tool::UsageError("cannot create " + outDir.toStdString());
    const bool isFull = o.full;
    const int nFrames = o.frames, px = o.size;
    const qint64 limit = o.memoryLimit;
    const std::vector<Case>& cases = o.cases;

    gl::OffscreenContext ctx;
    tool::createOffscreenContext(ctx);
    std::string glName;
    QTemporaryDir scratch; // the generated level sets (tens of MB), removed at exit
    if (!scratch.isValid())
        throw std::runtime_error("cannot create a temporary folder");

    QJsonArray rows;
    QString table;
    QTextStream t(&table);
    for (const Case& c : cases) {
        // Fresh renderers per case, released before the next one (GL objects need the context).
        gl::Renderer dense, sparse, half;
        struct Release {
            gl::OffscreenContext& ctx;
            gl::Renderer &a, &b, &c;
            ~Release()
            {
                ctx.makeCurrent();
                a.release();
                b.release();
                c.release();
            }
        } release{ctx, dense, sparse, half};
        try {
            ctx.makeCurrent();
            if (!dense.initialize(ctx.resolver()) || !sparse.initialize(ctx.resolver()) || !half.initialize(ctx.resolver()))
                throw std::runtime_error("GL renderer: " + dense.errorString() + " " + sparse.errorString() + " " + half.errorString());
            glName = sparse.rendererString();
            const std::string spec = c.levelSetVoxel > 0.0 ? writeLevelSet(scratch.path(), c.levelSetVoxel) : c.spec.toStdString();
            const FieldInput in = openSource(spec);
            BuildOptions bo;
            bo.cellsLongest = c.n;
            const double iso = c.iso ? *c.iso : in.defaultIsovalue;
            RangeOfInterest roi;
            roi.isovalues = {iso};
            double halfWidth = c.rangeHalfWidth;
            if (c.levelSetVoxel > 0.0)
                halfWidth = 0.5 * c.levelSetVoxel; // half a voxel either side of the surface
            if (halfWidth > 0.0)
                roi.isoRange = glm::dvec2(iso - halfWidth, iso + halfWidth);

            const GridSpec g = c.n > 0 ? GridSpec::fromLongestAxis(in.domain(), c.n, kMaxSparseCells) : in.nativeGrid();
            const std::int64_t denseNeed = estimateBuildBytes(g.dims);
            const bool doDense = denseNeed <= limit;

            SparseBuildOptions sbo;
            sbo.denseLimitBytes = std::min<std::int64_t>(sbo.denseLimitBytes, limit);
            SparseOptions sopt;
            sopt.memoryBudget = std::int64_t(1) << 30; // 1 GiB of GPU memory for the sparse grid
            auto t0 = std::chrono::steady_clock::now();
            const BuiltSparse bs = buildSparse(in, bo, roi, sopt, sbo);
            const double sparseBuildMs = msSince(t0);
            const SparseGrid& sg = *bs.grid;
            // The isovalue moved by a tenth of the value range, out of the range of interest:
            // re-bricked from this grid (rebrickSparse) against a fresh build for it.
            RangeOfInterest moved;
            moved.isovalues = {iso + 0.1 * (bs.sampleRange.y - bs.sampleRange.x)};
            t0 = std::chrono::steady_clock::now();
            const BuiltSparse rb = rebrickSparse(in, bo, bs, moved, sopt, sbo);
            const double rebrickMs = msSince(t0);
            t0 = std::chrono::steady_clock::now();
            const BuiltSparse fb = buildSparse(in, bo, moved, sopt, sbo);
            const double movedBuildMs = msSince(t0);
            const bool sameBricks = rb.grid->storedCount() == fb.grid->storedCount();
            ctx.makeCurrent();
            if (!sparse.setSparseGrid(sg))
                throw std::runtime_error("sparse upload: " + sparse.errorString());
            const gl::GpuMemory sm = sparse.gpuMemory();
            if (!half.setSparseGrid(sg, gl::SparseUpload{true}))
                throw std::runtime_error("sparse half upload: " + half.errorString());
            const bool halfOk = half.isSparseHalfFloat();
            const gl::GpuMemory hm = half.gpuMemory();

            BuiltGrid bd;
            double denseBuildMs = 0.0;
            gl::GpuMemory dm;
            if (doDense) {
                t0 = std::chrono::steady_clock::now();
                bd = buildGrid(in, bo);
                denseBuildMs = msSince(t0);
                dense.setPaperMarchEnabled(false);
                if (!dense.setGrid(*bd.grid, *bd.pyramid))
                    throw std::runtime_error("dense upload: " + dense.errorString());
                dm = dense.gpuMemory();
            }

            gl::FrameParams fp;
            fp.width = fp.height = px;
            fp.camera = Camera::orbit(g.box, 30.0, 20.0, 1.6, 30.0);
            fp.isovalue = iso;
            fp.outputHitDepth = true;
            std::vector<double> dms, sms, hms;
            RenderImage di, si, hi;
            for (int round = 0; round <= nFrames; ++round) {
                for (int which = 0; which < 3; ++which) {
                    gl::Renderer& r = which == 0 ? dense : which == 1 ? sparse : half;
                    if ((which == 0 && !doDense) || (which == 2 && !halfOk))
                        continue;
                    t0 = std::chrono::steady_clock::now();
                    if (!r.draw(fp))
                        throw std::runtime_error("frame: " + r.errorString());
                    r.finish();
                    const double ms = msSince(t0);
                    if (round == 0) {
                        if (!r.readback(which == 0 ? di : which == 1 ? si : hi))
                            throw std::runtime_error("readback: " + r.errorString());
                    } else {
                        (which == 0 ? dms : which == 1 ? sms : hms).push_back(ms);
                    }
                }
            }
            const double cell = glm::length(g.cellSizeWS()) / std::sqrt(3.0);
            // Pixels hit by one frame only, and the largest depth difference (cells) elsewhere.
            auto compare = [&](const RenderImage& a, const RenderImage& b, std::int64_t& mismatch, double& depthDiff) {
                mismatch = 0;
                depthDiff = 0.0;
                for (std::size_t i = 0; i < a.depth.size() && i < b.depth.size(); ++i) {
                    const bool ha = std::isfinite(a.depth[i]), hb = std::isfinite(b.depth[i]);
                    if (ha != hb)
                        ++mismatch;
                    else if (ha)
                        depthDiff = std::max(depthDiff, double(std::abs(a.depth[i] - b.depth[i])) / cell);
                }
            };
            std::int64_t mismatch = 0, halfMismatch = 0;
            double depthDiff = 0.0, halfDepthDiff = 0.0;
            if (doDense)
                compare(di, si, mismatch, depthDiff);
            if (halfOk)
                compare(si, hi, halfMismatch, halfDepthDiff);
            const double dFrame = median(dms), sFrame = median(sms), hFrame = median(hms);
            QJsonObject row{{QStringLiteral("case"), c.name},
                            {QStringLiteral("grid"), QJsonArray{g.dims.x, g.dims.y, g.dims.z}},
                            {QStringLiteral("isovalue"), iso},
                            {QStringLiteral("iso_range"), QJsonArray{sg.valueRange().x, sg.valueRange().y}},
                            {QStringLiteral("sparse_build"), bs.tiled ? QStringLiteral("tiled") : QStringLiteral("dense")},
                            {QStringLiteral("tiles_sampled"), double(bs.tilesSampled)},
                            {QStringLiteral("tiles_uniform"), double(bs.tilesUniform)},
                            {QStringLiteral("bricks_stored"), double(sg.storedCount())},
                            {QStringLiteral("bricks_constant"), double(sg.constantCount())},
                            {QStringLiteral("bricks_total"), double(sg.brickCount())},
                            {QStringLiteral("sparse_gpu_bytes"), double(sm.total())},
                            {QStringLiteral("sparse_coefficient_bytes"), double(sm.coefficients)},
                            {QStringLiteral("sparse_half_gpu_bytes"), halfOk ? QJsonValue(double(hm.total())) : QJsonValue()},
                            {QStringLiteral("sparse_half_frame_ms_median"), halfOk ? QJsonValue(hFrame) : QJsonValue()},
                            {QStringLiteral("half_mask_mismatch_pixels"), halfOk ? QJsonValue(double(halfMismatch)) : QJsonValue()},
                            {QStringLiteral("half_depth_diff_max_cells"), halfOk ? QJsonValue(halfDepthDiff) : QJsonValue()},
                            {QStringLiteral("half_float_error_bound"), sg.halfFloatError()},
                            {QStringLiteral("dense_coefficient_bytes"), double(sg.denseCoefficientBytes())},
                            {QStringLiteral("dense_gpu_bytes_estimate"), double(sg.denseGpuBytes())},
                            {QStringLiteral("dense_gpu_bytes"), doDense ? QJsonValue(double(dm.total())) : QJsonValue()},
                            {QStringLiteral("dense_build_needs_bytes"), double(denseNeed)},
                            {QStringLiteral("sparse_build_ms"), sparseBuildMs},
                            {QStringLiteral("moved_isovalue"), moved.isovalues[0]},
                            {QStringLiteral("rebrick_ms"), rebrickMs},
                            {QStringLiteral("rebrick_tiles_sampled"), double(rb.tilesSampled)},
                            {QStringLiteral("moved_build_ms"), movedBuildMs},
                            {QStringLiteral("moved_build_tiles_sampled"), double(fb.tilesSampled)},
                            {QStringLiteral("rebrick_same_bricks"), sameBricks},
                            {QStringLiteral("dense_build_ms"), doDense ? QJsonValue(denseBuildMs) : QJsonValue()},
                            {QStringLiteral("sparse_frame_ms_median"), sFrame},
                            {QStringLiteral("dense_frame_ms_median"), doDense ? QJsonValue(dFrame) : QJsonValue()},
                            {QStringLiteral("frame_ratio_sparse_to_dense"), doDense && dFrame > 0 ? QJsonValue(sFrame / dFrame) : QJsonValue()},
                            {QStringLiteral("mask_mismatch_pixels"), doDense ? QJsonValue(double(mismatch)) : QJsonValue()},
                            {QStringLiteral("depth_diff_max_cells"), doDense ? QJsonValue(depthDiff) : QJsonValue()},
                            {QStringLiteral("hit_pixels"), double(si.hitCount())}};
            rows.append(row);
            const double coeffFrac = double(sg.coefficientBytes()) / double(sg.denseCoefficientBytes());
            // Without a measured dense renderer (too large to build), its bytes as SparseGrid estimates them.
            const double denseTotal = doDense ? double(dm.total()) : double(sg.denseGpuBytes());
            t << "| " << c.name << " | " << g.dims.x << "x" << g.dims.y << "x" << g.dims.z << " | " << (bs.tiled ? "tiled" : "dense, bricked")
              << " | " << sg.storedCount() << " / " << sg.brickCount() << " | "
              << (doDense ? mib(denseTotal) : QStringLiteral("%1 (est.)").arg(mib(denseTotal))) << " -> " << mib(double(sm.total()))
              << QStringLiteral(" (%1%)").arg(100.0 * double(sm.total()) / denseTotal, 0, 'f', 1) << " | "
              << QString::number(100.0 * coeffFrac, 'f', 1) << " | "
              << (halfOk ? QStringLiteral("%1 (%2); %3 px, %4 cells, %5 ms")
                               .arg(100.0 * double(hm.total()) / denseTotal, 0, 'f', 1)
                               .arg(sg.halfFloatError(), 0, 'g', 2)
                               .arg(halfMismatch)
                               .arg(halfDepthDiff, 0, 'g', 2)
                               .arg(hFrame, 0, 'f', 1)
                         : QStringLiteral("refused: ") + QString::fromStdString(half.halfFloatError()))
              << " | " << (doDense ? QString::number(denseBuildMs, 'f', 0) : QStringLiteral("-")) << " / "
              << QString::number(sparseBuildMs, 'f', 0) << " | " << QString::number(rebrickMs, 'f', 0) << " / "
              << QString::number(movedBuildMs, 'f', 0) << (sameBricks ? "" : " (bricks differ!)") << " | "
              << (doDense ? QString::number(dFrame, 'f', 1) : QStringLiteral("-")) << " / "
              << QString::number(sFrame, 'f', 1) << (doDense ? QStringLiteral(" (%1)").arg(sFrame / dFrame, 0, 'f', 2) : QString()) << " | "
              << (doDense ? QString::number(mismatch) : QStringLiteral("-")) << " | "
              << (doDense ? QString::number(depthDiff, 'g', 2) : QStringLiteral("-")) << " |\n";
            std::fprintf(stderr, "polyiso-bench-sparse: %s done (sparse %s MiB, %lld/%lld bricks)\n", qPrintable(c.name),
                         qPrintable(mib(double(sm.total()))), (long long)sg.storedCount(), (long long)sg.brickCount());
        } catch (const std::exception& e) {
            std::fprintf(stderr, "polyiso-bench-sparse: %s: %s\n", qPrintable(c.name), e.what());
            rows.append(QJsonObject{{QStringLiteral("case"), c.name}, {QStringLiteral("error"), QString::fromUtf8(e.what())}});
            t << "| " << c.name << " | failed: " << QString::fromUtf8(e.what()) << " ||||||||||\n";
        }
    }
    t.flush();
    QString md;
    QTextStream h(&md);
    h << "# Sparse bricked grids against dense ones\n\n"
      << "Generated by `polyiso-bench-sparse" << (isFull ? " --full" : "") << "` on "
      << QDateTime::currentDateTimeUtc().toString(Qt::ISODate) << ", " << QString::fromStdString(glName) << ", " << workerCount()
      << " core threads, " << px << "x" << px << " frames, median of " << nFrames
      << " interleaved frames. GPU bytes are what each renderer holds (coefficients, per-cell ranges, pyramid, brick slots); "
         "dense grids too large to build show SparseGrid's estimate of them; 'coeff' compares the coefficient textures alone; "
         "'half' is the sparse grid with its atlas in half floats, uploaded and rendered in the same run: its share of the "
         "dense bytes, the error bound |g - g_half|, and against the float sparse frame the pixels hit by one only, the largest "
         "depth difference in cells and the frame time. 'Moved iso': the isovalue moved by a tenth of the value range, "
         "re-bricked from the grid (rebrickSparse: kept bricks copied, only tiles with newly needed bricks sampled) against a "
         "fresh sparse build. Frame ratio = sparse / dense, same run. 'Mismatch' counts pixels hit by "
         "one frame only; depth is the largest |depth difference| in cells.\n\n"
      << "| case | grid | build | bricks stored / total | GPU MiB dense -> sparse (%) | coeff % | half: % (error); vs float | build ms dense / sparse | moved iso: re-brick / build ms | frame ms dense / sparse (ratio) | mismatch px | depth diff (cells) |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
      << table;
    h.flush();
    QFile jf(QDir(outDir).absoluteFilePath(QStringLiteral("sparse.json")));
    QFile mf(QDir(outDir).absoluteFilePath(QStringLiteral("sparse.md")));
    if (!jf.open(QIODevice::WriteOnly) || !mf.open(QIODevice::WriteOnly))
        throw std::runtime_error("cannot write into " + outDir.toStdString());
    jf.write(QJsonDocument(QJsonObject{{QStringLiteral("schema"), QStringLiteral("polyiso-bench-sparse/1")},
                                       {QStringLiteral("gl_renderer"), QString::fromStdString(glName)},
                                       {QStringLiteral("core_threads"), workerCount()},
                                       {QStringLiteral("size"), px},
                                       {QStringLiteral("frames"), nFrames},
                                       {QStringLiteral("rows"), rows}})
                     .toJson());
    mf.write(md.toUtf8());
    std::fputs(qPrintable(md), stdout);
    return 0;
}

} // namespace

int main(int argc, char** argv)
{
    qputenv("QT_QPA_PLATFORM", "offscreen");
    QGuiApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("polyiso-bench-sparse"));
    return tool::runTool("polyiso-bench-sparse", [&] { return run(parseOptions(app)); });
}
