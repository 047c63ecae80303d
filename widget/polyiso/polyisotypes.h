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
    /// Isovalue in the field's units (see #value).
    Q_PROPERTY(double value MEMBER value)
    /// Colour of the surface (see #color).
    Q_PROPERTY(QColor color MEMBER color)
    /// Opacity in [0,1] (see #opacity).
    Q_PROPERTY(double opacity MEMBER opacity)
public:
    double value = 0.0;                  ///< isovalue, field units (setSurfaces drops non-finite ones)
    QColor color = QColor(80, 150, 255); ///< surface colour (RGB; alpha ignored)
    double opacity = 0.3;                ///< opacity in [0,1] (setSurfaces clamps it)

    /// Exact member-wise equality (PolyIsoWidget::setSurfaces emits only when the list changes).
    bool operator==(const PolyIsoSurface& o) const { return value == o.value && color == o.color && opacity == o.opacity; }
    /// Negation of operator==.
    bool operator!=(const PolyIsoSurface& o) const { return !(*this == o); }
};

/// Result of PolyIsoWidget::pickAt: the first opaque-isosurface hit under a pixel.
struct POLYISO_EXPORT PolyIsoPick {
    Q_GADGET
    /// Whether the ray hit the opaque isosurface (see #hit).
    Q_PROPERTY(bool hit MEMBER hit)
    /// World-space hit point (see #position).
    Q_PROPERTY(QVector3D position MEMBER position)
    /// Unit normal at the hit (see #normal).
    Q_PROPERTY(QVector3D normal MEMBER normal)
    /// World-space gradient at the hit (see #gradient).
    Q_PROPERTY(QVector3D gradient MEMBER gradient)
    /// Spline value at the hit (see #value).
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
