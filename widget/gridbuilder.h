// Background grid builds for PolyIsoWidget: a worker object in its own QThread runs the core's
// open -> sample -> prefilter -> bounds with progress and cancellation. Private header.
#pragma once

#include "core/build.h"
#include "core/field.h"

#include <QObject>
#include <QString>
#include <QThread>

#include <atomic>
#include <functional>
#include <memory>

namespace polyiso::widget {

/// One build request and, once done, its outcome. Shared between the GUI and worker threads;
/// the worker writes the outcome fields before emitting done().
struct BuildJob {
    using OpenFn = std::function<FieldInput(Interrupter*)>;

    quint64 generation = 0;
    OpenFn open;            ///< produces the input (reads the file ...); runs on the worker
    int cellsLongest = 0;   ///< 0 = native for volumes
    bool newSource = true;  ///< new data (adopt its default isovalue) or a rebuild of the same
    QString label;          ///< becomes PolyIsoWidget::source() when the build succeeds
    std::atomic<bool> cancel{false};

    // Outcome
    bool ok = false;
    bool cancelled = false;
    QString error;
    FieldInput input;
    BuiltGrid built;
    double totalMs = 0.0;
};

class BuildWorker : public QObject {
    Q_OBJECT
public slots:
    void run(std::shared_ptr<polyiso::widget::BuildJob> job);
signals:
    void progress(quint64 generation, int percent);
    void done(std::shared_ptr<polyiso::widget::BuildJob> job);
};

/// Owns the worker thread. submit() cancels the running job; the destructor cancels and joins.
class GridBuilder : public QObject {
    Q_OBJECT
public:
    explicit GridBuilder(QObject* parent = nullptr);
    ~GridBuilder() override;

    /// Queues `job` (generation must be set); cancels the previous job.
    void submit(std::shared_ptr<BuildJob> job);
    void cancel();

signals:
    void progress(quint64 generation, int percent);
    void done(std::shared_ptr<polyiso::widget::BuildJob> job);

private:
    QThread m_thread;
    BuildWorker* m_worker = nullptr;
    std::shared_ptr<BuildJob> m_current;
};

} // namespace polyiso::widget
