#include "polyisowidget_p.h"

#include "core/ray.h"
#include "core/tracer.h"
#include "sources/inmemory.h"

#include <QElapsedTimer>
#include <QGuiApplication>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QPainter>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace polyiso;
using widget::fuzzyEqual;
using widget::GridOnScreen;
using widget::toGlm;
using widget::toQt;

namespace {

QVector3D clamp01(const QVector3D& v)
{
    return QVector3D(std::clamp(v.x(), 0.0f, 1.0f), std::clamp(v.y(), 0.0f, 1.0f), std::clamp(v.z(), 0.0f, 1.0f));
}

} // namespace

int PolyIsoWidget::maxSurfaces() { return gl::kMaxTransparentSurfaces - 1; }

QString PolyIsoWidget::openGLProblem()
{
    QSurfaceFormat fmt;
    fmt.setVersion(4, 5);
    fmt.setProfile(QSurfaceFormat::CoreProfile);
    QOpenGLContext ctx;
    ctx.setFormat(fmt);
    QOffscreenSurface surface;
    surface.setFormat(fmt);
    surface.create();
    if (!ctx.create() || !surface.isValid() || !ctx.makeCurrent(&surface))
        return tr("OpenGL is not available: the window system (Qt platform \"%1\") could not create an OpenGL context. "
                  "PolyIso needs OpenGL 4.5 core: check the graphics driver, or use Mesa's software renderer (llvmpipe).")
            .arg(QGuiApplication::platformName());
    const QSurfaceFormat got = ctx.format();
    ctx.doneCurrent();
    if (got.version() < qMakePair(4, 5) || got.profile() != QSurfaceFormat::CoreProfile)
        return tr("OpenGL 4.5 core is not available: the driver gives OpenGL %1.%2 (%3). Update the graphics driver, or "
                  "use Mesa's software renderer (llvmpipe).")
            .arg(got.majorVersion())
            .arg(got.minorVersion())
            .arg(got.profile() == QSurfaceFormat::CoreProfile            ? tr("core profile")
                 : got.profile() == QSurfaceFormat::CompatibilityProfile ? tr("compatibility profile")
                                                                         : tr("no profile"));
    return {};
}

PolyIsoWidget::PolyIsoWidget(QWidget* parent) : QOpenGLWidget(parent), d(std::make_unique<PolyIsoWidgetPrivate>(this))
{
    QSurfaceFormat fmt = format();
    fmt.setVersion(4, 5);
    fmt.setProfile(QSurfaceFormat::CoreProfile);
    fmt.setDepthBufferSize(24);
    setFormat(fmt);
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(64, 64);
    connect(d->interactor, &widget::OrbitInteractor::interactionStarted, this, [this] { d->refinement.clear(); });
    connect(d->interactor, &widget::OrbitInteractor::refine, this, [this] {
        const qreal dpr = devicePixelRatioF();
        d->refinement = d->budget.refinementScales(d->dragScale > 0 ? d->dragScale : 1.0,
                                                   double(std::lround(width() * dpr)) * double(std::lround(height() * dpr)));
        d->dragScale = 0.0;
        update();
    });
    connect(d->camera, &PolyIsoCamera::changed, this, [this] { update(); });
    using BC = widget::BuildController;
    connect(d->build, &BC::buildingChanged, this, &PolyIsoWidget::buildingChanged);
    connect(d->build, &BC::buildProgressChanged, this, &PolyIsoWidget::buildProgressChanged);
    connect(d->build, &BC::buildStarted, this, &PolyIsoWidget::buildStarted);
    connect(d->build, &BC::buildFinished, this, &PolyIsoWidget::buildFinished);
    connect(d->build, &BC::buildFailed, this, &PolyIsoWidget::buildFailed);
    connect(d->build, &BC::rebrickingChanged, this, &PolyIsoWidget::rebrickingChanged);
    connect(d->build, &BC::sourceChanged, this, &PolyIsoWidget::sourceChanged);
    connect(d->build, &BC::usedReconstructionChanged, this, &PolyIsoWidget::usedReconstructionChanged);
    connect(d->build, &BC::pointFitChanged, this, &PolyIsoWidget::pointFitChanged);
    connect(d->build, &BC::valueRangeChanged, this, &PolyIsoWidget::valueRangeChanged);
    connect(d->build, &BC::sparseBricksChanged, this, &PolyIsoWidget::sparseBricksChanged);
    connect(d->build, &BC::sparseValueRangeChanged, this, &PolyIsoWidget::sparseValueRangeChanged);
    connect(d->build, &BC::domainChanged, this, [this] {
        emit domainChanged();
        resetView();
    });
    connect(d->build, &BC::repaintNeeded, this, [this] { update(); });
    d->exporter = new widget::MeshExporter(this);
    connect(d->exporter, &widget::MeshExporter::progress, this, &PolyIsoWidget::exportProgressChanged);
    connect(d->exporter, &widget::MeshExporter::done, this, [this](std::shared_ptr<widget::ExportJob> j) {
        if (j->ok)
            emit exportFinished(j->path, j->vertices, j->triangles);
        else
            emit exportFailed(j->error);
    });
}

