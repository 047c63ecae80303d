#include "orbitinteractor.h"

#include <polyiso/polyisocamera.h>
#include <polyiso/polyisowidget.h>

#include <QKeyEvent>
#include <QMouseEvent>
#include <QWheelEvent>
#include <QtMath>

#include <algorithm>
#include <cmath>

namespace polyiso::widget {

OrbitInteractor::OrbitInteractor(PolyIsoWidget* widget, std::function<Camera()> view, std::function<double()> domainDiagonal)
    : QObject(widget), m_widget(widget), m_view(std::move(view)), m_domainDiagonal(std::move(domainDiagonal))
{
    m_refineTimer.setSingleShot(true);
    connect(&m_refineTimer, &QTimer::timeout, this, [this] {
        m_interacting = false;
        emit refine();
    });
}

void OrbitInteractor::begin()
{
    m_interacting = true;
    emit interactionStarted();
    m_refineTimer.stop();
}

void OrbitInteractor::end()
{
    if (m_appInteractive)
        return;
    m_refineTimer.start(m_refineDelayMs);
}

void OrbitInteractor::setApplicationInteractive(bool interactive)
{
    m_appInteractive = interactive;
    if (interactive)
        begin();
    else
        end();
}

void OrbitInteractor::mousePress(QMouseEvent* e)
{
    m_pressPos = m_lastPos = e->position().toPoint();
    m_pressButton = e->button();
    m_dragged = false;
    begin();
    e->accept();
}

void OrbitInteractor::mouseMove(QMouseEvent* e)
{
    if (m_pressButton == Qt::NoButton)
        return;
    PolyIsoCamera* camera = m_widget->camera();
    const QPoint p = e->position().toPoint();
    const QPoint delta = p - m_lastPos;
    m_lastPos = p;
    if ((p - m_pressPos).manhattanLength() > 3)
        m_dragged = true;
    const bool pan = m_pressButton == Qt::RightButton || m_pressButton == Qt::MiddleButton || (e->modifiers() & Qt::ShiftModifier);
    if (pan) {
        // Move the target in the view plane: one pixel = the view height at the target / height.
        const double dist = camera->distance() * m_domainDiagonal();
        const double perPixel = 2.0 * dist * std::tan(qDegreesToRadians(camera->fieldOfView()) * 0.5) / std::max(1, m_widget->height());
        const Camera cam = m_view();
        const CameraBasisWS b = cam.basis();
        const glm::dvec3 t = cam.target + perPixel * (-double(delta.x()) * b.right + double(delta.y()) * b.up);
        camera->setTarget(QVector3D(float(t.x), float(t.y), float(t.z)));
    } else {
        camera->setView(camera->azimuth() - 0.4 * delta.x(), camera->elevation() + 0.4 * delta.y(), camera->distance(),
                        camera->target());
    }
    e->accept();
}

bool OrbitInteractor::mouseRelease(QMouseEvent* e)
{
    const bool click = !m_dragged && m_pressButton == Qt::LeftButton;
    m_pressButton = Qt::NoButton;
    end();
    e->accept();
    return click;
}

void OrbitInteractor::wheel(QWheelEvent* e)
{
    const double steps = e->angleDelta().y() / 120.0;
    if (steps != 0.0) {
        begin();
        m_widget->camera()->setDistance(m_widget->camera()->distance() * std::pow(0.9, steps));
        end();
    }
    e->accept();
}

bool OrbitInteractor::keyPress(QKeyEvent* e)
{
    using Axis = PolyIsoWidget::Axis;
    PolyIsoCamera* camera = m_widget->camera();
    const bool shift = e->modifiers() & Qt::ShiftModifier;
    switch (e->key()) {
    case Qt::Key_R: m_widget->resetView(); break;
    case Qt::Key_O:
        camera->setProjection(camera->projection() == PolyIsoCamera::Projection::Perspective ? PolyIsoCamera::Projection::Orthographic
                                                                                           : PolyIsoCamera::Projection::Perspective);
        break;
    case Qt::Key_X: m_widget->viewAlongAxis(Axis::X, !shift); break;
    case Qt::Key_Y: m_widget->viewAlongAxis(Axis::Y, !shift); break;
    case Qt::Key_Z: m_widget->viewAlongAxis(Axis::Z, !shift); break;
    case Qt::Key_Plus:
    case Qt::Key_Equal: camera->setDistance(camera->distance() * 0.9); break;
    case Qt::Key_Minus: camera->setDistance(camera->distance() / 0.9); break;
    case Qt::Key_Left: camera->setAzimuth(camera->azimuth() - 5.0); break;
    case Qt::Key_Right: camera->setAzimuth(camera->azimuth() + 5.0); break;
    case Qt::Key_Up: camera->setElevation(camera->elevation() + 5.0); break;
    case Qt::Key_Down: camera->setElevation(camera->elevation() - 5.0); break;
    case Qt::Key_Escape: m_widget->cancelBuild(); break;
    default: return false;
    }
    e->accept();
    return true;
}

} // namespace polyiso::widget
