// An isovalue slider with the field's value histogram drawn behind it, plus a spin box.
#pragma once

#include <QWidget>

class QDoubleSpinBox;
class QSlider;

class HistogramSlider : public QWidget {
    Q_OBJECT
public:
    explicit HistogramSlider(QWidget* parent = nullptr);

    /// Value range of the slider and the histogram over it (equal bins).
    void setRange(double lo, double hi, const QList<qint64>& histogram);
    double value() const;
    QSlider* slider() const { return m_slider; }
    QDoubleSpinBox* spinBox() const { return m_spin; }

public slots:
    void setValue(double v);

signals:
    void valueChanged(double v);

protected:
    void paintEvent(QPaintEvent* e) override;

private:
    double fromSlider(int pos) const;
    int toSlider(double v) const;

    QSlider* m_slider;
    QDoubleSpinBox* m_spin;
    double m_lo = 0.0, m_hi = 1.0;
    QList<qint64> m_hist;
    bool m_syncing = false;
};