PolyIsoWidget::~PolyIsoWidget()
{
    // Cancel and join the worker first (the controller is a child; delete it explicitly so no
    // result can arrive during destruction), then release GL with the context current.
    delete d->build;
    d->build = nullptr;
    delete d->exporter; // cancels and joins a running export
    d->exporter = nullptr;
    // ~QOpenGLWidget destroys the context and would call back into the (then destroyed)
    // private part through aboutToBeDestroyed: release GL here and drop the connection.
    QObject::disconnect(d->contextConnection);
    if (d->glReady)
        d->cleanupGL();
}

// ---- getters -------------------------------------------------------------------------------
double PolyIsoWidget::isovalue() const { return d->isovalue; }
QList<PolyIsoSurface> PolyIsoWidget::surfaces() const { return d->surfaces; }
QColor PolyIsoWidget::surfaceColor() const { return d->surfaceColor; }
double PolyIsoWidget::surfaceOpacity() const { return d->surfaceOpacity; }
bool PolyIsoWidget::sliceEnabled() const { return d->sliceEnabled; }
PolyIsoWidget::Axis PolyIsoWidget::sliceAxis() const { return d->sliceAxis; }
double PolyIsoWidget::slicePosition() const { return d->slicePosition; }
double PolyIsoWidget::sliceOpacity() const { return d->sliceOpacity; }
PolyIsoWidget::ColorMap PolyIsoWidget::colorMap() const { return d->colorMap; }
QPointF PolyIsoWidget::valueWindow() const { return d->valueWindow; }
bool PolyIsoWidget::clipEnabled() const { return d->clipEnabled; }
QVector3D PolyIsoWidget::clipMin() const { return d->clipMin; }
QVector3D PolyIsoWidget::clipMax() const { return d->clipMax; }
PolyIsoWidget::RenderMode PolyIsoWidget::renderMode() const { return d->renderMode; }
int PolyIsoWidget::maxSteps() const { return d->maxSteps; }
int PolyIsoWidget::gridResolution() const { return d->gridResolution; }
PolyIsoWidget::Reconstruction PolyIsoWidget::reconstruction() const { return Reconstruction(int(d->reconstruct.mode)); }
double PolyIsoWidget::smoothing() const { return d->reconstruct.smoothing; }
PolyIsoWidget::Reconstruction PolyIsoWidget::usedReconstruction() const { return Reconstruction(int(d->build->reconstructReport().used)); }
QString PolyIsoWidget::reconstructionSummary() const
{
    return d->build->hasInput() ? QString::fromStdString(d->build->reconstructReport().summary()) : QString();
}
bool PolyIsoWidget::sparse() const { return d->sparse; }
QPointF PolyIsoWidget::isoRange() const { return d->isoRange; }
qint64 PolyIsoWidget::memoryBudget() const { return d->memoryBudget; }
PolyIsoWidget::PointMethod PolyIsoWidget::pointMethod() const { return d->pointMethod; }
double PolyIsoWidget::pointBand() const { return d->pointBand; }
double PolyIsoWidget::pointTolerance() const { return d->pointTolerance; }
int PolyIsoWidget::pointNeighbours() const { return d->pointNeighbours; }
QString PolyIsoWidget::pointFitMethod() const { return d->build->pointFitMethod(); }
double PolyIsoWidget::pointFitResidual() const { return d->build->pointFitResidual(); }
QPoint PolyIsoWidget::sparseBricks() const { return d->build->sparseBricks(); }
QPointF PolyIsoWidget::sparseValueRange() const { return d->build->sparseValueRange(); }
bool PolyIsoWidget::isRebricking() const { return d->build->isRebricking(); }
QColor PolyIsoWidget::backgroundColor() const { return d->backgroundColor; }
QVector3D PolyIsoWidget::lightDirection() const { return d->lightDirection; }
bool PolyIsoWidget::progressive() const { return d->progressive; }
double PolyIsoWidget::interactiveScale() const { return d->interactiveScale; }
double PolyIsoWidget::targetFrameMs() const { return d->targetFrameMs; }
double PolyIsoWidget::frameScale() const { return d->frameScale; }
int PolyIsoWidget::refineDelayMs() const { return d->interactor->refineDelayMs(); }
PolyIsoCamera* PolyIsoWidget::camera() const { return d->camera; }
QString PolyIsoWidget::source() const { return d->build->source(); }
bool PolyIsoWidget::isBuilding() const { return d->build->isBuilding(); }
int PolyIsoWidget::buildProgress() const { return d->build->buildProgress(); }
QString PolyIsoWidget::errorString() const { return d->error; }
double PolyIsoWidget::frameTimeMs() const { return d->frameTimeMs; }
QPointF PolyIsoWidget::valueRange() const { return d->build->valueRange(); }
qint64 PolyIsoWidget::gpuBytes() const { return d->gpuBytes; }
QVector3D PolyIsoWidget::domainMin() const { return toQt(d->domain().lo); }
QVector3D PolyIsoWidget::domainMax() const { return toQt(d->domain().hi); }
QVector3D PolyIsoWidget::gridDimensions() const
{
    if (!d->shown().valid())
        return QVector3D();
    const glm::ivec3 n = d->shown().spec().dims;
    return QVector3D(float(n.x), float(n.y), float(n.z));
}
int PolyIsoWidget::buildCount() const { return d->build->buildCount(); }
QList<qint64> PolyIsoWidget::valueHistogram() const { return d->build->histogram(); }

