// PolyIsoWidget: isosurfaces of smooth 3D fields, ray cast on the GPU, in one QOpenGLWidget.
#pragma once

#include <polyiso/polyiso_export.h>
#include <polyiso/polyisocamera.h>
#include <polyiso/polyisotypes.h>

#include <QColor>
#include <QImage>
#include <QList>
#include <QOpenGLWidget>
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
/// Changing the isovalue, colours, slices or the camera never rebuilds the grid.
///
/// Context lifecycle: all GL resources are created in initializeGL() from CPU-side state and
/// released when the context announces aboutToBeDestroyed (reparenting to another top-level
/// window, undocking, a screen change). The widget then renders again from the same state.
/// No GL call is ever made outside a current context or from the worker thread.
///
/// Render vs paint: painting twice gives the same image. While the user drags (or
/// setInteractive(true) is in effect) frames are rendered at interactiveScale() of the full
/// resolution and upscaled; refineDelayMs() after the last interaction a full-resolution frame
/// follows. Set progressive to false to always render at full resolution.
///
/// Thread: every function must be called on the GUI thread.
class POLYISO_EXPORT PolyIsoWidget : public QOpenGLWidget {
    Q_OBJECT
    Q_PROPERTY(double isovalue READ isovalue WRITE setIsovalue NOTIFY isovalueChanged)
    Q_PROPERTY(QList<PolyIsoSurface> surfaces READ surfaces WRITE setSurfaces NOTIFY surfacesChanged)
    Q_PROPERTY(QColor surfaceColor READ surfaceColor WRITE setSurfaceColor NOTIFY surfaceColorChanged)
    Q_PROPERTY(double surfaceOpacity READ surfaceOpacity WRITE setSurfaceOpacity NOTIFY surfaceOpacityChanged)
    Q_PROPERTY(bool sliceEnabled READ sliceEnabled WRITE setSliceEnabled NOTIFY sliceEnabledChanged)
    Q_PROPERTY(Axis sliceAxis READ sliceAxis WRITE setSliceAxis NOTIFY sliceAxisChanged)
    Q_PROPERTY(double slicePosition READ slicePosition WRITE setSlicePosition NOTIFY slicePositionChanged)
    Q_PROPERTY(double sliceOpacity READ sliceOpacity WRITE setSliceOpacity NOTIFY sliceOpacityChanged)
    Q_PROPERTY(ColorMap colorMap READ colorMap WRITE setColorMap NOTIFY colorMapChanged)
    Q_PROPERTY(QPointF valueWindow READ valueWindow WRITE setValueWindow NOTIFY valueWindowChanged)
    Q_PROPERTY(bool clipEnabled READ clipEnabled WRITE setClipEnabled NOTIFY clipEnabledChanged)
    Q_PROPERTY(QVector3D clipMin READ clipMin WRITE setClipMin NOTIFY clipBoxChanged)
    Q_PROPERTY(QVector3D clipMax READ clipMax WRITE setClipMax NOTIFY clipBoxChanged)
    Q_PROPERTY(RenderMode renderMode READ renderMode WRITE setRenderMode NOTIFY renderModeChanged)
    Q_PROPERTY(int maxSteps READ maxSteps WRITE setMaxSteps NOTIFY maxStepsChanged)
    Q_PROPERTY(int gridResolution READ gridResolution WRITE setGridResolution NOTIFY gridResolutionChanged)
    Q_PROPERTY(QColor backgroundColor READ backgroundColor WRITE setBackgroundColor NOTIFY backgroundColorChanged)
    Q_PROPERTY(QVector3D lightDirection READ lightDirection WRITE setLightDirection NOTIFY lightDirectionChanged)
    Q_PROPERTY(bool progressive READ progressive WRITE setProgressive NOTIFY progressiveChanged)
    Q_PROPERTY(double interactiveScale READ interactiveScale WRITE setInteractiveScale NOTIFY interactiveScaleChanged)
    Q_PROPERTY(int refineDelayMs READ refineDelayMs WRITE setRefineDelayMs NOTIFY refineDelayMsChanged)
    Q_PROPERTY(PolyIsoCamera* camera READ camera CONSTANT)
    Q_PROPERTY(QString source READ source NOTIFY sourceChanged)
    Q_PROPERTY(bool building READ isBuilding NOTIFY buildingChanged)
    Q_PROPERTY(int buildProgress READ buildProgress NOTIFY buildProgressChanged)
    Q_PROPERTY(QString errorString READ errorString NOTIFY errorStringChanged)
    Q_PROPERTY(double frameTimeMs READ frameTimeMs NOTIFY frameTimeMsChanged)
    Q_PROPERTY(QPointF valueRange READ valueRange NOTIFY valueRangeChanged)
    Q_PROPERTY(qint64 gpuBytes READ gpuBytes NOTIFY gpuBytesChanged)
    Q_PROPERTY(QVector3D domainMin READ domainMin NOTIFY domainChanged)
    Q_PROPERTY(QVector3D domainMax READ domainMax NOTIFY domainChanged)

public:
    enum class RenderMode { Exact, PaperMarch };
    Q_ENUM(RenderMode)
    enum class Axis { X, Y, Z };
    Q_ENUM(Axis)
    enum class ColorMap { Grayscale, Viridis, CoolWarm };
    Q_ENUM(ColorMap)

