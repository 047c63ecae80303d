#include "scenejson.h"

#include <polyiso/polyisowidget.h>

#include <QCoreApplication>
#include <QJsonArray>
#include <QMetaProperty>
#include <QPointF>
#include <QVector3D>

bool sceneName(const QString& key, QByteArray* out)
{
    for (const QChar c : key)
        if (c.unicode() == 0 || c.unicode() > 0xff)
            return false;
    *out = key.toLatin1();
    return true;
}

namespace {

QJsonValue toJson(const QVariant& v, const QMetaProperty& p)
{
    if (p.isEnumType())
        return QString::fromLatin1(p.enumerator().valueToKey(v.toInt()));
    const int type = p.metaType().id();
    if (type == QMetaType::QColor)
        return v.value<QColor>().name(QColor::HexArgb);
    if (type == QMetaType::QPointF) {
        const QPointF q = v.toPointF();
        return QJsonArray{q.x(), q.y()};
    }
    if (type == QMetaType::QVector3D) {
        const QVector3D q = v.value<QVector3D>();
        return QJsonArray{q.x(), q.y(), q.z()};
    }
    if (p.metaType() == QMetaType::fromType<QList<PolyIsoSurface>>()) {
        QJsonArray a;
        for (const PolyIsoSurface& s : v.value<QList<PolyIsoSurface>>())
            a.append(QJsonObject{{QStringLiteral("value"), s.value}, {QStringLiteral("color"), s.color.name(QColor::HexArgb)},
                                 {QStringLiteral("opacity"), s.opacity}});
        return a;
    }
    return QJsonValue::fromVariant(v);
}

bool fromJson(const QJsonValue& j, const QMetaProperty& p, QVariant& out)
{
    if (p.isEnumType()) {
        QByteArray key;
        bool ok = false;
        const int value = sceneName(j.toString(), &key) ? p.enumerator().keyToValue(key.constData(), &ok) : -1;
        if (!ok)
            return false;
        out = QVariant(p.metaType(), &value);
        return true;
    }
    const int type = p.metaType().id();
    auto numbers = [&](int n, double* v) {
        const QJsonArray a = j.toArray();
        if (a.size() != n)
            return false;
        for (int i = 0; i < n; ++i) {
            if (!a[i].isDouble())
                return false;
            v[i] = a[i].toDouble();
        }
        return true;
    };
    if (type == QMetaType::QColor) {
        const QColor c = QColor::fromString(j.toString());
        if (!c.isValid())
            return false;
        out = c;
        return true;
    }
    if (type == QMetaType::QPointF) {
        double v[2];
        if (!numbers(2, v))
            return false;
        out = QPointF(v[0], v[1]);
        return true;
    }
    if (type == QMetaType::QVector3D) {
        double v[3];
        if (!numbers(3, v))
            return false;
        out = QVector3D(float(v[0]), float(v[1]), float(v[2]));
        return true;
    }
    if (p.metaType() == QMetaType::fromType<QList<PolyIsoSurface>>()) {
        if (!j.isArray())
            return false;
        QList<PolyIsoSurface> list;
        for (const QJsonValue& e : j.toArray()) {
            const QJsonObject o = e.toObject();
            PolyIsoSurface s;
            s.value = o.value(QStringLiteral("value")).toDouble();
            s.color = QColor::fromString(o.value(QStringLiteral("color")).toString());
            s.opacity = o.value(QStringLiteral("opacity")).toDouble(0.3);
            if (!s.color.isValid() || !o.value(QStringLiteral("value")).isDouble())
                return false;
            list.append(s);
        }
        out = QVariant::fromValue(list);
        return true;
    }
    if (type == QMetaType::Double || type == QMetaType::Int) {
        if (!j.isDouble())
            return false;
        out = type == QMetaType::Int ? QVariant(j.toInt()) : QVariant(j.toDouble());
        return true;
    }
    if (type == QMetaType::LongLong) {
        if (!j.isDouble())
            return false;
        out = QVariant::fromValue(qint64(j.toInteger()));
        return true;
    }
    if (type == QMetaType::Bool) {
        if (!j.isBool())
            return false;
        out = j.toBool();
        return true;
    }
    return false;
}

QJsonObject writable(const QObject* o, const QMetaObject& mo, int from)
{
    QJsonObject props;
    for (int i = from; i < mo.propertyCount(); ++i) {
        const QMetaProperty p = mo.property(i);
        if (!p.isWritable() || !p.isStored())
            continue;
        props.insert(QString::fromLatin1(p.name()), toJson(p.read(o), p));
    }
    return props;
}

bool apply(QObject* o, const QMetaObject& mo, const QJsonObject& props, QString* error)
{
    for (auto it = props.begin(); it != props.end(); ++it) {
        QByteArray name;
        const int idx = sceneName(it.key(), &name) ? mo.indexOfProperty(name.constData()) : -1;
        if (idx < 0)
            continue; // newer or older scene: ignore what we do not know
        const QMetaProperty p = mo.property(idx);
        if (!p.isWritable())
            continue;
        QVariant v;
        if (!fromJson(it.value(), p, v) || !p.write(o, v)) {
            if (error)
                *error = QCoreApplication::translate("Scene", "bad value for property '%1'").arg(it.key());
            return false;
        }
    }
    return true;
}

} // namespace

QJsonObject sceneFromWidget(const PolyIsoWidget* view)
{
    QJsonObject scene;
    scene.insert(QStringLiteral("format"), QStringLiteral("polyiso-scene"));
    scene.insert(QStringLiteral("version"), 1);
    scene.insert(QStringLiteral("source"), view->source());
    const QMetaObject& mo = PolyIsoWidget::staticMetaObject;
    scene.insert(QStringLiteral("properties"), writable(view, mo, mo.propertyOffset()));
    const QMetaObject& cmo = PolyIsoCamera::staticMetaObject;
    scene.insert(QStringLiteral("camera"), writable(view->camera(), cmo, cmo.propertyOffset()));
    return scene;
}

bool applySceneProperties(PolyIsoWidget* view, const QJsonObject& scene, QString* error)
{
    QJsonObject props = scene.value(QStringLiteral("properties")).toObject();
    // Applied before the build by the caller: the grid is built for them.
    for (const char* key : {"gridResolution", "sparse", "isoRange", "memoryBudget", "reconstruction", "smoothing",
                            "pointMethod", "pointBand", "pointTolerance", "pointNeighbours"})
        props.remove(QLatin1String(key));
    return apply(view, PolyIsoWidget::staticMetaObject, props, error)
        && apply(view->camera(), PolyIsoCamera::staticMetaObject, scene.value(QStringLiteral("camera")).toObject(), error);
}