qint64 PolyIsoWidget::estimatedGpuBytes(int cellsLongest, bool withPaperMarch) const
{
    if (!d->shown().valid() || cellsLongest < 1)
        return 0;
    const glm::ivec3 dims = GridSpec::fromLongestAxis(d->shown().spec().box, std::min(cellsLongest, kMaxCellsPerAxis)).dims;
    const gpu::DenseGpuBytes bytes = gpu::denseGpuBytes(dims); // what the renderer allocates
    return withPaperMarch ? bytes.total() : bytes.exact();
}

// ---- setters: clamp, return early when unchanged, update, emit once, repaint ----------------
void PolyIsoWidget::setIsovalue(double v)
{
    if (!std::isfinite(v) || fuzzyEqual(v, d->isovalue))
        return;
    d->isovalue = v;
    d->sceneChanged();
    emit isovalueChanged(v);
}

void PolyIsoWidget::setSurfaces(const QList<PolyIsoSurface>& list)
{
    QList<PolyIsoSurface> clamped;
    for (PolyIsoSurface s : list) {
        if (!std::isfinite(s.value))
            continue;
        s.opacity = std::isfinite(s.opacity) ? std::clamp(s.opacity, 0.0, 1.0) : 1.0;
        clamped.append(s);
    }
    if (clamped.size() > maxSurfaces())
        clamped = clamped.mid(0, maxSurfaces());
    if (clamped == d->surfaces)
        return;
    d->surfaces = clamped;
    d->sceneChanged();
    emit surfacesChanged();
}

void PolyIsoWidget::setSurfaceColor(const QColor& c)
{
    if (!c.isValid() || c == d->surfaceColor)
        return;
    d->surfaceColor = c;
    update();
    emit surfaceColorChanged(c);
}

