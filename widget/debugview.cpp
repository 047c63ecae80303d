// PolyIsoWidget's debug view: per-pixel work counters of the Exact ray caster (the counting
// variant of its shaders, FrameParams::debugCounters) shown as a heat map instead of the shaded
// frame, with a one-line summary. GL only with the context current (paintGL, renderToImage).
#include "polyisowidget_p.h"

#include "gl/heatmap.h"

#include <algorithm>
#include <cstdint>

using namespace polyiso;

namespace {

gl::WorkCounter counterOf(PolyIsoWidget::DebugView v)
{
    switch (v) {
    case PolyIsoWidget::DebugView::PolynomialsBuilt: return gl::WorkCounter::PolynomialsBuilt;
    case PolyIsoWidget::DebugView::RootIterations: return gl::WorkCounter::RootIterations;
    case PolyIsoWidget::DebugView::PyramidTests: return gl::WorkCounter::PyramidTests;
    case PolyIsoWidget::DebugView::None:
    case PolyIsoWidget::DebugView::CellsVisited: break;
    }
    return gl::WorkCounter::CellsVisited;
}

QString counterName(PolyIsoWidget::DebugView v)
{
    switch (v) {
    case PolyIsoWidget::DebugView::PolynomialsBuilt: return PolyIsoWidget::tr("polynomials built");
    case PolyIsoWidget::DebugView::RootIterations: return PolyIsoWidget::tr("root iterations");
    case PolyIsoWidget::DebugView::PyramidTests: return PolyIsoWidget::tr("pyramid tests");
    case PolyIsoWidget::DebugView::None:
    case PolyIsoWidget::DebugView::CellsVisited: break;
    }
    return PolyIsoWidget::tr("cells visited");
}

} // namespace

PolyIsoWidget::DebugView PolyIsoWidget::debugView() const { return d->debugView; }
QString PolyIsoWidget::debugSummary() const { return d->debugSummary; }

void PolyIsoWidget::setDebugView(DebugView view)
{
    if (int(view) < int(DebugView::None) || int(view) > int(DebugView::PyramidTests) || view == d->debugView)
        return;
    d->debugView = view;
    if (view == DebugView::None)
        d->setDebugSummary(QString());
    update();
    emit debugViewChanged(view);
}

void PolyIsoWidgetPrivate::setDebugSummary(const QString& summary)
{
    if (summary == debugSummary)
        return;
    debugSummary = summary;
    emit q->debugSummaryChanged(debugSummary);
}

bool PolyIsoWidgetPrivate::countersDrawn(gl::RenderMode mode) const
{
    return debugView != PolyIsoWidget::DebugView::None && mode == gl::RenderMode::Exact;
}

bool PolyIsoWidgetPrivate::prepareDebugView()
{
    if (debugView == PolyIsoWidget::DebugView::None)
        return false;
    if (countersDrawn(drawnMode()))
        return true;
    setDebugSummary(PolyIsoWidget::tr("%1: no counters in paper march mode (the debug view counts the work of the Exact "
                                      "ray caster; the frame is drawn as usual)")
                        .arg(counterName(debugView)));
    return false;
}

bool PolyIsoWidgetPrivate::heatmapFrame(gl::FrameParams p, RenderImage& out, QString* summary)
{
    p.debugCounters = true;
    gl::WorkCounters wc;
    if (!renderer->draw(p) || !renderer->readbackCounters(wc))
        return false;
    const gl::WorkCounter which = counterOf(debugView);
    out.width = wc.width;
    out.height = wc.height;
    out.rgba = gl::counterHeatmap(wc, which);
    out.depth.clear();
    if (summary) {
        const gl::WorkSummary s = gl::summarizeCounters(wc);
        const auto k = std::size_t(which);
        const double mean = s.sum[k] / double(std::max<std::int64_t>(1, s.pixels));
        *summary = PolyIsoWidget::tr("%1: mean %2, max %3 per pixel").arg(counterName(debugView)).arg(mean, 0, 'f', 1).arg(s.max[k], 0, 'f', 0);
    }
    return true;
}

QString PolyIsoWidgetPrivate::paintDebugFrame(GLuint target, int w, int h, int lw, int lh)
{
    RenderImage img;
    QString summary;
    if (!heatmapFrame(frameParams(lw, lh), img, &summary))
        return QString::fromStdString(renderer->errorString());
    if (!presenter.showImage(target, w, h, img.rgba.data(), img.width, img.height))
        return QString::fromStdString(presenter.errorString());
    setDebugSummary(summary);
    return {};
}
