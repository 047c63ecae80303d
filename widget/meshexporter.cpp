#include "meshexporter.h"

#include "core/meshio.h"
#include "sparse/sparsemesh.h"

#include <QMetaObject>

#include <algorithm>
#include <cstring>
#include <new>

namespace polyiso::widget {

namespace {

// Meshing is 0..90 %, writing 90..100 %; one monotone percentage (a refinement pass restarts
// the mesher's own fraction).
class ExportInterrupter : public Interrupter {
public:
    ExportInterrupter(ExportJob& job, ExportWorker& worker) : m_job(job), m_worker(worker) {}
    void progress(const char* stage, double fraction) override
    {
        const bool writing = std::strcmp(stage, "write") == 0;
        const int pct = int((writing ? 90.0 : 0.0) + (writing ? 10.0 : 90.0) * std::clamp(fraction, 0.0, 1.0));
        int last = m_last.load();
        while (pct > last && !m_last.compare_exchange_weak(last, pct)) {
        }
        if (pct > last)
            emit m_worker.progress(pct);
    }
    bool cancelled() const override { return m_job.cancel.load(); }

private:
    ExportJob& m_job;
    ExportWorker& m_worker;
    std::atomic<int> m_last{0};
};

} // namespace

void ExportWorker::run(std::shared_ptr<ExportJob> job)
{
    ExportInterrupter intr(*job, *this);
    try {
        MeshResult r = job->sparse ? extractMesh(*job->sparse, job->options, &intr) : extractMesh(*job->dense, job->options, &intr);
        writeMesh(r.mesh, job->path.toStdString(), &intr);
        job->vertices = qint64(r.mesh.vertexCount());
        job->triangles = qint64(r.mesh.triangleCount());
        job->report = std::move(r.report);
        job->ok = true;
    } catch (const BuildCancelled&) {
        job->cancelled = true;
        job->error = QStringLiteral("cancelled");
    } catch (const std::bad_alloc&) {
        job->error = QObject::tr("Not enough memory to export the mesh");
    } catch (const std::exception& e) {
        job->error = QString::fromUtf8(e.what());
    }
    emit done(job);
}

MeshExporter::MeshExporter(QObject* parent) : QObject(parent)
{
    qRegisterMetaType<std::shared_ptr<ExportJob>>("std::shared_ptr<polyiso::widget::ExportJob>");
    m_worker = new ExportWorker;
    m_worker->moveToThread(&m_thread);
    connect(&m_thread, &QThread::finished, m_worker, &QObject::deleteLater);
    connect(m_worker, &ExportWorker::progress, this, &MeshExporter::progress, Qt::QueuedConnection);
    connect(m_worker, &ExportWorker::done, this, [this](std::shared_ptr<ExportJob> job) {
        if (job == m_current)
            m_current.reset();
        emit done(job);
    }, Qt::QueuedConnection);
    m_thread.setObjectName(QStringLiteral("PolyIso mesh export"));
    m_thread.start();
}

MeshExporter::~MeshExporter()
{
    cancel();
    m_thread.quit();
    m_thread.wait();
}

void MeshExporter::submit(std::shared_ptr<ExportJob> job)
{
    m_current = job;
    QMetaObject::invokeMethod(m_worker, "run", Qt::QueuedConnection, Q_ARG(std::shared_ptr<polyiso::widget::ExportJob>, job));
}

void MeshExporter::cancel()
{
    if (m_current)
        m_current->cancel.store(true);
}

} // namespace polyiso::widget