void PolyIsoWidget::setSurfaceOpacity(double o)
{
    if (!std::isfinite(o))
        return;
    o = std::clamp(o, 0.0, 1.0);
    if (fuzzyEqual(o, d->surfaceOpacity))
        return;
    d->surfaceOpacity = o;
    update();
    emit surfaceOpacityChanged(o);
}

void PolyIsoWidget::setSliceEnabled(bool e)
{
    if (e == d->sliceEnabled)
        return;
    d->sliceEnabled = e;
    d->sceneChanged();
    emit sliceEnabledChanged(e);
}

void PolyIsoWidget::setSliceAxis(Axis a)
{
    if (a == d->sliceAxis)
        return;
    d->sliceAxis = a;
    d->sceneChanged();
    emit sliceAxisChanged(a);
}

void PolyIsoWidget::setSlicePosition(double f)
{
    if (!std::isfinite(f))
        return;
    f = std::clamp(f, 0.0, 1.0);
    if (fuzzyEqual(f, d->slicePosition))
        return;
    d->slicePosition = f;
    d->sceneChanged();
    emit slicePositionChanged(f);
}

void PolyIsoWidget::setSliceOpacity(double o)
{
    if (!std::isfinite(o))
        return;
    o = std::clamp(o, 0.0, 1.0);
    if (fuzzyEqual(o, d->sliceOpacity))
        return;
    d->sliceOpacity = o;
    update();
    emit sliceOpacityChanged(o);
}

void PolyIsoWidget::setColorMap(ColorMap m)
{
    if (m == d->colorMap)
        return;
    d->colorMap = m;
    update();
    emit colorMapChanged(m);
}

void PolyIsoWidget::setValueWindow(const QPointF& w)
{
    if (!std::isfinite(w.x()) || !std::isfinite(w.y()))
        return;
    const QPointF o(std::min(w.x(), w.y()), std::max(w.x(), w.y()));
    d->valueWindowSet = true;
    if (o == d->valueWindow)
        return;
    d->valueWindow = o;
    update();
    emit valueWindowChanged(o);
}

void PolyIsoWidget::setClipEnabled(bool e)
{
    if (e == d->clipEnabled)
        return;
    d->clipEnabled = e;
    update();
    emit clipEnabledChanged(e);
}

void PolyIsoWidget::setClipMin(const QVector3D& f)
{
    const QVector3D v = clamp01(f);
    if (v == d->clipMin)
        return;
    d->clipMin = v;
    update();
    emit clipBoxChanged();
}

void PolyIsoWidget::setClipMax(const QVector3D& f)
{
    const QVector3D v = clamp01(f);
    if (v == d->clipMax)
        return;
    d->clipMax = v;
    update();
    emit clipBoxChanged();
}

void PolyIsoWidget::setRenderMode(RenderMode m)
{
    if (m == d->renderMode)
        return;
    const bool wasSparse = d->wantSparse();
    d->renderMode = m;
    // Switching to PaperMarch needs its per-cell monomials on the GPU; switching back frees them.
    if (d->shown().dense)
        d->uploadPending = true;
    update();
    emit renderModeChanged(m);
    // PaperMarch draws the dense grid: with sparse on, a mode switch changes the grid.
    if (d->wantSparse() != wasSparse)
        d->build->rebuild();
}

void PolyIsoWidget::setMaxSteps(int s)
{
    s = std::clamp(s, 1, 10000);
    if (s == d->maxSteps)
        return;
    d->maxSteps = s;
    update();
    emit maxStepsChanged(s);
}

void PolyIsoWidget::setGridResolution(int n)
{
    n = std::clamp(n, 0, 2048);
    if (n == d->gridResolution)
        return;
    d->gridResolution = n;
    emit gridResolutionChanged(n);
    // New data still loading is built at the new resolution, not the old grid.
    d->build->rebuild();
}

static_assert(int(PolyIsoWidget::Reconstruction::Labels) == int(polyiso::Reconstruction::Labels)
                  && int(PolyIsoWidget::Reconstruction::Smooth) == int(polyiso::Reconstruction::Smooth)
                  && int(PolyIsoWidget::Reconstruction::Auto) == int(polyiso::Reconstruction::Auto),
              "the widget's Reconstruction mirrors the core's");

