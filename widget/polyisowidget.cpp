// The GL layer's headers bring glcorearb.h; they must come before Qt's OpenGL headers, which
// would otherwise include GL/gl.h first and hide the core-profile typedefs.
#include "gl/presenter.h"
#include "gl/renderer.h"

#include <polyiso/polyisowidget.h>

#include "gridbuilder.h"
#include "meshexporter.h"

#include "core/analytic.h"
#include "core/framebudget.h"
#include "core/ray.h"
#include "core/roots.h"
#include "core/tracer.h"
#include "sources/sources.h"
#include "sparse/gpulayout.h"
#include "sparse/sparsegrid.h"

#include <QElapsedTimer>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QPainter>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWheelEvent>
#include <QtMath>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

using namespace polyiso;

namespace {

/// Default of the sparse property: flip to true once sparse frames are at least as fast as dense.
constexpr bool kSparseByDefault = false;
/// The renderer's default GPU budget (sparse/gpulayout.h), used when memoryBudget is 0.
constexpr qint64 kRendererDefaultBudget = kDefaultGpuBudget;

glm::dvec3 toGlm(const QColor& c) { return {c.redF(), c.greenF(), c.blueF()}; }
glm::dvec3 toGlm(const QVector3D& v) { return {v.x(), v.y(), v.z()}; }
QVector3D toQt(const glm::dvec3& v) { return QVector3D(float(v.x), float(v.y), float(v.z)); }

bool fuzzyEqual(double a, double b) { return a == b || std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }

QVector3D clamp01(const QVector3D& v)
{
    return QVector3D(std::clamp(v.x(), 0.0f, 1.0f), std::clamp(v.y(), 0.0f, 1.0f), std::clamp(v.z(), 0.0f, 1.0f));
}

/// A FieldSource around a user callable (thread-safety is the caller's promise).
class CallableSource : public FieldSource {
public:
    CallableSource(std::function<double(double, double, double)> f, Box3 box, std::string name)
        : m_f(std::move(f)), m_box(box), m_name(std::move(name))
    {
    }
    double value(const glm::dvec3& p) const override { return m_f(p.x, p.y, p.z); }
    Box3 domain() const override { return m_box; }
    bool definedOutside() const override { return true; }
    std::string description() const override { return m_name; }

private:
    std::function<double(double, double, double)> m_f;
    Box3 m_box;
    std::string m_name;
};

/// The grid on screen: dense (coefficients + bounds pyramid) or sparse bricks.
struct GridOnScreen {
    std::shared_ptr<const CoefficientGrid> dense;
    std::shared_ptr<const BoundsPyramid> pyramid;
    std::shared_ptr<const SparseGrid> sparse;
    bool valid() const { return dense || sparse; }
    const GridSpec& spec() const { return sparse ? sparse->grid() : dense->grid(); }
};

/// The parts of the scene a sparse grid has to cover. The widget draws the last covered state
/// while a re-brick for the current one runs.
struct CoveredScene {
    double isovalue = 0.0;
    QList<PolyIsoSurface> surfaces;
    bool sliceEnabled = false;
    PolyIsoWidget::Axis sliceAxis = PolyIsoWidget::Axis::Z;
    double slicePosition = 0.5;
    bool operator==(const CoveredScene& o) const
    {
        return isovalue == o.isovalue && surfaces == o.surfaces && sliceEnabled == o.sliceEnabled
            && (!sliceEnabled || (sliceAxis == o.sliceAxis && slicePosition == o.slicePosition));
    }
};

} // namespace

class PolyIsoWidgetPrivate {
public:
    explicit PolyIsoWidgetPrivate(PolyIsoWidget* q) : q(q), camera(new PolyIsoCamera(q)), builder(new widget::GridBuilder(q)) {}

    PolyIsoWidget* q;

    // Scene state (CPU side; everything GL is rebuilt from it).
    double isovalue = 0.0;
    QList<PolyIsoSurface> surfaces;
    QColor surfaceColor = QColor(217, 140, 64);
    double surfaceOpacity = 1.0;
    bool sliceEnabled = false;
    PolyIsoWidget::Axis sliceAxis = PolyIsoWidget::Axis::Z;
    double slicePosition = 0.5;
    double sliceOpacity = 1.0;
    PolyIsoWidget::ColorMap colorMap = PolyIsoWidget::ColorMap::Viridis;
    QPointF valueWindow{0.0, 1.0};
    bool valueWindowSet = false;
    bool clipEnabled = false;
    QVector3D clipMin{0, 0, 0}, clipMax{1, 1, 1};
    PolyIsoWidget::RenderMode renderMode = PolyIsoWidget::RenderMode::Exact;
    int maxSteps = 100;
    int gridResolution = 0;
    ReconstructOptions reconstruct;
    /// The reconstruction of the grid on screen, and the input before it (a new reconstruction
    /// is made from it, without reading the file again).
    ReconstructReport reconstructReport;
    FieldInput rawInput;
    bool sparse = kSparseByDefault;
    QPointF isoRange{0.0, -1.0};
    qint64 memoryBudget = 0;
    // Point sets
    PolyIsoWidget::PointMethod pointMethod = PolyIsoWidget::PointMethod::Auto;
    double pointBand = 0.0; // 0 = the data's default band
    double pointTolerance = 0.0;
    int pointNeighbours = 0;
    QString pointFitMethod;
    double pointFitResidual = -1.0;
    QColor backgroundColor = QColor(20, 23, 28);
    QVector3D lightDirection = QVector3D(-0.4f, 0.5f, 1.0f).normalized();
    bool progressive = true;
    double interactiveScale = 0.1;
    double targetFrameMs = 50.0;
    int refineDelayMs = 150;
    PolyIsoCamera* camera;
    QString source;

