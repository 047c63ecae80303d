#include "pointfitpanel.h"

#include "controls.h"

#include <polyiso/polyisowidget.h>

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QSpinBox>

PointFitPanel::PointFitPanel(PolyIsoWidget* view, QWidget* parent) : QGroupBox(tr("Point set fit"), parent)
{
    auto* pointForm = new QFormLayout(this);
    m_method = new QComboBox;
    m_method->addItem(tr("Auto (best fit)"));
    m_method->addItem(tr("Wendland RBF"));
    m_method->addItem(tr("Thin-plate RBF"));
    m_method->addItem(tr("Robust MLS"));
    m_method->addItem(tr("Partition of unity"));
    m_method->addItem(tr("Poisson (CGAL)"));
    m_method->setToolTip(tr("How point sets are turned into a field; Auto fits robust MLS and partition of unity "
                            "and keeps the one that matches the points better"));
    connect(m_method, &QComboBox::currentIndexChanged, view, [view](int i) { view->setPointMethod(PolyIsoWidget::PointMethod(i)); });
    pointForm->addRow(tr("Method:"), m_method);
    m_band = makeSpin(0.0, 100.0, view->pointBand(), 1, 0.5,
                      tr("Oriented points: beyond this many point spacings from the data the field is outside, "
                         "so no surface appears far from the points (0 = chosen from the data)"));
    m_band->setSpecialValueText(tr("auto"));
    connect(m_band, &QDoubleSpinBox::valueChanged, view, &PolyIsoWidget::setPointBand);
    pointForm->addRow(tr("Band:"), m_band);
    m_tolerance = makeSpin(0.0, 0.1, 0.0, 4, 0.0005, tr("Fit tolerance as a fraction of the diagonal (0 = from the data's noise)"));
    m_tolerance->setSpecialValueText(tr("auto"));
    connect(m_tolerance, &QDoubleSpinBox::valueChanged, view, &PolyIsoWidget::setPointTolerance);
    pointForm->addRow(tr("Tolerance:"), m_tolerance);
    m_neighbours = new QSpinBox;
    m_neighbours->setRange(0, 256);
    m_neighbours->setSpecialValueText(tr("auto"));
    m_neighbours->setKeyboardTracking(false);
    m_neighbours->setToolTip(tr("Neighbours per local fit (MLS, partition of unity, Wendland; 0 = per method)"));
    connect(m_neighbours, &QSpinBox::valueChanged, view, &PolyIsoWidget::setPointNeighbours);
    pointForm->addRow(tr("Neighbours:"), m_neighbours);
}
