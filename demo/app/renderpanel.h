// The main window's rendering panel: render mode and its step count, the grid resolution with
// its GPU cost, the sparse grid's iso range and memory budget, the light, the background and
// the debug view (a heat map of the Exact ray caster's per-pixel work) with its summary.
#pragma once

#include <QGroupBox>

class PolyIsoWidget;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSpinBox;

class RenderPanel : public QGroupBox {
    Q_OBJECT
public:
    explicit RenderPanel(PolyIsoWidget* view, QWidget* parent = nullptr);

    /// Shows what the grid at the chosen resolution will take on the GPU.
    void updateMemoryLabel();

    QSpinBox* gridSpin() const { return m_gridSpin; }
    QPushButton* applyGridButton() const { return m_applyGrid; }
    QLabel* memoryLabel() const { return m_memoryLabel; }
    QCheckBox* isoRangeCheck() const { return m_isoRangeEnabled; }
    QDoubleSpinBox* isoRangeLoSpin() const { return m_isoRangeLo; }
    QDoubleSpinBox* isoRangeHiSpin() const { return m_isoRangeHi; }
    QSpinBox* budgetSpin() const { return m_budgetMiB; }
    QComboBox* debugViewCombo() const { return m_debugView; }
    QLabel* debugSummaryLabel() const { return m_debugSummary; }

private:
    void updateLight();
    void pushIsoRange();

    PolyIsoWidget* m_view;
    QComboBox* m_mode;
    QSpinBox* m_maxSteps;
    QSpinBox* m_gridSpin;
    QPushButton* m_applyGrid;
    QLabel* m_memoryLabel;
    QCheckBox* m_isoRangeEnabled;
    QDoubleSpinBox* m_isoRangeLo;
    QDoubleSpinBox* m_isoRangeHi;
    QSpinBox* m_budgetMiB;
    QDoubleSpinBox* m_lightAz;
    QDoubleSpinBox* m_lightEl;
    QPushButton* m_background;
    QComboBox* m_debugView;
    QLabel* m_debugSummary;
};
