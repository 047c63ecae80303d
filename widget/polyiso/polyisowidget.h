// PolyIsoWidget: isosurfaces of smooth 3D fields, ray cast on the GPU, in one QOpenGLWidget.
#pragma once

#include <polyiso/polyiso_export.h>
#include <polyiso/polyisocamera.h>
#include <polyiso/polyisotypes.h>

#include <QColor>
#include <QImage>
#include <QList>
#include <QOpenGLWidget>
#include <QPoint>
#include <QPointF>
#include <QSize>
#include <QString>
#include <QVector3D>

#include <functional>
#include <memory>

class PolyIsoWidgetPrivate;

/// Renders isosurfaces, slices and transparent nested surfaces of a smooth field by GLSL ray
/// casting over a quadratic B-spline coefficient grid.
///
/// Data: setSource() takes a file path, "analytic:NAME" or "expr:..." (the same strings as
/// polyiso-render); setFunction() and setVolume() take in-memory data. Building the grid
/// (reading, sampling, prefiltering) always runs on a background thread: the GUI never
/// blocks, progress arrives through buildProgressChanged(), a new request cancels the running
/// one, and on failure buildFailed() reports the reason and the last good grid stays on screen.
/// Changing the isovalue, colours, slices or the camera never rebuilds a dense grid. A sparse
/// grid (setSparse()) is re-bricked in the background from the same loaded data when an isovalue
/// or the slice leaves what it covers; until then the last covered picture stays.
///
/// Context lifecycle: all GL resources are created in initializeGL() from CPU-side state and
/// released when the context announces aboutToBeDestroyed (reparenting to another top-level
/// window, undocking, a screen change). The widget then renders again from the same state.
/// No GL call is ever made outside a current context or from the worker thread.
///
/// Render vs paint: painting twice gives the same image. While the user drags (or
/// setInteractive(true) is in effect) frames are rendered at a reduced resolution that fits
/// targetFrameMs() (never below interactiveScale()) and upscaled; refineDelayMs() after the last
/// interaction frames of growing resolution end in a full-resolution one. Set progressive to
/// false to always render at full resolution.
///
/// Thread: every function must be called on the GUI thread.
class POLYISO_EXPORT PolyIsoWidget : public QOpenGLWidget {
    Q_OBJECT
    /// Field value of the opaque isosurface {x : g(x) = isovalue}, in the field's own units. Any
    /// finite value (NaN and infinities are ignored). Default 0; replaced by the source's suggested
    /// isovalue when a build of new data finishes. Changing it never rebuilds the grid.
    Q_PROPERTY(double isovalue READ isovalue WRITE setIsovalue NOTIFY isovalueChanged)
    /// Extra, usually transparent isosurfaces (value in field units, colour, opacity clamped to
    /// [0,1]; entries with a non-finite value are dropped), composited front to back with the
    /// opaque one in hit order. At most maxSurfaces() are kept. Default: none.
    Q_PROPERTY(QList<PolyIsoSurface> surfaces READ surfaces WRITE setSurfaces NOTIFY surfacesChanged)
    /// Colour of the main isosurface (RGB; alpha is ignored, an invalid colour too). Default (217, 140, 64).
    Q_PROPERTY(QColor surfaceColor READ surfaceColor WRITE setSurfaceColor NOTIFY surfaceColorChanged)
    /// Opacity of the main isosurface, clamped to [0,1]; below 1 it is composited as a transparent
    /// surface. Default 1.
    Q_PROPERTY(double surfaceOpacity READ surfaceOpacity WRITE setSurfaceOpacity NOTIFY surfaceOpacityChanged)
    /// Draws an axis-aligned slice through the domain, coloured with colorMap over valueWindow.
    /// Default false.
    Q_PROPERTY(bool sliceEnabled READ sliceEnabled WRITE setSliceEnabled NOTIFY sliceEnabledChanged)
    /// Normal axis of the slice. Default Axis::Z.
    Q_PROPERTY(Axis sliceAxis READ sliceAxis WRITE setSliceAxis NOTIFY sliceAxisChanged)
    /// Slice position along sliceAxis as a fraction of the domain, clamped to [0,1]. Default 0.5.
    Q_PROPERTY(double slicePosition READ slicePosition WRITE setSlicePosition NOTIFY slicePositionChanged)
    /// Slice opacity, clamped to [0,1]. Default 1.
    Q_PROPERTY(double sliceOpacity READ sliceOpacity WRITE setSliceOpacity NOTIFY sliceOpacityChanged)
    /// Colour map of the slice. Default ColorMap::Viridis.
    Q_PROPERTY(ColorMap colorMap READ colorMap WRITE setColorMap NOTIFY colorMapChanged)
    /// Field values (field units) mapped to the low (x) and high (y) end of the colour map; stored
    /// with x <= y, non-finite values ignored. Default (0, 1); replaced by valueRange when a build
    /// of new data finishes.
    Q_PROPERTY(QPointF valueWindow READ valueWindow WRITE setValueWindow NOTIFY valueWindowChanged)
    /// Renders only the part of the field inside the clip box [clipMin, clipMax]. Default false.
    Q_PROPERTY(bool clipEnabled READ clipEnabled WRITE setClipEnabled NOTIFY clipEnabledChanged)
    /// Lower clip-box corner as fractions of the domain per axis, each clamped to [0,1]. Default (0,0,0).
    Q_PROPERTY(QVector3D clipMin READ clipMin WRITE setClipMin NOTIFY clipBoxChanged)
    /// Upper clip-box corner as fractions of the domain per axis, each clamped to [0,1]. Default (1,1,1).
    Q_PROPERTY(QVector3D clipMax READ clipMax WRITE setClipMax NOTIFY clipBoxChanged)
    /// Ray-casting method. Default RenderMode::Exact.
    Q_PROPERTY(RenderMode renderMode READ renderMode WRITE setRenderMode NOTIFY renderModeChanged)
    /// Steps per ray of RenderMode::PaperMarch (the paper's Mmax), clamped to [1, 10000]; Exact
    /// ignores it. Default 100.
    Q_PROPERTY(int maxSteps READ maxSteps WRITE setMaxSteps NOTIFY maxStepsChanged)
    /// Cells along the longest axis of the B-spline grid, clamped to [0, 2048]; 0 = a volume's
    /// native resolution (96 for analytic, expression and function sources). GPU memory grows with
    /// its cube (sparse grids: with the bricks kept); a dense grid of more than 2^29 cells is
    /// refused with an error that says so, a sparse one may have up to 2048^3. Changing it
    /// rebuilds the grid in the background. Default 0.
    Q_PROPERTY(int gridResolution READ gridResolution WRITE setGridResolution NOTIFY gridResolutionChanged)
    /// Which field the spline of a sampled volume represents (polyiso-render's --reconstruct):
    /// Auto smooths masks and label maps (Labels for volumes of at most 16 integer values) and
    /// interpolates everything else; analytic, expression, function and point sources are not
    /// affected. Changing it rebuilds in the background from the data already read. Default Auto.
    Q_PROPERTY(Reconstruction reconstruction READ reconstruction WRITE setReconstruction NOTIFY reconstructionChanged)
    /// Smoothing of Reconstruction::Smooth in voxels, clamped to [0.25, 16]; changing it while
    /// Smooth is in use rebuilds in the background. Default 1.
    Q_PROPERTY(double smoothing READ smoothing WRITE setSmoothing NOTIFY smoothingChanged)
    /// Read-only: the reconstruction the grid on screen was built with (Auto's choice).
    Q_PROPERTY(Reconstruction usedReconstruction READ usedReconstruction NOTIFY usedReconstructionChanged)
    /// Read-only: one line on it, e.g. "labels (2 values: 0, 100; 96 voxels constrained; label
    /// map: 2 integer values)"; empty before the first grid.
    Q_PROPERTY(QString reconstructionSummary READ reconstructionSummary NOTIFY usedReconstructionChanged)
    /// Sparse bricked grid: only the bricks of 8^3 cells whose bounds reach the isovalues in use
    /// (opaque and transparent), isoRange or the visible slice are kept on the GPU; constant bricks
    /// keep one value. Frames equal the dense grid's. Moving an isovalue or the slice outside what
    /// the grid covers re-bricks in the background (see rebricking). Exact mode only: while
    /// renderMode is PaperMarch the widget builds and draws the dense grid (the paper's method
    /// needs it), so switching the mode with sparse on rebuilds. Changing it rebuilds in the
    /// background. Default false.
    Q_PROPERTY(bool sparse READ sparse WRITE setSparse NOTIFY sparseChanged)
    /// Range of interest of the sparse grid in field units (x = lo, y = hi): the isovalues may move
    /// anywhere inside it without re-bricking. Empty when x > y (then only the isovalues in use
    /// are covered); non-finite values are ignored. Changing it re-bricks a sparse grid in the
    /// background. Default (0, -1), empty.
    Q_PROPERTY(QPointF isoRange READ isoRange WRITE setIsoRange NOTIFY isoRangeChanged)
    /// GPU bytes a grid may take (coefficients, bounds, brick tables), clamped to >= 0; 0 = no
    /// budget of the widget's own (the renderer's default limit of 4 GiB applies). A build or
    /// re-brick over the budget fails with errorString() naming the numbers and the grid on screen
    /// stays. Applies from the next build or re-brick: changing it rebuilds nothing. Default 0.
    Q_PROPERTY(qint64 memoryBudget READ memoryBudget WRITE setMemoryBudget NOTIFY memoryBudgetChanged)
    /// Point sets (setSource() of a .xyz/.pwn/.ply/.csv/... file): how the scattered data are
    /// fitted. Changing any of the four point properties while a point set is shown (or loading)
    /// refits it in the background (progress, Cancel and errors as for any build). Default Auto.
    Q_PROPERTY(PointMethod pointMethod READ pointMethod WRITE setPointMethod NOTIFY pointMethodChanged)
    /// Oriented point sets: the data band in point spacings, clamped to [0, 100]; beyond it the
    /// field is "outside", so surfaces appear only near the points; 0 = chosen from the data (3,
    /// or 1.25% of the domain diagonal where that is wider). Default 0. (polyiso-render --band 0
    /// turns the band off, for comparisons.)
    Q_PROPERTY(double pointBand READ pointBand WRITE setPointBand NOTIFY pointBandChanged)
    /// Fit tolerance relative to the domain diagonal (oriented points; values: to the value
    /// range), clamped to [0, 0.1]; 0 = chosen from the data's noise. Default 0.
    Q_PROPERTY(double pointTolerance READ pointTolerance WRITE setPointTolerance NOTIFY pointToleranceChanged)
    /// Neighbours per local fit (MLS k, PU points per cell, Wendland support), clamped to
    /// [0, 256]; 0 = per method. Default 0.
    Q_PROPERTY(int pointNeighbours READ pointNeighbours WRITE setPointNeighbours NOTIFY pointNeighboursChanged)
    /// Read-only: the method that fitted the point set on screen ("mls", "pu", ...: Auto's
    /// choice); empty when the source is not a point set.
    Q_PROPERTY(QString pointFitMethod READ pointFitMethod NOTIFY pointFitChanged)
    /// Read-only: share (0..1) of the points the fit on screen matches within its tolerance; -1
    /// when not measured or not a point set.
    Q_PROPERTY(double pointFitResidual READ pointFitResidual NOTIFY pointFitChanged)
    /// Colour behind the field (RGB; an invalid colour is ignored). Default (20, 23, 28).
    Q_PROPERTY(QColor backgroundColor READ backgroundColor WRITE setBackgroundColor NOTIFY backgroundColorChanged)
    /// Direction towards the light in view space (x right, y up, z towards the viewer), stored
    /// normalised; zero and non-finite vectors are ignored. Default (-0.4, 0.5, 1) normalised.
    Q_PROPERTY(QVector3D lightDirection READ lightDirection WRITE setLightDirection NOTIFY lightDirectionChanged)
    /// Progressive rendering: frames at interactiveScale while the user drags (or
    /// setInteractive(true) is on), a full-resolution frame refineDelayMs later. Default true.
    Q_PROPERTY(bool progressive READ progressive WRITE setProgressive NOTIFY progressiveChanged)
    /// Smallest resolution factor of interactive frames, clamped to [0.1, 1]. Default 0.1. With
    /// targetFrameMs 0 every interactive frame uses exactly this factor.
    Q_PROPERTY(double interactiveScale READ interactiveScale WRITE setInteractiveScale NOTIFY interactiveScaleChanged)
    /// Frame-time budget of interactive frames in milliseconds, clamped to [0, 10000]; 0 turns the
    /// budget off. While the user drags, the resolution factor of each frame is the largest (down
    /// to interactiveScale) whose time, predicted from the measured cost of the recent frames
    /// (fixed + per pixel), fits the budget; after the drag, frames of growing resolution end in
    /// the full one. Default 50.
    Q_PROPERTY(double targetFrameMs READ targetFrameMs WRITE setTargetFrameMs NOTIFY targetFrameMsChanged)
    /// Read-only: resolution factor of the frame last drawn (1 = full resolution).
    Q_PROPERTY(double frameScale READ frameScale NOTIFY frameTimeMsChanged)
    /// Milliseconds after the last interaction before the full-resolution frame, clamped to
    /// [0, 5000]. Default 150.
    Q_PROPERTY(int refineDelayMs READ refineDelayMs WRITE setRefineDelayMs NOTIFY refineDelayMsChanged)
    /// The orbit camera, owned by the widget and never null; set the view through its properties.
    Q_PROPERTY(PolyIsoCamera* camera READ camera CONSTANT)
    /// Read-only: the source string of the grid on screen (see setSource()).
    Q_PROPERTY(QString source READ source NOTIFY sourceChanged)
    /// Read-only: true while a background build runs.
    Q_PROPERTY(bool building READ isBuilding NOTIFY buildingChanged)
    /// Read-only: progress of the running build in percent, 0..100, never decreasing within a build.
    Q_PROPERTY(int buildProgress READ buildProgress NOTIFY buildProgressChanged)
    /// Read-only: the last error (build, file, GL) as a translated message; empty after success.
    Q_PROPERTY(QString errorString READ errorString NOTIFY errorStringChanged)
    /// Read-only: milliseconds the last frame took, GPU work included.
    Q_PROPERTY(double frameTimeMs READ frameTimeMs NOTIFY frameTimeMsChanged)
    /// Read-only: minimum (x) and maximum (y) of the loaded field's samples, in field units.
    Q_PROPERTY(QPointF valueRange READ valueRange NOTIFY valueRangeChanged)
    /// Read-only: GPU memory held by the renderer, in bytes.
    Q_PROPERTY(qint64 gpuBytes READ gpuBytes NOTIFY gpuBytesChanged)
    /// Read-only: bricks of the sparse grid on screen, x = stored in the GPU atlas, y = all bricks
    /// of the grid; (0, 0) while the grid on screen is dense.
    Q_PROPERTY(QPoint sparseBricks READ sparseBricks NOTIFY sparseBricksChanged)
    /// Read-only: the value interval the sparse grid on screen covers (isovalues inside it draw
    /// without re-bricking); empty (x > y) while the grid on screen is dense, which covers all.
    Q_PROPERTY(QPointF sparseValueRange READ sparseValueRange NOTIFY sparseValueRangeChanged)
    /// Read-only: true while a background build runs because an isovalue or the slice left what
    /// the sparse grid on screen covers. Meanwhile the properties already hold the new values and
    /// the picture keeps the last covered isovalues and slice; it follows when the grid arrives.
    Q_PROPERTY(bool rebricking READ isRebricking NOTIFY rebrickingChanged)
    /// Debug view: instead of the shaded frame, a heat map of one per-pixel work counter of the
    /// Exact ray caster (viridis of the count over the frame's largest count, 0 = black), drawn with the
    /// counting variant of the shaders; renderToImage() gives the same heat map. PaperMarch has
    /// no counters: its frames are drawn as usual and debugSummary says so. Default None.
    Q_PROPERTY(DebugView debugView READ debugView WRITE setDebugView NOTIFY debugViewChanged)
    /// Read-only: one line on the counter of the last debug-view frame, e.g. "cells visited: mean
    /// 12.3, max 80 per pixel" (mean over all pixels of the frame); a note when the render mode
    /// has no counters; empty while debugView is None.
    Q_PROPERTY(QString debugSummary READ debugSummary NOTIFY debugSummaryChanged)
    /// Read-only: world-space lower corner of the field's domain box ((-1,-1,-1) without data).
    Q_PROPERTY(QVector3D domainMin READ domainMin NOTIFY domainChanged)
    /// Read-only: world-space upper corner of the field's domain box ((1,1,1) without data).
    Q_PROPERTY(QVector3D domainMax READ domainMax NOTIFY domainChanged)

public:
    /// How a ray finds the isosurface (both exist so that speed and error are compared on one frame).
    enum class RenderMode {
        Exact,     ///< cell-by-cell DDA, empty bricks skipped, exact per-cell roots: never misses a crossing
        PaperMarch ///< the paper's method: maxSteps equal steps per ray and 5 bisection steps (baseline)
    };
    Q_ENUM(RenderMode)
    /// A coordinate axis of the domain (world x, y, z).
    enum class Axis { X, Y, Z };
    Q_ENUM(Axis)
    /// Colour maps of the slice, from valueWindow().x() (left end) to valueWindow().y() (right end).
    enum class ColorMap {
        Grayscale, ///< black to white
        Viridis,   ///< matplotlib's perceptually uniform purple - blue - green - yellow
        CoolWarm   ///< Moreland's diverging blue - light grey - red
    };
    Q_ENUM(ColorMap)
    /// The field a sampled volume's spline represents (see the reconstruction property).
    enum class Reconstruction {
        Auto,        ///< Labels for masks and label maps (<= 16 integer values), Interpolate otherwise
        Interpolate, ///< exact at the samples (the paper's spline)
        Approximate, ///< B-spline approximation: coefficients = samples (a mild low-pass)
        Smooth,      ///< Gaussian of smoothing() voxels whose isosurfaces do not shrink
        Labels       ///< smooth surfaces that keep inside voxels inside and outside voxels outside
    };
    Q_ENUM(Reconstruction)
    /// How point sets are fitted (polyiso-render's --method).
    enum class PointMethod {
        Auto,             ///< robust MLS or partition of unity, whichever fits the points better (values: RBF)
        Wendland,         ///< multilevel compactly supported RBF
        ThinPlate,        ///< global polyharmonic spline (small sets)
        Mls,              ///< (robust) moving least squares
        PartitionOfUnity, ///< the paper's multi-level partition of unity
        Poisson           ///< CGAL's Poisson reconstruction (oriented points)
    };
    Q_ENUM(PointMethod)
    /// What the debugView property shows instead of the shaded frame (Exact mode's counters).
    enum class DebugView {
        None,             ///< the shaded frame (no counting)
        CellsVisited,     ///< grid cells of non-skipped bricks each ray's DDA entered
        PolynomialsBuilt, ///< degree-6 ray polynomials built (cells whose range holds the isovalue)
        RootIterations,   ///< root isolation work: subdivision nodes and Newton steps
        PyramidTests      ///< brick range lookups in the bounds pyramid
    };
    Q_ENUM(DebugView)

