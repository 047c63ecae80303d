#include "renderpanel.h"

#include "controls.h"

#include <polyiso/polyisowidget.h>

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QtMath>

#include <algorithm>
#include <cmath>

RenderPanel::RenderPanel(PolyIsoWidget* view, QWidget* parent) : QGroupBox(tr("Rendering"), parent), m_view(view)
{
    auto* renderForm = new QFormLayout(this);
    m_mode = new QComboBox;
    m_mode->addItem(tr("Exact (cell roots)"));
    m_mode->addItem(tr("Paper march (baseline)"));
    m_mode->setToolTip(tr("Exact: every crossing of the spline. Paper march: the paper's fixed steps, for comparison"));
    connect(m_mode, &QComboBox::currentIndexChanged, this, [this](int i) { m_view->setRenderMode(PolyIsoWidget::RenderMode(i)); });
    renderForm->addRow(tr("Mode:"), m_mode);
    m_maxSteps = new QSpinBox;
    m_maxSteps->setRange(1, 10000);
    m_maxSteps->setValue(m_view->maxSteps());
    m_maxSteps->setToolTip(tr("Paper march: steps per ray (Mmax)"));
    connect(m_maxSteps, &QSpinBox::valueChanged, m_view, &PolyIsoWidget::setMaxSteps);
    renderForm->addRow(tr("Mmax:"), m_maxSteps);
    m_gridSpin = new QSpinBox;
    m_gridSpin->setRange(0, 2048);
    m_gridSpin->setSpecialValueText(tr("native"));
    m_gridSpin->setToolTip(tr("Cells along the longest axis (0 = the volume's own resolution)"));
    m_applyGrid = new QPushButton(tr("Build"));
    m_applyGrid->setToolTip(tr("Rebuild the grid at this resolution in the background"));
    connect(m_gridSpin, &QSpinBox::valueChanged, this, &RenderPanel::updateMemoryLabel);
    connect(m_applyGrid, &QPushButton::clicked, this, [this] { m_view->setGridResolution(m_gridSpin->value()); });
    auto* gridRow = new QHBoxLayout;
    gridRow->addWidget(m_gridSpin);
    gridRow->addWidget(m_applyGrid);
    renderForm->addRow(tr("Grid N:"), gridRow);
    m_memoryLabel = new QLabel;
    m_memoryLabel->setToolTip(tr("GPU memory the grid will take (dense coefficients and bounds)"));
    renderForm->addRow(QString(), m_memoryLabel);
    m_isoRangeEnabled = new QCheckBox(tr("Iso range:"));
    m_isoRangeEnabled->setToolTip(tr("Sparse bricks: keep the bricks for every isovalue in this range, so the isovalue "
                                     "moves inside it without re-bricking"));
    m_isoRangeLo = makeSpin(-1e30, 1e30, 0.0, 6, 0.01, tr("Lowest isovalue the sparse grid keeps bricks for"));
    m_isoRangeHi = makeSpin(-1e30, 1e30, 1.0, 6, 0.01, tr("Highest isovalue the sparse grid keeps bricks for"));
    m_isoRangeLo->setEnabled(false);
    m_isoRangeHi->setEnabled(false);
    connect(m_isoRangeEnabled, &QCheckBox::toggled, this, &RenderPanel::pushIsoRange);
    connect(m_isoRangeLo, &QDoubleSpinBox::valueChanged, this, &RenderPanel::pushIsoRange);
    connect(m_isoRangeHi, &QDoubleSpinBox::valueChanged, this, &RenderPanel::pushIsoRange);
    auto* isoRangeRow = new QHBoxLayout;
    isoRangeRow->addWidget(m_isoRangeLo);
    isoRangeRow->addWidget(m_isoRangeHi);
    renderForm->addRow(m_isoRangeEnabled, isoRangeRow);
    m_budgetMiB = new QSpinBox;
    m_budgetMiB->setRange(0, 1 << 20);
    m_budgetMiB->setSuffix(tr(" MiB"));
    m_budgetMiB->setSpecialValueText(tr("no limit"));
    m_budgetMiB->setKeyboardTracking(false);
    m_budgetMiB->setToolTip(tr("GPU memory a grid may take; a build or re-brick over it fails and the current scene stays"));
    connect(m_budgetMiB, &QSpinBox::valueChanged, this, [this](int mib) { m_view->setMemoryBudget(qint64(mib) << 20); });
    renderForm->addRow(tr("GPU budget:"), m_budgetMiB);
    m_lightAz = makeSpin(-180.0, 180.0, -22.0, 0, 5.0, tr("Light direction: azimuth in view space (degrees)"));
    m_lightEl = makeSpin(-89.0, 89.0, 25.0, 0, 5.0, tr("Light direction: elevation in view space (degrees)"));
    connect(m_lightAz, &QDoubleSpinBox::valueChanged, this, &RenderPanel::updateLight);
    connect(m_lightEl, &QDoubleSpinBox::valueChanged, this, &RenderPanel::updateLight);
    auto* lightRow = new QHBoxLayout;
    lightRow->addWidget(m_lightAz);
    lightRow->addWidget(m_lightEl);
    renderForm->addRow(tr("Light:"), lightRow);
    m_background = new QPushButton;
    m_background->setStyleSheet(colorButtonStyle(m_view->backgroundColor()));
    m_background->setToolTip(tr("Background colour"));
    connect(m_background, &QPushButton::clicked, this, [this] {
        const QColor c = QColorDialog::getColor(m_view->backgroundColor(), this, tr("Background colour"));
        if (c.isValid())
            m_view->setBackgroundColor(c);
    });
    renderForm->addRow(tr("Background:"), m_background);
    m_debugView = new QComboBox;
    // In the order of PolyIsoWidget::DebugView.
    m_debugView->addItem(tr("Off (shaded frame)"));
    m_debugView->addItem(tr("Cells visited"));
    m_debugView->addItem(tr("Polynomials built"));
    m_debugView->addItem(tr("Root iterations"));
    m_debugView->addItem(tr("Pyramid tests"));
    m_debugView->setToolTip(tr("Shows a heat map of the Exact ray caster's work per pixel instead of the shaded frame "
                               "(black = none, yellow = the frame's largest count)"));
    connect(m_debugView, &QComboBox::currentIndexChanged, this, [this](int i) { m_view->setDebugView(PolyIsoWidget::DebugView(i)); });
    renderForm->addRow(tr("Debug view:"), m_debugView);
    m_debugSummary = new QLabel;
    m_debugSummary->setWordWrap(true);
    m_debugSummary->setToolTip(tr("Work of the last debug-view frame"));
    renderForm->addRow(QString(), m_debugSummary);
    connect(m_view, &PolyIsoWidget::debugViewChanged, this, [this](PolyIsoWidget::DebugView v) {
        const QSignalBlocker b(m_debugView);
        m_debugView->setCurrentIndex(int(v));
    });
    connect(m_view, &PolyIsoWidget::debugSummaryChanged, m_debugSummary, &QLabel::setText);

    connect(m_view, &PolyIsoWidget::valueRangeChanged, this, [this](const QPointF& r) {
        const QSignalBlocker b1(m_isoRangeLo), b2(m_isoRangeHi);
        for (QDoubleSpinBox* s : {m_isoRangeLo, m_isoRangeHi}) {
            s->setRange(r.x() - (r.y() - r.x()), r.y() + (r.y() - r.x()));
            s->setSingleStep((r.y() - r.x()) / 100.0);
        }
        if (!m_isoRangeEnabled->isChecked()) {
            // A range not in use starts as the whole value range when it is switched on.
            m_isoRangeLo->setValue(r.x());
            m_isoRangeHi->setValue(r.y());
        }
    });
    connect(m_view, &PolyIsoWidget::isoRangeChanged, this, [this](const QPointF& r) {
        const QSignalBlocker b1(m_isoRangeEnabled), b2(m_isoRangeLo), b3(m_isoRangeHi);
        m_isoRangeEnabled->setChecked(r.x() <= r.y());
        if (r.x() <= r.y()) {
            m_isoRangeLo->setValue(r.x());
            m_isoRangeHi->setValue(r.y());
        }
        m_isoRangeLo->setEnabled(r.x() <= r.y());
        m_isoRangeHi->setEnabled(r.x() <= r.y());
    });
    connect(m_view, &PolyIsoWidget::memoryBudgetChanged, this, [this](qint64 bytes) {
        const QSignalBlocker b(m_budgetMiB);
        m_budgetMiB->setValue(int(std::min<qint64>(m_budgetMiB->maximum(), (bytes + (1 << 20) - 1) >> 20)));
    });
    connect(m_view, &PolyIsoWidget::domainChanged, this, &RenderPanel::updateMemoryLabel);
    connect(m_view, &PolyIsoWidget::gridResolutionChanged, m_gridSpin, &QSpinBox::setValue);
    connect(m_view, &PolyIsoWidget::backgroundColorChanged, this, [this](const QColor& c) { m_background->setStyleSheet(colorButtonStyle(c)); });
    connect(m_view, &PolyIsoWidget::renderModeChanged, this, [this](PolyIsoWidget::RenderMode m) { m_mode->setCurrentIndex(int(m)); });
    connect(m_view, &PolyIsoWidget::maxStepsChanged, m_maxSteps, &QSpinBox::setValue);
}