void PolyIsoWidget::setReconstruction(Reconstruction r)
{
    const auto mode = polyiso::Reconstruction(int(r));
    if (mode == d->reconstruct.mode)
        return;
    d->reconstruct.mode = mode;
    emit reconstructionChanged(r);
    d->build->reconstructAgain();
}

void PolyIsoWidget::setSmoothing(double voxels)
{
    if (!std::isfinite(voxels))
        return;
    voxels = std::clamp(voxels, 0.25, kMaxSmoothing);
    if (qFuzzyCompare(voxels, d->reconstruct.smoothing))
        return;
    d->reconstruct.smoothing = voxels;
    emit smoothingChanged(voxels);
    if (d->reconstruct.mode == polyiso::Reconstruction::Smooth)
        d->build->reconstructAgain();
}

void PolyIsoWidget::setSparse(bool enabled)
{
    if (enabled == d->sparse)
        return;
    const bool wasSparse = d->wantSparse();
    d->sparse = enabled;
    emit sparseChanged(enabled);
    if (d->wantSparse() != wasSparse)
        d->build->rebuild();
}

void PolyIsoWidget::setIsoRange(const QPointF& range)
{
    if (!std::isfinite(range.x()) || !std::isfinite(range.y()) || range == d->isoRange)
        return;
    d->isoRange = range;
    emit isoRangeChanged(range);
    // The range of interest of a sparse grid: re-brick for it (memory follows the range).
    if (d->wantSparse())
        d->build->rebuild();
}

void PolyIsoWidget::setMemoryBudget(qint64 bytes)
{
    bytes = std::max<qint64>(0, bytes);
    if (bytes == d->memoryBudget)
        return;
    d->memoryBudget = bytes;
    emit memoryBudgetChanged(bytes);
}

void PolyIsoWidget::setPointMethod(PointMethod method)
{
    if (int(method) < int(PointMethod::Auto) || int(method) > int(PointMethod::Poisson) || method == d->pointMethod)
        return;
    d->pointMethod = method;
    emit pointMethodChanged(method);
    d->build->refitPoints(d->sourceOptions());
}

void PolyIsoWidget::setPointBand(double spacings)
{
    if (!std::isfinite(spacings))
        return;
    spacings = std::clamp(spacings, 0.0, 100.0);
    if (qFuzzyCompare(1.0 + spacings, 1.0 + d->pointBand))
        return;
    d->pointBand = spacings;
    emit pointBandChanged(spacings);
    d->build->refitPoints(d->sourceOptions());
}

void PolyIsoWidget::setPointTolerance(double tolerance)
{
    if (!std::isfinite(tolerance))
        return;
    tolerance = std::clamp(tolerance, 0.0, 0.1);
    if (qFuzzyCompare(1.0 + tolerance, 1.0 + d->pointTolerance))
        return;
    d->pointTolerance = tolerance;
    emit pointToleranceChanged(tolerance);
    d->build->refitPoints(d->sourceOptions());
}

void PolyIsoWidget::setPointNeighbours(int neighbours)
{
    neighbours = std::clamp(neighbours, 0, 256);
    if (neighbours == d->pointNeighbours)
        return;
    d->pointNeighbours = neighbours;
    emit pointNeighboursChanged(neighbours);
    d->build->refitPoints(d->sourceOptions());
}

void PolyIsoWidget::setBackgroundColor(const QColor& c)
{
    if (!c.isValid() || c == d->backgroundColor)
        return;
    d->backgroundColor = c;
    update();
    emit backgroundColorChanged(c);
}

void PolyIsoWidget::setLightDirection(const QVector3D& dir)
{
    if (!(dir.lengthSquared() > 0.0f) || !std::isfinite(dir.x()) || !std::isfinite(dir.y()) || !std::isfinite(dir.z()))
        return;
    const QVector3D n = dir.normalized();
    if (qFuzzyCompare(n, d->lightDirection))
        return;
    d->lightDirection = n;
    update();
    emit lightDirectionChanged(n);
}

void PolyIsoWidget::setProgressive(bool e)
{
    if (e == d->progressive)
        return;
    d->progressive = e;
    update();
    emit progressiveChanged(e);
}

