// PolyIsoWidget's private part: the property values, the widget's side of builds (BuildHost),
// the frame parameters and the GL upload. The build state machine is in BuildController, input
// in OrbitInteractor. Private header.
#pragma once

// The GL layer's headers bring glcorearb.h; they must come before Qt's OpenGL headers, which
// would otherwise include GL/gl.h first and hide the core-profile typedefs.
#include "gl/presenter.h"
#include "gl/renderer.h"

#include <polyiso/polyisowidget.h>

#include "buildcontroller.h"
#include "meshexporter.h"
#include "orbitinteractor.h"

#include "core/camera.h"
#include "core/framebudget.h"
#include "sources/sources.h"
#include "sparse/gpulayout.h"

#include <QColor>
#include <QList>
#include <QMetaObject>
#include <QVector3D>

#include <memory>
#include <vector>

namespace polyiso::widget {
inline glm::dvec3 toGlm(const QColor& c) { return {c.redF(), c.greenF(), c.blueF()}; }
inline glm::dvec3 toGlm(const QVector3D& v) { return {v.x(), v.y(), v.z()}; }
inline QVector3D toQt(const glm::dvec3& v) { return QVector3D(float(v.x), float(v.y), float(v.z)); }
} // namespace polyiso::widget

class PolyIsoWidgetPrivate : public polyiso::widget::BuildHost {
public:
    using Camera = polyiso::Camera;
    using CoveredScene = polyiso::widget::CoveredScene;
    using GridOnScreen = polyiso::widget::GridOnScreen;
    /// Default of the sparse property: flip to true once sparse frames are at least as fast as dense.
    static constexpr bool kSparseByDefault = false;

    explicit PolyIsoWidgetPrivate(PolyIsoWidget* q)
        : q(q), camera(new PolyIsoCamera(q)), build(new polyiso::widget::BuildController(this, q)),
          interactor(new polyiso::widget::OrbitInteractor(q, [this] { return coreCamera(); }, [this] { return domain().diagonal(); }))
    {
    }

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
    polyiso::ReconstructOptions reconstruct;
    bool sparse = kSparseByDefault;
    QPointF isoRange{0.0, -1.0};
    qint64 memoryBudget = 0;
    // Point sets
    PolyIsoWidget::PointMethod pointMethod = PolyIsoWidget::PointMethod::Auto;
    double pointBand = 0.0; // 0 = the data's default band
    double pointTolerance = 0.0;
    int pointNeighbours = 0;
    QColor backgroundColor = QColor(20, 23, 28);
    QVector3D lightDirection = QVector3D(-0.4f, 0.5f, 1.0f).normalized();
    bool progressive = true;
    double interactiveScale = 0.1;
    double targetFrameMs = 50.0;
    PolyIsoWidget::DebugView debugView = PolyIsoWidget::DebugView::None;
    QString debugSummary; ///< of the last debug-view frame (debugview.cpp)
    PolyIsoCamera* camera;
    QString error;

    // Builds (the grid on screen, the running job, re-bricks) and input (camera, interaction).
    polyiso::widget::BuildController* build;
    polyiso::widget::OrbitInteractor* interactor;
    polyiso::widget::MeshExporter* exporter = nullptr; ///< created with the widget

    // GL (only touched with the context current)
    std::unique_ptr<polyiso::gl::Renderer> renderer;
    polyiso::gl::Presenter presenter;
    bool glReady = false;
    bool uploadPending = false; ///< the grid on screen waits for a context to be uploaded
    QString glError;
    QMetaObject::Connection contextConnection;
    double frameTimeMs = 0.0;
    double frameScale = 1.0;
    polyiso::FrameBudget budget;     ///< measured frame costs -> interactive resolution
    double dragScale = 0.0;          ///< scale of the last interactive frame (0: none since the last drag)
    std::vector<double> refinement;  ///< scales still to draw after a drag, ending with 1
    qint64 gpuBytes = 0;

    const GridOnScreen& shown() const { return build->shown(); }
    polyiso::Box3 domain() const { return shown().valid() ? shown().spec().box : polyiso::Box3{glm::dvec3(-1.0), glm::dvec3(1.0)}; }

    polyiso::SourceOptions sourceOptions() const;

    // BuildHost
    CoveredScene scene() const override { return CoveredScene{isovalue, surfaces, sliceEnabled, sliceAxis, slicePosition}; }
    /// Sparse bricks are built when asked for and the mode can draw them (PaperMarch needs dense).
    bool wantSparse() const override { return sparse && renderMode == PolyIsoWidget::RenderMode::Exact; }
    void fillJob(polyiso::widget::BuildJob& job) const override;
    bool present(const GridOnScreen& next) override;
    void adoptValues(bool newSource, double defaultIsovalue) override;
    void setError(const QString& e) override;

    /// A scene property changed: the controller decides what is drawn and whether to re-brick.
    void sceneChanged();
    /// The core camera of the PolyIsoCamera over the domain on screen.
    Camera coreCamera() const;
    /// The ray caster frames use: a sparse grid on screen draws Exact until the dense grid
    /// PaperMarch needs arrives.
    polyiso::gl::RenderMode drawnMode() const
    {
        return renderMode == PolyIsoWidget::RenderMode::Exact || shown().sparse ? polyiso::gl::RenderMode::Exact
                                                                                 : polyiso::gl::RenderMode::PaperMarch;
    }
    polyiso::gl::FrameParams frameParams(int w, int h) const;
    /// Resolution factor of the next frame of w x h pixels: budgeted while interacting, then
    /// the refinement ladder, else 1.
    double nextFrameScale(int w, int h);
    /// Uploads `g` (context must be current). Reports failure through errorString and
    /// buildFailed; the renderer then keeps its previous grid.
    bool upload(const GridOnScreen& g);
    /// Uploads the grid on screen (after a context change, or a build that arrived while the
    /// widget had no context).
    bool uploadShown();
    void updateGpuBytes();
    /// Debug view (debugview.cpp). True when frames of `mode` show a counter heat map: a debug
    /// view is chosen and the frame is Exact (PaperMarch has no counters).
    bool countersDrawn(polyiso::gl::RenderMode mode) const;
    /// Before a paint: true when the frame is a heat map; otherwise sets the summary (empty, or
    /// the note that the render mode has no counters).
    bool prepareDebugView();
    /// The heat map of `p` drawn with the counting variant, as an RGBA8 image (context current);
    /// `summary` (if given) gets the counter's one-line summary. False: see renderer->errorString().
    bool heatmapFrame(polyiso::gl::FrameParams p, polyiso::RenderImage& out, QString* summary);
    /// paintGL's debug-view frame: the heat map of an lw x lh counting frame shown over `target`
    /// (w x h); updates debugSummary. Returns the error, empty on success.
    QString paintDebugFrame(GLuint target, int w, int h, int lw, int lh);
    void setDebugSummary(const QString& summary);
    /// Releases the GL objects with the context current (aboutToBeDestroyed, destructor).
    void cleanupGL();
};