    /// Largest number of extra isosurfaces drawn (more are ignored, with an errorString note).
    static int maxSurfaces();
    /// Why this application cannot show a PolyIsoWidget, or an empty string when it can: the
    /// window system gives no OpenGL context (no driver, a platform without OpenGL), or no
    /// OpenGL 4.5 core one. Call it with a QGuiApplication, before the first PolyIsoWidget is
    /// shown: Qt 6.4 itself crashes when a window holding a QOpenGLWidget gets no context, so
    /// that failure can only be reported before the window exists (polyiso-demo does this).
    static QString openGLProblem();

    /// Creates an empty widget (no data until setSource(), setFunction() or setVolume()). It
    /// requests an OpenGL 4.5 core context with a 24-bit depth buffer; change format() only before
    /// the widget is first shown.
    explicit PolyIsoWidget(QWidget* parent = nullptr);
    /// Cancels and joins a running build, then releases the GL resources with the context current.
    ~PolyIsoWidget() override;

    /// Opaque isosurface value, any finite number. Set to the source's default isovalue when a
    /// build of new data (setSource, setFunction, setVolume) finishes. Default 0.
    double isovalue() const;
    /// Extra isosurfaces, composited front to back with the opaque one. Opacity clamped to [0,1].
    QList<PolyIsoSurface> surfaces() const;
    /// Colour of the main isosurface. Default (217, 140, 64).
    QColor surfaceColor() const;
    /// Opacity of the main isosurface in [0,1]; below 1 it is drawn as a transparent surface.
    double surfaceOpacity() const;
    /// Whether the slice is drawn. Default false.
    bool sliceEnabled() const;
    /// Normal axis of the slice. Default Axis::Z.
    Axis sliceAxis() const;
    /// Slice position as a fraction [0,1] of the domain along sliceAxis. Default 0.5.
    double slicePosition() const;
    /// Slice opacity in [0,1]. Default 1.
    double sliceOpacity() const;
    /// Colour map of the slice. Default ColorMap::Viridis.
    ColorMap colorMap() const;
    /// Field values mapped to the ends of the colour map (x = low, y = high). Default: the
    /// field's value range when a grid is loaded.
    QPointF valueWindow() const;
    /// Whether the clip box restricts rendering. Default false.
    bool clipEnabled() const;
    /// Clip box corners as fractions [0,1]^3 of the domain. Default (0,0,0) - (1,1,1).
    QVector3D clipMin() const;
    /// Upper clip-box corner as fractions [0,1]^3 of the domain. Default (1,1,1).
    QVector3D clipMax() const;
    /// Exact (default) or the paper's fixed-step march (baseline).
    RenderMode renderMode() const;
    /// PaperMarch steps per ray (Mmax), clamped to [1, 10000]. Default 100.
    int maxSteps() const;
    /// Cells along the longest axis of the grid, clamped to [0, 2048]; 0 = a volume's native
    /// resolution (analytic and expression sources then use 96). Default 0. Changing it rebuilds.
    int gridResolution() const;
    /// Reconstruction of sampled volumes. Default Reconstruction::Auto.
    Reconstruction reconstruction() const;
    /// Smooth's sigma in voxels, [0.25, 16]. Default 1.
    double smoothing() const;
    /// The reconstruction of the grid on screen (Auto resolved); Interpolate before any grid.
    Reconstruction usedReconstruction() const;
    /// One line on that reconstruction and why it was chosen; empty before any grid.
    QString reconstructionSummary() const;
    /// Whether the grid is built sparse (bricks the scene needs only; Exact mode). Default false.
    bool sparse() const;
    /// Range of interest of the sparse grid (x = lo, y = hi); empty when x > y. Default (0, -1).
    QPointF isoRange() const;
    /// GPU bytes a grid may take; 0 = no budget of the widget's own. Default 0.
    qint64 memoryBudget() const;
    /// How point sets are fitted. Default PointMethod::Auto.
    PointMethod pointMethod() const;
    /// Data band in point spacings, [0, 100], 0 = chosen from the data. Default 0.
    double pointBand() const;
    /// Fit tolerance relative to the diagonal, [0, 0.1], 0 = auto. Default 0.
    double pointTolerance() const;
    /// Neighbours per local fit, [0, 256], 0 = per method. Default 0.
    int pointNeighbours() const;
    /// The method that fitted the point set on screen; empty for other sources.
    QString pointFitMethod() const;
    /// Share of points within the fit's tolerance (0..1), -1 when unknown.
    double pointFitResidual() const;
    /// Colour behind the field. Default (20, 23, 28).
    QColor backgroundColor() const;
    /// Direction towards the light in view space (x right, y up, z towards the viewer),
    /// normalised; a zero vector is ignored. Default (-0.4, 0.5, 1).
    QVector3D lightDirection() const;
    /// Render at reduced resolution while interacting. Default true.
    bool progressive() const;
    /// Smallest resolution factor while interacting, clamped to [0.1, 1]. Default 0.1.
    double interactiveScale() const;
    /// Frame-time budget of interactive frames in ms, [0, 10000]; 0 = off. Default 50.
    double targetFrameMs() const;
    /// Resolution factor of the frame last drawn, (0, 1]; 1 = full resolution.
    double frameScale() const;
    /// Delay before the full-resolution refinement, clamped to [0, 5000] ms. Default 150.
    int refineDelayMs() const;
    /// The orbit camera (owned by the widget, never null).
    PolyIsoCamera* camera() const;
    /// Which work counter is shown as a heat map instead of the shaded frame. Default None.
    DebugView debugView() const;
    /// The counter of the last debug-view frame in one line (mean and max per pixel), a note
    /// when the render mode has no counters, or empty while debugView() is None.
    QString debugSummary() const;

