#include "mainwindow.h"

#include "histogramslider.h"
#include "rawdialog.h"
#include "scenejson.h"

#include <polyiso/polyisowidget.h>

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QColorDialog>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QJsonArray>
#include <QJsonDocument>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMetaEnum>
#include <QMimeData>
#include <QProgressBar>
#include <QProgressDialog>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QStatusBar>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtMath>

#include <cmath>

namespace {

constexpr int kMaxRecent = 8;

QString colorButtonStyle(const QColor& c)
{
    return QStringLiteral("background-color: %1; min-width: 3em;").arg(c.name());
}

QString formatBytes(qint64 b)
{
    if (b >= (qint64(1) << 30))
        return QObject::tr("%1 GiB").arg(double(b) / double(qint64(1) << 30), 0, 'f', 2);
    if (b >= (qint64(1) << 20))
        return QObject::tr("%1 MiB").arg(double(b) / double(1 << 20), 0, 'f', 1);
    return QObject::tr("%1 KiB").arg(double(b) / 1024.0, 0, 'f', 1);
}

QDoubleSpinBox* makeSpin(double lo, double hi, double value, int decimals, double step, const QString& tip)
{
    auto* s = new QDoubleSpinBox;
    s->setRange(lo, hi);
    s->setDecimals(decimals);
    s->setSingleStep(step);
    s->setValue(value);
    s->setToolTip(tip);
    s->setKeyboardTracking(false);
    return s;
}

} // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent)
{
    setWindowTitle(tr("PolyIso"));
    setAcceptDrops(true);
    m_view = new PolyIsoWidget(this);
    m_view->setMouseTracking(true);
    m_view->installEventFilter(this);
    setCentralWidget(m_view);

    auto* dock = new QDockWidget(tr("Controls"), this);
    dock->setObjectName(QStringLiteral("controlsDock"));
    auto* scroll = new QScrollArea;
    scroll->setWidgetResizable(true);
    scroll->setWidget(buildControls());
    dock->setWidget(scroll);
    addDockWidget(Qt::RightDockWidgetArea, dock);

    // Status bar: build progress with Cancel, frame time, grid size, GPU memory, picked value.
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
    statusBar()->addWidget(m_valueLabel, 1);
    statusBar()->addPermanentWidget(m_fitLabel);
    statusBar()->addPermanentWidget(m_progress);
    statusBar()->addPermanentWidget(m_cancel);
    statusBar()->addPermanentWidget(m_reconLabel);
    statusBar()->addPermanentWidget(m_gridLabel);
    statusBar()->addPermanentWidget(m_bricksLabel);
    statusBar()->addPermanentWidget(m_gpuLabel);
    statusBar()->addPermanentWidget(m_frameLabel);
    connect(m_cancel, &QPushButton::clicked, this, [this] {
        m_cancelRequested = true;
        m_view->cancelBuild();
    });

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
    connect(m_view, &PolyIsoWidget::buildFinished, this, [this] {
        m_lastError.clear();
        m_cancelRequested = false;
        if (!m_pendingScene.isEmpty()) {
            const QJsonObject scene = m_pendingScene;
            m_pendingScene = QJsonObject();
            QString err;
            if (!applySceneProperties(m_view, scene, &err))
                showError(tr("Scene"), err);
        }
        updateStatus();
        updateMemoryLabel();
    });
    connect(m_view, &PolyIsoWidget::buildFailed, this, [this](const QString& why) {
        m_pendingScene = QJsonObject();
        if (m_cancelRequested) {
            m_cancelRequested = false;
            statusBar()->showMessage(tr("Build cancelled; the previous scene stays."), 5000);
            return;
        }
        if (m_view->isRebricking()) {
            // A re-brick for a new isovalue or slice failed (the budget, say): the picture stays,
            // so a status message rather than a dialog on every slider step.
            m_lastError = why;
            statusBar()->showMessage(why, 10000);
            return;
        }
        showError(tr("Cannot open data"), why);
    });
    connect(m_view, &PolyIsoWidget::valueRangeChanged, this, [this](const QPointF& r) {
        m_iso->setRange(r.x(), r.y(), m_view->valueHistogram());
        const QSignalBlocker b1(m_windowLo), b2(m_windowHi), b3(m_isoRangeLo), b4(m_isoRangeHi);
        for (QDoubleSpinBox* s : {m_windowLo, m_windowHi, m_isoRangeLo, m_isoRangeHi}) {
            s->setRange(r.x() - (r.y() - r.x()), r.y() + (r.y() - r.x()));
            s->setSingleStep((r.y() - r.x()) / 100.0);
        }
        if (!m_isoRangeEnabled->isChecked()) {
            // A range not in use starts as the whole value range when it is switched on.
            m_isoRangeLo->setValue(r.x());
            m_isoRangeHi->setValue(r.y());
        }
    });
    connect(m_view, &PolyIsoWidget::isovalueChanged, m_iso, &HistogramSlider::setValue);
    connect(m_iso, &HistogramSlider::valueChanged, m_view, &PolyIsoWidget::setIsovalue);
    connect(m_view, &PolyIsoWidget::valueWindowChanged, this, [this](const QPointF& w) {
        const QSignalBlocker b1(m_windowLo), b2(m_windowHi);
        m_windowLo->setValue(w.x());
        m_windowHi->setValue(w.y());
    });
    connect(m_view, &PolyIsoWidget::surfacesChanged, this, &MainWindow::syncSurfaceTable);
    connect(m_view, &PolyIsoWidget::frameTimeMsChanged, this, &MainWindow::updateStatus);
    connect(m_view, &PolyIsoWidget::gpuBytesChanged, this, &MainWindow::updateStatus);
    connect(m_view, &PolyIsoWidget::sparseBricksChanged, this, &MainWindow::updateStatus);
    connect(m_view, &PolyIsoWidget::rebrickingChanged, this, &MainWindow::updateStatus);
    connect(m_view, &PolyIsoWidget::pointFitChanged, this, &MainWindow::updateStatus);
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
    connect(m_view, &PolyIsoWidget::domainChanged, this, &MainWindow::updateMemoryLabel);
    connect(m_view, &PolyIsoWidget::sliceEnabledChanged, m_sliceEnabled, &QCheckBox::setChecked);
    connect(m_view, &PolyIsoWidget::gridResolutionChanged, m_gridSpin, &QSpinBox::setValue);
    connect(m_view, &PolyIsoWidget::surfaceOpacityChanged, m_surfaceOpacity, &QDoubleSpinBox::setValue);
    connect(m_view, &PolyIsoWidget::surfaceColorChanged, this, [this](const QColor& c) { m_surfaceColor->setStyleSheet(colorButtonStyle(c)); });
    connect(m_view, &PolyIsoWidget::backgroundColorChanged, this, [this](const QColor& c) { m_background->setStyleSheet(colorButtonStyle(c)); });
    connect(m_view, &PolyIsoWidget::sliceAxisChanged, this, [this](PolyIsoWidget::Axis a) { m_sliceAxis->setCurrentIndex(int(a)); });
    connect(m_view, &PolyIsoWidget::slicePositionChanged, this, [this](double f) {
        const QSignalBlocker b(m_slicePos);
        m_slicePos->setValue(int(std::lround(f * 1000.0)));
    });
    connect(m_view, &PolyIsoWidget::sliceOpacityChanged, m_sliceOpacity, &QDoubleSpinBox::setValue);
    connect(m_view, &PolyIsoWidget::colorMapChanged, this, [this](PolyIsoWidget::ColorMap m) { m_colorMap->setCurrentIndex(int(m)); });
    connect(m_view, &PolyIsoWidget::renderModeChanged, this, [this](PolyIsoWidget::RenderMode m) { m_mode->setCurrentIndex(int(m)); });
    connect(m_view, &PolyIsoWidget::maxStepsChanged, m_maxSteps, &QSpinBox::setValue);
    connect(m_view, &PolyIsoWidget::clipEnabledChanged, m_clipEnabled, &QCheckBox::setChecked);
    connect(m_view, &PolyIsoWidget::clipBoxChanged, this, [this] {
        const QVector3D lo = m_view->clipMin(), hi = m_view->clipMax();
        for (int a = 0; a < 3; ++a) {
            const QSignalBlocker b1(m_clip[a]), b2(m_clip[a + 3]);
            m_clip[a]->setValue(lo[a]);
            m_clip[a + 3]->setValue(hi[a]);
        }
    });

    buildMenus();

    QSettings settings;
    restoreGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray());
    restoreState(settings.value(QStringLiteral("window/state")).toByteArray());
    m_view->setRenderMode(PolyIsoWidget::RenderMode(settings.value(QStringLiteral("options/renderMode"), 0).toInt()));
    m_view->setMaxSteps(settings.value(QStringLiteral("options/maxSteps"), 100).toInt());
    m_view->setSparse(settings.value(QStringLiteral("options/sparse"), m_view->sparse()).toBool());
    if (size().width() < 400)
        resize(1100, 720);
}

