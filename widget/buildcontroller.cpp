#include "buildcontroller.h"

#include "scattered/scattered.h"

#include <algorithm>

namespace polyiso::widget {

BuildController::BuildController(BuildHost* host, QObject* parent)
    : QObject(parent), m_host(host), m_builder(new GridBuilder(this))
{
    connect(m_builder, &GridBuilder::progress, this, [this](quint64 g, int p) { onProgress(g, p); });
    connect(m_builder, &GridBuilder::done, this, [this](std::shared_ptr<BuildJob> j) { onDone(j); });
}

BuildController::~BuildController()
{
    // Cancel and join the worker first, so no result arrives while the controller goes.
    delete m_builder;
    m_builder = nullptr;
}

void BuildController::cancel() { m_builder->cancel(); }

bool BuildController::surfacesCovered(const QList<PolyIsoSurface>& list) const
{
    return std::all_of(list.begin(), list.end(), [this](const PolyIsoSurface& s) { return isoCovered(s.value); });
}

bool BuildController::sliceCovered(bool enabled, PolyIsoWidget::Axis axis, double fraction) const
{
    if (!enabled || !m_shown.sparse)
        return true;
    const int a = int(axis);
    return m_shown.sparse->coversSlice(a, slicePositionWS(m_shown.sparse->grid().box, a, fraction));
}

bool BuildController::covered(const CoveredScene& s) const
{
    return isoCovered(s.isovalue) && surfacesCovered(s.surfaces) && sliceCovered(s.sliceEnabled, s.sliceAxis, s.slicePosition);
}

bool BuildController::pendingCovers() const
{
    if (!m_pending.sparse)
        return true;
    const CoveredScene now = m_host->scene();
    auto in = [this](double v) { return m_pending.range.x <= v && v <= m_pending.range.y; };
    if (!in(now.isovalue) || !std::all_of(now.surfaces.begin(), now.surfaces.end(), [&](const PolyIsoSurface& s) { return in(s.value); }))
        return false;
    return !now.sliceEnabled
        || (m_pending.scene.sliceEnabled && m_pending.scene.sliceAxis == now.sliceAxis
            && fuzzyEqual(m_pending.scene.slicePosition, now.slicePosition));
}

void BuildController::syncDrawn()
{
    const CoveredScene now = m_host->scene();
    if (isoCovered(now.isovalue))
        m_drawn.isovalue = now.isovalue;
    if (surfacesCovered(now.surfaces))
        m_drawn.surfaces = now.surfaces;
    if (sliceCovered(now.sliceEnabled, now.sliceAxis, now.slicePosition)) {
        m_drawn.sliceEnabled = now.sliceEnabled;
        m_drawn.sliceAxis = now.sliceAxis;
        m_drawn.slicePosition = now.slicePosition;
    }
}

void BuildController::updateRebricking()
{
    const bool r = m_building && !m_lastOpenIsNewSource && !covered(m_host->scene());
    if (r == m_rebricking)
        return;
    m_rebricking = r;
    emit rebrickingChanged(r);
}

void BuildController::rebuild()
{
    if (m_building && m_lastOpenIsNewSource) {
        startBuild(m_lastOpen, true, m_lastLabel);
    } else if (hasInput()) {
        const FieldInput in = m_input;
        startBuild([in](Interrupter*) { return in; }, false, m_source, true);
    }
}

void BuildController::reconstructAgain()
{
    if (m_building && m_lastOpenIsNewSource) {
        startBuild(m_lastOpen, true, m_lastLabel);
    } else if (hasInput()) {
        const FieldInput raw = m_rawInput;
        startBuild([raw](Interrupter*) { return raw; }, false, m_source);
    }
}

void BuildController::refitPoints(const SourceOptions& options)
{
    const QString spec = m_building && m_lastOpenIsNewSource ? m_lastLabel : m_source;
    if (spec.isEmpty() || !isScatteredPath(spec.toStdString()))
        return;
    const std::string s = spec.toStdString();
    startBuild([s, options](Interrupter* intr) { return openSource(s, options, intr); }, true, spec);
}

void BuildController::sceneChanged()
{
    syncDrawn();
    if (!m_finishing && m_shown.valid() && hasInput() && m_host->wantSparse()) {
        const bool need = m_building ? !m_lastOpenIsNewSource && !pendingCovers() : !covered(m_host->scene());
        if (need)
            rebuild();
    }
    updateRebricking();
}

void BuildController::updateSparseInfo()
{
    const SparseGrid* g = m_shown.sparse.get();
    const QPoint bricks = g ? QPoint(int(g->storedCount()), int(g->brickCount())) : QPoint(0, 0);
    const QPointF range = g ? QPointF(g->valueRange().x, g->valueRange().y) : QPointF(0.0, -1.0);
    if (bricks != m_sparseBricks) {
        m_sparseBricks = bricks;
        emit sparseBricksChanged(bricks);
    }
    if (range != m_sparseValueRange) {
        m_sparseValueRange = range;
        emit sparseValueRangeChanged(range);
    }
}

void BuildController::updatePointFit(const FieldInput& in)
{
    QString method;
    double residual = -1.0;
    if (const auto* sc = dynamic_cast<const ScatteredSource*>(in.source.get())) {
        method = QString::fromStdString(sc->stats().method);
        residual = sc->stats().residual;
    }
    if (method == m_pointFitMethod && residual == m_pointFitResidual)
        return;
    m_pointFitMethod = method;
    m_pointFitResidual = residual;
    emit pointFitChanged();
}

void BuildController::setBuilding(bool b)
{
    if (b == m_building)
        return;
    m_building = b;
    emit buildingChanged(m_building);
}

void BuildController::startBuild(BuildJob::OpenFn open, bool newSource, const QString& label, bool reuseReconstruction)
{
    m_lastOpen = open;
    m_lastOpenIsNewSource = newSource;
    m_lastLabel = label;
    auto job = std::make_shared<BuildJob>();
    m_host->fillJob(*job);
    if (reuseReconstruction) {
        job->reconstructed = true;
        job->rawInput = m_rawInput;
        job->reconstructReport = m_reconstructReport;
    }
    job->newSource = newSource;
    job->label = label;
    job->generation = ++m_generation;
    job->open = std::move(open);
    job->sparse = m_host->wantSparse();
    const CoveredScene scene = m_host->scene();
    job->isovalues.push_back(scene.isovalue);
    for (const PolyIsoSurface& s : scene.surfaces)
        job->isovalues.push_back(s.value);
    job->sliceEnabled = scene.sliceEnabled;
    job->sliceAxis = int(scene.sliceAxis);
    job->sliceFraction = scene.slicePosition;
    if (!newSource && job->sparse && m_shown.sparse) {
        auto prev = std::make_shared<BuiltSparse>();
        prev->grid = m_shown.sparse;
        prev->sampleRange = glm::dvec2(m_valueRange.x(), m_valueRange.y());
        prev->histogram.assign(m_histogram.begin(), m_histogram.end());
        job->previousSparse = std::move(prev);
    }
    m_pending.sparse = job->sparse;
    m_pending.scene = scene;
    RangeOfInterest roi;
    roi.isovalues = job->isovalues;
    roi.isoRange = job->isoRange;
    m_pending.range = roi.valueRange();
    m_buildProgress = 0;
    emit buildProgressChanged(0);
    setBuilding(true);
    emit buildStarted();
    m_builder->submit(job);
    updateRebricking();
}

void BuildController::onProgress(quint64 gen, int pct)
{
    if (gen != m_generation || pct <= m_buildProgress)
        return;
    m_buildProgress = pct;
    emit buildProgressChanged(pct);
}

void BuildController::onDone(const std::shared_ptr<BuildJob>& job)
{
    if (job->generation != m_generation)
        return; // stale: a newer request superseded it
    setBuilding(false);
    if (!job->ok) {
        const QString msg = m_rebricking && !job->cancelled
            ? PolyIsoWidget::tr("Cannot re-brick the sparse grid for the new isovalue or slice (the last grid stays): %1").arg(job->error)
            : job->error;
        m_host->setError(msg);
        emit buildFailed(msg);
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
    if (!m_host->present(next)) {
        updateRebricking();
        return;
    }
    m_finishing = true;
    const bool newDomain = !m_shown.valid() || m_shown.spec().box.lo != next.spec().box.lo || m_shown.spec().box.hi != next.spec().box.hi;
    m_shown = next;
    if (job->label != m_source) {
        m_source = job->label;
        emit sourceChanged(m_source);
    }
    m_input = job->input;
    m_rawInput = job->rawInput;
    if (job->reconstructReport.summary() != m_reconstructReport.summary() || job->newSource) {
        m_reconstructReport = job->reconstructReport;
        emit usedReconstructionChanged();
    }
    updatePointFit(m_input);
    ++m_buildCount;
    const glm::dvec2 sampleRange = job->sparse ? job->sparseBuilt.sampleRange : job->built.sampleRange;
    const std::vector<std::int64_t>& hist = job->sparse ? job->sparseBuilt.histogram : job->built.histogram;
    const QPointF range(sampleRange.x, sampleRange.y);
    m_histogram = QList<qint64>(hist.begin(), hist.end());
    if (range != m_valueRange || job->newSource) {
        m_valueRange = range;
        emit valueRangeChanged(m_valueRange);
    }
    syncDrawn();
    updateSparseInfo();
    m_host->adoptValues(job->newSource, job->input.defaultIsovalue);
    if (newDomain)
        emit domainChanged();
    m_finishing = false;
    m_host->setError(QString());
    m_buildProgress = 100;
    emit buildProgressChanged(100);
    emit buildFinished();
    // The scene may have moved on while the job ran (or a new source's surfaces lie outside
    // its default isovalue's bricks): re-brick, unless a buildFinished handler already
    // started a build or this grid was made for exactly this scene (avoids a loop).
    const CoveredScene now = m_host->scene();
    if (!m_building && !covered(now) && m_host->wantSparse() && hasInput() && !(job->sparse && jobMadeFor(*job, now)))
        rebuild();
    updateRebricking();
    emit repaintNeeded();
}

bool BuildController::jobMadeFor(const BuildJob& job, const CoveredScene& now)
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

} // namespace polyiso::widget
