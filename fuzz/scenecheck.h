// What a scene file (demo/app/scenejson) must do with any bytes, checked by fuzz_scene and, on
// the inputs it kept, by tests/demo/tst_scene: bytes that are not a JSON object are not a scene;
// an object either applies to a fresh PolyIsoWidget or gives an error that says why; once it
// applies, every number the widget and its camera hold is finite, and the scene written from
// that widget applies to a second fresh widget and writes back the very same JSON (what a user
// saves is what they load).
#pragma once

#include "scenejson.h"

#include <polyiso/polyisowidget.h>

#include <QJsonDocument>
#include <QJsonObject>
#include <QMetaProperty>
#include <QPointF>
#include <QVector3D>

#include <cmath>

namespace polyiso::scenecheck {

/// The first writable number property of `o` that is not finite, or "".
inline QString nonFinite(const QObject* o)
{
    const QMetaObject* mo = o->metaObject();
    for (int i = mo->propertyOffset(); i < mo->propertyCount(); ++i) {
        const QMetaProperty p = mo->property(i);
        const QVariant v = p.read(o);
        bool finite = true;
        switch (p.metaType().id()) {
        case QMetaType::Double:
            finite = std::isfinite(v.toDouble());
            break;
        case QMetaType::QPointF:
            finite = std::isfinite(v.toPointF().x()) && std::isfinite(v.toPointF().y());
            break;
        case QMetaType::QVector3D: {
            const QVector3D q = v.value<QVector3D>();
            finite = std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z());
            break;
        }
        default:
            break;
        }
        if (!finite)
            return QString::fromLatin1(p.name());
    }
    return {};
}

/// The keys of `a` and `b` (one level down in "properties" and "camera") whose values differ.
inline QString differences(const QJsonObject& a, const QJsonObject& b)
{
    QStringList out;
    for (const char* part : {"properties", "camera"}) {
        const QJsonObject pa = a.value(QLatin1String(part)).toObject(), pb = b.value(QLatin1String(part)).toObject();
        QStringList keys = pa.keys() + pb.keys();
        keys.removeDuplicates();
        for (const QString& k : keys)
            if (pa.value(k) != pb.value(k))
                out << QStringLiteral("%1.%2: %3 then %4")
                           .arg(QLatin1String(part), k,
                                QString::fromUtf8(QJsonDocument(QJsonObject{{k, pa.value(k)}}).toJson(QJsonDocument::Compact)),
                                QString::fromUtf8(QJsonDocument(QJsonObject{{k, pb.value(k)}}).toJson(QJsonDocument::Compact)));
    }
    return out.join(QStringLiteral("; "));
}

/// "" when `bytes` behave as the header says; otherwise what went wrong.
inline QString check(const QByteArray& bytes)
{
    const QJsonDocument doc = QJsonDocument::fromJson(bytes);
    if (!doc.isObject())
        return {};
    PolyIsoWidget first;
    QString error;
    if (!applySceneProperties(&first, doc.object(), &error))
        return error.isEmpty() ? QStringLiteral("a scene was refused without a message") : QString();
    for (const QObject* o : {static_cast<const QObject*>(&first), static_cast<const QObject*>(first.camera())})
        if (const QString p = nonFinite(o); !p.isEmpty())
            return QStringLiteral("property %1 is not finite after the scene applied").arg(p);
    const QJsonObject written = sceneFromWidget(&first);
    PolyIsoWidget second;
    if (!applySceneProperties(&second, written, &error))
        return QStringLiteral("the scene written from the widget does not apply: ") + error;
    const QJsonObject again = sceneFromWidget(&second);
    if (again != written)
        return QStringLiteral("the scene written from the widget reads back differently: ") + differences(written, again);
    return {};
}

} // namespace polyiso::scenecheck
