// A camera that turns pixels into world-space rays. Shared by the CPU reference tracer and the
// GL renderer (which receives the same matrices), so both cast exactly the same rays.
#pragma once

#include "core/ray.h"
#include "core/types.h"

#include <glm/glm.hpp>

namespace polyiso {

/// The camera's orthonormal frame in world space: `forward` from the eye to the target, `right`
/// = forward x up (normalised), `up` = right x forward. The one basis the CPU tracer, the GL
/// renderer and the widget's input use.
struct CameraBasisWS {
    glm::dvec3 forward;
    glm::dvec3 right;
    glm::dvec3 up;
};

/// Orbit eye position: `distanceWS` from `targetWS` at azimuth about +y from +z and elevation
/// towards +y (degrees, taken as given: callers clamp the elevation away from the poles).
glm::dvec3 orbitEyeWS(const glm::dvec3& targetWS, double azimuthDeg, double elevationDeg, double distanceWS);

struct Camera {
    enum class Projection { Perspective, Orthographic };
    Projection projection = Projection::Perspective;
    glm::dvec3 eye{0.0, 0.0, 5.0};
    glm::dvec3 target{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fovYDeg = 30.0;       ///< perspective: full vertical field of view
    double orthoHalfHeight = 1.0; ///< orthographic: half the view height in world units
    /// Orthographic only: half the view width; <= 0 means from the aspect ratio.
    double orthoHalfWidth = 0.0;

    /// Ray through the centre of pixel (px, py) of a W x H image; py = 0 is the top row.
    /// Perspective rays start at the eye; orthographic rays start on the plane through `eye`.
    /// Directions are unit length, so t is a world-space distance.
    Ray rayForPixel(double px, double py, int width, int height) const;
    /// The view frame (see CameraBasisWS); eye, target and up must not be collinear.
    CameraBasisWS basis() const;
    /// A light direction given in view space (x right, y up, z towards the viewer) in world
    /// space, unit length: what the tracer's and the shader's Blinn-Phong shading use.
    glm::dvec3 lightToWorld(const glm::dvec3& lightDirView) const;

    /// The `--ortho` view of polyiso-render: along -z, covering exactly the x-y extent of the
    /// box, image plane on the box's max-z face.
    static Camera orthoFront(const Box3& box);
    /// Orbit view: azimuth about +y from +z, elevation towards +y (degrees), distance in box
    /// diagonals from the box centre, looking at the centre.
    static Camera orbit(const Box3& box, double azimuthDeg, double elevationDeg, double distanceDiagonals,
                        double fovYDeg = 30.0);
    /// The widget's orbit camera (PolyIsoCamera): the eye at orbitEyeWS(targetWS, ...), up +y;
    /// orthographic views cover the height a perspective view shows at the target.
    static Camera orbitAround(const glm::dvec3& targetWS, double azimuthDeg, double elevationDeg, double distanceWS,
                              double fovYDeg, Projection projection);
};

} // namespace polyiso
