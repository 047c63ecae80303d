#include "polyisowidget_p.h"

#include <polyiso/polyisocamera.h>

#include <QTimer>

#include <algorithm>

using namespace polyiso;
using widget::toGlm;

namespace {
/// The renderer's default GPU budget (sparse/gpulayout.h), used when memoryBudget is 0.
constexpr qint64 kRendererDefaultBudget = kDefaultGpuBudget;
} // namespace

SourceOptions PolyIsoWidgetPrivate::sourceOptions() const
{
    SourceOptions o;
    static const ScatteredMethod methods[] = {ScatteredMethod::Auto, ScatteredMethod::RbfWendland,
                                              ScatteredMethod::RbfThinPlate, ScatteredMethod::Mls,
                                              ScatteredMethod::PartitionOfUnity, ScatteredMethod::Poisson};
    o.scattered.method = methods[int(pointMethod)];
    o.scattered.band = pointBand; // 0 = the default chosen from the data
    o.scattered.tolerance = pointTolerance;
    o.scattered.k = pointNeighbours;
    return o;
}

void PolyIsoWidgetPrivate::fillJob(widget::BuildJob& job) const
{
    job.reconstruct = reconstruct;
    job.cellsLongest = gridResolution;
    job.isoRange = glm::dvec2(isoRange.x(), isoRange.y());
    job.memoryBudget = memoryBudget;
    job.gpuBudget = memoryBudget > 0 ? memoryBudget : kRendererDefaultBudget;
}
bool PolyIsoWidgetPrivate::present(const GridOnScreen& next)
{
    if (q->context() && glReady) {
        q->makeCurrent();
        const bool ok = upload(next);
        q->doneCurrent();
        if (!ok)
            return false;
        uploadPending = false;
    } else {
        uploadPending = true;
    }
    return true;
}
void PolyIsoWidgetPrivate::adoptValues(bool newSource, double defaultIsovalue)
{
    if (newSource) {
        valueWindowSet = false;
        q->setIsovalue(defaultIsovalue);
    }
    const QPointF range = build->valueRange();
    if (!valueWindowSet && valueWindow != range) {
        valueWindow = range;
        emit q->valueWindowChanged(valueWindow);
    }
}
void PolyIsoWidgetPrivate::setError(const QString& e)
{
    if (e == error)
        return;
    error = e;
    emit q->errorStringChanged(error);
}

void PolyIsoWidgetPrivate::sceneChanged()
{
    build->sceneChanged();
    q->update();
}

Camera PolyIsoWidgetPrivate::coreCamera() const
{
    return Camera::orbitAround(toGlm(camera->target()), camera->azimuth(), camera->elevation(),
                               camera->distance() * domain().diagonal(), camera->fieldOfView(),
                               camera->projection() == PolyIsoCamera::Projection::Orthographic ? Camera::Projection::Orthographic
                                                                                             : Camera::Projection::Perspective);
}

gl::FrameParams PolyIsoWidgetPrivate::frameParams(int w, int h) const
{
    const CoveredScene& drawn = build->drawn();
    gl::FrameParams p;
    p.width = w;
    p.height = h;
    p.camera = coreCamera();
    p.mode = drawnMode();
    p.maxSteps = maxSteps;
    p.shading.surfaceColor = toGlm(surfaceColor);
    p.shading.backgroundColor = toGlm(backgroundColor);
    p.shading.lightDirView = toGlm(lightDirection);
    // Isovalues and slice as drawn (see `drawn`); colours and opacities as set.
    p.opaqueEnabled = surfaceOpacity >= 1.0;
    p.isovalue = drawn.isovalue;
    if (!p.opaqueEnabled && surfaceOpacity > 0.0)
        p.transparent.push_back({drawn.isovalue, toGlm(surfaceColor), surfaceOpacity});
    const bool sameList = drawn.surfaces.size() == surfaces.size();
    for (qsizetype i = 0; i < drawn.surfaces.size(); ++i) {
        if (int(p.transparent.size()) >= gl::kMaxTransparentSurfaces)
            break;
        const PolyIsoSurface& s = sameList ? surfaces[i] : drawn.surfaces[i];
        p.transparent.push_back({drawn.surfaces[i].value, toGlm(s.color), std::clamp(s.opacity, 0.0, 1.0)});
    }
    const Box3 box = domain();
    if (drawn.sliceEnabled) {
        const int axis = int(drawn.sliceAxis);
        gl::Slice s = gl::Slice::axisAligned(axis, widget::slicePositionWS(box, axis, drawn.slicePosition));
        s.colorMap = colorMap == PolyIsoWidget::ColorMap::Grayscale ? gl::ColorMap::Grayscale
            : colorMap == PolyIsoWidget::ColorMap::Viridis          ? gl::ColorMap::Viridis
                                                                    : gl::ColorMap::CoolWarm;
        s.window = glm::dvec2(valueWindow.x(), valueWindow.y());
        s.opacity = sliceOpacity;
        p.slices.push_back(s);
    }
    if (clipEnabled) {
        p.clipEnabled = true;
        p.clipBox.lo = box.lo + toGlm(clipMin) * box.extent();
        p.clipBox.hi = box.lo + toGlm(clipMax) * box.extent();
    }
    const double diag = box.diagonal();
    p.nearPlane = 1e-3 * diag;
    p.farPlane = (camera->distance() + 2.0) * diag;
    return p;
}

double PolyIsoWidgetPrivate::nextFrameScale(int w, int h)
{
    if (!progressive)
        return 1.0;
    const double full = double(w) * double(h);
    if (interactor->isInteracting()) {
        budget.setMinScale(interactiveScale);
        budget.setTargetMs(targetFrameMs);
        dragScale = targetFrameMs > 0 ? budget.interactiveScale(full, dragScale) : interactiveScale;
        return dragScale;
    }
    if (refinement.empty())
        return 1.0;
    const double s = refinement.front();
    refinement.erase(refinement.begin());
    if (!refinement.empty())
        QTimer::singleShot(0, q, [this] { q->update(); });
    return s;
}

bool PolyIsoWidgetPrivate::upload(const GridOnScreen& g)
{
    if (!glReady || !g.valid())
        return false;
    renderer->setMemoryBudget(memoryBudget > 0 ? memoryBudget : kRendererDefaultBudget);
    // The paper's 27 floats per cell only when that mode is in use: model what the scene needs.
    renderer->setPaperMarchEnabled(!g.sparse && renderMode == PolyIsoWidget::RenderMode::PaperMarch);
    const bool ok = g.sparse ? renderer->setSparseGrid(*g.sparse) : renderer->setGrid(*g.dense, *g.pyramid);
    budget.reset(); // another grid, other frame costs
    if (!ok) {
        const QString msg = PolyIsoWidget::tr("Cannot upload the grid to the GPU: %1").arg(QString::fromStdString(renderer->errorString()));
        setError(msg);
        emit q->buildFailed(msg);
        return false;
    }
    updateGpuBytes();
    return true;
}
bool PolyIsoWidgetPrivate::uploadShown()
{
    uploadPending = false;
    return upload(shown());
}

void PolyIsoWidgetPrivate::updateGpuBytes()
{
    const qint64 b = renderer ? qint64(renderer->gpuMemory().total()) : 0;
    if (b != gpuBytes) {
        gpuBytes = b;
        emit q->gpuBytesChanged(gpuBytes);
    }
}

void PolyIsoWidgetPrivate::cleanupGL()
{
    q->makeCurrent();
    if (renderer)
        renderer->release();
    presenter.release();
    glReady = false;
    uploadPending = build && shown().valid();
    q->doneCurrent();
}
