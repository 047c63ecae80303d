#include "core/camera.h"

#include <algorithm>
#include <cmath>

namespace polyiso {

glm::dvec3 orbitEyeWS(const glm::dvec3& targetWS, double azimuthDeg, double elevationDeg, double distanceWS)
{
    const double el = glm::radians(elevationDeg);
    const double az = glm::radians(azimuthDeg);
    return targetWS + distanceWS * glm::dvec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
}

CameraBasisWS Camera::basis() const
{
    CameraBasisWS b;
    b.forward = glm::normalize(target - eye);
    b.right = glm::normalize(glm::cross(b.forward, up));
    b.up = glm::cross(b.right, b.forward);
    return b;
}

glm::dvec3 Camera::lightToWorld(const glm::dvec3& lightDirView) const
{
    const CameraBasisWS b = basis();
    return glm::normalize(lightDirView.x * b.right + lightDirView.y * b.up - lightDirView.z * b.forward);
}

Ray Camera::rayForPixel(double px, double py, int width, int height) const
{
    const double x = ((px + 0.5) / double(width)) * 2.0 - 1.0;
    const double y = 1.0 - ((py + 0.5) / double(height)) * 2.0;
    const CameraBasisWS b = basis();
    const glm::dvec3& f = b.forward;
    const glm::dvec3& r = b.right;
    const glm::dvec3& u = b.up;
    const double aspect = double(width) / double(height);
    Ray ray;
    if (projection == Projection::Perspective) {
        const double th = std::tan(glm::radians(fovYDeg) * 0.5);
        ray.origin = eye;
        ray.dir = glm::normalize(f + (x * th * aspect) * r + (y * th) * u);
    } else {
        const double hh = orthoHalfHeight;
        const double hw = orthoHalfWidth > 0.0 ? orthoHalfWidth : hh * aspect;
        ray.origin = eye + (x * hw) * r + (y * hh) * u;
        ray.dir = f;
    }
    return ray;
}

Camera Camera::orthoFront(const Box3& box)
{
    Camera c;
    c.projection = Projection::Orthographic;
    const glm::dvec3 ctr = box.center();
    c.eye = glm::dvec3(ctr.x, ctr.y, box.hi.z);
    c.target = c.eye - glm::dvec3(0.0, 0.0, 1.0);
    c.up = glm::dvec3(0.0, 1.0, 0.0);
    c.orthoHalfHeight = 0.5 * box.extent().y;
    c.orthoHalfWidth = 0.5 * box.extent().x;
    return c;
}

Camera Camera::orbit(const Box3& box, double azimuthDeg, double elevationDeg, double distanceDiagonals, double fovYDeg)
{
    return orbitAround(box.center(), azimuthDeg, std::clamp(elevationDeg, -89.9, 89.9), distanceDiagonals * box.diagonal(),
                       fovYDeg, Projection::Perspective);
}

Camera Camera::orbitAround(const glm::dvec3& targetWS, double azimuthDeg, double elevationDeg, double distanceWS,
                           double fovYDeg, Projection projection)
{
    Camera c;
    c.projection = projection;
    c.target = targetWS;
    c.eye = orbitEyeWS(targetWS, azimuthDeg, elevationDeg, distanceWS);
    c.up = glm::dvec3(0.0, 1.0, 0.0);
    c.fovYDeg = fovYDeg;
    if (projection == Projection::Orthographic)
        c.orthoHalfHeight = distanceWS * std::tan(glm::radians(fovYDeg) * 0.5);
    return c;
}

} // namespace polyiso
