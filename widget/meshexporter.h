// Background mesh export for PolyIsoWidget: a worker object in its own QThread runs
// the core's extractMesh + writeMesh on the grid on screen, with progress and cancellation.
// Private header.
#pragma once

#include "core/bspline.h"
#include "core/mesher.h"
#include "sparse/sparsegrid.h"

#include <QObject>
#include <QString>
#include <QThread>

#include <atomic>
#include <memory>

namespace polyiso::widget {

/// One export request and, once done, its outcome (written by the worker before done()).
struct ExportJob {
    std::shared_ptr<const CoefficientGrid> dense; ///< exactly one of dense / sparse
    std::shared_ptr<const SparseGrid> sparse;
    MeshOptions options;
    QString path;
    std::atomic<bool> cancel{false};

    bool ok = false;
    bool cancelled = false;
    QString error;
    qint64 vertices = 0, triangles = 0;
    MeshReport report;
};

class ExportWorker : public QObject {
    Q_OBJECT
public slots:
    void run(std::shared_ptr<polyiso::widget::ExportJob> job);
signals:
    void progress(int percent);
    void done(std::shared_ptr<polyiso::widget::ExportJob> job);
};

/// Owns the worker thread; one export at a time. The destructor cancels and joins.
class MeshExporter : public QObject {
    Q_OBJECT
public:
    explicit MeshExporter(QObject* parent = nullptr);
    ~MeshExporter() override;

    bool busy() const { return bool(m_current); }
    /// Starts `job` (busy() must be false).
    void submit(std::shared_ptr<ExportJob> job);
    void cancel();

signals:
    void progress(int percent);
    void done(std::shared_ptr<polyiso::widget::ExportJob> job);

private:
    QThread m_thread;
    ExportWorker* m_worker = nullptr;
    std::shared_ptr<ExportJob> m_current;
};

} // namespace polyiso::widget
