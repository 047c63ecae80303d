#include "slicepanel.h"

#include "controls.h"

#include <polyiso/polyisowidget.h>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QSlider>
#include <QVBoxLayout>

#include <cmath>

SlicePanel::SlicePanel(PolyIsoWidget* view, QWidget* parent) : QWidget(parent), m_view(view)
{
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);

    auto* sliceBox = new QGroupBox(tr("Slice"));
    auto* sliceForm = new QFormLayout(sliceBox);
    m_sliceEnabled = new QCheckBox(tr("Show slice"));
    m_sliceEnabled->setToolTip(tr("An axis-aligned slice colour-mapped from the field (S)"));
    connect(m_sliceEnabled, &QCheckBox::toggled, m_view, &PolyIsoWidget::setSliceEnabled);
    sliceForm->addRow(m_sliceEnabled);
    m_sliceAxis = new QComboBox;
    m_sliceAxis->addItems({tr("X"), tr("Y"), tr("Z")});
    m_sliceAxis->setCurrentIndex(int(m_view->sliceAxis()));
    connect(m_sliceAxis, &QComboBox::currentIndexChanged, this, [this](int i) { m_view->setSliceAxis(PolyIsoWidget::Axis(i)); });
    sliceForm->addRow(tr("Axis:"), m_sliceAxis);
    m_slicePos = new QSlider(Qt::Horizontal);
    m_slicePos->setRange(0, 1000);
    m_slicePos->setValue(500);
    m_slicePos->setToolTip(tr("Slice position across the domain"));
    connect(m_slicePos, &QSlider::valueChanged, this, [this](int v) { m_view->setSlicePosition(v / 1000.0); });
    sliceForm->addRow(tr("Position:"), m_slicePos);
    m_sliceOpacity = makeSpin(0.0, 1.0, 1.0, 2, 0.05, tr("Slice opacity"));
    connect(m_sliceOpacity, &QDoubleSpinBox::valueChanged, m_view, &PolyIsoWidget::setSliceOpacity);
    sliceForm->addRow(tr("Opacity:"), m_sliceOpacity);
    m_colorMap = new QComboBox;
    m_colorMap->addItems({tr("Grayscale"), tr("Viridis"), tr("Cool to warm")});
    m_colorMap->setCurrentIndex(int(m_view->colorMap()));
    connect(m_colorMap, &QComboBox::currentIndexChanged, this, [this](int i) { m_view->setColorMap(PolyIsoWidget::ColorMap(i)); });
    sliceForm->addRow(tr("Colour map:"), m_colorMap);
    m_windowLo = makeSpin(-1e30, 1e30, 0.0, 6, 0.01, tr("Field value at the low end of the colour map"));
    m_windowHi = makeSpin(-1e30, 1e30, 1.0, 6, 0.01, tr("Field value at the high end of the colour map"));
    auto pushWindow = [this] { m_view->setValueWindow(QPointF(m_windowLo->value(), m_windowHi->value())); };
    connect(m_windowLo, &QDoubleSpinBox::valueChanged, this, pushWindow);
    connect(m_windowHi, &QDoubleSpinBox::valueChanged, this, pushWindow);
    auto* windowRow = new QHBoxLayout;
    windowRow->addWidget(m_windowLo);
    windowRow->addWidget(m_windowHi);
    sliceForm->addRow(tr("Window:"), windowRow);
    layout->addWidget(sliceBox);

    auto* clipBox = new QGroupBox(tr("Clip box"));
    auto* clipForm = new QFormLayout(clipBox);
    m_clipEnabled = new QCheckBox(tr("Clip to box"));
    connect(m_clipEnabled, &QCheckBox::toggled, m_view, &PolyIsoWidget::setClipEnabled);
    clipForm->addRow(m_clipEnabled);
    for (int row = 0; row < 2; ++row) {
        auto* r = new QHBoxLayout;
        for (int a = 0; a < 3; ++a) {
            QDoubleSpinBox*& s = m_clip[row * 3 + a];
            s = makeSpin(0.0, 1.0, row, 3, 0.05,
                         row == 0 ? tr("Clip box minimum along %1 (fraction of the domain)").arg(QChar("xyz"[a]))
                                  : tr("Clip box maximum along %1 (fraction of the domain)").arg(QChar("xyz"[a])));
            r->addWidget(s);
            connect(s, &QDoubleSpinBox::valueChanged, this, [this] {
                m_view->setClipMin(QVector3D(float(m_clip[0]->value()), float(m_clip[1]->value()), float(m_clip[2]->value())));
                m_view->setClipMax(QVector3D(float(m_clip[3]->value()), float(m_clip[4]->value()), float(m_clip[5]->value())));
            });
        }
        clipForm->addRow(row == 0 ? tr("Min:") : tr("Max:"), r);
    }
    layout->addWidget(clipBox);

    connect(m_view, &PolyIsoWidget::valueRangeChanged, this, [this](const QPointF& r) {
        const QSignalBlocker b1(m_windowLo), b2(m_windowHi);
        for (QDoubleSpinBox* s : {m_windowLo, m_windowHi}) {
            s->setRange(r.x() - (r.y() - r.x()), r.y() + (r.y() - r.x()));
            s->setSingleStep((r.y() - r.x()) / 100.0);
        }
    });
    connect(m_view, &PolyIsoWidget::valueWindowChanged, this, [this](const QPointF& w) {
        const QSignalBlocker b1(m_windowLo), b2(m_windowHi);
        m_windowLo->setValue(w.x());
        m_windowHi->setValue(w.y());
    });
    connect(m_view, &PolyIsoWidget::sliceEnabledChanged, m_sliceEnabled, &QCheckBox::setChecked);
    connect(m_view, &PolyIsoWidget::sliceAxisChanged, this, [this](PolyIsoWidget::Axis a) { m_sliceAxis->setCurrentIndex(int(a)); });
    connect(m_view, &PolyIsoWidget::slicePositionChanged, this, [this](double f) {
        const QSignalBlocker b(m_slicePos);
        m_slicePos->setValue(int(std::lround(f * 1000.0)));
    });
    connect(m_view, &PolyIsoWidget::sliceOpacityChanged, m_sliceOpacity, &QDoubleSpinBox::setValue);
    connect(m_view, &PolyIsoWidget::colorMapChanged, this, [this](PolyIsoWidget::ColorMap m) { m_colorMap->setCurrentIndex(int(m)); });
    connect(m_view, &PolyIsoWidget::clipEnabledChanged, m_clipEnabled, &QCheckBox::setChecked);
    connect(m_view, &PolyIsoWidget::clipBoxChanged, this, [this] {
        const QVector3D lo = m_view->clipMin(), hi = m_view->clipMax();
        for (int a = 0; a < 3; ++a) {
            const QSignalBlocker b1(m_clip[a]), b2(m_clip[a + 3]);
            m_clip[a]->setValue(lo[a]);
            m_clip[a + 3]->setValue(hi[a]);
        }
    });
}
