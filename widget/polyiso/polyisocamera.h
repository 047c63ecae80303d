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
    /// Perspective (default) or orthographic projection.
    Q_PROPERTY(Projection projection READ projection WRITE setProjection NOTIFY changed)
    /// Orbit angle about +y in degrees, measured from +z towards +x; any value, wrapped to (-180, 180]. Default 30.
    Q_PROPERTY(double azimuth READ azimuth WRITE setAzimuth NOTIFY changed)
    /// Angle above the x-z plane in degrees, clamped to [-89.9, 89.9]. Default 20.
    Q_PROPERTY(double elevation READ elevation WRITE setElevation NOTIFY changed)
    /// Eye distance from the target in diagonals of the field's domain box, clamped to [0.05, 1000]. Default 1.6.
    Q_PROPERTY(double distance READ distance WRITE setDistance NOTIFY changed)
    /// Vertical field of view in degrees, clamped to [1, 120]; in orthographic projection it sets
    /// the view height the perspective view has at the target. Default 30.
    Q_PROPERTY(double fieldOfView READ fieldOfView WRITE setFieldOfView NOTIFY changed)
    /// World-space point the camera orbits and looks at. (0,0,0) for a new camera; PolyIsoWidget::resetView()
    /// (called for every new domain) sets it to the domain centre.
    Q_PROPERTY(QVector3D target READ target WRITE setTarget NOTIFY changed)
public:
    /// Camera projection.
    enum class Projection {
        Perspective, ///< pinhole camera at the eye
        Orthographic ///< parallel rays along the view direction
    };
    Q_ENUM(Projection)

    /// A camera with the default view. PolyIsoWidget creates and owns its own; see PolyIsoWidget::camera().
    explicit PolyIsoCamera(QObject* parent = nullptr);

    /// Perspective (default) or orthographic.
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
    /// @name Setters

    /// @{

    /// Setter of the property of the same name: clamps (or wraps the azimuth), ignores equal and
    /// non-finite values, otherwise emits changed() once.
    void setProjection(Projection p);
    void setAzimuth(double degrees);
    void setElevation(double degrees);
    void setDistance(double diagonals);
    void setFieldOfView(double degrees);
    void setTarget(const QVector3D& world);
    /// @}
    /// Sets everything at once (one changed() at most).
    void setView(double azimuth, double elevation, double distance, const QVector3D& target);

signals:
    /// Emitted once after any change of the view (the NOTIFY signal of every property).
    void changed();

private:
    Projection m_projection = Projection::Perspective;
    double m_azimuth = 30.0;
    double m_elevation = 20.0;
    double m_distance = 1.6;
    double m_fov = 30.0;
    QVector3D m_target;
};
