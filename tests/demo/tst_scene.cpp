// Scene files (demo/app/scenejson): the checks of fuzz/scenecheck.h (an object applies or says
// why; what applied is finite and writes a scene that reads back the same) on hand-made scenes
// whose answers are known, and on every input fuzz_scene kept (tests/demo/fuzz-regressions).
#include "scenecheck.h"
#include "scenejson.h"

#include <polyiso/polyisowidget.h>

#include <QDirIterator>
#include <QFile>
#include <QJsonArray>
#include <QtTest>

class TestScene : public QObject {
    Q_OBJECT

    /// JSON written with ' for " (easier to read in C++ strings).
    static QByteArray js(const char* json) { return QByteArray(json).replace('\'', '"'); }
    static QJsonObject parse(const char* json) { return QJsonDocument::fromJson(js(json)).object(); }

private slots:
    void defaultSceneRoundTrips()
    {
        QFile f(QStringLiteral(POLYISO_DEFAULT_SCENE));
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QByteArray bytes = f.readAll();
        QCOMPARE(polyiso::scenecheck::check(bytes), QString());
        PolyIsoWidget w;
        QString error;
        QVERIFY2(applySceneProperties(&w, QJsonDocument::fromJson(bytes).object(), &error), qPrintable(error));
        QCOMPARE(w.isovalue(), 0.05);
        QCOMPARE(w.sliceAxis(), PolyIsoWidget::Axis::Y);
        QCOMPARE(w.surfaces().size(), 1);
        QCOMPARE(w.surfaces().front().opacity, 0.25);
        QCOMPARE(w.camera()->azimuth(), 35.0);
        QCOMPARE(w.camera()->distance(), 1.3);
    }

    void wrongTypesNameTheProperty_data()
    {
        QTest::addColumn<QByteArray>("json");
        QTest::addColumn<QString>("property");
        QTest::newRow("string for a number") << js("{'properties': {'isovalue': 'high'}}") << "isovalue";
        QTest::newRow("unknown enum key") << js("{'properties': {'renderMode': 'Fastest'}}") << "renderMode";
        QTest::newRow("bad colour") << js("{'properties': {'surfaceColor': '#zzzzzz'}}") << "surfaceColor";
        QTest::newRow("two numbers for a vector") << js("{'properties': {'clipMin': [0, 1]}}") << "clipMin";
        QTest::newRow("surface without a value") << js("{'properties': {'surfaces': [{'color': '#ffffff'}]}}") << "surfaces";
        QTest::newRow("number for a bool") << js("{'properties': {'sliceEnabled': 1}}") << "sliceEnabled";
        QTest::newRow("camera: string distance") << js("{'camera': {'distance': 'far'}}") << "distance";
    }
    void wrongTypesNameTheProperty()
    {
        QFETCH(QByteArray, json);
        QFETCH(QString, property);
        PolyIsoWidget w;
        const double iso = w.isovalue();
        QString error;
        QVERIFY(!applySceneProperties(&w, QJsonDocument::fromJson(json).object(), &error));
        QVERIFY2(error.contains(QLatin1Char('\'') + property + QLatin1Char('\'')), qPrintable(error));
        QCOMPARE(w.isovalue(), iso);
        QCOMPARE(polyiso::scenecheck::check(json), QString());
    }

    void unknownKeysAndBuildPropertiesAreLeftAlone()
    {
        PolyIsoWidget w;
        const int resolution = w.gridResolution();
        QString error;
        // gridResolution and the other build properties are the caller's (MainWindow applies them
        // before the build); keys of another version are ignored.
        QVERIFY2(applySceneProperties(&w,
                                      parse("{'properties': {'gridResolution': 7, 'futureKey': [1, 2], 'isovalue': 0.25},"
                                            " 'camera': {'roll': 3}}"),
                                      &error),
                 qPrintable(error));
        QCOMPARE(w.gridResolution(), resolution);
        QCOMPARE(w.isovalue(), 0.25);
    }

