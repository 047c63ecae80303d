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
class QPushButton;
class QSpinBox;
class QTableWidget;
class PointFitPanel;
class RenderPanel;
class SlicePanel;
class StatusPanel;
class SurfacePanel;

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

    /// Whether closing the window saves its geometry and dock layout (default on). A scripted
    /// run (a screenshot) turns it off so that the next start is not sized by it.
    void setRemembersLayout(bool on);
    bool remembersLayout() const { return m_remembersLayout; }

    // Controls, for tests that drive the window as a person would.
    HistogramSlider* isoSlider() const;
    QTableWidget* surfaceTable() const;
    QPushButton* addSurfaceButton() const;
    QCheckBox* sliceCheck() const;
    QSpinBox* gridSpin() const;
    QPushButton* applyGridButton() const;
    QPushButton* cancelButton() const;
    QLabel* memoryLabel() const;
    QAction* sparseAction() const { return m_sparseAction; }
    QCheckBox* isoRangeCheck() const;
    QDoubleSpinBox* isoRangeLoSpin() const;
    QDoubleSpinBox* isoRangeHiSpin() const;
    QSpinBox* budgetSpin() const;
    QLabel* bricksLabel() const;
    QLabel* reconstructionLabel() const;
    QActionGroup* reconstructionGroup() const { return m_reconGroup; }
    QComboBox* pointMethodCombo() const;
    QDoubleSpinBox* pointBandSpin() const;
    QDoubleSpinBox* pointToleranceSpin() const;
    QSpinBox* pointNeighboursSpin() const;
    QLabel* fitLabel() const;

protected:
    void closeEvent(QCloseEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;
    bool eventFilter(QObject* watched, QEvent* e) override;

private:
    void buildMenus();
    QWidget* buildControls();
    /// Restores a saved geometry; false if there is none or it is too small to use.
    bool restoreUsableGeometry(const QByteArray& saved);
    /// The first-start size: most of the screen's available geometry, centred.
    void fitToScreen();
    void showError(const QString& title, const QString& text);
    void addRecent(const QString& spec);
    void rebuildRecentMenu();
    void openFileDialog();
    void openRawDialog();
    void openExpressionDialog();
    void openSceneDialog();
    void saveSceneDialog();
    void screenshotDialog();
    void chooseLanguage(const QString& code);

    PolyIsoWidget* m_view;
    SurfacePanel* m_surfacePanel;
    SlicePanel* m_slicePanel;
    PointFitPanel* m_pointFitPanel;
    RenderPanel* m_renderPanel;
    StatusPanel* m_status;
    QAction* m_sparseAction = nullptr;
    QActionGroup* m_reconGroup; ///< Field > Reconstruction, one action per PolyIsoWidget::Reconstruction
    QMenu* m_recentMenu;
    QString m_lastError;
    bool m_cancelRequested = false;
    bool m_remembersLayout = true;
    /// Properties of a scene being loaded: re-applied when its build finishes (the widget adopts
    /// the new source's default isovalue then).
    QJsonObject m_pendingScene;
};