MainWindow::~MainWindow() = default;

QWidget* MainWindow::buildControls()
{
    auto* panel = new QWidget;
    auto* layout = new QVBoxLayout(panel);

    auto* isoBox = new QGroupBox(tr("Isosurface"));
    auto* isoForm = new QFormLayout(isoBox);
    m_iso = new HistogramSlider;
    isoForm->addRow(tr("Value:"), m_iso);
    m_surfaceColor = new QPushButton;
    m_surfaceColor->setToolTip(tr("Colour of the main isosurface"));
    m_surfaceColor->setStyleSheet(colorButtonStyle(m_view->surfaceColor()));
    connect(m_surfaceColor, &QPushButton::clicked, this, [this] {
        const QColor c = QColorDialog::getColor(m_view->surfaceColor(), this, tr("Surface colour"));
        if (c.isValid())
            m_view->setSurfaceColor(c);
    });
    isoForm->addRow(tr("Colour:"), m_surfaceColor);
    m_surfaceOpacity = makeSpin(0.0, 1.0, 1.0, 2, 0.05, tr("Opacity of the main isosurface (1 = opaque)"));
    connect(m_surfaceOpacity, &QDoubleSpinBox::valueChanged, m_view, &PolyIsoWidget::setSurfaceOpacity);
    isoForm->addRow(tr("Opacity:"), m_surfaceOpacity);
    layout->addWidget(isoBox);

    auto* listBox = new QGroupBox(tr("More isosurfaces"));
    auto* listLayout = new QVBoxLayout(listBox);
    m_surfaceTable = new QTableWidget(0, 3);
    m_surfaceTable->setHorizontalHeaderLabels({tr("Value"), tr("Colour"), tr("Opacity")});
    m_surfaceTable->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    m_surfaceTable->verticalHeader()->setVisible(false);
    m_surfaceTable->setMinimumHeight(110);
    m_surfaceTable->setToolTip(tr("Transparent isosurfaces, composited front to back with the main one"));
    listLayout->addWidget(m_surfaceTable);
    auto* listButtons = new QHBoxLayout;
    m_addSurface = new QPushButton(tr("Add"));
    m_addSurface->setToolTip(tr("Add a transparent isosurface at the current isovalue"));
    m_removeSurface = new QPushButton(tr("Remove"));
    m_removeSurface->setToolTip(tr("Remove the selected isosurface"));
    listButtons->addWidget(m_addSurface);
    listButtons->addWidget(m_removeSurface);
    listLayout->addLayout(listButtons);
    connect(m_addSurface, &QPushButton::clicked, this, [this] {
        QList<PolyIsoSurface> list = m_view->surfaces();
        if (list.size() >= PolyIsoWidget::maxSurfaces()) {
            statusBar()->showMessage(tr("At most %1 extra isosurfaces.").arg(PolyIsoWidget::maxSurfaces()), 4000);
            return;
        }
        PolyIsoSurface s;
        s.value = m_view->isovalue();
        s.color = QColor::fromHsv((list.size() * 67 + 200) % 360, 160, 255);
        s.opacity = 0.3;
        list.append(s);
        m_view->setSurfaces(list);
    });
    connect(m_removeSurface, &QPushButton::clicked, this, [this] {
        const int row = m_surfaceTable->currentRow();
        QList<PolyIsoSurface> list = m_view->surfaces();
        if (row < 0 || row >= list.size())
            return;
        list.removeAt(row);
        m_view->setSurfaces(list);
    });
    layout->addWidget(listBox);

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

    // Point sets: how scattered points are fitted; every change refits in the background.
    auto* pointBox = new QGroupBox(tr("Point set fit"));
    auto* pointForm = new QFormLayout(pointBox);
    m_pointMethod = new QComboBox;
    m_pointMethod->addItem(tr("Auto (best fit)"));
    m_pointMethod->addItem(tr("Wendland RBF"));
    m_pointMethod->addItem(tr("Thin-plate RBF"));
    m_pointMethod->addItem(tr("Robust MLS"));
    m_pointMethod->addItem(tr("Partition of unity"));
    m_pointMethod->addItem(tr("Poisson (CGAL)"));
    m_pointMethod->setToolTip(tr("How point sets are turned into a field; Auto fits robust MLS and partition of unity "
                                 "and keeps the one that matches the points better"));
    connect(m_pointMethod, &QComboBox::currentIndexChanged, this,
            [this](int i) { m_view->setPointMethod(PolyIsoWidget::PointMethod(i)); });
    pointForm->addRow(tr("Method:"), m_pointMethod);
    m_pointBand = makeSpin(0.0, 100.0, m_view->pointBand(), 1, 0.5,
                           tr("Oriented points: beyond this many point spacings from the data the field is outside, "
                              "so no surface appears far from the points (0 = chosen from the data)"));
    m_pointBand->setSpecialValueText(tr("auto"));
    m_pointBand->setKeyboardTracking(false);
    connect(m_pointBand, &QDoubleSpinBox::valueChanged, m_view, &PolyIsoWidget::setPointBand);
    pointForm->addRow(tr("Band:"), m_pointBand);
    m_pointTolerance = makeSpin(0.0, 0.1, 0.0, 4, 0.0005,
                                tr("Fit tolerance as a fraction of the diagonal (0 = from the data's noise)"));
    m_pointTolerance->setSpecialValueText(tr("auto"));
    m_pointTolerance->setKeyboardTracking(false);
    connect(m_pointTolerance, &QDoubleSpinBox::valueChanged, m_view, &PolyIsoWidget::setPointTolerance);
    pointForm->addRow(tr("Tolerance:"), m_pointTolerance);
    m_pointNeighbours = new QSpinBox;
    m_pointNeighbours->setRange(0, 256);
    m_pointNeighbours->setSpecialValueText(tr("auto"));
    m_pointNeighbours->setKeyboardTracking(false);
    m_pointNeighbours->setToolTip(tr("Neighbours per local fit (MLS, partition of unity, Wendland; 0 = per method)"));
    connect(m_pointNeighbours, &QSpinBox::valueChanged, m_view, &PolyIsoWidget::setPointNeighbours);
    pointForm->addRow(tr("Neighbours:"), m_pointNeighbours);
    layout->addWidget(pointBox);

    auto* renderBox = new QGroupBox(tr("Rendering"));
    auto* renderForm = new QFormLayout(renderBox);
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
    connect(m_gridSpin, &QSpinBox::valueChanged, this, &MainWindow::updateMemoryLabel);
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
    connect(m_isoRangeEnabled, &QCheckBox::toggled, this, &MainWindow::pushIsoRange);
    connect(m_isoRangeLo, &QDoubleSpinBox::valueChanged, this, &MainWindow::pushIsoRange);
    connect(m_isoRangeHi, &QDoubleSpinBox::valueChanged, this, &MainWindow::pushIsoRange);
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
    connect(m_lightAz, &QDoubleSpinBox::valueChanged, this, &MainWindow::updateLight);
    connect(m_lightEl, &QDoubleSpinBox::valueChanged, this, &MainWindow::updateLight);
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
    layout->addWidget(renderBox);
    layout->addStretch(1);
    return panel;
}

