// Background grid builds for PolyIsoWidget: a worker object in its own QThread runs the core's
// open -> sample -> prefilter -> bounds (dense) or open -> buildSparse (sparse bricks) with
// progress and cancellation. Private header.
#pragma once

#include "core/build.h"
#include "core/field.h"
#include "core/reconstruct.h"
#include "sparse/sparsebuild.h"

#include <QObject>
#include <QString>
#include <QThread>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace polyiso::widget {

/// One build request and, once done, its outcome. Shared between the GUI and worker threads;
/// the worker writes the outcome fields before emitting done().
struct BuildJob {
    using OpenFn = std::function<FieldInput(Interrupter*)>;

    quint64 generation = 0;
    OpenFn open;            ///< produces the input (reads the file ...); runs on the worker
    int cellsLongest = 0;   ///< 0 = native for volumes
    /// How a sampled volume becomes the field (core/reconstruct.h), applied on the worker after
    /// `open` unless `reconstructed`: then `open` returns the input already reconstructed (a
    /// rebuild of the data on screen) and rawInput / reconstructReport are carried over.
    ReconstructOptions reconstruct;
    bool reconstructed = false;
    bool newSource = true;  ///< new data (adopt its default isovalue) or a rebuild of the same
    QString label;          ///< becomes PolyIsoWidget::source() when the build succeeds
    std::atomic<bool> cancel{false};

    // Sparse builds (sparse = false: a dense grid). The range of interest is assembled on the
    // worker: a new source's default isovalue and domain are only known once it is open.
    bool sparse = false;
    std::vector<double> isovalues;          ///< in use; [0] = the opaque one (a new source: its default)
    glm::dvec2 isoRange{0.0, -1.0};         ///< empty when x > y
    bool sliceEnabled = false;
    int sliceAxis = 2;                      ///< 0/1/2 = x/y/z
    double sliceFraction = 0.5;             ///< position along sliceAxis as a fraction of the domain
    std::int64_t memoryBudget = 0;          ///< GPU bytes the sparse grid may take; 0 = none
    /// GPU bytes the renderer accepts (the widget's memoryBudget, or the renderer's default):
    /// a dense grid over it is refused before it is built, a sparse build stops at it.
    std::int64_t gpuBudget = 0;
    /// A re-brick: the sparse grid on screen (with its sample range and histogram), re-bricked
    /// with rebrickSparse instead of built again (it falls back to a build if it does not match).
    std::shared_ptr<const BuiltSparse> previousSparse;

    // Outcome
    bool ok = false;
    bool cancelled = false;
    QString error;
    FieldInput input;       ///< what the grid is built from (reconstructed)
    FieldInput rawInput;    ///< what `open` gave, before the reconstruction
    ReconstructReport reconstructReport;
    BuiltGrid built;        ///< dense builds
    BuiltSparse sparseBuilt; ///< sparse builds
    double totalMs = 0.0;
};

/// World-space position of a slice at `fraction` of `box` along `axis` (the widget draws it there).
double slicePositionWS(const Box3& box, int axis, double fraction);

/// The range of interest of a sparse job once its input is open.
RangeOfInterest rangeOfInterest(const BuildJob& job);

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