    /// The source of the grid on screen (set when a build succeeds; a failed setSource()
    /// leaves it unchanged).
    QString source() const;
    /// True while a background build runs.
    bool isBuilding() const;
    /// 0..100 during a build.
    int buildProgress() const;
    /// Last error (build, file, GL); empty when the last operation succeeded.
    QString errorString() const;
    /// Time of the last rendered frame in milliseconds (GPU work included).
    double frameTimeMs() const;
    /// Minimum and maximum sample value of the loaded field (x = min, y = max).
    QPointF valueRange() const;
    /// Histogram of the loaded field's samples: equal bins over valueRange() (empty before the
    /// first build). Changes with valueRangeChanged.
    QList<qint64> valueHistogram() const;
    /// GPU memory held by the renderer in bytes.
    qint64 gpuBytes() const;
    /// Bricks of the sparse grid on screen: x = stored, y = total; (0, 0) for a dense grid.
    QPoint sparseBricks() const;
    /// Value interval the sparse grid on screen covers; empty (x > y) for a dense grid.
    QPointF sparseValueRange() const;
    /// True while a re-brick for an isovalue or slice outside the sparse grid's cover runs.
    bool isRebricking() const;
    /// World-space lower corner of the domain box ((-1,-1,-1) without data).
    QVector3D domainMin() const;
    /// World-space upper corner of the domain box ((1,1,1) without data).
    QVector3D domainMax() const;
    /// Grid cells per axis of the loaded grid (0,0,0 before the first build).
    QVector3D gridDimensions() const;
    /// GPU bytes a dense grid of `cellsLongest` cells along the longest axis of the current
    /// domain needs (coefficients, Exact's per-cell ranges and the bounds pyramid; PaperMarch
    /// adds 27 floats per cell), for showing
    /// the cost of a resolution before building it. 0 without a loaded field.
    qint64 estimatedGpuBytes(int cellsLongest, bool withPaperMarch = false) const;
    /// Number of grid builds that completed since construction (tests, diagnostics).
    int buildCount() const;

