#include "histogramslider.h"

#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QPainter>
#include <QSlider>

#include <algorithm>
#include <cmath>

namespace {
constexpr int kSteps = 10000;
}

HistogramSlider::HistogramSlider(QWidget* parent) : QWidget(parent)
{
    m_slider = new QSlider(Qt::Horizontal, this);
    m_slider->setRange(0, kSteps);
    m_slider->setMinimumHeight(36);
    m_slider->setToolTip(tr("Isovalue: drag to move the isosurface (re-renders live, no rebuild)"));
    m_spin = new QDoubleSpinBox(this);
    m_spin->setDecimals(6);
    m_spin->setKeyboardTracking(false);
    m_spin->setToolTip(tr("Isovalue"));
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_slider, 1);
    layout->addWidget(m_spin);
    connect(m_slider, &QSlider::valueChanged, this, [this](int pos) {
        if (m_syncing)
            return;
        setValue(fromSlider(pos));
    });
    connect(m_spin, &QDoubleSpinBox::valueChanged, this, [this](double v) {
        if (!m_syncing)
            setValue(v);
    });
}

void HistogramSlider::setRange(double lo, double hi, const QList<qint64>& histogram)
{
    if (!(hi > lo)) {
        hi = lo + 1.0;
    }
    m_lo = lo;
    m_hi = hi;
    m_hist = histogram;
    const double v = value();
    m_syncing = true;
    m_spin->setRange(lo, hi);
    const double step = (hi - lo) / 1000.0;
    m_spin->setSingleStep(step);
    m_spin->setDecimals(std::clamp(int(std::ceil(-std::log10(step))) + 2, 2, 10));
    m_syncing = false;
    setValue(std::clamp(v, lo, hi));
    update();
}

double HistogramSlider::value() const { return m_spin->value(); }

void HistogramSlider::setValue(double v)
{
    if (!std::isfinite(v))
        return;
    v = std::clamp(v, m_lo, m_hi);
    const bool changed = v != m_spin->value();
    m_syncing = true;
    m_spin->setValue(v);
    m_slider->setValue(toSlider(v));
    m_syncing = false;
    if (changed)
        emit valueChanged(v);
}

double HistogramSlider::fromSlider(int pos) const { return m_lo + (m_hi - m_lo) * double(pos) / kSteps; }
int HistogramSlider::toSlider(double v) const { return int(std::lround((v - m_lo) / (m_hi - m_lo) * kSteps)); }

void HistogramSlider::paintEvent(QPaintEvent* e)
{
    QWidget::paintEvent(e);
    if (m_hist.isEmpty())
        return;
    // Log-scaled bars behind the slider groove: most volumes are dominated by the background.
    QPainter p(this);
    const QRect r = m_slider->geometry().adjusted(6, 2, -6, -2);
    double peak = 0.0;
    for (qint64 c : m_hist)
        peak = std::max(peak, std::log1p(double(c)));
    if (peak <= 0.0)
        return;
    const QColor bar = palette().color(QPalette::Highlight);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(bar.red(), bar.green(), bar.blue(), 90));
    const int n = int(m_hist.size());
    for (int i = 0; i < n; ++i) {
        const double h = std::log1p(double(m_hist[i])) / peak * r.height();
        const int x0 = r.left() + int(double(i) / n * r.width());
        const int x1 = r.left() + int(double(i + 1) / n * r.width());
        p.drawRect(QRect(x0, r.bottom() - int(h), std::max(1, x1 - x0), int(h)));
    }
}
