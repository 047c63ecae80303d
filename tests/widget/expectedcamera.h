// The core camera a PolyIsoWidget renders with, for the widget tests that compare its frames
// with the CPU reference or a Renderer of their own.
#pragma once

#include <polyiso/polyisowidget.h>

#include "core/camera.h"

/// The core camera the widget uses for its PolyIsoCamera: core's orbit camera (the one the
/// widget calls; its conventions are checked in tst_camera) from the public camera and domain.
inline polyiso::Camera expectedCamera(const PolyIsoWidget& w)
{
    using polyiso::Camera;
    const PolyIsoCamera* c = w.camera();
    const polyiso::Box3 box{glm::dvec3(w.domainMin().x(), w.domainMin().y(), w.domainMin().z()),
                            glm::dvec3(w.domainMax().x(), w.domainMax().y(), w.domainMax().z())};
    const auto projection = c->projection() == PolyIsoCamera::Projection::Orthographic ? Camera::Projection::Orthographic
                                                                                        : Camera::Projection::Perspective;
    return Camera::orbitAround(glm::dvec3(c->target().x(), c->target().y(), c->target().z()), c->azimuth(), c->elevation(),
                               c->distance() * box.diagonal(), c->fieldOfView(), projection);
}