void PolyIsoWidget::setInteractiveScale(double s)
{
    if (!std::isfinite(s))
        return;
    s = std::clamp(s, 0.1, 1.0);
    if (fuzzyEqual(s, d->interactiveScale))
        return;
    d->interactiveScale = s;
    update();
    emit interactiveScaleChanged(s);
}

void PolyIsoWidget::setTargetFrameMs(double ms)
{
    if (!std::isfinite(ms))
        return;
    ms = std::clamp(ms, 0.0, 10000.0);
    if (fuzzyEqual(ms, d->targetFrameMs))
        return;
    d->targetFrameMs = ms;
    update();
    emit targetFrameMsChanged(ms);
}

void PolyIsoWidget::setRefineDelayMs(int ms)
{
    ms = std::clamp(ms, 0, 5000);
    if (ms == d->interactor->refineDelayMs())
        return;
    d->interactor->setRefineDelayMs(ms);
    emit refineDelayMsChanged(ms);
}

void PolyIsoWidget::setInteractive(bool interactive)
{
    d->interactor->setApplicationInteractive(interactive);
    if (interactive)
        update(); // when it ends, the refinement frames follow refineDelayMs later
}

// ---- sources -------------------------------------------------------------------------------
void PolyIsoWidget::setSource(const QString& spec)
{
    const std::string s = spec.toStdString();
    const SourceOptions o = d->sourceOptions();
    d->build->startBuild([s, o](Interrupter* intr) { return openSource(s, o, intr); }, true, spec);
}

void PolyIsoWidget::setFunction(std::function<double(double, double, double)> f, const QVector3D& boxMin,
                                const QVector3D& boxMax, const QString& name)
{
    const QString label = name.isEmpty() ? tr("function") : name;
    const Box3 box{toGlm(boxMin), toGlm(boxMax)};
    const std::string n = label.toStdString();
    d->build->startBuild([f = std::move(f), box, n](Interrupter*) { return callableInput(f, box, n); }, true, label);
}

void PolyIsoWidget::setVolume(const QList<float>& values, int nx, int ny, int nz, const QVector3D& spacing,
                              const QVector3D& origin)
{
    const QString label = tr("volume %1x%2x%3").arg(nx).arg(ny).arg(nz);
    auto copy = std::make_shared<QList<float>>(values);
    const glm::dvec3 sp = toGlm(spacing), org = toGlm(origin);
    d->build->startBuild([copy, nx, ny, nz, sp, org](Interrupter*) {
        return volumeInput(copy->constData(), std::size_t(copy->size()), glm::ivec3(nx, ny, nz), sp, org);
    }, true, label);
}

void PolyIsoWidget::cancelBuild() { d->build->cancel(); }

// ---- camera --------------------------------------------------------------------------------
void PolyIsoWidget::resetView()
{
    d->camera->setView(30.0, 20.0, 1.6, toQt(d->domain().center()));
}

void PolyIsoWidget::viewAlongAxis(Axis axis, bool fromPositive)
{
    double az = 0.0, el = 0.0;
    switch (axis) {
    case Axis::X: az = fromPositive ? 90.0 : -90.0; break;
    case Axis::Y: el = fromPositive ? 89.9 : -89.9; break;
    case Axis::Z: az = fromPositive ? 0.0 : 180.0; break;
    }
    d->camera->setView(az, el, d->camera->distance(), d->camera->target());
}

PolyIsoPick PolyIsoWidget::pickAt(const QPoint& pos) const
{
    PolyIsoPick pick;
    if (!d->shown().valid())
        return pick;
    const qreal dpr = devicePixelRatioF();
    const int w = std::max(1, int(std::lround(width() * dpr))), h = std::max(1, int(std::lround(height() * dpr)));
    const Camera cam = d->coreCamera();
    const Ray ray = cam.rayForPixel(pos.x() * dpr, pos.y() * dpr, w, h);
    // The surface on screen: the drawn isovalue (it lags the property while a re-brick runs).
    const GridOnScreen& g = d->shown();
    const double iso = d->build->drawn().isovalue;
    const auto hit = g.sparse ? traceFirstHit(*g.sparse, ray, iso) : traceFirstHit(*g.dense, g.pyramid.get(), ray, iso);
    if (!hit)
        return pick;
    pick.hit = true;
    pick.position = toQt(hit->positionWS);
    pick.normal = toQt(hit->normalWS);
    pick.gradient = toQt(hit->gradientWS);
    pick.value = hit->value;
    return pick;
}

