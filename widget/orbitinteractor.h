// Mouse, wheel and key input of PolyIsoWidget turned into PolyIsoCamera changes (the widget's
// event handlers only forward here), and the interaction state that picks the progressive
// low-resolution frames. Private header.
#pragma once

#include "core/camera.h"

#include <QObject>
#include <QPoint>
#include <QTimer>

#include <functional>

class PolyIsoWidget;
class QKeyEvent;
class QMouseEvent;
class QWheelEvent;

namespace polyiso::widget {

class OrbitInteractor : public QObject {
    Q_OBJECT
public:
    /// `view` gives the core camera of the widget's PolyIsoCamera and the domain's diagonal
    /// (world units); both are read on each pan step.
    OrbitInteractor(PolyIsoWidget* widget, std::function<Camera()> view, std::function<double()> domainDiagonal);

    /// True while the user drags (or the application says it interacts) and for refineDelayMs
    /// after: frames may be drawn at the interactive scale.
    bool isInteracting() const { return m_interacting; }
    int refineDelayMs() const { return m_refineDelayMs; }
    void setRefineDelayMs(int ms) { m_refineDelayMs = ms; }
    /// PolyIsoWidget::setInteractive.
    void setApplicationInteractive(bool interactive);

    void mousePress(QMouseEvent* e);
    void mouseMove(QMouseEvent* e);
    /// True if the release ends a click (left button, no drag): the widget picks there.
    bool mouseRelease(QMouseEvent* e);
    void wheel(QWheelEvent* e);
    /// False if the key is not one of the camera keys (the widget passes it on).
    bool keyPress(QKeyEvent* e);

signals:
    /// An interaction began (press, wheel, setApplicationInteractive(true)).
    void interactionStarted();
    /// The interaction ended and the refine delay passed: refine towards full resolution.
    void refine();

private:
    void begin();
    void end();

    PolyIsoWidget* m_widget;
    std::function<Camera()> m_view;
    std::function<double()> m_domainDiagonal;
    bool m_interacting = false; ///< mouse drag or setInteractive(true)
    bool m_appInteractive = false;
    int m_refineDelayMs = 150;
    QTimer m_refineTimer;
    QPoint m_pressPos, m_lastPos;
    Qt::MouseButton m_pressButton = Qt::NoButton;
    bool m_dragged = false;
};

} // namespace polyiso::widget
