// PolyIsoWidget inside Qt Designer's own form editor (the QtDesignerComponents library the
// designer application is made of): the plugin puts it in the widget database, Designer's
// property sheet offers every writable property, edits made through the sheet reach the
// widget's setters, and the form Designer saves loads back with QUiLoader and compiles to the
// expected code with uic.
#include <polyiso/polyisowidget.h>

#include <QtTest>

#include <QProcess>
#include <QTemporaryDir>
#include <QUiLoader>
#include <QtDesigner/QDesignerComponents>
#include <QtDesigner/QDesignerFormEditorInterface>
#include <QtDesigner/QDesignerFormWindowInterface>
#include <QtDesigner/QDesignerFormWindowManagerInterface>
#include <QtDesigner/QDesignerIntegration>
#include <QtDesigner/QDesignerPropertyEditorInterface>
#include <QtDesigner/QDesignerPropertySheetExtension>
#include <QtDesigner/QDesignerWidgetBoxInterface>
#include <QtDesigner/QDesignerWidgetDataBaseInterface>
#include <QtDesigner/QExtensionManager>

#include <memory>

namespace {

/// Property types Designer's property editor has an editor for, among those PolyIsoWidget uses.
bool designerEditable(const QMetaProperty& p)
{
    if (p.isEnumType())
        return true;
    switch (p.metaType().id()) {
    case QMetaType::Bool:
    case QMetaType::Int:
    case QMetaType::Double:
    case QMetaType::QString:
    case QMetaType::QColor:
    case QMetaType::QPointF:
        return true;
    default:
        return false;
    }
}

QByteArray formFile()
{
    QFile file(QStringLiteral(POLYISO_PACKAGE_TEST_DIR "/polyiso_form.ui"));
    return file.open(QIODevice::ReadOnly) ? file.readAll() : QByteArray();
}

} // namespace

class TestDesignerEditor : public QObject {
    Q_OBJECT
    QDesignerFormEditorInterface* m_core = nullptr;

private slots:
    void initTestCase()
    {
        // Set up as the designer application does; it loads custom-widget plugins from
        // <library path>/designer, so this build's plugin folder is added first.
        QCoreApplication::addLibraryPath(QStringLiteral(POLYISO_PLUGIN_ROOT));
        QDesignerComponents::initializeResources();
        m_core = QDesignerComponents::createFormEditor(this);
        QDesignerComponents::initializePlugins(m_core);
        m_core->setWidgetBox(QDesignerComponents::createWidgetBox(m_core, nullptr));
        m_core->setPropertyEditor(QDesignerComponents::createPropertyEditor(m_core, nullptr));
        m_core->setIntegration(new QDesignerIntegration(m_core, this));
    }

    void cleanupTestCase()
    {
        delete m_core->widgetBox();
        delete m_core->propertyEditor();
    }

    // What the widget box shows comes from Designer's widget database.
    void widgetDataBase()
    {
        QDesignerWidgetDataBaseInterface* db = m_core->widgetDataBase();
        const int i = db->indexOfClassName(QStringLiteral("PolyIsoWidget"));
        QVERIFY2(i >= 0, "Designer's widget database has no PolyIsoWidget: the plugin was not loaded");
        QDesignerWidgetDataBaseItemInterface* item = db->item(i);
        QCOMPARE(item->group(), QStringLiteral("PolyIso"));
        QCOMPARE(item->includeFile(), QStringLiteral("<polyiso/polyisowidget.h>"));
        QVERIFY(item->isCustom());
        QVERIFY(!item->isContainer());
        QVERIFY(!item->icon().isNull());
        QVERIFY(!item->toolTip().isEmpty());
    }