    /// Builds from a user callable f(x,y,z) over [boxMin, boxMax] at gridResolution() (96 if 0).
    /// The callable is invoked from worker threads concurrently: it must be thread-safe.
    void setFunction(std::function<double(double, double, double)> f, const QVector3D& boxMin, const QVector3D& boxMax,
                     const QString& name = QString());
    /// Builds from an in-memory volume: dims.x*dims.y*dims.z floats, x fastest; `spacing` and
    /// `origin` (centre of the first voxel) in world units. The data is copied.
    void setVolume(const QList<float>& values, int nx, int ny, int nz, const QVector3D& spacing = QVector3D(1, 1, 1),
                   const QVector3D& origin = QVector3D(0, 0, 0));

    /// The first opaque-isosurface hit under a widget pixel (logical coordinates), from the
    /// CPU copy of the grid in double precision; hit = false when nothing is there.
    PolyIsoPick pickAt(const QPoint& pos) const;
    /// Renders the current scene at any size, independent of the window (needs a context:
    /// the widget must have been shown once). Returns a null image and sets errorString on failure.
    QImage renderToImage(const QSize& size);

    /// Writes the isosurface g = `isovalue` of the grid on screen as a mesh whose vertices lie on
    /// the spline (binary PLY with normals, OBJ or binary STL by the extension of `path`), cut at
    /// the clip box when clipping is on, on a background thread: exportProgressChanged(),
    /// then exportFinished() or exportFailed() (cancelExport() gives "cancelled"). The file
    /// appears only when complete. `chordToleranceCells` > 0 adds vertices on the surface
    /// wherever a chord strays from it by more than that many grid cells (the mesh's distance to
    /// the surface then stays about that small, with vertices only where it curves; 0: the
    /// lattice's chords). Returns false, after emitting exportFailed(), when there is no grid,
    /// an export is already running, the tolerance is negative or not finite, or a sparse grid
    /// does not cover the isovalue.
    bool exportMesh(const QString& path, double isovalue, double chordToleranceCells = 0.0);
    /// True while an export runs.
    bool isExporting() const;

public slots:
    /// A file path, "analytic:NAME" or "expr:EXPRESSION[@xmin,ymin,zmin,xmax,ymax,zmax]".
    void setSource(const QString& source);
    /// @name Property setters