    // Grid
    GridOnScreen shown;
    FieldInput input;          ///< what the grid was built from (rebuilt on a new resolution, re-bricked)
    bool uploadPending = false;
    /// What frames draw: the properties, except values the sparse grid on screen does not cover,
    /// which keep their last covered value until a re-brick brings a grid that covers them.
    CoveredScene drawn;
    QPoint sparseBricks{0, 0};
    QPointF sparseValueRange{0.0, -1.0};
    bool rebricking = false;
    QPointF valueRange{0.0, 0.0};
    QList<qint64> histogram;
    int buildCount = 0;

    // Build state
    widget::GridBuilder* builder;
    widget::MeshExporter* exporter = nullptr; ///< created with the widget
    widget::BuildJob::OpenFn lastOpen; ///< the latest request (re-sent when N changes mid-build)
    bool lastOpenIsNewSource = false;
    QString lastLabel;
    /// What the running job will cover (valid while building): a dense job covers everything.
    struct Pending {
        bool sparse = false;
        glm::dvec2 range{0.0, -1.0};
        CoveredScene scene;
    } pending;
    bool finishing = false; ///< inside onDone: scene changes there do not start builds
    quint64 generation = 0;
    bool building = false;
    int buildProgress = 0;
    QString error;

    // GL (only touched with the context current)
    std::unique_ptr<gl::Renderer> renderer;
    gl::Presenter presenter;
    bool glReady = false;
    QString glError;
    QMetaObject::Connection contextConnection;
    double frameTimeMs = 0.0;
    double frameScale = 1.0;
    qint64 gpuBytes = 0;
    FrameBudget budget;              ///< measured frame costs -> interactive resolution
    double dragScale = 0.0;          ///< scale of the last interactive frame (0: none since the last drag)
    std::vector<double> refinement;  ///< scales still to draw after a drag, ending with 1

    // Interaction
    bool interacting = false;   ///< mouse drag or setInteractive(true)
    bool appInteractive = false;
    QTimer refineTimer;
    QPoint pressPos, lastPos;
    Qt::MouseButton pressButton = Qt::NoButton;
    bool dragged = false;

    Box3 domain() const { return shown.valid() ? shown.spec().box : Box3{glm::dvec3(-1.0), glm::dvec3(1.0)}; }

    bool hasInput() const { return input.source || input.isVolume(); }

    SourceOptions sourceOptions() const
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
    /// A point-fit option changed: refit the point set on screen (or the one loading).
    void refitPoints()
    {
        const QString spec = building && lastOpenIsNewSource ? lastLabel : source;
        if (spec.isEmpty() || !isScatteredPath(spec.toStdString()))
            return;
        const std::string s = spec.toStdString();
        const SourceOptions o = sourceOptions();
        startBuild([s, o](Interrupter* intr) { return openSource(s, o, intr); }, true, spec);
    }
    void updatePointFit(const FieldInput& in)
    {
        QString method;
        double residual = -1.0;
        if (const auto* sc = dynamic_cast<const ScatteredSource*>(in.source.get())) {
            method = QString::fromStdString(sc->stats().method);
            residual = sc->stats().residual;
        }
        if (method == pointFitMethod && residual == pointFitResidual)
            return;
        pointFitMethod = method;
        pointFitResidual = residual;
        emit q->pointFitChanged();
    }
    /// Sparse bricks are built when asked for and the mode can draw them (PaperMarch needs dense).
    bool wantSparse() const { return sparse && renderMode == PolyIsoWidget::RenderMode::Exact; }

    CoveredScene currentScene() const
    {
        return CoveredScene{isovalue, surfaces, sliceEnabled, sliceAxis, slicePosition};
    }

