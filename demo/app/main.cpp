// polyiso-demo: explore smooth fields and volumes with PolyIsoWidget.
#include "mainwindow.h"

#include <polyiso/polyisowidget.h>

#include <QApplication>
#include <QCommandLineParser>
#include <QIcon>
#include <QLibraryInfo>
#include <QLocale>
#include <QMessageBox>
#include <QSettings>
#include <QTimer>
#include <QTranslator>

#include <cstdio>

int main(int argc, char** argv)
{
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("PolyIso"));
    QApplication::setApplicationName(QStringLiteral("polyiso-demo"));
    QApplication::setApplicationVersion(QStringLiteral(POLYISO_VERSION));
    QApplication::setWindowIcon(QIcon(QStringLiteral(":/polyiso/icons/polyiso.svg")));

    // Language: the one chosen in Settings > Language, else the system's.
    const QString chosen = QSettings().value(QStringLiteral("language")).toString();
    const QLocale locale = chosen.isEmpty() ? QLocale::system() : QLocale(chosen);
    QTranslator ours, qt;
    if (ours.load(locale, QStringLiteral("polyiso"), QStringLiteral("_"), QStringLiteral(":/i18n")))
        QApplication::installTranslator(&ours);
    if (qt.load(locale, QStringLiteral("qtbase"), QStringLiteral("_"), QLibraryInfo::path(QLibraryInfo::TranslationsPath)))
        QApplication::installTranslator(&qt);

    QCommandLineParser p;
    p.setApplicationDescription(QApplication::translate("main", "Explore isosurfaces of smooth fields and volumes."));
    p.addHelpOption();
    p.addVersionOption();
    p.addPositionalArgument(QStringLiteral("SOURCE"), QApplication::translate("main", "file, analytic:NAME or expr:... (default: the built-in scene)"));
    const QCommandLineOption scene(QStringLiteral("scene"), QApplication::translate("main", "open a scene file"), QStringLiteral("FILE.json"));
    const QCommandLineOption grid(QStringLiteral("grid"), QApplication::translate("main", "cells along the longest axis"), QStringLiteral("N"));
    const QCommandLineOption shot(QStringLiteral("screenshot"), QApplication::translate("main", "save a screenshot once the scene is built, then quit"), QStringLiteral("FILE.png"));
    const QCommandLineOption size(QStringLiteral("size"), QApplication::translate("main", "screenshot size (default 1280x800)"), QStringLiteral("WxH"));
    const QCommandLineOption grabWindow(QStringLiteral("grab-window"), QApplication::translate("main", "save a picture of the whole window once the scene is built, then quit"), QStringLiteral("FILE.png"));
    const QCommandLineOption sparse(QStringLiteral("sparse"), QApplication::translate("main", "keep only the grid bricks the scene needs on the GPU (Exact mode)"));
    const QCommandLineOption dense(QStringLiteral("dense"), QApplication::translate("main", "use the dense grid (the default unless sparse bricks were chosen last time)"));
    const QCommandLineOption isoRange(QStringLiteral("iso-range"), QApplication::translate("main", "isovalue range the sparse grid keeps bricks for"), QStringLiteral("LO:HI"));
    p.addOptions({scene, grid, shot, size, grabWindow, sparse, dense, isoRange});
    p.process(app);
    if (p.isSet(sparse) && p.isSet(dense)) {
        std::fprintf(stderr, "polyiso-demo: %s\n", qPrintable(QApplication::translate("main", "--sparse and --dense exclude each other")));
        return 2;
    }
    QPointF range(0.0, -1.0);
    if (p.isSet(isoRange)) {
        const QStringList v = p.value(isoRange).split(QLatin1Char(':'));
        bool okLo = false, okHi = false;
        if (v.size() == 2)
            range = QPointF(v[0].toDouble(&okLo), v[1].toDouble(&okHi));
        if (!okLo || !okHi || range.x() > range.y()) {
            std::fprintf(stderr, "polyiso-demo: %s\n",
                         qPrintable(QApplication::translate("main", "bad --iso-range '%1' (expected LO:HI with LO <= HI)").arg(p.value(isoRange))));
            return 2;
        }
    }

    // Without a usable OpenGL the window could not draw (and Qt 6.4 crashes showing it): say why.
    if (const QString why = PolyIsoWidget::openGLProblem(); !why.isEmpty()) {
        std::fprintf(stderr, "polyiso-demo: %s\n", qPrintable(why));
        if (!p.isSet(shot) && !p.isSet(grabWindow))
            QMessageBox::critical(nullptr, QApplication::translate("main", "PolyIso"), why);
        return 1;
    }

    MainWindow window;
    const bool scripted = p.isSet(shot) || p.isSet(grabWindow);
    if (scripted)
        window.setRemembersLayout(false); // a scripted run's window must not size the next start
    if (p.isSet(grid))
        window.view()->setGridResolution(p.value(grid).toInt());
    if (p.isSet(sparse) || p.isSet(dense))
        window.view()->setSparse(p.isSet(sparse));
    if (p.isSet(isoRange))
        window.view()->setIsoRange(range);
    window.show();
    if (p.isSet(scene)) {
        QString err;
        if (!window.loadScene(p.value(scene), &err)) {
            std::fprintf(stderr, "polyiso-demo: %s\n", qPrintable(err));
            return 2;
        }
    } else if (!p.positionalArguments().isEmpty()) {
        window.openSource(p.positionalArguments().front());
    } else {
        window.loadDefaultScene();
    }

    if (scripted) {
        // Scripted screenshot (docs, tests): wait for the build, render, save, quit.
        QSize s(1280, 800);
        if (p.isSet(size)) {
            const QStringList wh = p.value(size).split(QLatin1Char('x'));
            s = QSize(wh.value(0).toInt(), wh.value(1).toInt());
        }
        const QString file = p.isSet(shot) ? p.value(shot) : p.value(grabWindow);
        int rc = 1;
        auto save = [&] {
            if (window.view()->isBuilding())
                return; // a scene's properties re-brick a sparse grid: its buildFinished saves
            QString err;
            if (p.isSet(shot)) {
                rc = window.saveScreenshot(file, s, &err) ? 0 : 1;
            } else {
                window.resize(s);
                rc = window.grab().save(file, "PNG") ? 0 : 1;
                if (rc)
                    err = QApplication::translate("main", "cannot write '%1'").arg(file);
            }
            if (rc)
                std::fprintf(stderr, "polyiso-demo: %s\n", qPrintable(err));
            app.quit();
        };
        QObject::connect(window.view(), &PolyIsoWidget::buildFinished, &app, [&] { QTimer::singleShot(0, &app, save); });
        QObject::connect(window.view(), &PolyIsoWidget::buildFailed, &app, [&](const QString& why) {
            std::fprintf(stderr, "polyiso-demo: %s\n", qPrintable(why));
            app.exit(1);
        });
        app.exec();
        return rc;
    }
    return app.exec();
}
