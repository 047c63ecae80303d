// polyiso-bench-interactive (run as `polyiso-bench --interactive ...`, which hands its arguments
// over): a real PolyIsoWidget on a display (or Xvfb) through a scripted orbit of the demo's
// default scene; prints the drag frame times, the resolution the frame budget chose and the
// time until the full-resolution frame after the drag. A process of its own: the other benches
// link OSMesa, whose gl* symbols must not meet the widget's GL.
#include "common/options.h"
#include "scenejson.h"

#include <polyiso/polyisocamera.h>
#include <polyiso/polyisowidget.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTimer>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

namespace polyiso::bench {
namespace {

struct InteractiveOptions {
    QString scene;
    tool::FrameSize size{1280, 800};
    int frames = 60;
    double degreesPerFrame = 3.0;
    double targetMs = -1.0; // < 0: the widget's default
    bool json = false;
};

InteractiveOptions parseInteractive(const QStringList& args)
{
    QCommandLineParser p;
    p.setApplicationDescription(QStringLiteral(
        "Drives a real PolyIsoWidget on the display (run under xvfb-run without one) through a scripted orbit of a scene "
        "(default: the demo's default scene) while the widget is interactive, then stops; prints the drag frame times "
        "(event to frame on screen), the resolution factor the frame budget chose and the time from the last drag frame "
        "to the finished full-resolution frame."));
    p.addHelpOption();
    const QCommandLineOption interactive(QStringLiteral("interactive"), QStringLiteral("run this bench"));
    const QCommandLineOption scene(QStringLiteral("scene"), QStringLiteral("scene file (polyiso-scene JSON)"), QStringLiteral("FILE"));
    const QCommandLineOption size(QStringLiteral("size"), QStringLiteral("window size (default 1280x800)"), QStringLiteral("WxH"));
    const QCommandLineOption frames(QStringLiteral("frames"), QStringLiteral("drag frames (default 60)"), QStringLiteral("N"));
    const QCommandLineOption degrees(QStringLiteral("degrees"), QStringLiteral("azimuth step per frame (default 3)"), QStringLiteral("D"));
    const QCommandLineOption target(QStringLiteral("target-ms"), QStringLiteral("the widget's targetFrameMs (default: its default, 50)"),
                                    QStringLiteral("MS"));
    const QCommandLineOption json(QStringLiteral("json"), QStringLiteral("one JSON object on stdout"));
    p.addOptions({interactive, scene, size, frames, degrees, target, json});
    tool::parseCommandLine(p, args);
    if (!p.positionalArguments().isEmpty())
        throw tool::UsageError("--interactive takes no positional arguments");
    InteractiveOptions o;
    o.scene = p.isSet(scene) ? p.value(scene) : QStringLiteral(POLYISO_SOURCE_DIR "/resources/scenes/default.json");
    if (p.isSet(size))
        o.size = tool::parseSize(p.value(size), "--size", 64, 8192);
    if (p.isSet(frames))
        o.frames = int(tool::parseInteger(p.value(frames), "--frames", 2, 100000));
    if (p.isSet(degrees))
        o.degreesPerFrame = tool::parseNumber(p.value(degrees), "--degrees");
    if (p.isSet(target)) {
        o.targetMs = tool::parseNumber(p.value(target), "--target-ms");
        if (o.targetMs < 0)
            throw tool::UsageError("--target-ms must be >= 0");
    }
    o.json = p.isSet(json);
    return o;
}

double quantile(std::vector<double> v, double q)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const std::size_t i = std::size_t(pos);
    const double f = pos - double(i);
    return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

/// Runs the event loop until `done` holds or `timeoutMs` passes; false on the timeout.
template <class Done>
bool waitFor(Done done, int timeoutMs)
{
    QElapsedTimer t;
    t.start();
    while (!done()) {
        if (t.elapsed() > timeoutMs)
            return false;
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    }
    return true;
}

int run(const InteractiveOptions& o)
{
    const QString platform = QGuiApplication::platformName();
    if (platform == QLatin1String("offscreen") || platform == QLatin1String("minimal"))
        throw std::runtime_error("the interactive bench needs a display (QT_QPA_PLATFORM is " + platform.toStdString() +
                                 "); run it under xvfb-run on a machine without one");
    QFile f(o.scene);
    if (!f.open(QIODevice::ReadOnly))
        throw tool::UsageError(o.scene.toStdString() + ": cannot be read (" + f.errorString().toStdString() + ")");
    QJsonParseError pe;
    const QJsonObject scene = QJsonDocument::fromJson(f.readAll(), &pe).object();
    if (pe.error != QJsonParseError::NoError || scene.value(QStringLiteral("source")).toString().isEmpty())
        throw tool::UsageError(o.scene.toStdString() + ": not a PolyIso scene");

    PolyIsoWidget w;
    w.resize(o.size.width, o.size.height);
    // As the demo opens a scene: the resolution before the source (one build), every other
    // property once the grid is there.
    const QJsonObject props = scene.value(QStringLiteral("properties")).toObject();
    if (props.contains(QStringLiteral("gridResolution")))
        w.setGridResolution(props.value(QStringLiteral("gridResolution")).toInt());
    if (o.targetMs >= 0)
        w.setTargetFrameMs(o.targetMs);
    bool built = false, failed = false;
    QString failure;
    QObject::connect(&w, &PolyIsoWidget::buildFinished, [&] { built = true; });
    QObject::connect(&w, &PolyIsoWidget::buildFailed, [&](const QString& m) {
        failed = true;
        failure = m;
    });
    int painted = 0;
    QObject::connect(&w, &PolyIsoWidget::frameTimeMsChanged, [&] { ++painted; });
    QElapsedTimer buildTimer;
    buildTimer.start();
    w.setSource(scene.value(QStringLiteral("source")).toString());
    w.show();
    if (!waitFor([&] { return built || failed; }, 600000))
        throw std::runtime_error("the scene did not finish building within 10 minutes");
    if (failed)
        throw std::runtime_error("the scene failed to build: " + failure.toStdString());
    const double buildMs = double(buildTimer.elapsed());
    QString error;
    if (!applySceneProperties(&w, scene, &error))
        throw tool::UsageError(o.scene.toStdString() + ": " + error.toStdString());
    if (!waitFor([&] { return !w.isBuilding(); }, 600000))
        throw std::runtime_error("the scene's properties started a build that did not finish within 10 minutes");
    // The first full-resolution frames (the budget learns their cost).
    for (int i = 0; i < 2; ++i) {
        const int before = painted;
        w.update();
        if (!waitFor([&] { return painted > before; }, 120000))
            throw std::runtime_error("no frame was drawn (" + w.errorString().toStdString() + ")");
    }
    const double fullMs = w.frameTimeMs();

    // The drag: every camera step is one frame, timed from the change to the frame on screen.
    std::vector<double> frameMs, paintMs, scales;
    PolyIsoCamera* cam = w.camera();
    double azimuth = cam->azimuth();
    w.setInteractive(true);
    QElapsedTimer clock;
    clock.start();
    double lastDragEnd = 0.0;
    for (int i = 0; i < o.frames; ++i) {
        const int before = painted;
        const double t0 = double(clock.nsecsElapsed()) * 1e-6;
        azimuth += o.degreesPerFrame;
        cam->setAzimuth(azimuth);
        if (!waitFor([&] { return painted > before; }, 120000))
            throw std::runtime_error("a drag frame was not drawn within 2 minutes");
        QCoreApplication::processEvents(); // the composition of the frame on screen
        lastDragEnd = double(clock.nsecsElapsed()) * 1e-6;
        frameMs.push_back(lastDragEnd - t0);
        paintMs.push_back(w.frameTimeMs());
        scales.push_back(w.frameScale());
    }
    // Stop: the refinement frames follow after refineDelayMs.
    std::vector<double> ladder;
    QObject::connect(&w, &PolyIsoWidget::frameTimeMsChanged, [&] { ladder.push_back(w.frameScale()); });
    w.setInteractive(false);
    if (!waitFor([&] { return !ladder.empty() && ladder.back() >= 1.0; }, 120000))
        throw std::runtime_error("the full-resolution frame did not follow the drag within 2 minutes");
    QCoreApplication::processEvents();
    const double refineMs = double(clock.nsecsElapsed()) * 1e-6 - lastDragEnd;
    const double refinedFullMs = w.frameTimeMs();

    const double dragMedian = quantile(frameMs, 0.5), dragP90 = quantile(frameMs, 0.9);
    const double scaleMedian = quantile(scales, 0.5);
    if (o.json) {
        QString steps;
        for (double s : ladder)
            steps += (steps.isEmpty() ? "" : ", ") + QString::number(s, 'g', 4);
        std::printf("{\"size\": \"%dx%d\", \"frames\": %d, \"target_frame_ms\": %.3g, \"min_scale\": %.3g, \"source\": \"%s\", "
                    "\"build_ms\": %.0f, \"full_frame_ms\": %.1f, \"drag_frame_ms_median\": %.1f, \"drag_frame_ms_p90\": %.1f, "
                    "\"drag_paint_ms_median\": %.1f, \"drag_scale_median\": %.4g, \"drag_scale_min\": %.4g, \"drag_scale_max\": %.4g, "
                    "\"refine_scales\": [%s], \"refine_ms\": %.1f, \"refined_full_frame_ms\": %.1f, \"refine_delay_ms\": %d}\n",
                    o.size.width, o.size.height, o.frames, w.targetFrameMs(), w.interactiveScale(),
                    qPrintable(scene.value(QStringLiteral("source")).toString()), buildMs, fullMs, dragMedian, dragP90,
                    quantile(paintMs, 0.5), scaleMedian, *std::min_element(scales.begin(), scales.end()),
                    *std::max_element(scales.begin(), scales.end()), qPrintable(steps), refineMs, refinedFullMs, w.refineDelayMs());
    } else {
        std::printf("interactive bench: %s at %dx%d, %d drag frames of %.3g degrees, targetFrameMs %.3g, interactiveScale %.3g\n",
                    qPrintable(scene.value(QStringLiteral("source")).toString()), o.size.width, o.size.height, o.frames,
                    o.degreesPerFrame, w.targetFrameMs(), w.interactiveScale());
        std::printf("  full-resolution frame      %8.1f ms (build %.0f ms)\n", fullMs, buildMs);
        std::printf("  drag frame, median / p90   %8.1f / %.1f ms (paint alone %.1f ms)\n", dragMedian, dragP90, quantile(paintMs, 0.5));
        std::printf("  drag resolution factor     %8.3f median (%.3f .. %.3f)\n", scaleMedian,
                    *std::min_element(scales.begin(), scales.end()), *std::max_element(scales.begin(), scales.end()));
        std::printf("  refine to full resolution  %8.1f ms (refineDelayMs %d, %zu frames)\n", refineMs, w.refineDelayMs(), ladder.size());
    }
    return tool::kExitOk;
}

} // namespace
} // namespace polyiso::bench

int main(int argc, char** argv)
{
    QApplication app(argc, argv);
    return polyiso::tool::runTool("polyiso-bench", [&] {
        return polyiso::bench::run(polyiso::bench::parseInteractive(app.arguments()));
    });
}
