// The smallest PolyIso app: a window with the widget, an isovalue slider, and a file from the
// command line (or the built-in hydrogen orbital).
#include <polyiso/polyisowidget.h>

#include <QApplication>
#include <QSlider>
#include <QVBoxLayout>

int main(int argc, char** argv)
{
    QApplication app(argc, argv);
    if (const QString why = PolyIsoWidget::openGLProblem(); !why.isEmpty()) { // no usable OpenGL: say so, do not show
        qCritical("%s", qPrintable(why));
        return 1;
    }
    QWidget window;
    auto* view = new PolyIsoWidget;
    auto* slider = new QSlider(Qt::Horizontal);
    slider->setRange(1, 100);
    QObject::connect(slider, &QSlider::valueChanged, view, [view](int v) {
        const QPointF r = view->valueRange();
        view->setIsovalue(r.x() + (r.y() - r.x()) * v / 100.0);
    });
    QObject::connect(view, &PolyIsoWidget::buildFailed, view, [](const QString& why) { qWarning("%s", qPrintable(why)); });
    auto* layout = new QVBoxLayout(&window);
    layout->addWidget(view, 1);
    layout->addWidget(slider);
    const int shot = int(app.arguments().indexOf(QStringLiteral("--screenshot")));
    if (shot > 0) { // --screenshot FILE: save the first finished frame and quit (the package test)
        const QString file = app.arguments().value(shot + 1);
        QObject::connect(view, &PolyIsoWidget::buildFinished, &app, [view, file] { QCoreApplication::exit(view->grabFramebuffer().save(file) ? 0 : 1); });
        QObject::connect(view, &PolyIsoWidget::buildFailed, &app, [] { QCoreApplication::exit(1); });
    }
    view->setSource(argc > 1 && shot != 1 ? QString::fromLocal8Bit(argv[1]) : QStringLiteral("analytic:hydrogen"));
    window.resize(640, 600);
    window.show();
    return app.exec();
}
