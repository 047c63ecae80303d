#include "gridbuilder.h"

#include "sparse/gpulayout.h"

#include <QElapsedTimer>
#include <QMetaObject>

#include <algorithm>
#include <cstring>
#include <new>

namespace polyiso::widget {

namespace {

// Maps the core's stage progress to one monotone percentage for the whole build.
class JobInterrupter : public Interrupter {
public:
    JobInterrupter(BuildJob& job, BuildWorker& worker) : m_job(job), m_worker(worker) {}

    void progress(const char* stage, double fraction) override
    {
        struct Range {
            const char* stage;
            double lo, hi;
        };
        static const Range ranges[] = {{"sampling", 10, 60}, {"prefilter x", 60, 70}, {"prefilter y", 70, 80},
                                       {"prefilter z", 80, 90}, {"bounds", 90, 99}, {"bricks", 90, 99},
                                       {"reconstruct", 5, 10}};
        // Opening the input (reading, fitting scattered data) is 0..10; other stages after it
        // (reading blocks, tiles of a sparse build) share 10..90.
        double lo = m_opened ? 10 : 0, hi = m_opened ? 90 : 10;
        for (const Range& r : ranges)
            if (std::strcmp(stage, r.stage) == 0)
                lo = r.lo, hi = r.hi;
        const int pct = int(lo + (hi - lo) * std::clamp(fraction, 0.0, 1.0));
        int last = m_last.load();
        while (pct > last && !m_last.compare_exchange_weak(last, pct)) {
        }
        if (pct > last)
            emit m_worker.progress(m_job.generation, pct);
    }
    bool cancelled() const override { return m_job.cancel.load(); }
    void setOpened() { m_opened = true; }

private:
    BuildJob& m_job;
    BuildWorker& m_worker;
    std::atomic<int> m_last{0};
    std::atomic<bool> m_opened{false};
};

} // namespace

double slicePositionWS(const Box3& box, int axis, double fraction) { return box.lo[axis] + fraction * box.extent()[axis]; }

RangeOfInterest rangeOfInterest(const BuildJob& job)
{
    RangeOfInterest roi;
    roi.isovalues = job.isovalues;
    if (job.newSource && !roi.isovalues.empty())
        roi.isovalues[0] = job.input.defaultIsovalue; // the widget adopts it when the build ends
    roi.isoRange = job.isoRange;
    if (job.sliceEnabled) {
        SlicePlaneWS plane;
        plane.normalWS = glm::dvec3(0.0);
        plane.normalWS[job.sliceAxis] = 1.0;
        plane.offset = slicePositionWS(job.input.domain(), job.sliceAxis, job.sliceFraction);
        roi.slices.push_back(plane);
    }
    return roi;
}

void BuildWorker::run(std::shared_ptr<BuildJob> job)
{
    QElapsedTimer timer;
    timer.start();
    JobInterrupter intr(*job, *this);
    try {
        if (job->cancel.load())
            throw BuildCancelled();
        job->input = job->open(&intr);
        if (!job->reconstructed) {
            job->rawInput = job->input;
            job->input = reconstructInput(job->rawInput, job->reconstruct, &job->reconstructReport, &intr);
        }
        intr.setOpened();
        if (job->cancel.load())
            throw BuildCancelled();
        BuildOptions opt;
        opt.cellsLongest = job->cellsLongest;
        if (!job->input.isVolume() && opt.cellsLongest <= 0)
            opt.cellsLongest = 96;
        if (job->sparse) {
            SparseOptions sopt;
            sopt.memoryBudget = job->memoryBudget > 0 ? job->memoryBudget : job->gpuBudget;
            job->sparseBuilt = job->previousSparse && !job->newSource
                ? rebrickSparse(job->input, opt, *job->previousSparse, rangeOfInterest(*job), sopt, {}, &intr)
                : buildSparse(job->input, opt, rangeOfInterest(*job), sopt, {}, &intr);
        } else {
            // What the renderer will need for the dense grid (coefficients, Exact's per-cell
            // ranges, the pyramid): refused here, before gigabytes are built.
            const glm::ivec3 dims = opt.cellsLongest > 0 ? GridSpec::fromLongestAxis(job->input.domain(), opt.cellsLongest).dims
                                                         : job->input.nativeGrid().dims;
            const std::int64_t need = gpu::denseGpuBytes(dims).exact();
            if (job->gpuBudget > 0 && need > job->gpuBudget) {
                job->error = QObject::tr("A dense grid of %1x%2x%3 cells needs %4 MiB of GPU memory, more than the budget of %5 MiB; "
                                         "use sparse bricks or fewer cells")
                                 .arg(dims.x)
                                 .arg(dims.y)
                                 .arg(dims.z)
                                 .arg(need >> 20)
                                 .arg(job->gpuBudget >> 20);
                job->totalMs = double(timer.nsecsElapsed()) * 1e-6;
                emit done(job);
                return;
            }
            job->built = buildGrid(job->input, opt, &intr);
        }
        job->ok = true;
    } catch (const BuildCancelled&) {
        job->cancelled = true;
        job->error = QObject::tr("Build cancelled");
    } catch (const std::bad_alloc&) {
        job->error = QObject::tr("Not enough memory to build the grid");
    } catch (const std::exception& e) {
        job->error = QString::fromUtf8(e.what());
    }
    job->totalMs = double(timer.nsecsElapsed()) * 1e-6;
    emit done(job);
}

GridBuilder::GridBuilder(QObject* parent) : QObject(parent)
{
    qRegisterMetaType<std::shared_ptr<BuildJob>>("std::shared_ptr<polyiso::widget::BuildJob>");
    m_worker = new BuildWorker;
    m_worker->moveToThread(&m_thread);
    connect(&m_thread, &QThread::finished, m_worker, &QObject::deleteLater);
    connect(m_worker, &BuildWorker::progress, this, &GridBuilder::progress, Qt::QueuedConnection);
    connect(m_worker, &BuildWorker::done, this, &GridBuilder::done, Qt::QueuedConnection);
    m_thread.setObjectName(QStringLiteral("PolyIso grid builder"));
    m_thread.start();
}

GridBuilder::~GridBuilder()
{
    cancel();
    m_thread.quit();
    m_thread.wait();
}

void GridBuilder::submit(std::shared_ptr<BuildJob> job)
{
    cancel();
    m_current = job;
    QMetaObject::invokeMethod(m_worker, "run", Qt::QueuedConnection, Q_ARG(std::shared_ptr<polyiso::widget::BuildJob>, job));
}

void GridBuilder::cancel()
{
    if (m_current)
        m_current->cancel.store(true);
}

} // namespace polyiso::widget
