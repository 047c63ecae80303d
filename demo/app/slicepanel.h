// The main window's slice and clip panel: an axis-aligned colour-mapped slice (axis, position,
// opacity, colour map and its value window) and the clip box.
#pragma once

#include <QWidget>

class PolyIsoWidget;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QSlider;

class SlicePanel : public QWidget {
    Q_OBJECT
public:
    explicit SlicePanel(PolyIsoWidget* view, QWidget* parent = nullptr);

    QCheckBox* sliceCheck() const { return m_sliceEnabled; }

private:
    PolyIsoWidget* m_view;
    QCheckBox* m_sliceEnabled;
    QComboBox* m_sliceAxis;
    QSlider* m_slicePos;
    QDoubleSpinBox* m_sliceOpacity;
    QComboBox* m_colorMap;
    QDoubleSpinBox* m_windowLo;
    QDoubleSpinBox* m_windowHi;
    QCheckBox* m_clipEnabled;
    QDoubleSpinBox* m_clip[6]; ///< minimum x, y, z, then maximum x, y, z (fractions of the domain)
};