    bool isoCovered(double v) const { return !shown.sparse || shown.sparse->covers(v); }
    bool surfacesCovered(const QList<PolyIsoSurface>& list) const
    {
        return std::all_of(list.begin(), list.end(), [this](const PolyIsoSurface& s) { return isoCovered(s.value); });
    }
    /// True if the slice crosses only stored or constant bricks of the sparse grid on screen (the
    /// same closed-box test that kept the bricks of a slice in the range of interest).
    bool sliceCovered(bool enabled, PolyIsoWidget::Axis axis, double fraction) const
    {
        if (!enabled || !shown.sparse)
            return true;
        const SparseGrid& g = *shown.sparse;
        const GridSpec& spec = g.grid();
        const int a = int(axis), b1 = (a + 1) % 3, b2 = (a + 2) % 3;
        const double pos = widget::slicePositionWS(spec.box, a, fraction);
        const double h = spec.cellSizeWS()[a];
        const int B = g.brickCells();
        const glm::ivec3 bd = g.brickDims();
        for (int layer = 0; layer < bd[a]; ++layer) {
            const double lo = spec.box.lo[a] + double(layer * B) * h;
            const double hi = spec.box.lo[a] + double(std::min(layer * B + B, spec.dims[a])) * h;
            if (pos < lo || pos > hi)
                continue;
            glm::ivec3 b;
            b[a] = layer;
            for (b[b2] = 0; b[b2] < bd[b2]; ++b[b2])
                for (b[b1] = 0; b[b1] < bd[b1]; ++b[b1])
                    if (g.kind(b) == BrickKind::Empty)
                        return false;
        }
        return true;
    }
    bool covered(const CoveredScene& s) const
    {
        return isoCovered(s.isovalue) && surfacesCovered(s.surfaces) && sliceCovered(s.sliceEnabled, s.sliceAxis, s.slicePosition);
    }
    /// True if the running job's grid will cover the current scene.
    bool pendingCovers() const
    {
        if (!pending.sparse)
            return true;
        const CoveredScene now = currentScene();
        auto in = [this](double v) { return pending.range.x <= v && v <= pending.range.y; };
        if (!in(now.isovalue) || !std::all_of(now.surfaces.begin(), now.surfaces.end(), [&](const PolyIsoSurface& s) { return in(s.value); }))
            return false;
        return !now.sliceEnabled
            || (pending.scene.sliceEnabled && pending.scene.sliceAxis == now.sliceAxis
                && fuzzyEqual(pending.scene.slicePosition, now.slicePosition));
    }

    /// Brings what frames draw up to the properties wherever the grid on screen covers them.
    void syncDrawn()
    {
        if (isoCovered(isovalue))
            drawn.isovalue = isovalue;
        if (surfacesCovered(surfaces))
            drawn.surfaces = surfaces;
        if (sliceCovered(sliceEnabled, sliceAxis, slicePosition)) {
            drawn.sliceEnabled = sliceEnabled;
            drawn.sliceAxis = sliceAxis;
            drawn.slicePosition = slicePosition;
        }
    }

    void updateRebricking()
    {
        const bool r = building && !lastOpenIsNewSource && !covered(currentScene());
        if (r == rebricking)
            return;
        rebricking = r;
        emit q->rebrickingChanged(r);
    }

    /// Rebuilds the data on screen (or the new data still loading) with the current options.
    void rebuild()
    {
        if (building && lastOpenIsNewSource) {
            startBuild(lastOpen, true, lastLabel);
        } else if (hasInput()) {
            const FieldInput in = input;
            startBuild([in](Interrupter*) { return in; }, false, source, true);
        }
    }

    /// The reconstruction options changed: the data on screen is reconstructed again from what
    /// was read (new data still loading is opened again with them).
    void reconstructAgain()
    {
        if (building && lastOpenIsNewSource) {
            startBuild(lastOpen, true, lastLabel);
        } else if (hasInput()) {
            const FieldInput raw = rawInput;
            startBuild([raw](Interrupter*) { return raw; }, false, source);
        }
    }

    /// An isovalue, the surfaces or the slice changed: draw what the grid covers and re-brick
    /// (cancelling a running re-brick that would not cover it either) when it does not.
    void sceneChanged()
    {
        syncDrawn();
        if (!finishing && shown.valid() && hasInput() && wantSparse()) {
            const bool need = building ? !lastOpenIsNewSource && !pendingCovers() : !covered(currentScene());
            if (need)
                rebuild();
        }
        updateRebricking();
        q->update();
    }

    void updateSparseInfo()
    {
        const QPoint bricks = shown.sparse ? QPoint(int(shown.sparse->storedCount()), int(shown.sparse->brickCount())) : QPoint(0, 0);
        const QPointF range = shown.sparse ? QPointF(shown.sparse->valueRange().x, shown.sparse->valueRange().y) : QPointF(0.0, -1.0);
        if (bricks != sparseBricks) {
            sparseBricks = bricks;
            emit q->sparseBricksChanged(bricks);
        }
        if (range != sparseValueRange) {
            sparseValueRange = range;
            emit q->sparseValueRangeChanged(range);
        }
    }

    void setError(const QString& e)
    {
        if (e == error)
            return;
        error = e;
        emit q->errorStringChanged(error);
    }

    void setBuilding(bool b)
    {
        if (b == building)
            return;
        building = b;
        emit q->buildingChanged(building);
    }

    Camera coreCamera(int w, int h) const
    {
        const Box3 box = domain();
        const double az = qDegreesToRadians(camera->azimuth()), el = qDegreesToRadians(camera->elevation());
        const double dist = camera->distance() * box.diagonal();
        Camera c;
        c.target = toGlm(camera->target());
        c.eye = c.target + dist * glm::dvec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
        c.up = glm::dvec3(0.0, 1.0, 0.0);
        c.fovYDeg = camera->fieldOfView();
        if (camera->projection() == PolyIsoCamera::Projection::Orthographic) {
            c.projection = Camera::Projection::Orthographic;
            c.orthoHalfHeight = dist * std::tan(qDegreesToRadians(camera->fieldOfView()) * 0.5);
        }
        (void)w, (void)h;
        return c;
    }

