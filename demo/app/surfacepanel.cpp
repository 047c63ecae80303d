#include "surfacepanel.h"

#include "controls.h"
#include "histogramslider.h"

#include <polyiso/polyisowidget.h>

#include <QColorDialog>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>

SurfacePanel::SurfacePanel(PolyIsoWidget* view, QWidget* parent) : QWidget(parent), m_view(view)
{
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);

    auto* isoBox = new QGroupBox(tr("Isosurface"));
    auto* isoForm = new QFormLayout(isoBox);
    m_iso = new HistogramSlider;
    isoForm->addRow(tr("Value:"), m_iso);
    m_color = new QPushButton;
    m_color->setToolTip(tr("Colour of the main isosurface"));
    m_color->setStyleSheet(colorButtonStyle(m_view->surfaceColor()));
    connect(m_color, &QPushButton::clicked, this, [this] {
        const QColor c = QColorDialog::getColor(m_view->surfaceColor(), this, tr("Surface colour"));
        if (c.isValid())
            m_view->setSurfaceColor(c);
    });
    isoForm->addRow(tr("Colour:"), m_color);
    m_opacity = makeSpin(0.0, 1.0, 1.0, 2, 0.05, tr("Opacity of the main isosurface (1 = opaque)"));
    connect(m_opacity, &QDoubleSpinBox::valueChanged, m_view, &PolyIsoWidget::setSurfaceOpacity);
    isoForm->addRow(tr("Opacity:"), m_opacity);
    layout->addWidget(isoBox);

    auto* listBox = new QGroupBox(tr("More isosurfaces"));
    auto* listLayout = new QVBoxLayout(listBox);
    m_table = new QTableWidget(0, 3);
    m_table->setHorizontalHeaderLabels({tr("Value"), tr("Colour"), tr("Opacity")});
    m_table->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    m_table->verticalHeader()->setVisible(false);
    m_table->setMinimumHeight(110);
    m_table->setToolTip(tr("Transparent isosurfaces, composited front to back with the main one"));
    listLayout->addWidget(m_table);
    auto* listButtons = new QHBoxLayout;
    m_add = new QPushButton(tr("Add"));
    m_add->setToolTip(tr("Add a transparent isosurface at the current isovalue"));
    m_remove = new QPushButton(tr("Remove"));
    m_remove->setToolTip(tr("Remove the selected isosurface"));
    listButtons->addWidget(m_add);
    listButtons->addWidget(m_remove);
    listLayout->addLayout(listButtons);
    connect(m_add, &QPushButton::clicked, this, [this] {
        QList<PolyIsoSurface> list = m_view->surfaces();
        if (list.size() >= PolyIsoWidget::maxSurfaces()) {
            emit message(tr("At most %1 extra isosurfaces.").arg(PolyIsoWidget::maxSurfaces()), 4000);
            return;
        }
        PolyIsoSurface s;
        s.value = m_view->isovalue();
        s.color = QColor::fromHsv((list.size() * 67 + 200) % 360, 160, 255);
        s.opacity = 0.3;
        list.append(s);
        m_view->setSurfaces(list);
    });
    connect(m_remove, &QPushButton::clicked, this, [this] {
        const int row = m_table->currentRow();
        QList<PolyIsoSurface> list = m_view->surfaces();
        if (row < 0 || row >= list.size())
            return;
        list.removeAt(row);
        m_view->setSurfaces(list);
    });
    layout->addWidget(listBox);

    connect(m_view, &PolyIsoWidget::valueRangeChanged, this,
            [this](const QPointF& r) { m_iso->setRange(r.x(), r.y(), m_view->valueHistogram()); });
    connect(m_view, &PolyIsoWidget::isovalueChanged, m_iso, &HistogramSlider::setValue);
    connect(m_iso, &HistogramSlider::valueChanged, m_view, &PolyIsoWidget::setIsovalue);
    connect(m_view, &PolyIsoWidget::surfacesChanged, this, &SurfacePanel::syncTable);
    connect(m_view, &PolyIsoWidget::surfaceOpacityChanged, m_opacity, &QDoubleSpinBox::setValue);
    connect(m_view, &PolyIsoWidget::surfaceColorChanged, this, [this](const QColor& c) { m_color->setStyleSheet(colorButtonStyle(c)); });
}

void SurfacePanel::syncTable()
{
    m_syncing = true;
    const QList<PolyIsoSurface> list = m_view->surfaces();
    m_table->setRowCount(int(list.size()));
    const QPointF range = m_view->valueRange();
    for (int row = 0; row < list.size(); ++row) {
        const PolyIsoSurface& s = list[row];
        auto* value = makeSpin(std::min(range.x(), s.value) - 1e9, std::max(range.y(), s.value) + 1e9, s.value, 6,
                               (range.y() - range.x()) / 200.0 + 1e-12, tr("Isovalue of this surface"));
        auto* color = new QPushButton;
        color->setStyleSheet(colorButtonStyle(s.color));
        color->setToolTip(tr("Colour of this surface"));
        auto* opacity = makeSpin(0.0, 1.0, s.opacity, 2, 0.05, tr("Opacity of this surface"));
        m_table->setCellWidget(row, 0, value);
        m_table->setCellWidget(row, 1, color);
        m_table->setCellWidget(row, 2, opacity);
        connect(value, &QDoubleSpinBox::valueChanged, this, &SurfacePanel::pushTable);
        connect(opacity, &QDoubleSpinBox::valueChanged, this, &SurfacePanel::pushTable);
        connect(color, &QPushButton::clicked, this, [this, row] {
            QList<PolyIsoSurface> l = m_view->surfaces();
            if (row >= l.size())
                return;
            const QColor c = QColorDialog::getColor(l[row].color, this, tr("Surface colour"));
            if (!c.isValid())
                return;
            l[row].color = c;
            m_view->setSurfaces(l);
        });
    }
    m_syncing = false;
}

void SurfacePanel::pushTable()
{
    if (m_syncing)
        return;
    QList<PolyIsoSurface> list = m_view->surfaces();
    for (int row = 0; row < list.size() && row < m_table->rowCount(); ++row) {
        list[row].value = static_cast<QDoubleSpinBox*>(m_table->cellWidget(row, 0))->value();
        list[row].opacity = static_cast<QDoubleSpinBox*>(m_table->cellWidget(row, 2))->value();
    }
    m_view->setSurfaces(list);
}
