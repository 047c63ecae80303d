// The widget's build side: which grid is on screen, which build runs, and when a sparse grid
// must be re-bricked. Private header.
//
// A sparse grid holds only the bricks its range of interest needs. When an isovalue, a surface
// or the slice leaves what the grid on screen covers, the controller starts a re-brick and frames
// keep drawing the last covered scene (`drawn`) until a grid that covers the new one arrives. The
// GL upload and the properties stay in the widget, reached through BuildHost.
#pragma once

#include "gridbuilder.h"

#include <polyiso/polyisowidget.h>

#include "core/bounds.h"
#include "sources/sources.h"
#include "sparse/sparsegrid.h"

#include <QList>
#include <QObject>
#include <QPoint>
#include <QPointF>
#include <QString>

#include <algorithm>
#include <cmath>
#include <memory>

namespace polyiso::widget {

/// Equal up to rounding (1e-12 relative): what the setters and the re-brick checks call unchanged.
inline bool fuzzyEqual(double a, double b) { return a == b || std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b)); }

/// The grid on screen: dense (coefficients + bounds pyramid) or sparse bricks.
struct GridOnScreen {
    std::shared_ptr<const CoefficientGrid> dense;
    std::shared_ptr<const BoundsPyramid> pyramid;
    std::shared_ptr<const SparseGrid> sparse;
    bool valid() const { return dense || sparse; }
    const GridSpec& spec() const { return sparse ? sparse->grid() : dense->grid(); }
};

/// The parts of the scene a sparse grid has to cover.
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

/// What the controller asks of the widget. Called on the GUI thread.
class BuildHost {
public:
    virtual ~BuildHost() = default;
    /// The scene as the properties say now.
    virtual CoveredScene scene() const = 0;
    /// True if sparse bricks are wanted (the sparse property and a mode that can draw them).
    virtual bool wantSparse() const = 0;
    /// Writes the options of a new job from the properties: reconstruction, resolution, the
    /// iso range of interest and the memory budgets.
    virtual void fillJob(BuildJob& job) const = 0;
    /// Uploads a finished grid (or defers it until the widget has a context). False: the GPU
    /// refused it, the grid on screen stays.
    virtual bool present(const GridOnScreen& next) = 0;
    /// A build of new data finished: adopt its default isovalue (when `newSource`) and value window.
    virtual void adoptValues(bool newSource, double defaultIsovalue) = 0;
    virtual void setError(const QString& error) = 0;
};

class BuildController : public QObject {
    Q_OBJECT
public:
    BuildController(BuildHost* host, QObject* parent);
    ~BuildController() override;

    const GridOnScreen& shown() const { return m_shown; }
    /// What frames draw: the properties, except values the sparse grid on screen does not cover,
    /// which keep their last covered value until a re-brick brings a grid that covers them.
    const CoveredScene& drawn() const { return m_drawn; }
    /// True if there is an input to rebuild from (the grid on screen was built from it).
    bool hasInput() const { return m_input.source || m_input.isVolume(); }
    QString source() const { return m_source; }
    const ReconstructReport& reconstructReport() const { return m_reconstructReport; }
    bool isBuilding() const { return m_building; }
    int buildProgress() const { return m_buildProgress; }
    bool isRebricking() const { return m_rebricking; }
    QPoint sparseBricks() const { return m_sparseBricks; }
    QPointF sparseValueRange() const { return m_sparseValueRange; }
    QPointF valueRange() const { return m_valueRange; }
    QList<qint64> histogram() const { return m_histogram; }
    int buildCount() const { return m_buildCount; }
    QString pointFitMethod() const { return m_pointFitMethod; }
    double pointFitResidual() const { return m_pointFitResidual; }

    /// `newSource`: the build loads new data, so its default isovalue and value window are
    /// adopted when it finishes (a new resolution of the same data keeps them).
    /// `reuseReconstruction`: `open` returns the reconstructed input on screen (a new resolution
    /// or a re-brick), which is built as it is.
    void startBuild(BuildJob::OpenFn open, bool newSource, const QString& label, bool reuseReconstruction = false);
    /// Rebuilds the data on screen (or the new data still loading) with the current options.
    void rebuild();
    /// The reconstruction options changed: the data on screen is reconstructed again from what
    /// was read (new data still loading is opened again with them).
    void reconstructAgain();
    /// A point-fit option changed: refit the point set on screen (or the one loading).
    void refitPoints(const SourceOptions& options);
    /// An isovalue, the surfaces or the slice changed: draw what the grid covers and re-brick
    /// (cancelling a running re-brick that would not cover it either) when it does not.
    void sceneChanged();
    void cancel();

signals:
    void buildingChanged(bool building);
    void buildProgressChanged(int percent);
    void buildStarted();
    void buildFinished();
    void buildFailed(const QString& message);
    void rebrickingChanged(bool rebricking);
    void sourceChanged(const QString& source);
    void usedReconstructionChanged();
    void pointFitChanged();
    void valueRangeChanged(const QPointF& range);
    void sparseBricksChanged(const QPoint& bricks);
    void sparseValueRangeChanged(const QPointF& range);
    void domainChanged();
    /// The frame must be drawn again.
    void repaintNeeded();

private:
    bool isoCovered(double v) const { return !m_shown.sparse || m_shown.sparse->covers(v); }
    bool surfacesCovered(const QList<PolyIsoSurface>& list) const;
    bool sliceCovered(bool enabled, PolyIsoWidget::Axis axis, double fraction) const;
    bool covered(const CoveredScene& s) const;
    bool pendingCovers() const;
    void syncDrawn();
    void updateRebricking();
    void updateSparseInfo();
    void updatePointFit(const FieldInput& in);
    void setBuilding(bool b);
    void onProgress(quint64 gen, int pct);
    void onDone(const std::shared_ptr<BuildJob>& job);
    static bool jobMadeFor(const BuildJob& job, const CoveredScene& now);

    BuildHost* m_host;
    GridBuilder* m_builder;

    GridOnScreen m_shown;
    FieldInput m_input;    ///< what the grid was built from (rebuilt on a new resolution, re-bricked)
    /// The reconstruction of the grid on screen, and the input before it (a new reconstruction
    /// is made from it, without reading the file again).
    FieldInput m_rawInput;
    ReconstructReport m_reconstructReport;
    CoveredScene m_drawn;
    QString m_source;
    QPoint m_sparseBricks{0, 0};
    QPointF m_sparseValueRange{0.0, -1.0};
    QPointF m_valueRange{0.0, 0.0};
    QList<qint64> m_histogram;
    int m_buildCount = 0;
    QString m_pointFitMethod;
    double m_pointFitResidual = -1.0;

    BuildJob::OpenFn m_lastOpen; ///< the latest request (re-sent when N changes mid-build)
    bool m_lastOpenIsNewSource = false;
    QString m_lastLabel;
    /// What the running job will cover (valid while building): a dense job covers everything.
    struct Pending {
        bool sparse = false;
        glm::dvec2 range{0.0, -1.0};
        CoveredScene scene;
    } m_pending;
    bool m_finishing = false; ///< inside onDone: scene changes there do not start builds
    quint64 m_generation = 0;
    bool m_building = false;
    int m_buildProgress = 0;
    bool m_rebricking = false;
};

} // namespace polyiso::widget