QImage PolyIsoWidget::renderToImage(const QSize& size)
{
    if (size.width() < 1 || size.height() < 1 || size.width() > 16384 || size.height() > 16384) {
        d->setError(tr("Invalid image size %1x%2").arg(size.width()).arg(size.height()));
        return {};
    }
    if (!context() || !d->glReady) {
        d->setError(tr("Cannot render an image: the OpenGL context is not available (show the widget first)"));
        return {};
    }
    if (!d->shown().valid()) {
        d->setError(tr("Cannot render an image: no field is loaded"));
        return {};
    }
    makeCurrent();
    if (d->uploadPending)
        d->uploadShown();
    gl::FrameParams p = d->frameParams(size.width(), size.height());
    p.outputHitDepth = true;
    RenderImage img;
    const bool ok = d->countersDrawn(p.mode) ? d->heatmapFrame(p, img, nullptr) : d->renderer->draw(p) && d->renderer->readback(img);
    const QString err = ok ? QString() : QString::fromStdString(d->renderer->errorString());
    doneCurrent();
    if (!ok) {
        d->setError(tr("Rendering failed: %1").arg(err));
        return {};
    }
    QImage out(img.width, img.height, QImage::Format_RGBA8888);
    for (int y = 0; y < img.height; ++y)
        std::memcpy(out.scanLine(y), img.rgba.data() + std::size_t(y) * std::size_t(img.width) * 4, std::size_t(img.width) * 4);
    return out;
}

// ---- GL ------------------------------------------------------------------------------------
void PolyIsoWidget::initializeGL()
{
    QOpenGLContext* ctx = context();
    QObject::disconnect(d->contextConnection);
    d->contextConnection = connect(ctx, &QOpenGLContext::aboutToBeDestroyed, this, [this] { d->cleanupGL(); });
    auto resolve = [ctx](const char* name) -> void* { return reinterpret_cast<void*>(ctx->getProcAddress(name)); };
    if (!d->renderer)
        d->renderer = std::make_unique<gl::Renderer>();
    d->glReady = false;
    if (!d->renderer->initialize(resolve) || !d->presenter.initialize(resolve)) {
        const bool rendererOk = d->renderer->isInitialized();
        const QString why = QString::fromStdString(rendererOk ? d->presenter.errorString() : d->renderer->errorString());
        if (!rendererOk && d->renderer->initFailure() == gl::Renderer::InitFailure::Shaders)
            d->glError = tr("The ray-casting shaders cannot be built by this OpenGL driver: %1").arg(why);
        else if (rendererOk || d->renderer->initFailure() == gl::Renderer::InitFailure::GlError)
            d->glError = tr("OpenGL could not be set up: %1").arg(why);
        else
            d->glError = tr("OpenGL 4.5 core is not available: %1").arg(why);
        d->setError(d->glError);
        return;
    }
    d->glError.clear();
    d->glReady = true;
    if (d->shown().valid())
        d->uploadShown();
}

void PolyIsoWidget::resizeGL(int, int) {}


