#include "core/camera.h"

#include <algorithm>
#include <cmath>

namespace polyiso {

Ray Camera::rayForPixel(double px, double py, int width, int height) const
{
    const double x = ((px + 0.5) / double(width)) * 2.0 - 1.0;
    const double y = 1.0 - ((py + 0.5) / double(height)) * 2.0;
    const glm::dvec3 f = glm::normalize(target - eye);
    const glm::dvec3 r = glm::normalize(glm::cross(f, up));
    const glm::dvec3 u = glm::cross(r, f);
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
    Camera c;
    c.projection = Projection::Perspective;
    const double el = glm::radians(std::clamp(elevationDeg, -89.9, 89.9));
    const double az = glm::radians(azimuthDeg);
    const double d = distanceDiagonals * box.diagonal();
    c.target = box.center();
    c.eye = c.target + d * glm::dvec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    c.up = glm::dvec3(0.0, 1.0, 0.0);
    c.fovYDeg = fovYDeg;
    return c;
}

} // namespace polyiso
