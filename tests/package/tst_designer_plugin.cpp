// The Qt Designer plugin of PolyIsoWidget: what Designer's widget box reads from it, and a .ui
// file containing the widget loaded at run time with QUiLoader through the built plugin
// (tst_designer_editor covers Designer's own form editor, saving and uic).
#include <polyiso/polyisowidget.h>

#include <QtTest>

#include <QFile>
#include <QLabel>
#include <QPluginLoader>
#include <QUiLoader>
#include <QXmlStreamReader>
#include <QtUiPlugin/QDesignerCustomWidgetInterface>

#include <memory>

namespace {

/// QUiLoader that sees only the PolyIso plugin folder of this build.
std::unique_ptr<QUiLoader> pluginLoader()
{
    auto loader = std::make_unique<QUiLoader>();
    loader->clearPluginPaths();
    loader->addPluginPath(QStringLiteral(POLYISO_DESIGNER_PLUGIN_DIR));
    return loader;
}

} // namespace

class TestDesignerPlugin : public QObject {
    Q_OBJECT
private slots:
    // What Designer's widget box shows: name, group, include, icon, and a valid initial XML.
    void pluginInterface()
    {
        QPluginLoader pl(QStringLiteral(POLYISO_DESIGNER_PLUGIN_FILE));
        QVERIFY2(pl.load(), qPrintable(pl.errorString()));
        QCOMPARE(pl.metaData().value(QStringLiteral("IID")).toString(),
                 QStringLiteral("org.qt-project.Qt.QDesignerCustomWidgetInterface"));
        auto* iface = qobject_cast<QDesignerCustomWidgetInterface*>(pl.instance());
        QVERIFY2(iface, "the plugin does not implement QDesignerCustomWidgetInterface");
        QCOMPARE(iface->name(), QStringLiteral("PolyIsoWidget"));
        QCOMPARE(iface->group(), QStringLiteral("PolyIso"));
        QCOMPARE(iface->includeFile(), QStringLiteral("<polyiso/polyisowidget.h>"));
        QVERIFY(!iface->isContainer());
        QVERIFY(!iface->toolTip().isEmpty());
        QVERIFY(!iface->whatsThis().isEmpty());
        QVERIFY(!iface->icon().isNull());
        QVERIFY(!iface->icon().pixmap(QSize(16, 16)).isNull());
        QVERIFY(!iface->isInitialized());
        iface->initialize(nullptr);
        QVERIFY(iface->isInitialized());

        // The widget box drops exactly this XML into a form.
        QXmlStreamReader xml(iface->domXml());
        QString widgetClass, header, headerLocation, extends;
        QSize geometry;
        while (!xml.atEnd()) {
            if (xml.readNext() != QXmlStreamReader::StartElement)
                continue;
            if (xml.name() == QLatin1String("widget") && widgetClass.isEmpty())
                widgetClass = xml.attributes().value(QLatin1String("class")).toString();
            else if (xml.name() == QLatin1String("header")) {
                headerLocation = xml.attributes().value(QLatin1String("location")).toString();
                header = xml.readElementText();
            } else if (xml.name() == QLatin1String("extends"))
                extends = xml.readElementText();
            else if (xml.name() == QLatin1String("width"))
                geometry.setWidth(xml.readElementText().toInt());
            else if (xml.name() == QLatin1String("height"))
                geometry.setHeight(xml.readElementText().toInt());
        }
        QVERIFY2(!xml.hasError(), qPrintable(xml.errorString()));
        QCOMPARE(widgetClass, QStringLiteral("PolyIsoWidget"));
        QCOMPARE(header, QStringLiteral("polyiso/polyisowidget.h"));
        QCOMPARE(headerLocation, QStringLiteral("global"));
        QCOMPARE(extends, QStringLiteral("QOpenGLWidget"));
        QVERIFY(geometry.width() >= 64 && geometry.height() >= 64);

        std::unique_ptr<QWidget> w(iface->createWidget(nullptr));
        QVERIFY(qobject_cast<PolyIsoWidget*>(w.get()));
    }

    // A .ui file with PolyIsoWidget: QUiLoader creates the real widget through the plugin and
    // every property set in the file arrives (through the setters: out-of-range values clamped).
    void loadUiFile()
    {
        auto loader = pluginLoader();
        QVERIFY2(loader->availableWidgets().contains(QStringLiteral("PolyIsoWidget")),
                 "QUiLoader does not see PolyIsoWidget through the plugin");
        QFile file(QStringLiteral(POLYISO_PACKAGE_TEST_DIR "/polyiso_form.ui"));
        QVERIFY2(file.open(QIODevice::ReadOnly), qPrintable(file.fileName()));
        std::unique_ptr<QWidget> form(loader->load(&file));
        QVERIFY2(form, qPrintable(loader->errorString()));
        QVERIFY(loader->errorString().isEmpty());
        auto* w = form->findChild<PolyIsoWidget*>(QStringLiteral("view"));
        QVERIFY2(w, "the form has no PolyIsoWidget named 'view' (the plugin did not create it)");
        QCOMPARE(form->findChild<QLabel*>(QStringLiteral("title"))->text(), QStringLiteral("Field"));

        QCOMPARE(w->isovalue(), 0.125);
        QCOMPARE(w->surfaceColor(), QColor(20, 200, 90));
        QCOMPARE(w->surfaceOpacity(), 0.4);
        QCOMPARE(w->sliceEnabled(), true);
        QCOMPARE(w->sliceAxis(), PolyIsoWidget::Axis::Y);
        QCOMPARE(w->slicePosition(), 0.25);
        QCOMPARE(w->sliceOpacity(), 0.7);
        QCOMPARE(w->colorMap(), PolyIsoWidget::ColorMap::CoolWarm);
        QCOMPARE(w->valueWindow(), QPointF(-1.5, 2.5));
        QCOMPARE(w->clipEnabled(), true);
        QCOMPARE(w->renderMode(), PolyIsoWidget::RenderMode::PaperMarch);
        QCOMPARE(w->maxSteps(), 10000);          // 20000 in the file, clamped to [1, 10000]
        QCOMPARE(w->gridResolution(), 48);
        QCOMPARE(w->backgroundColor(), QColor(250, 240, 230));
        QCOMPARE(w->progressive(), false);
        QCOMPARE(w->interactiveScale(), 0.1);    // 0.01 in the file, clamped to [0.1, 1]
        QCOMPARE(w->refineDelayMs(), 400);
        QCOMPARE(w->targetFrameMs(), 33.0);
        QCOMPARE(w->debugView(), PolyIsoWidget::DebugView::PyramidTests);
        QCOMPARE(w->minimumSize(), QSize(64, 64));
        // No data in a .ui file: nothing is built until the application sets a source.
        QVERIFY(!w->isBuilding());
        QVERIFY(w->source().isEmpty());
    }
};

QTEST_MAIN(TestDesignerPlugin)
#include "tst_designer_plugin.moc"
