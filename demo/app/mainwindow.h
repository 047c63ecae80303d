// The PolyIso demo's main window: data, isosurfaces, slices, clip box, rendering options,
// status, scenes and screenshots around one PolyIsoWidget.
#pragma once

#include <QJsonObject>
#include <QMainWindow>
#include <QPointer>

class PolyIsoWidget;
class HistogramSlider;
class QAction;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QActionGroup;
class QLabel;
class QMenu;
class QProgressBar;
class QPushButton;
class QSlider;
class QSpinBox;
class QTableWidget;
class QToolButton;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    PolyIsoWidget* view() const { return m_view; }
    /// Opens a data source (file path, "analytic:NAME", "expr:...", "raw:LAYOUT|PATH"). Errors
    /// are shown in a message box; the current scene stays.
    void openSource(const QString& spec);
    /// The built-in default scene (hydrogen orbital, transparent outer surface, a slice).
    void loadDefaultScene();
    /// Scene files: {"format": "polyiso-scene", "source", "properties", "camera"}.
    QJsonObject sceneToJson() const;
    bool applyScene(const QJsonObject& scene, QString* error);
    bool loadScene(const QString& path, QString* error);
    bool saveScene(const QString& path, QString* error) const;
    /// Renders the scene at `size` and saves it as PNG.
    bool saveScreenshot(const QString& path, const QSize& size, QString* error);
    /// The last error shown to the user (empty if none since the last successful load).
    QString lastError() const { return m_lastError; }

    // Controls, for tests that drive the window as a person would.
    HistogramSlider* isoSlider() const { return m_iso; }
    QTableWidget* surfaceTable() const { return m_surfaceTable; }
    QPushButton* addSurfaceButton() const { return m_addSurface; }
    QCheckBox* sliceCheck() const { return m_sliceEnabled; }
    QSpinBox* gridSpin() const { return m_gridSpin; }
    QPushButton* applyGridButton() const { return m_applyGrid; }
    QPushButton* cancelButton() const { return m_cancel; }
    QLabel* memoryLabel() const { return m_memoryLabel; }
    QAction* sparseAction() const { return m_sparseAction; }
    QCheckBox* isoRangeCheck() const { return m_isoRangeEnabled; }
    QDoubleSpinBox* isoRangeLoSpin() const { return m_isoRangeLo; }
    QDoubleSpinBox* isoRangeHiSpin() const { return m_isoRangeHi; }
    QSpinBox* budgetSpin() const { return m_budgetMiB; }
    QLabel* bricksLabel() const { return m_bricksLabel; }
    QLabel* reconstructionLabel() const { return m_reconLabel; }
    QActionGroup* reconstructionGroup() const { return m_reconGroup; }
    QComboBox* pointMethodCombo() const { return m_pointMethod; }
    QDoubleSpinBox* pointBandSpin() const { return m_pointBand; }
    QDoubleSpinBox* pointToleranceSpin() const { return m_pointTolerance; }
    QSpinBox* pointNeighboursSpin() const { return m_pointNeighbours; }
    QLabel* fitLabel() const { return m_fitLabel; }

protected:
    void closeEvent(QCloseEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;
    bool eventFilter(QObject* watched, QEvent* e) override;

private:
    void buildMenus();
    QWidget* buildControls();
    void showError(const QString& title, const QString& text);
    void addRecent(const QString& spec);
    void rebuildRecentMenu();
    void syncSurfaceTable();
    void pushSurfaceTable();
    void updateMemoryLabel();
    void updateStatus();
    void updateLight();
    void pushIsoRange();
    /// The status bar's name for a fitted point-set method ("mls", "pu", ...).
    QString pointMethodLabel(const QString& method) const;
    void openFileDialog();
    void openRawDialog();
    void openExpressionDialog();
    void openSceneDialog();
    void saveSceneDialog();
    void screenshotDialog();
    void chooseLanguage(const QString& code);

    PolyIsoWidget* m_view;
    HistogramSlider* m_iso;
    QTableWidget* m_surfaceTable;
    QPushButton* m_addSurface;
    QPushButton* m_removeSurface;
    QCheckBox* m_sliceEnabled;
    QComboBox* m_sliceAxis;
    QSlider* m_slicePos;
    QDoubleSpinBox* m_sliceOpacity;
    QComboBox* m_colorMap;
    QDoubleSpinBox* m_windowLo;
    QDoubleSpinBox* m_windowHi;
    QCheckBox* m_clipEnabled;
    QDoubleSpinBox* m_clip[6];
    QComboBox* m_mode;
    QSpinBox* m_maxSteps;
    QSpinBox* m_gridSpin;
    QPushButton* m_applyGrid;
    QLabel* m_memoryLabel;
    QAction* m_sparseAction = nullptr;
    QCheckBox* m_isoRangeEnabled;
    QDoubleSpinBox* m_isoRangeLo;
    QDoubleSpinBox* m_isoRangeHi;
    QSpinBox* m_budgetMiB;
    QLabel* m_bricksLabel;
    QLabel* m_reconLabel;       ///< status bar: what the reconstruction did ("label map: smoothed")
    QActionGroup* m_reconGroup; ///< Field > Reconstruction, one action per PolyIsoWidget::Reconstruction
    QComboBox* m_pointMethod;
    QDoubleSpinBox* m_pointBand;
    QDoubleSpinBox* m_pointTolerance;
    QSpinBox* m_pointNeighbours;
    QLabel* m_fitLabel;
    QDoubleSpinBox* m_surfaceOpacity;
    QPushButton* m_surfaceColor;
    QDoubleSpinBox* m_lightAz;
    QDoubleSpinBox* m_lightEl;
    QPushButton* m_background;
    QProgressBar* m_progress;
    QPushButton* m_cancel;
    QLabel* m_frameLabel;
    QLabel* m_gridLabel;
    QLabel* m_gpuLabel;
    QLabel* m_valueLabel;
    QMenu* m_recentMenu;
    QString m_lastError;
    bool m_cancelRequested = false;
    bool m_syncing = false;
    /// Properties of a scene being loaded: re-applied when its build finishes (the widget adopts
    /// the new source's default isovalue then).
    QJsonObject m_pendingScene;
};
