#include "statuspanel.h"

#include "controls.h"

#include <polyiso/polyisowidget.h>

#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QStatusBar>

StatusPanel::StatusPanel(QStatusBar* bar, PolyIsoWidget* view, QObject* parent) : QObject(parent), m_view(view)
{
    m_progress = new QProgressBar;
    m_progress->setRange(0, 100);
    m_progress->setMaximumWidth(160);
    m_cancel = new QPushButton(tr("Cancel"));
    m_cancel->setToolTip(tr("Cancel the grid build (Esc); the current scene stays"));
    m_progress->setVisible(false);
    m_cancel->setVisible(false);
    m_frameLabel = new QLabel;
    m_gridLabel = new QLabel;
    m_gpuLabel = new QLabel;
    m_bricksLabel = new QLabel;
    m_bricksLabel->setToolTip(tr("Sparse grid: bricks stored on the GPU / all bricks of the grid"));
    m_valueLabel = new QLabel;
    m_reconLabel = new QLabel;
    m_reconLabel->setVisible(false);
    m_fitLabel = new QLabel;
    m_fitLabel->setToolTip(tr("Point set: the method that fitted it and the share of points it matches within its tolerance"));
    m_fitLabel->setVisible(false);
    bar->addWidget(m_valueLabel, 1);
    bar->addPermanentWidget(m_fitLabel);
    bar->addPermanentWidget(m_progress);
    bar->addPermanentWidget(m_cancel);
    bar->addPermanentWidget(m_reconLabel);
    bar->addPermanentWidget(m_gridLabel);
    bar->addPermanentWidget(m_bricksLabel);
    bar->addPermanentWidget(m_gpuLabel);
    bar->addPermanentWidget(m_frameLabel);
    connect(m_cancel, &QPushButton::clicked, this, &StatusPanel::cancelRequested);

    connect(m_view, &PolyIsoWidget::buildStarted, this, [this] {
        m_progress->setValue(0);
        m_progress->setVisible(true);
        m_cancel->setVisible(true);
    });
    connect(m_view, &PolyIsoWidget::buildProgressChanged, m_progress, &QProgressBar::setValue);
    connect(m_view, &PolyIsoWidget::buildingChanged, this, [this](bool building) {
        m_progress->setVisible(building);
        m_cancel->setVisible(building);
    });
    connect(m_view, &PolyIsoWidget::frameTimeMsChanged, this, &StatusPanel::update);
    connect(m_view, &PolyIsoWidget::gpuBytesChanged, this, &StatusPanel::update);
    connect(m_view, &PolyIsoWidget::sparseBricksChanged, this, &StatusPanel::update);
    connect(m_view, &PolyIsoWidget::rebrickingChanged, this, &StatusPanel::update);
    connect(m_view, &PolyIsoWidget::pointFitChanged, this, &StatusPanel::update);
    connect(m_view, &PolyIsoWidget::usedReconstructionChanged, this, &StatusPanel::update);
}

void StatusPanel::update()
{
    const QVector3D d = m_view->gridDimensions();
    m_gridLabel->setText(d.x() > 0 ? tr("grid %1x%2x%3").arg(int(d.x())).arg(int(d.y())).arg(int(d.z())) : QString());
    m_gpuLabel->setText(tr("GPU %1").arg(formatBytes(m_view->gpuBytes())));
    const QPoint bricks = m_view->sparseBricks();
    QString bricksText;
    if (bricks.y() > 0)
        bricksText = m_view->isRebricking() ? tr("bricks %1/%2, re-bricking...").arg(bricks.x()).arg(bricks.y())
                                            : tr("bricks %1/%2").arg(bricks.x()).arg(bricks.y());
    m_bricksLabel->setText(bricksText);
    m_bricksLabel->setVisible(!bricksText.isEmpty());
    QString reconText;
    switch (m_view->usedReconstruction()) {
    case PolyIsoWidget::Reconstruction::Labels:
        reconText = m_view->reconstruction() == PolyIsoWidget::Reconstruction::Auto ? tr("label map: smoothed") : tr("labels: smoothed");
        break;
    case PolyIsoWidget::Reconstruction::Smooth:
        reconText = tr("smoothed (%1 voxels)").arg(m_view->smoothing(), 0, 'g', 3);
        break;
    case PolyIsoWidget::Reconstruction::Approximate:
        reconText = tr("B-spline approximation");
        break;
    default:
        break;
    }
    m_reconLabel->setText(reconText);
    m_reconLabel->setToolTip(m_view->reconstructionSummary());
    m_reconLabel->setVisible(!reconText.isEmpty());
    m_frameLabel->setText(tr("%1 ms").arg(m_view->frameTimeMs(), 0, 'f', 1));
    const QString method = m_view->pointFitMethod();
    QString fit;
    if (!method.isEmpty()) {
        const QString name = pointMethodLabel(method);
        const bool automatic = m_view->pointMethod() == PolyIsoWidget::PointMethod::Auto;
        const double r = m_view->pointFitResidual();
        fit = r >= 0.0 ? (automatic ? tr("fit: %1 (auto), %2% of points within tolerance") : tr("fit: %1, %2% of points within tolerance"))
                             .arg(name)
                             .arg(100.0 * r, 0, 'f', 1)
                       : (automatic ? tr("fit: %1 (auto)") : tr("fit: %1")).arg(name);
    }
    m_fitLabel->setText(fit);
    m_fitLabel->setVisible(!fit.isEmpty());
}

void StatusPanel::showPick(const PolyIsoPick& pick)
{
    m_valueLabel->setText(pick.hit ? tr("value %1 at (%2, %3, %4)")
                                         .arg(pick.value, 0, 'g', 6)
                                         .arg(pick.position.x(), 0, 'g', 4)
                                         .arg(pick.position.y(), 0, 'g', 4)
                                         .arg(pick.position.z(), 0, 'g', 4)
                                   : QString());
}

QString StatusPanel::pointMethodLabel(const QString& method) const
{
    if (method == QLatin1String("mls"))
        return tr("robust MLS");
    if (method == QLatin1String("pu"))
        return tr("partition of unity");
    if (method == QLatin1String("wendland"))
        return tr("Wendland RBF");
    if (method == QLatin1String("thin-plate"))
        return tr("thin-plate RBF");
    if (method == QLatin1String("poisson"))
        return tr("Poisson");
    return method;
}