    /// @{

    /// Setter of the property of the same name: clamps to the documented range, ignores invalid
    /// and equal (fuzzy for floating point) values, otherwise stores the value, emits the NOTIFY
    /// signal once and updates the view (gridResolution starts a rebuild). GUI thread only.
    void setIsovalue(double value);
    void setSurfaces(const QList<PolyIsoSurface>& surfaces);
    void setSurfaceColor(const QColor& color);
    void setSurfaceOpacity(double opacity);
    void setSliceEnabled(bool enabled);
    void setSliceAxis(Axis axis);
    void setSlicePosition(double fraction);
    void setSliceOpacity(double opacity);
    void setColorMap(ColorMap map);
    void setValueWindow(const QPointF& window);
    void setClipEnabled(bool enabled);
    void setClipMin(const QVector3D& fraction);
    void setClipMax(const QVector3D& fraction);
    void setRenderMode(RenderMode mode);
    void setMaxSteps(int steps);
    void setGridResolution(int cells);
    void setReconstruction(Reconstruction reconstruction);
    void setSmoothing(double voxels);
    void setSparse(bool enabled);
    void setIsoRange(const QPointF& range);
    void setMemoryBudget(qint64 bytes);
    void setPointMethod(PointMethod method);
    void setPointBand(double spacings);
    void setPointTolerance(double tolerance);
    void setPointNeighbours(int neighbours);
    void setBackgroundColor(const QColor& color);
    void setLightDirection(const QVector3D& dir);
    void setProgressive(bool enabled);
    void setInteractiveScale(double scale);
    void setTargetFrameMs(double ms);
    void setRefineDelayMs(int ms);
    void setDebugView(DebugView view);
    /// @}
    /// Frames the domain: default orbit angles, target = domain centre.
    void resetView();
    /// Looks along -axis (axis 0/1/2 = x/y/z; positive = from the + side).
    void viewAlongAxis(Axis axis, bool fromPositive = true);
    /// Cancels a running build (buildFailed("cancelled") follows; the current grid stays).
    void cancelBuild();
    /// Cancels a running exportMesh() (exportFailed("cancelled") follows; no file is written).
    void cancelExport();
    /// While true, frames are rendered as during a drag (for animations driven by the app).
    void setInteractive(bool interactive);

signals:
    /// @name Property change notifications

