// The main window's isosurface panel: the main isosurface (value on a histogram slider, colour,
// opacity) and the list of extra transparent isosurfaces.
#pragma once

#include <QWidget>

class PolyIsoWidget;
class HistogramSlider;
class QDoubleSpinBox;
class QPushButton;
class QTableWidget;

class SurfacePanel : public QWidget {
    Q_OBJECT
public:
    explicit SurfacePanel(PolyIsoWidget* view, QWidget* parent = nullptr);

    HistogramSlider* isoSlider() const { return m_iso; }
    QTableWidget* surfaceTable() const { return m_table; }
    QPushButton* addButton() const { return m_add; }

signals:
    /// A note for the status bar (shown for `timeoutMs`).
    void message(const QString& text, int timeoutMs);

private:
    void syncTable();
    void pushTable();

    PolyIsoWidget* m_view;
    HistogramSlider* m_iso;
    QPushButton* m_color;
    QDoubleSpinBox* m_opacity;
    QTableWidget* m_table;
    QPushButton* m_add;
    QPushButton* m_remove;
    bool m_syncing = false;
};
