#include <polyiso/polyisocamera.h>

#include <QtMath>

#include <algorithm>
#include <cmath>

namespace {
double wrapDegrees(double a)
{
    a = std::fmod(a, 360.0);
    if (a > 180.0)
        a -= 360.0;
    if (a <= -180.0)
        a += 360.0;
    return a;
}
} // namespace

PolyIsoCamera::PolyIsoCamera(QObject* parent) : QObject(parent) {}

void PolyIsoCamera::setProjection(Projection p)
{
    if (p == m_projection)
        return;
    m_projection = p;
    emit changed();
}

void PolyIsoCamera::setAzimuth(double degrees)
{
    if (!std::isfinite(degrees))
        return;
    const double a = wrapDegrees(degrees);
    if (qFuzzyCompare(1.0 + a, 1.0 + m_azimuth))
        return;
    m_azimuth = a;
    emit changed();
}

void PolyIsoCamera::setElevation(double degrees)
{
    if (!std::isfinite(degrees))
        return;
    const double e = std::clamp(degrees, -89.9, 89.9);
    if (qFuzzyCompare(1.0 + e, 1.0 + m_elevation))
        return;
    m_elevation = e;
    emit changed();
}

void PolyIsoCamera::setDistance(double diagonals)
{
    if (!std::isfinite(diagonals))
        return;
    const double d = std::clamp(diagonals, 0.05, 1000.0);
    if (qFuzzyCompare(d, m_distance))
        return;
    m_distance = d;
    emit changed();
}

void PolyIsoCamera::setFieldOfView(double degrees)
{
    if (!std::isfinite(degrees))
        return;
    const double f = std::clamp(degrees, 1.0, 120.0);
    if (qFuzzyCompare(f, m_fov))
        return;
    m_fov = f;
    emit changed();
}

void PolyIsoCamera::setTarget(const QVector3D& world)
{
    if (world == m_target || !std::isfinite(world.x()) || !std::isfinite(world.y()) || !std::isfinite(world.z()))
        return;
    m_target = world;
    emit changed();
}

void PolyIsoCamera::setView(double azimuth, double elevation, double distance, const QVector3D& target)
{
    const double a0 = m_azimuth, e0 = m_elevation, d0 = m_distance;
    const QVector3D t0 = m_target;
    const bool wasBlocked = blockSignals(true);
    setAzimuth(azimuth);
    setElevation(elevation);
    setDistance(distance);
    setTarget(target);
    blockSignals(wasBlocked);
    if (a0 != m_azimuth || e0 != m_elevation || d0 != m_distance || t0 != m_target)
        emit changed();
}
