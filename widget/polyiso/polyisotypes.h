// Small value types of PolyIso's public API (Qt types only).
#pragma once

#include <polyiso/polyiso_export.h>

#include <QColor>
#include <QList>
#include <QMetaType>
#include <QVector3D>

/// One extra (usually transparent) isosurface: its value, colour and opacity in [0,1].
struct POLYISO_EXPORT PolyIsoSurface {
    Q_GADGET
    Q_PROPERTY(double value MEMBER value)
    Q_PROPERTY(QColor color MEMBER color)
    Q_PROPERTY(double opacity MEMBER opacity)
public:
    double value = 0.0;
    QColor color = QColor(80, 150, 255);
    double opacity = 0.3;

    bool operator==(const PolyIsoSurface& o) const { return value == o.value && color == o.color && opacity == o.opacity; }
    bool operator!=(const PolyIsoSurface& o) const { return !(*this == o); }
};

/// Result of PolyIsoWidget::pickAt: the first opaque-isosurface hit under a pixel.
struct POLYISO_EXPORT PolyIsoPick {
    Q_GADGET
    Q_PROPERTY(bool hit MEMBER hit)
    Q_PROPERTY(QVector3D position MEMBER position)
    Q_PROPERTY(QVector3D normal MEMBER normal)
    Q_PROPERTY(QVector3D gradient MEMBER gradient)
    Q_PROPERTY(double value MEMBER value)
public:
    bool hit = false;     ///< false: the ray missed the isosurface (other fields are zero)
    QVector3D position;   ///< world space
    QVector3D normal;     ///< unit, towards larger field values
    QVector3D gradient;   ///< world-space gradient of the spline
    double value = 0.0;   ///< spline value at the hit (the isovalue up to root tolerance)
};

Q_DECLARE_METATYPE(PolyIsoSurface)
Q_DECLARE_METATYPE(PolyIsoPick)
