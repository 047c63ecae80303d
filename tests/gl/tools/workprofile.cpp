// polyiso-workprofile: where the time of an Exact frame goes. Per dataset and N: the median
// frame time of the normal program, of the same frame with no surface hit (isovalue above the
// field's range: traversal and pyramid only), the per-pixel work counters of the counting variant
// (FrameParams::debugCounters), their heat maps as PNGs, and one markdown table row each. The
// counting frame's pixels are checked against the normal frame's (they must be identical).
#include "core/build.h"
#include "core/camera.h"
#include "core/tracer.h"
#include "gl/heatmap.h"
#include "gl/offscreencontext.h"
#include "gl/renderer.h"
#include "sources/sources.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QImage>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

using namespace polyiso;

namespace {
double medianFrameMs(gl::Renderer& r, const gl::FrameParams& p, int frames)
{
    std::vector<double> t;
    r.draw(p); // warm-up (program build)
    r.finish();
    for (int i = 0; i < frames; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        if (!r.draw(p))
            throw std::runtime_error("draw: " + r.errorString());
        r.finish();
        t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

QString baseName(const QString& spec)
{
    QString n = spec.startsWith(QLatin1String("analytic:")) ? spec.mid(9) : QFileInfo(spec).fileName();
    return n.section(QLatin1Char('.'), 0, 0);
}
} // namespace

int main(int argc, char** argv)
{
    QCoreApplication app(argc, argv);
    QCommandLineParser cl;
    cl.setApplicationDescription(QStringLiteral("Exact-mode work counters, heat maps and frame times."));
    cl.addHelpOption();
    const QCommandLineOption optData(QStringLiteral("datasets"), QStringLiteral("comma-separated inputs"), QStringLiteral("LIST"),
                                     QStringLiteral("analytic:hydrogen"));
    const QCommandLineOption optGrids(QStringLiteral("grids"), QStringLiteral("N list"), QStringLiteral("N,..."), QStringLiteral("32,128"));
    const QCommandLineOption optSize(QStringLiteral("size"), QStringLiteral("WxH"), QStringLiteral("WxH"), QStringLiteral("512x512"));
    const QCommandLineOption optCam(QStringLiteral("camera"), QStringLiteral("AZ,EL,DIST,FOV"), QStringLiteral("C"),
                                    QStringLiteral("30,20,1.6,30"));
    const QCommandLineOption optIso(QStringLiteral("iso"), QStringLiteral("isovalue (default: the field's)"), QStringLiteral("V"));
    const QCommandLineOption optFrames(QStringLiteral("frames"), QStringLiteral("timed frames"), QStringLiteral("K"), QStringLiteral("3"));
    const QCommandLineOption optOut(QStringLiteral("out"), QStringLiteral("folder for heat-map PNGs (none if not given)"), QStringLiteral("DIR"));
    const QCommandLineOption optTag(QStringLiteral("tag"), QStringLiteral("file name tag, e.g. before/after"), QStringLiteral("TAG"),
                                    QStringLiteral("now"));
    const QCommandLineOption optPasses(QStringLiteral("start-pass"), QStringLiteral("start pass variants, in this order: off,on"),
                                       QStringLiteral("LIST"), QStringLiteral("off,on"));
    const QCommandLineOption optScale(QStringLiteral("scale"), QStringLiteral("heat-map maxima of cells,polys,root iterations,pyramid tests"),
                                      QStringLiteral("C,P,R,T"), QStringLiteral("64,16,64,32"));
    const QCommandLineOption optRef(QStringLiteral("reference"), QStringLiteral("also count hit pixels missed / extra against the CPU reference"));
    const QCommandLineOption optAb(QStringLiteral("ab-shaders"),
                                   QStringLiteral("A/B timing instead of the profile: two shader folders (POLYISO_SHADER_DIR), one renderer each, their "
                                                  "frames interleaved one by one, in the order AB BA AB ... (start pass on); prints both medians and the median of the per-pair ratios B/A"),
                                   QStringLiteral("DIR_A,DIR_B"));
    const QCommandLineOption optBase(QStringLiteral("base-level"),
                                     QStringLiteral("pyramid level the traversal tests first (Renderer::setPyramidBaseLevel; default -1: per frame)"),
                                     QStringLiteral("K"), QStringLiteral("-1"));
    cl.addOption(optRef);
    cl.addOption(optAb);
    cl.addOption(optBase);
    cl.addOptions({optData, optGrids, optSize, optCam, optIso, optFrames, optOut, optTag, optPasses, optScale});
    cl.process(app);

    const QStringList size = cl.value(optSize).split(QLatin1Char('x'));
    const QStringList cam = cl.value(optCam).split(QLatin1Char(','));
    const QStringList scale = cl.value(optScale).split(QLatin1Char(','));
    if (size.size() != 2 || cam.size() != 4 || scale.size() != 4) {
        std::fprintf(stderr, "bad --size, --camera or --scale\n");
        return 2;
    }
    const int W = size[0].toInt(), H = size[1].toInt(), frames = std::max(1, cl.value(optFrames).toInt());
    gl::OffscreenContext ctx;
    if (!ctx.create(16, 16)) {
        std::fprintf(stderr, "no GL context: %s\n", ctx.errorString().c_str());
        return 1;
    }
    auto initRenderer = [&](gl::Renderer& rr) {
        if (!rr.initialize(ctx.resolver())) {
            std::fprintf(stderr, "renderer: %s\n", rr.errorString().c_str());
            return false;
        }
        rr.setPyramidBaseLevel(cl.value(optBase).toInt());
        return true;
    };
    auto gridFor = [&](const FieldInput& in, const QString& ns) {
        BuildOptions bo;
        bo.cellsLongest = ns.toInt();
        BuiltGrid g = buildGrid(in, bo);
        ctx.makeCurrent();
        return g;
    };
    // The renderer's own W x H target (outputHitDepth; the context's is 16 x 16).
    auto frameFor = [&](const BuiltGrid& g, const FieldInput& in) {
        gl::FrameParams p;
        p.width = W;
        p.height = H;
        p.camera = Camera::orbit(g.grid->grid().box, cam[0].toDouble(), cam[1].toDouble(), cam[2].toDouble(), cam[3].toDouble());
        p.isovalue = cl.isSet(optIso) ? cl.value(optIso).toDouble() : in.defaultIsovalue;
        p.outputHitDepth = true;
        return p;
    };
    gl::Renderer r;
    if (!initRenderer(r))
        return 1;
    if (cl.isSet(optAb)) {
        const QStringList dirs = cl.value(optAb).split(QLatin1Char(','));
        if (dirs.size() != 2) {
            std::fprintf(stderr, "bad --ab-shaders (expected DIR_A,DIR_B)\n");
            return 2;
        }
        gl::Renderer rb;
        if (!initRenderer(rb))
            return 1;
        gl::Renderer* rs[2] = {&r, &rb};
        std::printf("| dataset | N | A ms | B ms | B / A |\n|---|---:|---:|---:|---:|\n");
        for (const QString& spec : cl.value(optData).split(QLatin1Char(','))) {
            const FieldInput in = openSource(spec.toStdString());
            for (const QString& ns : cl.value(optGrids).split(QLatin1Char(','))) {
                const BuiltGrid g = gridFor(in, ns);
                const gl::FrameParams p = frameFor(g, in);
                for (int k = 0; k < 2; ++k) {
                    // The programs are built at the first draw, from the folder in the environment then.
                    qputenv("POLYISO_SHADER_DIR", dirs[k].toLocal8Bit());
                    if (!rs[k]->setGrid(*g.grid, *g.pyramid) || !rs[k]->draw(p)) {
                        std::fprintf(stderr, "%s: %s\n", qPrintable(dirs[k]), rs[k]->errorString().c_str());
                        return 1;
                    }
                    rs[k]->finish();
                }
                std::vector<double> t[2], ratio;
                for (int i = 0; i < frames; ++i) {
                    for (int kk = 0; kk < 2; ++kk) {
                        const int k = (i & 1) ? 1 - kk : kk; // A B, B A, ...: no side is always second
                        const auto t0 = std::chrono::steady_clock::now();
                        if (!rs[k]->draw(p))
                            throw std::runtime_error("draw: " + rs[k]->errorString());
                        rs[k]->finish();
                        t[k].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
                    }
                    ratio.push_back(t[1].back() / t[0].back());
                }
                auto median = [](std::vector<double> v) {
                    std::sort(v.begin(), v.end());
                    return v[v.size() / 2];
                };
                std::printf("| %s | %s | %.1f | %.1f | %.3f |\n", qPrintable(baseName(spec)), qPrintable(ns), median(t[0]), median(t[1]), median(ratio));
                std::fflush(stdout);
            }
        }
        return 0;
    }
    std::printf("| dataset | N | start pass | frame ms | no-hit ms | counting ms | hit px | cells/px | polys/px | root it/px | pyr/px | "
                "cells/hit px | polys/hit px | root it/hit px | divergence (4x4 max / mean, cells; polys; roots) |\n");
    std::printf("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    int failures = 0;
    for (const QString& spec : cl.value(optData).split(QLatin1Char(','))) {
        const FieldInput in = openSource(spec.toStdString());
        for (const QString& ns : cl.value(optGrids).split(QLatin1Char(','))) {
            const BuiltGrid g = gridFor(in, ns);
            if (!r.setGrid(*g.grid, *g.pyramid)) {
                std::fprintf(stderr, "upload: %s\n", r.errorString().c_str());
                return 1;
            }
            const gl::FrameParams p = frameFor(g, in);
            for (const QString& variant : cl.value(optPasses).split(QLatin1Char(','))) {
            r.setStartPassEnabled(variant == QLatin1String("on"));
            const double tFrame = medianFrameMs(r, p, frames);
            gl::FrameParams none = p;
            none.isovalue = double(g.pyramid->levels().back().minMax[0].y) + std::abs(double(g.pyramid->levels().back().minMax[0].y)) + 1.0;
            const double tNone = medianFrameMs(r, none, frames);
            gl::FrameParams pc = p;
            RenderImage normal;
            if (!r.draw(pc) || !r.readback(normal)) {
                std::fprintf(stderr, "draw: %s\n", r.errorString().c_str());
                return 1;
            }
            pc.debugCounters = true;
            const double tCount = medianFrameMs(r, pc, 1);
            RenderImage counted;
            gl::WorkCounters wc;
            if (!r.draw(pc) || !r.readback(counted) || !r.readbackCounters(wc)) {
                std::fprintf(stderr, "counting draw: %s\n", r.errorString().c_str());
                return 1;
            }
            if (cl.isSet(optRef)) {
                const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, W, H, p.isovalue, p.shading);
                long long missed = 0, extra = 0, refHits = 0;
                for (std::size_t i = 0; i < ref.depth.size(); ++i) {
                    const bool a = std::isfinite(normal.depth[i]), b = std::isfinite(ref.depth[i]);
                    refHits += b;
                    missed += b && !a;
                    extra += a && !b;
                }
                std::fprintf(stderr, "%s N=%s start pass %s: reference hits %lld, missed %lld, extra %lld\n", qPrintable(spec), qPrintable(ns),
                             qPrintable(variant), refHits, missed, extra);
            }
            if (counted.rgba != normal.rgba) {
                std::fprintf(stderr, "%s N=%s: the counting frame's pixels differ from the normal frame's\n", qPrintable(spec), qPrintable(ns));
                ++failures;
            }
            std::int64_t hits = 0;
            gl::WorkCounters wh = wc; // counters of the pixels with a hit only
            for (std::size_t i = 0; i < normal.depth.size(); ++i) {
                if (std::isfinite(normal.depth[i]))
                    ++hits;
                else
                    wh.perPixel[i] = glm::vec4(0.0f);
            }
            const gl::WorkSummary s = gl::summarizeCounters(wc);
            const gl::WorkSummary sh = gl::summarizeCounters(wh);
            const double px = double(s.pixels), hp = double(std::max<std::int64_t>(1, hits));
            auto div = [&](int k) { return s.sum[std::size_t(k)] > 0 ? s.blockMaxSum[std::size_t(k)] / s.sum[std::size_t(k)] : 0.0; };
            std::printf("| %s | %s | %s | %.0f | %.0f | %.0f | %lld | %.2f | %.2f | %.2f | %.2f | %.1f | %.2f | %.1f | %.2f; %.2f; %.2f |\n",
                        qPrintable(baseName(spec)), qPrintable(ns), qPrintable(variant), tFrame, tNone, tCount, (long long)hits, s.sum[0] / px, s.sum[1] / px,
                        s.sum[2] / px, s.sum[3] / px, sh.sum[0] / hp, sh.sum[1] / hp, sh.sum[2] / hp, div(0), div(1), div(2));
            std::fflush(stdout);
            if (cl.isSet(optOut)) {
                QDir().mkpath(cl.value(optOut));
                const char* names[4] = {"cells", "polys", "roots", "pyramid"};
                for (int k = 0; k < 4; ++k) {
                    const std::vector<std::uint8_t> rgba = gl::counterHeatmap(wc, gl::WorkCounter(k), scale[k].toDouble());
                    QImage im(rgba.data(), W, H, W * 4, QImage::Format_RGBA8888);
                    const QString file = QStringLiteral("%1/heat-%2-N%3-%4-%5%6.png")
                                             .arg(cl.value(optOut), baseName(spec), ns, QString::fromLatin1(names[k]), cl.value(optTag),
                                                  variant == QLatin1String("on") ? QStringLiteral("-startpass") : QString());
                    if (!im.save(file))
                        std::fprintf(stderr, "cannot write %s\n", qPrintable(file));
                }
            }
            }
        }
    }
    return failures == 0 ? 0 : 1;
}
