// The orbit camera of PolyIsoWidget, as a property object users can read, set and animate.
#pragma once

#include <polyiso/polyiso_export.h>

#include <QObject>
#include <QVector3D>

/// An orbit camera around `target`: azimuth about +y measured from +z, elevation towards +y,
/// distance in diagonals of the field's domain box. All setters clamp, ignore equal values and
/// emit changed() once. Thread: GUI thread only.
class POLYISO_EXPORT PolyIsoCamera : public QObject {
    Q_OBJECT
    Q_PROPERTY(Projection projection READ projection WRITE setProjection NOTIFY changed)
    Q_PROPERTY(double azimuth READ azimuth WRITE setAzimuth NOTIFY changed)
    Q_PROPERTY(double elevation READ elevation WRITE setElevation NOTIFY changed)
    Q_PROPERTY(double distance READ distance WRITE setDistance NOTIFY changed)
    Q_PROPERTY(double fieldOfView READ fieldOfView WRITE setFieldOfView NOTIFY changed)
    Q_PROPERTY(QVector3D target READ target WRITE setTarget NOTIFY changed)
public:
    enum class Projection { Perspective, Orthographic };
    Q_ENUM(Projection)

    explicit PolyIsoCamera(QObject* parent = nullptr);

    Projection projection() const { return m_projection; }
    /// Degrees, any value (wrapped to (-180, 180]). Default 30.
    double azimuth() const { return m_azimuth; }
    /// Degrees, clamped to [-89.9, 89.9]. Default 20.
    double elevation() const { return m_elevation; }
    /// Eye distance from the target in domain diagonals, clamped to [0.05, 1000]. Default 1.6.
    double distance() const { return m_distance; }
    /// Vertical field of view in degrees, clamped to [1, 120]. In orthographic projection the
    /// view height is the one the perspective view has at the target. Default 30.
    double fieldOfView() const { return m_fov; }
    /// World-space point the camera orbits and looks at. Default: the domain centre.
    QVector3D target() const { return m_target; }

public slots:
    void setProjection(Projection p);
    void setAzimuth(double degrees);
    void setElevation(double degrees);
    void setDistance(double diagonals);
    void setFieldOfView(double degrees);
    void setTarget(const QVector3D& world);
    /// Sets everything at once (one changed() at most).
    void setView(double azimuth, double elevation, double distance, const QVector3D& target);

signals:
    void changed();

private:
    Projection m_projection = Projection::Perspective;
    double m_azimuth = 30.0;
    double m_elevation = 20.0;
    double m_distance = 1.6;
    double m_fov = 30.0;
    QVector3D m_target;
};