    /// @{

    /// NOTIFY signal of the property of the same name: emitted once per actual change, with the new value.
    void isovalueChanged(double value);
    void surfacesChanged();
    void surfaceColorChanged(const QColor& color);
    void surfaceOpacityChanged(double opacity);
    void sliceEnabledChanged(bool enabled);
    void sliceAxisChanged(PolyIsoWidget::Axis axis);
    void slicePositionChanged(double fraction);
    void sliceOpacityChanged(double opacity);
    void colorMapChanged(PolyIsoWidget::ColorMap map);
    void valueWindowChanged(const QPointF& window);
    void clipEnabledChanged(bool enabled);
    void clipBoxChanged();
    void renderModeChanged(PolyIsoWidget::RenderMode mode);
    void maxStepsChanged(int steps);
    void gridResolutionChanged(int cells);
    void reconstructionChanged(Reconstruction reconstruction);
    void smoothingChanged(double voxels);
    void usedReconstructionChanged();
    void sparseChanged(bool enabled);
    void isoRangeChanged(const QPointF& range);
    void memoryBudgetChanged(qint64 bytes);
    void pointMethodChanged(PolyIsoWidget::PointMethod method);
    void pointBandChanged(double spacings);
    void pointToleranceChanged(double tolerance);
    void pointNeighboursChanged(int neighbours);
    void backgroundColorChanged(const QColor& color);
    void lightDirectionChanged(const QVector3D& dir);
    void progressiveChanged(bool enabled);
    void interactiveScaleChanged(double scale);
    void targetFrameMsChanged(double ms);
    void refineDelayMsChanged(int ms);
    void debugViewChanged(PolyIsoWidget::DebugView view);
    void sourceChanged(const QString& source);
    void buildingChanged(bool building);
    /// @}