void MainWindow::buildMenus()
{
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* open = file->addAction(tr("&Open..."), this, &MainWindow::openFileDialog);
    open->setShortcut(QKeySequence::Open);
    file->addAction(tr("Open &raw volume..."), this, &MainWindow::openRawDialog);
    file->addAction(tr("Open &folder (DICOM series, TIFF stack)..."), this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, tr("Open folder"), QSettings().value(QStringLiteral("lastDir")).toString());
        if (dir.isEmpty())
            return;
        QSettings().setValue(QStringLiteral("lastDir"), dir);
        openSource(dir);
    });
    m_recentMenu = file->addMenu(tr("Open &recent"));
    rebuildRecentMenu();
    file->addSeparator();
    file->addAction(tr("Open &scene..."), this, &MainWindow::openSceneDialog)->setShortcut(QKeySequence(tr("Ctrl+Shift+O")));
    file->addAction(tr("Sa&ve scene..."), this, &MainWindow::saveSceneDialog)->setShortcut(QKeySequence::Save);
    file->addAction(tr("Save screens&hot..."), this, &MainWindow::screenshotDialog)->setShortcut(QKeySequence(tr("Ctrl+Shift+S")));
    // The opaque isosurface on screen as a mesh on the spline, in the background.
    file->addAction(tr("&Export surface..."), this, [this] {
        QString path = QFileDialog::getSaveFileName(this, tr("Export surface"), QStringLiteral("surface.ply"),
                                                    tr("Meshes (*.ply *.obj *.stl);;PLY with normals (*.ply);;OBJ (*.obj);;STL (*.stl)"));
        if (path.isEmpty())
            return;
        const QString suffix = QFileInfo(path).suffix().toLower();
        if (suffix != QLatin1String("ply") && suffix != QLatin1String("obj") && suffix != QLatin1String("stl"))
            path += QStringLiteral(".ply");
        auto* progress = new QProgressDialog(tr("Exporting the surface at %1...").arg(m_view->isovalue()), tr("Cancel"), 0, 100, this);
        progress->setWindowTitle(tr("Export surface"));
        progress->setAttribute(Qt::WA_DeleteOnClose);
        progress->setMinimumDuration(500);
        connect(progress, &QProgressDialog::canceled, m_view, &PolyIsoWidget::cancelExport);
        connect(m_view, &PolyIsoWidget::exportProgressChanged, progress, &QProgressDialog::setValue);
        connect(m_view, &PolyIsoWidget::exportFinished, progress, [this, progress](const QString& file, qint64 v, qint64 t) {
            progress->close();
            statusBar()->showMessage(tr("Exported %1: %2 vertices, %3 triangles.").arg(QFileInfo(file).fileName()).arg(v).arg(t), 8000);
        });
        connect(m_view, &PolyIsoWidget::exportFailed, progress, [this, progress](const QString& why) {
            progress->close();
            if (why == QLatin1String("cancelled"))
                statusBar()->showMessage(tr("Export cancelled; no file was written."), 5000);
            else
                showError(tr("Export surface"), why);
        });
        m_view->exportMesh(path, m_view->isovalue()); // a refusal arrives as exportFailed (closes the dialog)
    });
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    QMenu* field = menuBar()->addMenu(tr("F&ield"));
    const QList<QPair<QString, QString>> presets = {
        {tr("Hydrogen 3d orbital"), QStringLiteral("analytic:hydrogen")},
        {tr("Marschner-Lobb"), QStringLiteral("analytic:marschner-lobb")},
        {tr("Tangle cube"), QStringLiteral("analytic:tangle")},
        {tr("Torus"), QStringLiteral("analytic:torus")},
        {tr("Sphere"), QStringLiteral("analytic:sphere")},
        {tr("Thin shell"), QStringLiteral("analytic:thin-shell")}};
    for (const auto& p : presets) {
        const QString spec = p.second;
        field->addAction(p.first, this, [this, spec] { openSource(spec); });
    }
    field->addSeparator();
    field->addAction(tr("&Expression..."), this, &MainWindow::openExpressionDialog)->setShortcut(QKeySequence(tr("Ctrl+E")));
    field->addAction(tr("&Default scene"), this, &MainWindow::loadDefaultScene);
    field->addSeparator();
    // How a sampled volume becomes the field: masks and label maps are smoothed by default.
    QMenu* recon = field->addMenu(tr("&Reconstruction"));
    m_reconGroup = new QActionGroup(this);
    const QList<QPair<QString, PolyIsoWidget::Reconstruction>> recons = {
        {tr("&Auto (smooth masks and label maps)"), PolyIsoWidget::Reconstruction::Auto},
        {tr("&Interpolate (exact at the samples)"), PolyIsoWidget::Reconstruction::Interpolate},
        {tr("A&pproximate (B-spline approximation)"), PolyIsoWidget::Reconstruction::Approximate},
        {tr("&Smooth (Gaussian, shapes kept)"), PolyIsoWidget::Reconstruction::Smooth},
        {tr("&Labels (smooth, voxels kept on their side)"), PolyIsoWidget::Reconstruction::Labels}};
    for (const auto& r : recons) {
        QAction* a = recon->addAction(r.first);
        a->setCheckable(true);
        a->setData(int(r.second));
        a->setChecked(r.second == m_view->reconstruction());
        m_reconGroup->addAction(a);
        const PolyIsoWidget::Reconstruction mode = r.second;
        connect(a, &QAction::triggered, this, [this, mode] { m_view->setReconstruction(mode); });
    }
    connect(m_view, &PolyIsoWidget::reconstructionChanged, this, [this](PolyIsoWidget::Reconstruction mode) {
        for (QAction* a : m_reconGroup->actions())
            a->setChecked(a->data().toInt() == int(mode));
    });
    recon->addSeparator();
    recon->addAction(tr("S&moothing..."), this, [this] {
        bool ok = false;
        const double s = QInputDialog::getDouble(this, tr("Smoothing"), tr("Smoothing of the Smooth reconstruction (voxels):"),
                                                 m_view->smoothing(), 0.25, 16.0, 2, &ok, Qt::WindowFlags(), 0.25);
        if (!ok)
            return;
        m_view->setSmoothing(s);
        m_view->setReconstruction(PolyIsoWidget::Reconstruction::Smooth);
    });
    connect(m_view, &PolyIsoWidget::usedReconstructionChanged, this, &MainWindow::updateStatus);

    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->addAction(tr("&Reset view"), m_view, &PolyIsoWidget::resetView)->setShortcut(QKeySequence(tr("R")));
    view->addAction(tr("View along &X"), this, [this] { m_view->viewAlongAxis(PolyIsoWidget::Axis::X); })->setShortcut(QKeySequence(tr("X")));
    view->addAction(tr("View along &Y"), this, [this] { m_view->viewAlongAxis(PolyIsoWidget::Axis::Y); })->setShortcut(QKeySequence(tr("Y")));
    view->addAction(tr("View along &Z"), this, [this] { m_view->viewAlongAxis(PolyIsoWidget::Axis::Z); })->setShortcut(QKeySequence(tr("Z")));
    QAction* ortho = view->addAction(tr("&Orthographic projection"));
    ortho->setCheckable(true);
    ortho->setShortcut(QKeySequence(tr("O")));
    connect(ortho, &QAction::toggled, this, [this](bool on) {
        m_view->camera()->setProjection(on ? PolyIsoCamera::Projection::Orthographic : PolyIsoCamera::Projection::Perspective);
    });
    connect(m_view->camera(), &PolyIsoCamera::changed, ortho, [this, ortho] {
        const QSignalBlocker b(ortho);
        ortho->setChecked(m_view->camera()->projection() == PolyIsoCamera::Projection::Orthographic);
    });
    QAction* slice = view->addAction(tr("Show &slice"));
    slice->setShortcut(QKeySequence(tr("S")));
    connect(slice, &QAction::triggered, this, [this] { m_view->setSliceEnabled(!m_view->sliceEnabled()); });
    view->addSeparator();
    m_sparseAction = view->addAction(tr("Sparse &bricks"));
    m_sparseAction->setCheckable(true);
    m_sparseAction->setChecked(m_view->sparse());
    m_sparseAction->setToolTip(tr("Keep only the bricks the isovalues, the iso range and the slice need on the GPU "
                                  "(Exact mode; the paper's march draws the dense grid)"));
    connect(m_sparseAction, &QAction::toggled, m_view, &PolyIsoWidget::setSparse);
    connect(m_view, &PolyIsoWidget::sparseChanged, m_sparseAction, [this](bool on) {
        const QSignalBlocker b(m_sparseAction);
        m_sparseAction->setChecked(on);
    });
    view->addAction(tr("&Cancel build"), this, [this] {
        m_cancelRequested = true;
        m_view->cancelBuild();
    })->setShortcut(QKeySequence(Qt::Key_Escape));

    QMenu* settingsMenu = menuBar()->addMenu(tr("&Settings"));
    QMenu* language = settingsMenu->addMenu(tr("&Language"));
    auto* group = new QActionGroup(this);
    const QString current = QSettings().value(QStringLiteral("language")).toString();
    const QList<QPair<QString, QString>> languages = {
        {tr("System default"), QString()}, {QStringLiteral("English"), QStringLiteral("en")},
        {QStringLiteral("Deutsch"), QStringLiteral("de")}, {QStringLiteral("日本語"), QStringLiteral("ja")}};
    for (const auto& l : languages) {
        QAction* a = language->addAction(l.first);
        a->setCheckable(true);
        a->setChecked(l.second == current);
        group->addAction(a);
        const QString code = l.second;
        connect(a, &QAction::triggered, this, [this, code] { chooseLanguage(code); });
    }

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Keyboard shortcuts"), this, [this] {
        QMessageBox::information(this, tr("Keyboard shortcuts"),
                                 tr("Left drag: orbit    Right/middle drag or Shift+drag: pan    Wheel: zoom\n"
                                    "R: reset view    X/Y/Z: view along an axis (Shift: from the other side)\n"
                                    "O: orthographic/perspective    S: slice    +/-: zoom    arrows: orbit\n"
                                    "Esc: cancel the build    %1: open    %2: open scene    %3: save scene\n"
                                    "%4: screenshot    %5: expression field")
                                     .arg(QKeySequence(QKeySequence::Open).toString(QKeySequence::NativeText),
                                          QKeySequence(tr("Ctrl+Shift+O")).toString(QKeySequence::NativeText),
                                          QKeySequence(QKeySequence::Save).toString(QKeySequence::NativeText),
                                          QKeySequence(tr("Ctrl+Shift+S")).toString(QKeySequence::NativeText),
                                          QKeySequence(tr("Ctrl+E")).toString(QKeySequence::NativeText)));
    });
    help->addAction(tr("&About PolyIso"), this, [this] {
        QMessageBox::about(this, tr("About PolyIso"),
                           tr("<b>PolyIso</b> renders isosurfaces of smooth fields by ray casting a quadratic B-spline "
                              "coefficient grid on the GPU, without building a mesh."));
    });
}

