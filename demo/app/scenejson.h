// Scene files: every writable property of a PolyIsoWidget and its camera as JSON.
#pragma once

#include <QJsonObject>
#include <QString>

class QByteArray;
class PolyIsoWidget;

/// A property or enumerator name as Qt's meta-object system looks it up: false for a string
/// that no name can equal (an embedded NUL, which C-string lookups would stop at and so match a
/// shorter name, or a character outside Latin-1, which would become '?').
bool sceneName(const QString& key, QByteArray* out);

/// {"format": "polyiso-scene", "version": 1, "source": ..., "properties": {...}, "camera": {...}}
QJsonObject sceneFromWidget(const PolyIsoWidget* view);
/// Applies "properties" and "camera" (not the source). Unknown keys are ignored; a value of
/// the wrong type is an error naming the property.
bool applySceneProperties(PolyIsoWidget* view, const QJsonObject& scene, QString* error);