    // Designer's property sheet: every writable property of PolyIsoWidget is offered (and the
    // read-only status properties are not); edits go through the widget's own setters; the
    // saved form carries them (enums as Designer writes them) and loads back with QUiLoader.
    void editSaveReload()
    {
        std::unique_ptr<QDesignerFormWindowInterface> fw(m_core->formWindowManager()->createFormWindow(nullptr));
        QVERIFY(fw);
        QVERIFY(fw->setContents(QString::fromUtf8(formFile())));
        auto* w = fw->mainContainer()->findChild<PolyIsoWidget*>(QStringLiteral("view"));
        QVERIFY2(w, "Designer did not create a PolyIsoWidget for the form");
        // Values of polyiso_form.ui as Designer reads them (all three enums included).
        QCOMPARE(w->sliceAxis(), PolyIsoWidget::Axis::Y);
        QCOMPARE(w->colorMap(), PolyIsoWidget::ColorMap::CoolWarm);
        QCOMPARE(w->renderMode(), PolyIsoWidget::RenderMode::PaperMarch);
        QCOMPARE(w->maxSteps(), 10000); // clamped
        QCOMPARE(w->reconstruction(), PolyIsoWidget::Reconstruction::Labels);
        QCOMPARE(w->smoothing(), 2.5);
        QCOMPARE(w->pointMethod(), PolyIsoWidget::PointMethod::Mls);
        QCOMPARE(w->pointBand(), 4.0);
        QCOMPARE(w->pointNeighbours(), 20);
        QCOMPARE(w->debugView(), PolyIsoWidget::DebugView::PyramidTests);

        auto* sheet = qt_extension<QDesignerPropertySheetExtension*>(m_core->extensionManager(), w);
        QVERIFY(sheet);
        const QMetaObject* mo = &PolyIsoWidget::staticMetaObject;
        QStringList editable;
        const QString form = QString::fromUtf8(formFile());
        for (int p = mo->propertyOffset(); p < mo->propertyCount(); ++p) {
            const QMetaProperty mp = mo->property(p);
            const QString name = QString::fromLatin1(mp.name());
            const int i = sheet->indexOf(name);
            QVERIFY2(i >= 0, qPrintable(name + QStringLiteral(" is not in Designer's property sheet")));
            QCOMPARE(sheet->isVisible(i), mp.isWritable());
            if (mp.isWritable() && designerEditable(mp)) {
                editable << name;
                // polyiso_form.ui (read by tst_designer_plugin too) sets every one of them.
                QVERIFY2(form.contains(QStringLiteral("<property name=\"%1\">").arg(name)),
                         qPrintable(name + QStringLiteral(" is missing from polyiso_form.ui")));
            }
        }
        QCOMPARE(editable.size(), 27);
        QVERIFY(w->sparse());
        QCOMPARE(w->isoRange(), QPointF(0.1, 0.3));

        // Edit as the property editor does (out-of-range values clamped by the setters).
        const QList<QPair<const char*, QVariant>> edits = {
            {"isovalue", 0.75},           {"surfaceColor", QColor(1, 2, 3)},   {"surfaceOpacity", 0.9},
            {"sliceEnabled", false},      {"slicePosition", 1.5},              {"sliceOpacity", 0.2},
            {"valueWindow", QPointF(4.0, -2.0)}, {"clipEnabled", false},       {"maxSteps", 0},
            {"gridResolution", 5000},     {"backgroundColor", QColor(5, 6, 7)}, {"progressive", true},
            {"interactiveScale", 0.25},   {"refineDelayMs", 9999}};
        for (const auto& [name, value] : edits) {
            const int i = sheet->indexOf(QLatin1String(name));
            sheet->setProperty(i, value);
            sheet->setChanged(i, true);
        }
        QCOMPARE(w->isovalue(), 0.75);
        QCOMPARE(w->surfaceColor(), QColor(1, 2, 3));
        QCOMPARE(w->slicePosition(), 1.0);
        QCOMPARE(w->valueWindow(), QPointF(-2.0, 4.0));
        QCOMPARE(w->maxSteps(), 1);
        QCOMPARE(w->gridResolution(), 2048);
        QCOMPARE(w->refineDelayMs(), 5000);

        const QString saved = fw->contents();
        QVERIFY(saved.contains(QStringLiteral("<enum>PolyIsoWidget::Y</enum>")));
        QVERIFY(saved.contains(QStringLiteral("<enum>PolyIsoWidget::PaperMarch</enum>")));
        QVERIFY(saved.contains(QStringLiteral("<header location=\"global\">polyiso/polyisowidget.h</header>")));

        QUiLoader loader;
        loader.clearPluginPaths();
        loader.addPluginPath(QStringLiteral(POLYISO_PLUGIN_ROOT "/designer"));
        QByteArray bytes = saved.toUtf8();
        QBuffer buffer(&bytes);
        std::unique_ptr<QWidget> loaded(loader.load(&buffer));
        QVERIFY2(loaded, qPrintable(loader.errorString()));
        auto* back = loaded->findChild<PolyIsoWidget*>(QStringLiteral("view"));
        QVERIFY(back);
        for (const QString& name : editable) {
            const QByteArray n = name.toLatin1();
            QVERIFY2(back->property(n.constData()) == w->property(n.constData()),
                     qPrintable(name + QStringLiteral(": ") + back->property(n.constData()).toString()
                                + QStringLiteral(" after save and load, expected ") + w->property(n.constData()).toString()));
        }

        // uic turns the saved form into code that includes the installed header and creates the widget.
        QTemporaryDir dir;
        QFile ui(dir.filePath(QStringLiteral("form.ui")));
        QVERIFY(ui.open(QIODevice::WriteOnly));
        ui.write(bytes);
        ui.close();
        QProcess uic;
        uic.start(QStringLiteral(POLYISO_UIC), {ui.fileName()});
        QVERIFY(uic.waitForFinished(30000));
        const QString code = QString::fromUtf8(uic.readAllStandardOutput());
        QVERIFY2(uic.exitCode() == 0, qPrintable(QString::fromUtf8(uic.readAllStandardError())));
        QVERIFY(code.contains(QStringLiteral("#include <polyiso/polyisowidget.h>")));
        QVERIFY(code.contains(QStringLiteral("view = new PolyIsoWidget(")));
        QVERIFY(code.contains(QStringLiteral("view->setRenderMode(PolyIsoWidget::PaperMarch);")));
        QVERIFY(code.contains(QStringLiteral("view->setIsovalue(0.750000000000000);")));
    }
};

QTEST_MAIN(TestDesignerEditor)
#include "tst_designer_editor.moc"
