// The main window's point-set fit panel: how scattered points become a field (method, band,
// tolerance, neighbours); every change refits in the background.
#pragma once

#include <QGroupBox>

class PolyIsoWidget;
class QComboBox;
class QDoubleSpinBox;
class QSpinBox;

class PointFitPanel : public QGroupBox {
    Q_OBJECT
public:
    explicit PointFitPanel(PolyIsoWidget* view, QWidget* parent = nullptr);

    QComboBox* methodCombo() const { return m_method; }
    QDoubleSpinBox* bandSpin() const { return m_band; }
    QDoubleSpinBox* toleranceSpin() const { return m_tolerance; }
    QSpinBox* neighboursSpin() const { return m_neighbours; }

private:
    QComboBox* m_method;
    QDoubleSpinBox* m_band;
    QDoubleSpinBox* m_tolerance;
    QSpinBox* m_neighbours;
};
