// A window system that refuses OpenGL. PolyIsoWidget::openGLProblem() is empty with a driver
// (here Mesa's llvmpipe under Xvfb) and names the platform without one: Qt's xcb platform
// without its GLX integration (QT_XCB_GL_INTEGRATION=none), where every context creation fails
// as on a machine without a usable driver. Qt 6.4 crashes when a window holding a QOpenGLWidget
// gets no context, so polyiso-demo asks first: it must print why and exit 1, not crash.
#include <polyiso/polyisowidget.h>

#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

class TestNoGl : public QObject {
    Q_OBJECT

private slots:
    void openGLProblemIsEmptyWithADriver() { QCOMPARE(PolyIsoWidget::openGLProblem(), QString()); }

    void demoSaysWhyWithoutOpenGL_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::newRow("screenshot") << QStringList{QStringLiteral("--screenshot"), QStringLiteral("shot.png")};
        QTest::newRow("window grab") << QStringList{QStringLiteral("--grab-window"), QStringLiteral("shot.png")};
    }
    void demoSaysWhyWithoutOpenGL()
    {
        QFETCH(QStringList, args);
        QTemporaryDir dir;
        QProcess demo;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert(QStringLiteral("QT_QPA_PLATFORM"), QStringLiteral("xcb"));
        env.insert(QStringLiteral("QT_XCB_GL_INTEGRATION"), QStringLiteral("none"));
        demo.setProcessEnvironment(env);
        demo.setWorkingDirectory(dir.path());
        demo.start(QStringLiteral(POLYISO_DEMO_EXE), args);
        QVERIFY(demo.waitForFinished(120000));
        const QString err = QString::fromUtf8(demo.readAllStandardError());
        QCOMPARE(demo.exitStatus(), QProcess::NormalExit); // no crash
        QCOMPARE(demo.exitCode(), 1);
        QVERIFY2(err.contains(QLatin1String("polyiso-demo: OpenGL is not available")) && err.contains(QLatin1String("\"xcb\"")) &&
                     err.contains(QLatin1String("OpenGL 4.5 core")),
                 qPrintable(err));
        QVERIFY(!QFile::exists(dir.filePath(QStringLiteral("shot.png"))));
    }
};

QTEST_MAIN(TestNoGl)
#include "tst_nogl.moc"
