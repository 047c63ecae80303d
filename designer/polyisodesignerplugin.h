// Qt Designer plugin for PolyIsoWidget (also what QUiLoader uses to create it from a .ui file).
#pragma once

#include <QObject>
#include <QtUiPlugin/QDesignerCustomWidgetInterface>

/// Describes PolyIsoWidget to Designer: widget box entry, icon, include file and the initial
/// XML of a new instance. Designer builds the property editor from the widget's meta-object,
/// so every Q_PROPERTY with a WRITE accessor and a type Designer edits (numbers, bool, enums,
/// QColor, QPointF, QString) is editable. Thread: GUI thread (Designer and QUiLoader call it there).
class PolyIsoDesignerPlugin : public QObject, public QDesignerCustomWidgetInterface {
    Q_OBJECT
    Q_PLUGIN_METADATA(IID "org.qt-project.Qt.QDesignerCustomWidgetInterface")
    Q_INTERFACES(QDesignerCustomWidgetInterface)
public:
    explicit PolyIsoDesignerPlugin(QObject* parent = nullptr);

    QString name() const override;
    QString group() const override;
    QString toolTip() const override;
    QString whatsThis() const override;
    QString includeFile() const override;
    QIcon icon() const override;
    bool isContainer() const override;
    QWidget* createWidget(QWidget* parent) override;
    bool isInitialized() const override;
    void initialize(QDesignerFormEditorInterface* core) override;
    QString domXml() const override;

private:
    bool m_initialized = false;
};