void PolyIsoWidget::paintGL()
{
    if (!d->glReady) {
        QPainter painter(this);
        painter.fillRect(rect(), d->backgroundColor);
        painter.setPen(Qt::white);
        painter.drawText(rect().adjusted(8, 8, -8, -8), Qt::AlignCenter | Qt::TextWordWrap, d->glError);
        return;
    }
    if (d->uploadPending)
        d->uploadShown();
    const qreal dpr = devicePixelRatioF();
    const int w = std::max(1, int(std::lround(width() * dpr))), h = std::max(1, int(std::lround(height() * dpr)));
    const GLuint target = defaultFramebufferObject();
    if (!d->shown().valid() || !d->renderer->hasGrid()) {
        d->presenter.clear(target, w, h, glm::vec3(toGlm(d->backgroundColor)));
        return;
    }
    QElapsedTimer timer;
    timer.start();
    const double scale = d->nextFrameScale(w, h);
    const bool lowRes = scale < 1.0;
    const int lw = lowRes ? std::max(1, int(std::lround(w * scale))) : w;
    const int lh = lowRes ? std::max(1, int(std::lround(h * scale))) : h;
    QString failure;
    if (d->prepareDebugView()) {
        failure = d->paintDebugFrame(target, w, h, lw, lh); // the heat map instead of the shaded frame
    } else if (lowRes) {
        if (!d->presenter.bindLowRes(lw, lh))
            failure = QString::fromStdString(d->presenter.errorString());
        else if (d->renderer->draw(d->frameParams(lw, lh)))
            d->presenter.present(target, w, h);
        else
            failure = QString::fromStdString(d->renderer->errorString());
    } else {
        d->presenter.clear(target, w, h, glm::vec3(toGlm(d->backgroundColor)));
        if (!d->renderer->draw(d->frameParams(w, h)))
            failure = QString::fromStdString(d->renderer->errorString());
    }
    d->presenter.finish();
    if (!failure.isEmpty()) {
        d->presenter.clear(target, w, h, glm::vec3(toGlm(d->backgroundColor)));
        d->setError(tr("Rendering failed: %1").arg(failure));
        return;
    }
    d->frameTimeMs = double(timer.nsecsElapsed()) * 1e-6;
    d->frameScale = lowRes ? scale : 1.0;
    d->budget.record(double(lw) * double(lh), d->frameTimeMs);
    emit frameTimeMsChanged(d->frameTimeMs);
}

// ---- input: forwarded to the OrbitInteractor ----------------------------------------------
void PolyIsoWidget::mousePressEvent(QMouseEvent* e) { d->interactor->mousePress(e); }
void PolyIsoWidget::mouseMoveEvent(QMouseEvent* e) { d->interactor->mouseMove(e); }

void PolyIsoWidget::mouseReleaseEvent(QMouseEvent* e)
{
    if (d->interactor->mouseRelease(e)) {
        const PolyIsoPick pick = pickAt(e->position().toPoint());
        if (pick.hit)
            emit surfacePicked(pick);
    }
}

void PolyIsoWidget::wheelEvent(QWheelEvent* e) { d->interactor->wheel(e); }

void PolyIsoWidget::keyPressEvent(QKeyEvent* e)
{
    if (!d->interactor->keyPress(e))
        QOpenGLWidget::keyPressEvent(e);
}

bool PolyIsoWidget::exportMesh(const QString& path, double isovalue, double chordToleranceCells)
{
    QString why;
    if (!d->shown().valid())
        why = tr("There is no surface to export: no field is loaded");
    else if (d->exporter->busy())
        why = tr("An export is already running");
    else if (!std::isfinite(isovalue))
        why = tr("The isovalue must be finite");
    else if (!(chordToleranceCells >= 0.0 && std::isfinite(chordToleranceCells)))
        why = tr("The chord tolerance must be 0 or a positive number of grid cells");
    else if (d->shown().sparse && !d->shown().sparse->covers(isovalue))
        why = tr("The sparse grid on screen does not cover the isovalue %1").arg(isovalue);
    if (!why.isEmpty()) {
        emit exportFailed(why);
        return false;
    }
    auto job = std::make_shared<widget::ExportJob>();
    job->dense = d->shown().sparse ? nullptr : d->shown().dense;
    job->sparse = d->shown().sparse;
    job->options.isovalue = isovalue;
    const glm::dvec3 h = d->shown().spec().cellSizeWS();
    job->options.chordTolerance = chordToleranceCells * std::min({h.x, h.y, h.z});
    if (d->clipEnabled) {
        const Box3 box = d->domain();
        job->options.regionWS = Box3{box.lo + toGlm(d->clipMin) * box.extent(), box.lo + toGlm(d->clipMax) * box.extent()};
    }
    job->path = path;
    d->exporter->submit(job);
    return true;
}

bool PolyIsoWidget::isExporting() const { return d->exporter && d->exporter->busy(); }

void PolyIsoWidget::cancelExport()
{
    if (d->exporter)
        d->exporter->cancel();
}