    /// A build of new data or a new resolution was queued (building becomes true).
    void buildStarted();
    /// Progress of the running build in percent (0..100, never decreasing within one build).
    void buildProgressChanged(int percent);
    /// The new grid is on the GPU (or uploads at the next paint); isovalue and valueWindow are set for new data.
    void buildFinished();
    /// The build failed or was cancelled: `message` names the file and the problem (or
    /// "cancelled"); the previous grid stays on screen. For a failed re-brick it is emitted while
    /// isRebricking() is still true (it turns false right after).
    void buildFailed(const QString& message);
    /// Progress of the running mesh export in percent (0..100, never decreasing within one).
    void exportProgressChanged(int percent);
    /// exportMesh() wrote `path`: `vertices` vertices and `triangles` triangles.
    void exportFinished(const QString& path, qint64 vertices, qint64 triangles);
    /// exportMesh() failed or was cancelled ("cancelled"); no file was written.
    void exportFailed(const QString& message);
    /// @name Status change notifications

    /// @{

    /// NOTIFY signal of the read-only property of the same name, emitted once per change.
    void errorStringChanged(const QString& message);
    void frameTimeMsChanged(double ms);
    void valueRangeChanged(const QPointF& range);
    void gpuBytesChanged(qint64 bytes);
    void sparseBricksChanged(const QPoint& bricks);
    void sparseValueRangeChanged(const QPointF& range);
    void rebrickingChanged(bool rebricking);
    void domainChanged();
    void debugSummaryChanged(const QString& summary);
    /// pointFitMethod or pointFitResidual changed (a point set was fitted, or another source shown).
    void pointFitChanged();
    /// @}
    /// The user clicked (without dragging) on a point of the opaque isosurface.
    void surfacePicked(const PolyIsoPick& pick);

protected:
    /// @name QOpenGLWidget and input overrides

    /// @{

    /// QOpenGLWidget / QWidget override: GL set-up and painting (see the class comment on the
    /// context lifecycle) or camera input (drag orbits, right/middle/shift-drag pans, wheel zooms,
    /// keys R, O, X/Y/Z, +/-, arrows, Esc cancels a build).
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;
    /// @}

private:
    Q_DISABLE_COPY(PolyIsoWidget)
    friend class PolyIsoWidgetPrivate;
    std::unique_ptr<PolyIsoWidgetPrivate> d;
};