    gl::FrameParams frameParams(int w, int h) const
    {
        gl::FrameParams p;
        p.width = w;
        p.height = h;
        p.camera = coreCamera(w, h);
        // A sparse grid on screen draws Exact until the dense grid PaperMarch needs arrives.
        p.mode = renderMode == PolyIsoWidget::RenderMode::Exact || shown.sparse ? gl::RenderMode::Exact : gl::RenderMode::PaperMarch;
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

    /// Uploads `g` (context must be current). Reports failure through errorString and
    /// buildFailed; the renderer then keeps its previous grid.
    bool upload(const GridOnScreen& g)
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
    /// Uploads the grid on screen (after a context change, or a build that arrived while the
    /// widget had no context).
    bool uploadShown()
    {
        uploadPending = false;
        return upload(shown);
    }

    void updateGpuBytes()
    {
        const qint64 b = renderer ? qint64(renderer->gpuMemory().total()) : 0;
        if (b != gpuBytes) {
            gpuBytes = b;
            emit q->gpuBytesChanged(gpuBytes);
        }
    }

    /// `newSource`: the build loads new data, so its default isovalue and value window are
    /// adopted when it finishes (a new resolution of the same data keeps them).
    /// `reuseReconstruction`: `open` returns the reconstructed input on screen (a new resolution
    /// or a re-brick), which is built as it is.
    void startBuild(widget::BuildJob::OpenFn open, bool newSource, const QString& label, bool reuseReconstruction = false)
    {
        lastOpen = open;
        lastOpenIsNewSource = newSource;
        lastLabel = label;
        auto job = std::make_shared<widget::BuildJob>();
        job->reconstruct = reconstruct;
        if (reuseReconstruction) {
            job->reconstructed = true;
            job->rawInput = rawInput;
            job->reconstructReport = reconstructReport;
        }
        job->newSource = newSource;
        job->label = label;
        job->generation = ++generation;
        job->open = std::move(open);
        job->cellsLongest = gridResolution;
        job->sparse = wantSparse();
        job->isovalues.push_back(isovalue);
        for (const PolyIsoSurface& s : surfaces)
            job->isovalues.push_back(s.value);
        job->isoRange = glm::dvec2(isoRange.x(), isoRange.y());
        job->sliceEnabled = sliceEnabled;
        job->sliceAxis = int(sliceAxis);
        job->sliceFraction = slicePosition;
        job->memoryBudget = memoryBudget;
        job->gpuBudget = memoryBudget > 0 ? memoryBudget : kRendererDefaultBudget;
        if (!newSource && job->sparse && shown.sparse) {
            auto prev = std::make_shared<BuiltSparse>();
            prev->grid = shown.sparse;
            prev->sampleRange = glm::dvec2(valueRange.x(), valueRange.y());
            prev->histogram.assign(histogram.begin(), histogram.end());
            job->previousSparse = std::move(prev);
        }
        pending.sparse = job->sparse;
        pending.scene = currentScene();
        RangeOfInterest roi;
        roi.isovalues = job->isovalues;
        roi.isoRange = job->isoRange;
        pending.range = roi.valueRange();
        buildProgress = 0;
        emit q->buildProgressChanged(0);
        setBuilding(true);
        emit q->buildStarted();
        builder->submit(job);
        updateRebricking();
    }

    void onProgress(quint64 gen, int pct)
    {
        if (gen != generation || pct <= buildProgress)
            return;
        buildProgress = pct;
        emit q->buildProgressChanged(pct);
    }

    void onDone(const std::shared_ptr<widget::BuildJob>& job)
    {
        if (job->generation != generation)
            return; // stale: a newer request superseded it
        setBuilding(false);
        if (!job->ok) {
            const bool rebrick = rebricking;
            const QString msg = rebrick && !job->cancelled
                ? PolyIsoWidget::tr("Cannot re-brick the sparse grid for the new isovalue or slice (the last grid stays): %1").arg(job->error)
                : job->error;
            setError(msg);
            emit q->buildFailed(msg);
            updateRebricking();
            return;
        }
        GridOnScreen next;
        if (job->sparse) {
            next.sparse = job->sparseBuilt.grid;
        } else {
            next.dense = job->built.grid;
            next.pyramid = job->built.pyramid;
        }
        // Upload first: when the GPU refuses the new grid, the old one stays, CPU side too.
        if (q->context() && glReady) {
            q->makeCurrent();
            const bool ok = upload(next);
            q->doneCurrent();
            if (!ok) {
                updateRebricking();
                return;
            }
            uploadPending = false;
        } else {
            uploadPending = true;
        }
        finishing = true;
        const bool domainChanged = !shown.valid() || shown.spec().box.lo != next.spec().box.lo || shown.spec().box.hi != next.spec().box.hi;
        shown = next;
        if (job->label != source) {
            source = job->label;
            emit q->sourceChanged(source);
        }
        input = job->input;
        rawInput = job->rawInput;
        if (job->reconstructReport.summary() != reconstructReport.summary() || job->newSource) {
            reconstructReport = job->reconstructReport;
            emit q->usedReconstructionChanged();
        }
        updatePointFit(input);
        ++buildCount;
        const glm::dvec2 sampleRange = job->sparse ? job->sparseBuilt.sampleRange : job->built.sampleRange;
        const std::vector<std::int64_t>& hist = job->sparse ? job->sparseBuilt.histogram : job->built.histogram;
        const QPointF range(sampleRange.x, sampleRange.y);
        histogram = QList<qint64>(hist.begin(), hist.end());
        if (range != valueRange || job->newSource) {
            valueRange = range;
            emit q->valueRangeChanged(valueRange);
        }
        syncDrawn();
        updateSparseInfo();
        if (job->newSource) {
            valueWindowSet = false;
            q->setIsovalue(job->input.defaultIsovalue);
        }
        if (!valueWindowSet && valueWindow != valueRange) {
            valueWindow = valueRange;
            emit q->valueWindowChanged(valueWindow);
        }
        if (domainChanged) {
            emit q->domainChanged();
            q->resetView();
        }
        finishing = false;
        setError(QString());
        buildProgress = 100;
        emit q->buildProgressChanged(100);
        emit q->buildFinished();
        // The scene may have moved on while the job ran (or a new source's surfaces lie outside
        // its default isovalue's bricks): re-brick, unless a buildFinished handler already
        // started a build or this grid was made for exactly this scene (avoids a loop).
        const CoveredScene now = currentScene();
        if (!building && !covered(now) && wantSparse() && hasInput() && !(job->sparse && jobMadeFor(*job, now)))
            rebuild();
        updateRebricking();
        q->update();
    }

    /// True if `job` was built for the isovalues and slice of `now`.
    static bool jobMadeFor(const widget::BuildJob& job, const CoveredScene& now)
    {
        if (job.isovalues.size() != std::size_t(now.surfaces.size()) + 1)
            return false;
        if ((job.newSource ? job.input.defaultIsovalue : job.isovalues[0]) != now.isovalue)
            return false;
        for (qsizetype i = 0; i < now.surfaces.size(); ++i)
            if (job.isovalues[std::size_t(i) + 1] != now.surfaces[i].value)
                return false;
        return job.sliceEnabled == now.sliceEnabled
            && (!now.sliceEnabled || (job.sliceAxis == int(now.sliceAxis) && job.sliceFraction == now.slicePosition));
    }

    void beginInteraction()
    {
        interacting = true;
        refinement.clear();
        refineTimer.stop();
    }
    /// Resolution factor of the next frame of w x h pixels: budgeted while interacting, then
    /// the refinement ladder, else 1.
    double nextFrameScale(int w, int h)
    {
        if (!progressive)
            return 1.0;
        const double full = double(w) * double(h);
        if (interacting) {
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
    void endInteraction()
    {
        if (appInteractive)
            return;
        refineTimer.start(refineDelayMs);
    }

    void cleanupGL()
    {
        q->makeCurrent();
        if (renderer)
            renderer->release();
        presenter.release();
        glReady = false;
        uploadPending = shown.valid();
        q->doneCurrent();
    }
};

int PolyIsoWidget::maxSurfaces() { return gl::kMaxTransparentSurfaces - 1; }

PolyIsoWidget::PolyIsoWidget(QWidget* parent) : QOpenGLWidget(parent), d(std::make_unique<PolyIsoWidgetPrivate>(this))
{
    QSurfaceFormat fmt = format();
    fmt.setVersion(4, 5);
    fmt.setProfile(QSurfaceFormat::CoreProfile);
    fmt.setDepthBufferSize(24);
    setFormat(fmt);
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(64, 64);
    d->refineTimer.setSingleShot(true);
    connect(&d->refineTimer, &QTimer::timeout, this, [this] {
        d->interacting = false;
        const qreal dpr = devicePixelRatioF();
        d->refinement = d->budget.refinementScales(d->dragScale > 0 ? d->dragScale : 1.0,
                                                   double(std::lround(width() * dpr)) * double(std::lround(height() * dpr)));
        d->dragScale = 0.0;
        update();
    });
    connect(d->camera, &PolyIsoCamera::changed, this, [this] { update(); });
    connect(d->builder, &widget::GridBuilder::progress, this, [this](quint64 g, int p) { d->onProgress(g, p); });
    connect(d->builder, &widget::GridBuilder::done, this, [this](std::shared_ptr<widget::BuildJob> j) { d->onDone(j); });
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
    // Cancel and join the worker first (the GridBuilder is a child; delete it explicitly so no
    // result can arrive during destruction), then release GL with the context current.
    delete d->builder;
    d->builder = nullptr;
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
PolyIsoWidget::Reconstruction PolyIsoWidget::usedReconstruction() const { return Reconstruction(int(d->reconstructReport.used)); }
QString PolyIsoWidget::reconstructionSummary() const
{
    return d->hasInput() ? QString::fromStdString(d->reconstructReport.summary()) : QString();
}
bool PolyIsoWidget::sparse() const { return d->sparse; }
QPointF PolyIsoWidget::isoRange() const { return d->isoRange; }
qint64 PolyIsoWidget::memoryBudget() const { return d->memoryBudget; }
PolyIsoWidget::PointMethod PolyIsoWidget::pointMethod() const { return d->pointMethod; }
double PolyIsoWidget::pointBand() const { return d->pointBand; }
double PolyIsoWidget::pointTolerance() const { return d->pointTolerance; }
int PolyIsoWidget::pointNeighbours() const { return d->pointNeighbours; }
QString PolyIsoWidget::pointFitMethod() const { return d->pointFitMethod; }
double PolyIsoWidget::pointFitResidual() const { return d->pointFitResidual; }
QPoint PolyIsoWidget::sparseBricks() const { return d->sparseBricks; }
QPointF PolyIsoWidget::sparseValueRange() const { return d->sparseValueRange; }
bool PolyIsoWidget::isRebricking() const { return d->rebricking; }
QColor PolyIsoWidget::backgroundColor() const { return d->backgroundColor; }
QVector3D PolyIsoWidget::lightDirection() const { return d->lightDirection; }
bool PolyIsoWidget::progressive() const { return d->progressive; }
double PolyIsoWidget::interactiveScale() const { return d->interactiveScale; }
double PolyIsoWidget::targetFrameMs() const { return d->targetFrameMs; }
double PolyIsoWidget::frameScale() const { return d->frameScale; }
int PolyIsoWidget::refineDelayMs() const { return d->refineDelayMs; }
PolyIsoCamera* PolyIsoWidget::camera() const { return d->camera; }
QString PolyIsoWidget::source() const { return d->source; }
bool PolyIsoWidget::isBuilding() const { return d->building; }
int PolyIsoWidget::buildProgress() const { return d->buildProgress; }
QString PolyIsoWidget::errorString() const { return d->error; }
double PolyIsoWidget::frameTimeMs() const { return d->frameTimeMs; }
QPointF PolyIsoWidget::valueRange() const { return d->valueRange; }
qint64 PolyIsoWidget::gpuBytes() const { return d->gpuBytes; }
QVector3D PolyIsoWidget::domainMin() const { return toQt(d->domain().lo); }
QVector3D PolyIsoWidget::domainMax() const { return toQt(d->domain().hi); }
QVector3D PolyIsoWidget::gridDimensions() const
{
    if (!d->shown.valid())
        return QVector3D();
    const glm::ivec3 n = d->shown.spec().dims;
    return QVector3D(float(n.x), float(n.y), float(n.z));
}
int PolyIsoWidget::buildCount() const { return d->buildCount; }
QList<qint64> PolyIsoWidget::valueHistogram() const { return d->histogram; }

qint64 PolyIsoWidget::estimatedGpuBytes(int cellsLongest, bool withPaperMarch) const
{
    if (!d->shown.valid() || cellsLongest < 1)
        return 0;
    const glm::ivec3 dims = GridSpec::fromLongestAxis(d->shown.spec().box, std::min(cellsLongest, kMaxCellsPerAxis)).dims;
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
    if (d->shown.dense)
        d->uploadPending = true;
    update();
    emit renderModeChanged(m);
    // PaperMarch draws the dense grid: with sparse on, a mode switch changes the grid.
    if (d->wantSparse() != wasSparse)
        d->rebuild();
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
    d->rebuild();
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
    d->reconstructAgain();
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
        d->reconstructAgain();
}

void PolyIsoWidget::setSparse(bool enabled)
{
    if (enabled == d->sparse)
        return;
    const bool wasSparse = d->wantSparse();
    d->sparse = enabled;
    emit sparseChanged(enabled);
    if (d->wantSparse() != wasSparse)
        d->rebuild();
}

void PolyIsoWidget::setIsoRange(const QPointF& range)
{
    if (!std::isfinite(range.x()) || !std::isfinite(range.y()) || range == d->isoRange)
        return;
    d->isoRange = range;
    emit isoRangeChanged(range);
    // The range of interest of a sparse grid: re-brick for it (memory follows the range).
    if (d->wantSparse())
        d->rebuild();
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
    d->refitPoints();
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
    d->refitPoints();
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
    d->refitPoints();
}

void PolyIsoWidget::setPointNeighbours(int neighbours)
{
    neighbours = std::clamp(neighbours, 0, 256);
    if (neighbours == d->pointNeighbours)
        return;
    d->pointNeighbours = neighbours;
    emit pointNeighboursChanged(neighbours);
    d->refitPoints();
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
    if (ms == d->refineDelayMs)
        return;
    d->refineDelayMs = ms;
    emit refineDelayMsChanged(ms);
}

void PolyIsoWidget::setInteractive(bool interactive)
{
    d->appInteractive = interactive;
    if (interactive) {
        d->beginInteraction();
        update();
    } else {
        d->endInteraction(); // the refinement frames follow refineDelayMs later
    }
}

// ---- sources -------------------------------------------------------------------------------
void PolyIsoWidget::setSource(const QString& spec)
{
    const std::string s = spec.toStdString();
    const SourceOptions o = d->sourceOptions();
    d->startBuild([s, o](Interrupter* intr) { return openSource(s, o, intr); }, true, spec);
}

void PolyIsoWidget::setFunction(std::function<double(double, double, double)> f, const QVector3D& boxMin,
                                const QVector3D& boxMax, const QString& name)
{
    const QString label = name.isEmpty() ? tr("function") : name;
    const Box3 box{toGlm(boxMin), toGlm(boxMax)};
    const std::string n = label.toStdString();
    d->startBuild([f = std::move(f), box, n](Interrupter*) {
        if (!f)
            throw InputError("no function given");
        if (!box.valid())
            throw InputError(n + ": the box is empty or not finite");
        FieldInput in;
        in.source = std::make_shared<CallableSource>(f, box, n);
        in.description = n;
        return in;
    }, true, label);
}

void PolyIsoWidget::setVolume(const QList<float>& values, int nx, int ny, int nz, const QVector3D& spacing,
                              const QVector3D& origin)
{
    const QString label = tr("volume %1x%2x%3").arg(nx).arg(ny).arg(nz);
    auto copy = std::make_shared<QList<float>>(values);
    const glm::dvec3 sp = toGlm(spacing), org = toGlm(origin);
    d->startBuild([copy, nx, ny, nz, sp, org](Interrupter*) {
        auto vol = std::make_shared<SampledField>();
        vol->grid.dims = glm::ivec3(nx, ny, nz);
        vol->grid.box = Box3{org - 0.5 * sp, org + (glm::dvec3(nx, ny, nz) - 0.5) * sp};
        vol->grid.validate();
        if (std::int64_t(copy->size()) != vol->grid.cellCount())
            throw InputError("the volume has " + std::to_string(copy->size()) + " values but " + std::to_string(nx) + "x" +
                             std::to_string(ny) + "x" + std::to_string(nz) + " needs " + std::to_string(vol->grid.cellCount()));
        vol->values.assign(copy->begin(), copy->end());
        replaceNonFinite(*vol);
        vol->description = "volume";
        FieldInput in;
        in.volume = vol;
        in.description = "volume";
        const glm::dvec2 r = vol->valueRange();
        in.defaultIsovalue = 0.5 * (r.x + r.y);
        return in;
    }, true, label);
}

void PolyIsoWidget::cancelBuild() { d->builder->cancel(); }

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
    if (!d->shown.valid())
        return pick;
    const qreal dpr = devicePixelRatioF();
    const int w = std::max(1, int(std::lround(width() * dpr))), h = std::max(1, int(std::lround(height() * dpr)));
    const Camera cam = d->coreCamera(w, h);
    const Ray ray = cam.rayForPixel(pos.x() * dpr, pos.y() * dpr, w, h);
    // The surface on screen: the drawn isovalue (it lags the property while a re-brick runs).
    const auto hit = d->shown.sparse ? traceFirstHit(*d->shown.sparse, ray, d->drawn.isovalue)
                                     : traceFirstHit(*d->shown.dense, d->shown.pyramid.get(), ray, d->drawn.isovalue);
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
    if (!d->shown.valid()) {
        d->setError(tr("Cannot render an image: no field is loaded"));
        return {};
    }
    makeCurrent();
    if (d->uploadPending)
        d->uploadShown();
    gl::FrameParams p = d->frameParams(size.width(), size.height());
    p.outputHitDepth = true;
    RenderImage img;
    const bool ok = d->renderer->draw(p) && d->renderer->readback(img);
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
        const std::string why = d->renderer->isInitialized() ? d->presenter.errorString() : d->renderer->errorString();
        d->glError = tr("OpenGL 4.5 core is not available: %1").arg(QString::fromStdString(why));
        d->setError(d->glError);
        return;
    }
    d->glError.clear();
    d->glReady = true;
    if (d->shown.valid())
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
    if (!d->shown.valid() || !d->renderer->hasGrid()) {
        d->presenter.clear(target, w, h, glm::vec3(toGlm(d->backgroundColor)));
        return;
    }
    QElapsedTimer timer;
    timer.start();
    const double scale = d->nextFrameScale(w, h);
    const bool lowRes = scale < 1.0;
    const int lw = lowRes ? std::max(1, int(std::lround(w * scale))) : w;
    const int lh = lowRes ? std::max(1, int(std::lround(h * scale))) : h;
    bool ok;
    if (lowRes) {
        ok = d->presenter.bindLowRes(lw, lh) && d->renderer->draw(d->frameParams(lw, lh));
        if (ok)
            d->presenter.present(target, w, h);
    } else {
        d->presenter.clear(target, w, h, glm::vec3(toGlm(d->backgroundColor)));
        ok = d->renderer->draw(d->frameParams(w, h));
    }
    d->presenter.finish();
    if (!ok) {
        d->presenter.clear(target, w, h, glm::vec3(toGlm(d->backgroundColor)));
        d->setError(tr("Rendering failed: %1").arg(QString::fromStdString(d->renderer->errorString())));
        return;
    }
    d->frameTimeMs = double(timer.nsecsElapsed()) * 1e-6;
    d->frameScale = lowRes ? scale : 1.0;
    d->budget.record(double(lw) * double(lh), d->frameTimeMs);
    emit frameTimeMsChanged(d->frameTimeMs);
}

// ---- input ---------------------------------------------------------------------------------
void PolyIsoWidget::mousePressEvent(QMouseEvent* e)
{
    d->pressPos = d->lastPos = e->position().toPoint();
    d->pressButton = e->button();
    d->dragged = false;
    d->beginInteraction();
    e->accept();
}

void PolyIsoWidget::mouseMoveEvent(QMouseEvent* e)
{
    if (d->pressButton == Qt::NoButton)
        return;
    const QPoint p = e->position().toPoint();
    const QPoint delta = p - d->lastPos;
    d->lastPos = p;
    if ((p - d->pressPos).manhattanLength() > 3)
        d->dragged = true;
    const bool pan = d->pressButton == Qt::RightButton || d->pressButton == Qt::MiddleButton
        || (e->modifiers() & Qt::ShiftModifier);
    if (pan) {
        // Move the target in the view plane: one pixel = the view height at the target / height.
        const Box3 box = d->domain();
        const double dist = d->camera->distance() * box.diagonal();
        const double perPixel = 2.0 * dist * std::tan(qDegreesToRadians(d->camera->fieldOfView()) * 0.5) / std::max(1, height());
        const Camera cam = d->coreCamera(width(), height());
        const glm::dvec3 f = glm::normalize(cam.target - cam.eye);
        const glm::dvec3 r = glm::normalize(glm::cross(f, cam.up));
        const glm::dvec3 u = glm::cross(r, f);
        const glm::dvec3 t = cam.target + perPixel * (-double(delta.x()) * r + double(delta.y()) * u);
        d->camera->setTarget(toQt(t));
    } else {
        d->camera->setView(d->camera->azimuth() - 0.4 * delta.x(), d->camera->elevation() + 0.4 * delta.y(),
                           d->camera->distance(), d->camera->target());
    }
    e->accept();
}

void PolyIsoWidget::mouseReleaseEvent(QMouseEvent* e)
{
    const bool click = !d->dragged && d->pressButton == Qt::LeftButton;
    d->pressButton = Qt::NoButton;
    d->endInteraction();
    if (click) {
        const PolyIsoPick pick = pickAt(e->position().toPoint());
        if (pick.hit)
            emit surfacePicked(pick);
    }
    e->accept();
}

void PolyIsoWidget::wheelEvent(QWheelEvent* e)
{
    const double steps = e->angleDelta().y() / 120.0;
    if (steps != 0.0) {
        d->beginInteraction();
        d->camera->setDistance(d->camera->distance() * std::pow(0.9, steps));
        d->endInteraction();
    }
    e->accept();
}

void PolyIsoWidget::keyPressEvent(QKeyEvent* e)
{
    const bool shift = e->modifiers() & Qt::ShiftModifier;
    switch (e->key()) {
    case Qt::Key_R: resetView(); break;
    case Qt::Key_O:
        d->camera->setProjection(d->camera->projection() == PolyIsoCamera::Projection::Perspective
                                     ? PolyIsoCamera::Projection::Orthographic
                                     : PolyIsoCamera::Projection::Perspective);
        break;
    case Qt::Key_X: viewAlongAxis(Axis::X, !shift); break;
    case Qt::Key_Y: viewAlongAxis(Axis::Y, !shift); break;
    case Qt::Key_Z: viewAlongAxis(Axis::Z, !shift); break;
    case Qt::Key_Plus:
    case Qt::Key_Equal: d->camera->setDistance(d->camera->distance() * 0.9); break;
    case Qt::Key_Minus: d->camera->setDistance(d->camera->distance() / 0.9); break;
    case Qt::Key_Left: d->camera->setAzimuth(d->camera->azimuth() - 5.0); break;
    case Qt::Key_Right: d->camera->setAzimuth(d->camera->azimuth() + 5.0); break;
    case Qt::Key_Up: d->camera->setElevation(d->camera->elevation() + 5.0); break;
    case Qt::Key_Down: d->camera->setElevation(d->camera->elevation() - 5.0); break;
    case Qt::Key_Escape: cancelBuild(); break;
    default: QOpenGLWidget::keyPressEvent(e); return;
    }
    e->accept();
}

bool PolyIsoWidget::exportMesh(const QString& path, double isovalue)
{
    QString why;
    if (!d->shown.valid())
        why = tr("There is no surface to export: no field is loaded");
    else if (d->exporter->busy())
        why = tr("An export is already running");
    else if (!std::isfinite(isovalue))
        why = tr("The isovalue must be finite");
    else if (d->shown.sparse && !d->shown.sparse->covers(isovalue))
        why = tr("The sparse grid on screen does not cover the isovalue %1").arg(isovalue);
    if (!why.isEmpty()) {
        emit exportFailed(why);
        return false;
    }
    auto job = std::make_shared<widget::ExportJob>();
    job->dense = d->shown.sparse ? nullptr : d->shown.dense;
    job->sparse = d->shown.sparse;
    job->options.isovalue = isovalue;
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
