#include "mainwindow.h"

#include "pointfitpanel.h"
#include "rawdialog.h"
#include "renderpanel.h"
#include "scenejson.h"
#include "slicepanel.h"
#include "statuspanel.h"
#include "surfacepanel.h"

#include <polyiso/polyisowidget.h>

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QJsonArray>
#include <QJsonDocument>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMetaEnum>
#include <QMimeData>
#include <QProgressDialog>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QStatusBar>
#include <QStyle>
#include <QVBoxLayout>

#include <algorithm>

namespace {

constexpr int kMaxRecent = 8;
/// A first start (no usable saved geometry) opens the window on this share of the screen's
/// available width and height, centred.
constexpr double kFirstStartScreenShare = 0.8;
/// A saved geometry smaller than this (or than half the screen, if that is less) is not usable.
constexpr QSize kMinUsableSize(640, 480);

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

    m_status = new StatusPanel(statusBar(), m_view, this);
    connect(m_status, &StatusPanel::cancelRequested, this, [this] {
        m_cancelRequested = true;
        m_view->cancelBuild();
    });
    connect(m_surfacePanel, &SurfacePanel::message, statusBar(), &QStatusBar::showMessage);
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
        m_status->update();
        m_renderPanel->updateMemoryLabel();
    });
    // Whatever the widget reports (GL set-up and rendering failures included) reaches the status
    // bar, so a window that cannot draw still says why.
    connect(m_view, &PolyIsoWidget::errorStringChanged, this, [this](const QString& message) {
        if (!message.isEmpty())
            statusBar()->showMessage(message);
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

    buildMenus();

    QSettings settings;
    if (!restoreUsableGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray()))
        fitToScreen();
    restoreState(settings.value(QStringLiteral("window/state")).toByteArray());
    m_view->setRenderMode(PolyIsoWidget::RenderMode(settings.value(QStringLiteral("options/renderMode"), 0).toInt()));
    m_view->setMaxSteps(settings.value(QStringLiteral("options/maxSteps"), 100).toInt());
    m_view->setSparse(settings.value(QStringLiteral("options/sparse"), m_view->sparse()).toBool());
}

MainWindow::~MainWindow() = default;

bool MainWindow::restoreUsableGeometry(const QByteArray& saved)
{
    if (saved.isEmpty() || !restoreGeometry(saved))
        return false;
    // A window smaller than this leaves the 3D view a strip beside the controls; a geometry
    // saved that small (a scripted run, a mistake) is not worth keeping. On a small screen,
    // half of it is enough.
    const QScreen* s = screen();
    const QSize avail = s ? s->availableGeometry().size() : kMinUsableSize * 2;
    return width() >= std::min(kMinUsableSize.width(), avail.width() / 2) && height() >= std::min(kMinUsableSize.height(), avail.height() / 2);
}

void MainWindow::fitToScreen()
{
    const QScreen* s = screen();
    if (!s)
        return;
    const QRect avail = s->availableGeometry();
    const QSize size(int(avail.width() * kFirstStartScreenShare), int(avail.height() * kFirstStartScreenShare));
    setGeometry(QStyle::alignedRect(Qt::LeftToRight, Qt::AlignCenter, size, avail));
}

void MainWindow::setRemembersLayout(bool on) { m_remembersLayout = on; }

QWidget* MainWindow::buildControls()
{
    auto* panel = new QWidget;
    auto* layout = new QVBoxLayout(panel);
    m_surfacePanel = new SurfacePanel(m_view);
    m_slicePanel = new SlicePanel(m_view);
    m_pointFitPanel = new PointFitPanel(m_view);
    m_renderPanel = new RenderPanel(m_view);
    layout->addWidget(m_surfacePanel);
    layout->addWidget(m_slicePanel);
    layout->addWidget(m_pointFitPanel);
    layout->addWidget(m_renderPanel);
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
        // How far a chord may stray from the surface: vertices are added where it curves.
        bool ok = false;
        const double tolerance = QInputDialog::getDouble(
            this, tr("Export surface"), tr("Chord tolerance in grid cells (0: one vertex per lattice edge):"),
            QSettings().value(QStringLiteral("exportChordTolerance"), 0.1).toDouble(), 0.0, 1.0, 3, &ok);
        if (!ok)
            return;
        QSettings().setValue(QStringLiteral("exportChordTolerance"), tolerance);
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
        m_view->exportMesh(path, m_view->isovalue(), tolerance); // a refusal arrives as exportFailed (closes the dialog)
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
        QByteArray key;
        bool ok = false;
        const int value = v.typeId() != QMetaType::QString ? v.toInt(&ok)
                          : sceneName(v.toString(), &key) ? me.keyToValue(key.constData(), &ok)
                                                          : -1;
        if (ok && value >= 0)
            m_view->setReconstruction(PolyIsoWidget::Reconstruction(value));
    }
    // And how a point set is fitted.
    if (props.contains(QStringLiteral("pointMethod"))) {
        const QMetaEnum me = QMetaEnum::fromType<PolyIsoWidget::PointMethod>();
        QByteArray key;
        bool ok = false;
        const int value = sceneName(props.value(QStringLiteral("pointMethod")).toString(), &key)
                              ? me.keyToValue(key.constData(), &ok)
                              : -1;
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
    if (m_remembersLayout) {
        s.setValue(QStringLiteral("window/geometry"), saveGeometry());
        s.setValue(QStringLiteral("window/state"), saveState());
    }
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
            m_status->showPick(m_view->pickAt(me->position().toPoint()));
        }
    }
    return QMainWindow::eventFilter(watched, e);
}

HistogramSlider* MainWindow::isoSlider() const { return m_surfacePanel->isoSlider(); }
QTableWidget* MainWindow::surfaceTable() const { return m_surfacePanel->surfaceTable(); }
QPushButton* MainWindow::addSurfaceButton() const { return m_surfacePanel->addButton(); }
QCheckBox* MainWindow::sliceCheck() const { return m_slicePanel->sliceCheck(); }
QSpinBox* MainWindow::gridSpin() const { return m_renderPanel->gridSpin(); }
QPushButton* MainWindow::applyGridButton() const { return m_renderPanel->applyGridButton(); }
QPushButton* MainWindow::cancelButton() const { return m_status->cancelButton(); }
QLabel* MainWindow::memoryLabel() const { return m_renderPanel->memoryLabel(); }
QCheckBox* MainWindow::isoRangeCheck() const { return m_renderPanel->isoRangeCheck(); }
QDoubleSpinBox* MainWindow::isoRangeLoSpin() const { return m_renderPanel->isoRangeLoSpin(); }
QDoubleSpinBox* MainWindow::isoRangeHiSpin() const { return m_renderPanel->isoRangeHiSpin(); }
QSpinBox* MainWindow::budgetSpin() const { return m_renderPanel->budgetSpin(); }
QLabel* MainWindow::bricksLabel() const { return m_status->bricksLabel(); }
QLabel* MainWindow::reconstructionLabel() const { return m_status->reconstructionLabel(); }
QComboBox* MainWindow::pointMethodCombo() const { return m_pointFitPanel->methodCombo(); }
QDoubleSpinBox* MainWindow::pointBandSpin() const { return m_pointFitPanel->bandSpin(); }
QDoubleSpinBox* MainWindow::pointToleranceSpin() const { return m_pointFitPanel->toleranceSpin(); }
QSpinBox* MainWindow::pointNeighboursSpin() const { return m_pointFitPanel->neighboursSpin(); }
QLabel* MainWindow::fitLabel() const { return m_status->fitLabel(); }
