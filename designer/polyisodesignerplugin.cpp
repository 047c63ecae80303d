#include "polyisodesignerplugin.h"

#include <polyiso/polyisowidget.h>

#include <QIcon>
#include <QPainter>
#include <QPixmap>
#include <QRadialGradient>

PolyIsoDesignerPlugin::PolyIsoDesignerPlugin(QObject* parent) : QObject(parent) {}

QString PolyIsoDesignerPlugin::name() const { return QStringLiteral("PolyIsoWidget"); }
QString PolyIsoDesignerPlugin::group() const { return QStringLiteral("PolyIso"); }
QString PolyIsoDesignerPlugin::toolTip() const
{
    return tr("Isosurfaces of smooth 3D fields, ray cast on the GPU");
}
QString PolyIsoDesignerPlugin::whatsThis() const
{
    return tr("PolyIsoWidget renders isosurfaces, slices and transparent nested surfaces of a smooth "
              "field (volume file, OpenVDB grid, expression, scattered points) by GLSL ray casting. "
              "Set the data in code with setSource(), setFunction() or setVolume().");
}
// Angle brackets: Designer then writes <header location="global"> and uic #include <...>.
QString PolyIsoDesignerPlugin::includeFile() const { return QStringLiteral("<polyiso/polyisowidget.h>"); }

QIcon PolyIsoDesignerPlugin::icon() const
{
    // A shaded sphere, drawn here so that the plugin needs no image-format plugin.
    QPixmap pm(32, 32);
    pm.fill(Qt::transparent);
    QPainter p(&pm);
    p.setRenderHint(QPainter::Antialiasing);
    QRadialGradient g(QPointF(12, 11), 16, QPointF(11, 10));
    g.setColorAt(0.0, QColor(255, 226, 190));
    g.setColorAt(0.6, QColor(217, 140, 64));
    g.setColorAt(1.0, QColor(110, 60, 20));
    p.setBrush(g);
    p.setPen(Qt::NoPen);
    p.drawEllipse(QRectF(3, 3, 26, 26));
    return QIcon(pm);
}

bool PolyIsoDesignerPlugin::isContainer() const { return false; }

QWidget* PolyIsoDesignerPlugin::createWidget(QWidget* parent) { return new PolyIsoWidget(parent); }

bool PolyIsoDesignerPlugin::isInitialized() const { return m_initialized; }
void PolyIsoDesignerPlugin::initialize(QDesignerFormEditorInterface*) { m_initialized = true; }

QString PolyIsoDesignerPlugin::domXml() const
{
    return QStringLiteral(R"(<ui language="c++" displayname="PolyIsoWidget">
 <widget class="PolyIsoWidget" name="polyIsoWidget">
  <property name="geometry">
   <rect><x>0</x><y>0</y><width>320</width><height>240</height></rect>
  </property>
  <property name="minimumSize">
   <size><width>64</width><height>64</height></size>
  </property>
 </widget>
 <customwidgets>
  <customwidget>
   <class>PolyIsoWidget</class>
   <extends>QOpenGLWidget</extends>
   <header location="global">polyiso/polyisowidget.h</header>
  </customwidget>
 </customwidgets>
</ui>
)");
}