void RenderPanel::updateMemoryLabel()
{
    const int n = m_gridSpin->value();
    if (n == 0) {
        const QVector3D d = m_view->gridDimensions();
        m_memoryLabel->setText(tr("native resolution"));
        if (d.x() > 0)
            m_memoryLabel->setText(tr("native: %1 on the GPU").arg(formatBytes(m_view->estimatedGpuBytes(int(std::max({d.x(), d.y(), d.z()}))))));
        return;
    }
    const qint64 bytes = m_view->estimatedGpuBytes(n);
    m_memoryLabel->setText(bytes > 0 ? tr("%1 on the GPU (paper's layout: %2)")
                                           .arg(formatBytes(bytes), formatBytes(m_view->estimatedGpuBytes(n, true)))
                                     : QString());
}

void RenderPanel::updateLight()
{
    const double az = qDegreesToRadians(m_lightAz->value()), el = qDegreesToRadians(m_lightEl->value());
    m_view->setLightDirection(QVector3D(float(std::cos(el) * std::sin(az)), float(std::sin(el)), float(std::cos(el) * std::cos(az))));
}

void RenderPanel::pushIsoRange()
{
    const bool on = m_isoRangeEnabled->isChecked();
    m_isoRangeLo->setEnabled(on);
    m_isoRangeHi->setEnabled(on);
    const double lo = m_isoRangeLo->value(), hi = m_isoRangeHi->value();
    m_view->setIsoRange(on ? QPointF(std::min(lo, hi), std::max(lo, hi)) : QPointF(0.0, -1.0));
}
