// The main window's status bar: build progress with Cancel, the picked value, the point-set fit,
// the reconstruction, grid size, sparse bricks, GPU memory and frame time.
#pragma once

#include <polyiso/polyisotypes.h>

#include <QObject>

class PolyIsoWidget;
class QLabel;
class QProgressBar;
class QPushButton;
class QStatusBar;

class StatusPanel : public QObject {
    Q_OBJECT
public:
    /// Adds its widgets to `bar` (which owns them) and follows `view`.
    StatusPanel(QStatusBar* bar, PolyIsoWidget* view, QObject* parent = nullptr);

    /// Re-reads every status value of the view.
    void update();
    /// The value under the mouse (nothing where `pick` missed).
    void showPick(const PolyIsoPick& pick);

    QPushButton* cancelButton() const { return m_cancel; }
    QLabel* bricksLabel() const { return m_bricksLabel; }
    QLabel* reconstructionLabel() const { return m_reconLabel; }
    QLabel* fitLabel() const { return m_fitLabel; }

signals:
    /// Cancel was clicked.
    void cancelRequested();

private:
    /// The name for a fitted point-set method ("mls", "pu", ...).
    QString pointMethodLabel(const QString& method) const;

    PolyIsoWidget* m_view;
    QProgressBar* m_progress;
    QPushButton* m_cancel;
    QLabel* m_frameLabel;
    QLabel* m_gridLabel;
    QLabel* m_gpuLabel;
    QLabel* m_bricksLabel;
    QLabel* m_valueLabel;
    QLabel* m_reconLabel; ///< what the reconstruction did ("label map: smoothed")
    QLabel* m_fitLabel;
};