    /// A key or enumerator with an embedded NUL or a character outside Latin-1 names nothing: Qt's
    /// C-string lookups stop at the NUL (or see '?'), so "gridResolution\u0000c" had matched
    /// gridResolution, which the caller applies before the build: the widget took 64 and the
    /// scene it wrote read back as 0 (a fuzz_scene find, kept in fuzz-regressions).
    void keysWithNulOrWideCharactersNameNothing()
    {
        PolyIsoWidget w;
        const int resolution = w.gridResolution();
        const double opacity = w.surfaceOpacity();
        QString error;
        QVERIFY2(applySceneProperties(&w,
                                      parse("{'properties': {'gridResolution\\u0000c': 64, 'surfaceOpacity\\u0000': 0.5,"
                                            " 'surfaceOpacit\\u0179': 0.25, 'isovalue': 0.125}}"),
                                      &error),
                 qPrintable(error));
        QCOMPARE(w.gridResolution(), resolution);
        QCOMPARE(w.surfaceOpacity(), opacity);
        QCOMPARE(w.isovalue(), 0.125);
        // An enumerator that only matches up to a NUL is a bad value, named.
        QVERIFY(!applySceneProperties(&w, parse("{'properties': {'sliceAxis': 'Y\\u0000Z'}}"), &error));
        QVERIFY2(error.contains(QLatin1String("sliceAxis")), qPrintable(error));
        QVERIFY(!applySceneProperties(&w, parse("{'properties': {'sliceAxis': '\\u0179'}}"), &error));
    }

    /// Values outside a property's range are clamped by its setter, and the clamped state is
    /// what the written scene holds and reads back.
    void outOfRangeValuesClampAndRoundTrip()
    {
        const QByteArray json = js("{'properties': {'surfaceOpacity': 7, 'sliceOpacity': -3, 'slicePosition': 1e300,"
                                   " 'interactiveScale': 1e-300, 'targetFrameMs': 1e308, 'maxSteps': -5,"
                                   " 'clipMin': [-1e30, 0.5, 2], 'clipMax': [0.25, 1e30, -2]},"
                                   " 'camera': {'distance': -4, 'elevation': 1000, 'fieldOfView': 0}}");
        QCOMPARE(polyiso::scenecheck::check(json), QString());
        PolyIsoWidget w;
        QString error;
        QVERIFY2(applySceneProperties(&w, QJsonDocument::fromJson(json).object(), &error), qPrintable(error));
        QVERIFY(w.surfaceOpacity() >= 0.0 && w.surfaceOpacity() <= 1.0);
        QVERIFY(w.sliceOpacity() >= 0.0 && w.sliceOpacity() <= 1.0);
        QVERIFY(w.slicePosition() >= 0.0 && w.slicePosition() <= 1.0);
        QVERIFY(w.targetFrameMs() <= 10000.0);
        QVERIFY(w.maxSteps() > 0);
        QVERIFY(w.camera()->distance() > 0.0);
        QVERIFY(w.camera()->elevation() >= -90.0 && w.camera()->elevation() <= 90.0);
        QVERIFY(w.camera()->fieldOfView() > 0.0);
    }

    void notAnObjectIsNotAScene()
    {
        for (const char* bytes : {"", "[1, 2]", "\"scene\"", "{\"properties\": ", "\xff\xfe{}"})
            QCOMPARE(polyiso::scenecheck::check(QByteArray(bytes)), QString());
    }

    void fuzzRegressionInputs()
    {
        int n = 0;
        QDirIterator it(QStringLiteral(POLYISO_SCENE_REGRESSIONS), QDir::Files);
        while (it.hasNext()) {
            QFile f(it.next());
            if (f.fileName().endsWith(QLatin1String(".md")))
                continue;
            QVERIFY(f.open(QIODevice::ReadOnly));
            const QString problem = polyiso::scenecheck::check(f.readAll());
            QVERIFY2(problem.isEmpty(), qPrintable(f.fileName() + QStringLiteral(": ") + problem));
            ++n;
        }
        qInfo("%d scene fuzz regression inputs", n);
    }
};

QTEST_MAIN(TestScene)
#include "tst_scene.moc"