    /// Largest number of extra isosurfaces drawn (more are ignored, with an errorString note).
    static int maxSurfaces();

    explicit PolyIsoWidget(QWidget* parent = nullptr);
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
    bool sliceEnabled() const;
    Axis sliceAxis() const;
    /// Slice position as a fraction [0,1] of the domain along sliceAxis. Default 0.5.
    double slicePosition() const;
    /// Slice opacity in [0,1]. Default 1.
    double sliceOpacity() const;
    ColorMap colorMap() const;
    /// Field values mapped to the ends of the colour map (x = low, y = high). Default: the
    /// field's value range when a grid is loaded.
    QPointF valueWindow() const;
    bool clipEnabled() const;
    /// Clip box corners as fractions [0,1]^3 of the domain. Default (0,0,0) - (1,1,1).
    QVector3D clipMin() const;
    QVector3D clipMax() const;
    /// Exact (default) or the paper's fixed-step march (baseline).
    RenderMode renderMode() const;
    /// PaperMarch steps per ray (Mmax), clamped to [1, 10000]. Default 100.
    int maxSteps() const;
    /// Cells along the longest axis of the grid, clamped to [0, 1024]; 0 = a volume's native
    /// resolution (analytic and expression sources then use 96). Default 0. Changing it rebuilds.
    int gridResolution() const;
    QColor backgroundColor() const;
    /// Direction towards the light in view space (x right, y up, z towards the viewer),
    /// normalised; a zero vector is ignored. Default (-0.4, 0.5, 1).
    QVector3D lightDirection() const;
    /// Render at reduced resolution while interacting. Default true.
    bool progressive() const;
    /// Resolution factor while interacting, clamped to [0.1, 1]. Default 0.5.
    double interactiveScale() const;
    /// Delay before the full-resolution refinement, clamped to [0, 5000] ms. Default 150.
    int refineDelayMs() const;
    PolyIsoCamera* camera() const;

    QString source() const;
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
    QVector3D domainMin() const;
    QVector3D domainMax() const;
    /// Grid cells per axis of the loaded grid (0,0,0 before the first build).
    QVector3D gridDimensions() const;
    /// GPU bytes a dense grid of `cellsLongest` cells along the longest axis of the current
    /// domain needs (coefficients + bounds; PaperMarch adds 27 floats per cell), for showing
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

public slots:
    /// A file path, "analytic:NAME" or "expr:EXPRESSION[@xmin,ymin,zmin,xmax,ymax,zmax]".
    void setSource(const QString& source);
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
    void setBackgroundColor(const QColor& color);
    void setLightDirection(const QVector3D& dir);
    void setProgressive(bool enabled);
    void setInteractiveScale(double scale);
    void setRefineDelayMs(int ms);
    /// Frames the domain: default orbit angles, target = domain centre.
    void resetView();
    /// Looks along -axis (axis 0/1/2 = x/y/z; positive = from the + side).
    void viewAlongAxis(Axis axis, bool fromPositive = true);
    /// Cancels a running build (buildFailed("cancelled") follows; the current grid stays).
    void cancelBuild();
    /// While true, frames are rendered at interactiveScale (for animations driven by the app).
    void setInteractive(bool interactive);

signals:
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
    void backgroundColorChanged(const QColor& color);
    void lightDirectionChanged(const QVector3D& dir);
    void progressiveChanged(bool enabled);
    void interactiveScaleChanged(double scale);
    void refineDelayMsChanged(int ms);
    void sourceChanged(const QString& source);
    void buildingChanged(bool building);
    void buildStarted();
    void buildProgressChanged(int percent);
    void buildFinished();
    void buildFailed(const QString& message);
    void errorStringChanged(const QString& message);
    void frameTimeMsChanged(double ms);
    void valueRangeChanged(const QPointF& range);
    void gpuBytesChanged(qint64 bytes);
    void domainChanged();
    /// The user clicked (without dragging) on a point of the opaque isosurface.
    void surfacePicked(const PolyIsoPick& pick);

protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;

private:
    Q_DISABLE_COPY(PolyIsoWidget)
    friend class PolyIsoWidgetPrivate;
    std::unique_ptr<PolyIsoWidgetPrivate> d;
};