void MainWindow::showError(const QString& title, const QString& text)
{
    m_lastError = text;
    // Non-modal for the event loop (open(), not exec()): the window stays responsive.
    auto* box = new QMessageBox(QMessageBox::Warning, title, text, QMessageBox::Ok, this);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
}

void MainWindow::openSource(const QString& spec)
{
    if (spec.trimmed().isEmpty())
        return;
    m_cancelRequested = false;
    m_view->setSource(spec);
    if (!spec.startsWith(QLatin1String("analytic:")) && !spec.startsWith(QLatin1String("expr:")))
        addRecent(spec);
    setWindowTitle(tr("PolyIso — %1").arg(spec.startsWith(QLatin1String("raw:")) ? spec.section(QLatin1Char('|'), 1) : spec));
}

void MainWindow::loadDefaultScene()
{
    QString err;
    if (!loadScene(QStringLiteral(":/polyiso/scenes/default.json"), &err))
        showError(tr("Default scene"), err);
}

QJsonObject MainWindow::sceneToJson() const { return sceneFromWidget(m_view); }

bool MainWindow::applyScene(const QJsonObject& scene, QString* error)
{
    if (scene.value(QStringLiteral("format")).toString() != QLatin1String("polyiso-scene")) {
        if (error)
            *error = tr("not a PolyIso scene (missing \"format\": \"polyiso-scene\")");
        return false;
    }
    const QString source = scene.value(QStringLiteral("source")).toString();
    if (source.isEmpty()) {
        if (error)
            *error = tr("the scene names no data source");
        return false;
    }
    // The resolution first (so the source builds once), then the source; every other property
    // is applied once the build has finished.
    const QJsonObject props = scene.value(QStringLiteral("properties")).toObject();
    if (props.contains(QStringLiteral("gridResolution")))
        m_view->setGridResolution(props.value(QStringLiteral("gridResolution")).toInt());
    // So are the sparse-grid options (the bricks are kept for them).
    if (props.contains(QStringLiteral("sparse")))
        m_view->setSparse(props.value(QStringLiteral("sparse")).toBool());
    // And the reconstruction (the grid is built with it).
    if (props.contains(QStringLiteral("smoothing")))
        m_view->setSmoothing(props.value(QStringLiteral("smoothing")).toDouble());
    if (props.contains(QStringLiteral("reconstruction"))) {
        const QVariant v = props.value(QStringLiteral("reconstruction")).toVariant();
        const QMetaEnum me = QMetaEnum::fromType<PolyIsoWidget::Reconstruction>();
        bool ok = false;
        const int value = v.typeId() == QMetaType::QString ? me.keyToValue(v.toString().toLatin1().constData(), &ok) : v.toInt(&ok);
        if (ok && value >= 0)
            m_view->setReconstruction(PolyIsoWidget::Reconstruction(value));
    }
    // And how a point set is fitted.
    if (props.contains(QStringLiteral("pointMethod"))) {
        const QMetaEnum me = QMetaEnum::fromType<PolyIsoWidget::PointMethod>();
        bool ok = false;
        const int value = me.keyToValue(props.value(QStringLiteral("pointMethod")).toString().toLatin1().constData(), &ok);
        if (ok && value >= 0)
            m_view->setPointMethod(PolyIsoWidget::PointMethod(value));
    }
    if (props.contains(QStringLiteral("pointBand")))
        m_view->setPointBand(props.value(QStringLiteral("pointBand")).toDouble());
    if (props.contains(QStringLiteral("pointTolerance")))
        m_view->setPointTolerance(props.value(QStringLiteral("pointTolerance")).toDouble());
    if (props.contains(QStringLiteral("pointNeighbours")))
        m_view->setPointNeighbours(props.value(QStringLiteral("pointNeighbours")).toInt());
    if (props.contains(QStringLiteral("memoryBudget")))
        m_view->setMemoryBudget(props.value(QStringLiteral("memoryBudget")).toInteger());
    const QJsonArray range = props.value(QStringLiteral("isoRange")).toArray();
    if (range.size() == 2 && range[0].isDouble() && range[1].isDouble())
        m_view->setIsoRange(QPointF(range[0].toDouble(), range[1].toDouble()));
    m_pendingScene = scene;
    openSource(source);
    return true;
}

