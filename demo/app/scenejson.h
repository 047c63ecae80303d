// Scene files: every writable property of a PolyIsoWidget and its camera as JSON.
#pragma once

#include <QJsonObject>
#include <QString>

class PolyIsoWidget;

/// {"format": "polyiso-scene", "version": 1, "source": ..., "properties": {...}, "camera": {...}}
QJsonObject sceneFromWidget(const PolyIsoWidget* view);
/// Applies "properties" and "camera" (not the source). Unknown keys are ignored; a value of
/// the wrong type is an error naming the property.
bool applySceneProperties(PolyIsoWidget* view, const QJsonObject& scene, QString* error);