bool MainWindow::loadScene(const QString& path, QString* error)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) {
        if (error)
            *error = tr("Cannot read scene '%1': %2").arg(path, f.errorString());
        return false;
    }
    QJsonParseError pe;
    const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &pe);
    if (pe.error != QJsonParseError::NoError || !doc.isObject()) {
        if (error)
            *error = tr("Scene '%1' is not valid JSON: %2").arg(path, pe.errorString());
        return false;
    }
    QString why;
    if (!applyScene(doc.object(), &why)) {
        if (error)
            *error = tr("Scene '%1': %2").arg(path, why);
        return false;
    }
    return true;
}

bool MainWindow::saveScene(const QString& path, QString* error) const
{
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) {
        if (error)
            *error = tr("Cannot write scene '%1': %2").arg(path, f.errorString());
        return false;
    }
    f.write(QJsonDocument(sceneToJson()).toJson());
    return true;
}

bool MainWindow::saveScreenshot(const QString& path, const QSize& size, QString* error)
{
    const QImage img = m_view->renderToImage(size);
    if (img.isNull() || !img.save(path, "PNG")) {
        if (error)
            *error = img.isNull() ? m_view->errorString() : tr("Cannot write '%1'").arg(path);
        return false;
    }
    return true;
}

void MainWindow::addRecent(const QString& spec)
{
    QSettings s;
    QStringList list = s.value(QStringLiteral("recentFiles")).toStringList();
    list.removeAll(spec);
    list.prepend(spec);
    while (list.size() > kMaxRecent)
        list.removeLast();
    s.setValue(QStringLiteral("recentFiles"), list);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu()
{
    m_recentMenu->clear();
    const QStringList list = QSettings().value(QStringLiteral("recentFiles")).toStringList();
    for (const QString& spec : list) {
        const QString label = spec.startsWith(QLatin1String("raw:")) ? spec.section(QLatin1Char('|'), 1) : spec;
        m_recentMenu->addAction(QFileInfo(label).fileName(), this, [this, spec] { openSource(spec); })->setToolTip(spec);
    }
    m_recentMenu->setEnabled(!list.isEmpty());
}

void MainWindow::syncSurfaceTable()
{
    m_syncing = true;
    const QList<PolyIsoSurface> list = m_view->surfaces();
    m_surfaceTable->setRowCount(int(list.size()));
    const QPointF range = m_view->valueRange();
    for (int row = 0; row < list.size(); ++row) {
        const PolyIsoSurface& s = list[row];
        auto* value = makeSpin(std::min(range.x(), s.value) - 1e9, std::max(range.y(), s.value) + 1e9, s.value, 6,
                               (range.y() - range.x()) / 200.0 + 1e-12, tr("Isovalue of this surface"));
        auto* color = new QPushButton;
        color->setStyleSheet(colorButtonStyle(s.color));
        color->setToolTip(tr("Colour of this surface"));
        auto* opacity = makeSpin(0.0, 1.0, s.opacity, 2, 0.05, tr("Opacity of this surface"));
        m_surfaceTable->setCellWidget(row, 0, value);
        m_surfaceTable->setCellWidget(row, 1, color);
        m_surfaceTable->setCellWidget(row, 2, opacity);
        connect(value, &QDoubleSpinBox::valueChanged, this, &MainWindow::pushSurfaceTable);
        connect(opacity, &QDoubleSpinBox::valueChanged, this, &MainWindow::pushSurfaceTable);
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

void MainWindow::pushSurfaceTable()
{
    if (m_syncing)
        return;
    QList<PolyIsoSurface> list = m_view->surfaces();
    for (int row = 0; row < list.size() && row < m_surfaceTable->rowCount(); ++row) {
        list[row].value = static_cast<QDoubleSpinBox*>(m_surfaceTable->cellWidget(row, 0))->value();
        list[row].opacity = static_cast<QDoubleSpinBox*>(m_surfaceTable->cellWidget(row, 2))->value();
    }
    m_view->setSurfaces(list);
}

void MainWindow::updateMemoryLabel()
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

void MainWindow::updateStatus()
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

QString MainWindow::pointMethodLabel(const QString& method) const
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

void MainWindow::updateLight()
{
    const double az = qDegreesToRadians(m_lightAz->value()), el = qDegreesToRadians(m_lightEl->value());
    m_view->setLightDirection(QVector3D(float(std::cos(el) * std::sin(az)), float(std::sin(el)), float(std::cos(el) * std::cos(az))));
}

void MainWindow::pushIsoRange()
{
    const bool on = m_isoRangeEnabled->isChecked();
    m_isoRangeLo->setEnabled(on);
    m_isoRangeHi->setEnabled(on);
    const double lo = m_isoRangeLo->value(), hi = m_isoRangeHi->value();
    m_view->setIsoRange(on ? QPointF(std::min(lo, hi), std::max(lo, hi)) : QPointF(0.0, -1.0));
}

void MainWindow::openFileDialog()
{
    const QString filters = tr("All supported (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.vdb *.mrc *.map *.ccp4 *.cube *.raw "
                               "*.dcm *.tif *.tiff *.vti *.vtk *.xyz *.pwn *.ply *.csv *.txt *.pts);;"
                               "Volumes (*.nrrd *.nhdr *.nii *.nii.gz *.mhd *.mha *.mrc *.map *.ccp4 *.cube *.raw *.dcm *.tif *.tiff *.vti *.vtk);;"
                               "OpenVDB (*.vdb);;Point sets (*.xyz *.pwn *.ply *.csv *.txt *.pts);;All files (*)");
    const QString path = QFileDialog::getOpenFileName(this, tr("Open data"), QSettings().value(QStringLiteral("lastDir")).toString(), filters);
    if (path.isEmpty())
        return;
    QSettings().setValue(QStringLiteral("lastDir"), QFileInfo(path).absolutePath());
    if (path.endsWith(QLatin1String(".raw"), Qt::CaseInsensitive)) {
        RawDialog dlg(path, this);
        if (dlg.exec() == QDialog::Accepted)
            openSource(dlg.sourceString());
        return;
    }
    openSource(path);
}

void MainWindow::openRawDialog()
{
    const QString path = QFileDialog::getOpenFileName(this, tr("Open raw volume"), QSettings().value(QStringLiteral("lastDir")).toString());
    if (path.isEmpty())
        return;
    RawDialog dlg(path, this);
    if (dlg.exec() == QDialog::Accepted)
        openSource(dlg.sourceString());
}

void MainWindow::openExpressionDialog()
{
    bool ok = false;
    const QString expr = QInputDialog::getText(this, tr("Expression field"),
                                               tr("f(x, y, z) =   (optionally @xmin,ymin,zmin,xmax,ymax,zmax)"), QLineEdit::Normal,
                                               QStringLiteral("x^4-5*x^2+y^4-5*y^2+z^4-5*z^2+11.8@-3,-3,-3,3,3,3"), &ok);
    if (ok && !expr.trimmed().isEmpty())
        openSource(QStringLiteral("expr:") + expr.trimmed());
}

void MainWindow::openSceneDialog()
{
    const QString path = QFileDialog::getOpenFileName(this, tr("Open scene"), QString(), tr("PolyIso scenes (*.json)"));
    QString err;
    if (!path.isEmpty() && !loadScene(path, &err))
        showError(tr("Open scene"), err);
}

void MainWindow::saveSceneDialog()
{
    const QString path = QFileDialog::getSaveFileName(this, tr("Save scene"), QStringLiteral("scene.json"), tr("PolyIso scenes (*.json)"));
    QString err;
    if (!path.isEmpty() && !saveScene(path, &err))
        showError(tr("Save scene"), err);
}

void MainWindow::screenshotDialog()
{
    bool ok = false;
    const QString text = QInputDialog::getText(this, tr("Screenshot"), tr("Image size (width x height):"), QLineEdit::Normal,
                                               QStringLiteral("%1x%2").arg(m_view->width()).arg(m_view->height()), &ok);
    if (!ok)
        return;
    const QStringList wh = text.split(QLatin1Char('x'));
    const int w = wh.size() == 2 ? wh[0].trimmed().toInt() : 0, h = wh.size() == 2 ? wh[1].trimmed().toInt() : 0;
    if (w < 1 || h < 1) {
        showError(tr("Screenshot"), tr("'%1' is not a size like 1920x1080").arg(text));
        return;
    }
    const QString path = QFileDialog::getSaveFileName(this, tr("Save screenshot"), QStringLiteral("polyiso.png"), tr("PNG images (*.png)"));
    QString err;
    if (!path.isEmpty() && !saveScreenshot(path, QSize(w, h), &err))
        showError(tr("Screenshot"), err);
}

void MainWindow::chooseLanguage(const QString& code)
{
    QSettings().setValue(QStringLiteral("language"), code);
    statusBar()->showMessage(tr("The language changes when PolyIso starts next time."), 6000);
}

void MainWindow::closeEvent(QCloseEvent* e)
{
    QSettings s;
    s.setValue(QStringLiteral("window/geometry"), saveGeometry());
    s.setValue(QStringLiteral("window/state"), saveState());
    s.setValue(QStringLiteral("options/renderMode"), int(m_view->renderMode()));
    s.setValue(QStringLiteral("options/maxSteps"), m_view->maxSteps());
    s.setValue(QStringLiteral("options/sparse"), m_view->sparse());
    QMainWindow::closeEvent(e);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e)
{
    if (e->mimeData()->hasUrls())
        e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e)
{
    const QList<QUrl> urls = e->mimeData()->urls();
    if (urls.isEmpty() || !urls.front().isLocalFile())
        return;
    const QString path = urls.front().toLocalFile();
    if (path.endsWith(QLatin1String(".json"), Qt::CaseInsensitive)) {
        QString err;
        if (!loadScene(path, &err))
            showError(tr("Open scene"), err);
    } else {
        openSource(path);
    }
    e->acceptProposedAction();
}

bool MainWindow::eventFilter(QObject* watched, QEvent* e)
{
    if (watched == m_view && e->type() == QEvent::MouseMove) {
        const auto* me = static_cast<QMouseEvent*>(e);
        if (me->buttons() == Qt::NoButton) {
            const PolyIsoPick pick = m_view->pickAt(me->position().toPoint());
            m_valueLabel->setText(pick.hit ? tr("value %1 at (%2, %3, %4)")
                                                 .arg(pick.value, 0, 'g', 6)
                                                 .arg(pick.position.x(), 0, 'g', 4)
                                                 .arg(pick.position.y(), 0, 'g', 4)
                                                 .arg(pick.position.z(), 0, 'g', 4)
                                           : QString());
        }
    }
    return QMainWindow::eventFilter(watched, e);
}
