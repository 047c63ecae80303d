// PolyIsoWidget::exportMesh: the mesh of the surface on screen written in the
// background, with progress, cancel, and failures that leave no file.
#include <polyiso/polyisowidget.h>

#include <QDir>
#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>

class TestWidgetExport : public QObject {
    Q_OBJECT
private slots:
    void exportWritesTheSurfaceOnScreen()
    {
        PolyIsoWidget w;
        QTemporaryDir dir;
        QSignalSpy finished(&w, &PolyIsoWidget::exportFinished);
        QSignalSpy failed(&w, &PolyIsoWidget::exportFailed);
        QSignalSpy progress(&w, &PolyIsoWidget::exportProgressChanged);
        // Nothing loaded yet.
        QVERIFY(!w.exportMesh(dir.filePath(QStringLiteral("none.ply")), 0.36));
        QCOMPARE(failed.count(), 1);
        failed.clear();

        w.setGridResolution(32);
        QSignalSpy built(&w, &PolyIsoWidget::buildFinished);
        w.setSource(QStringLiteral("analytic:sphere"));
        QVERIFY(built.wait(20000));

        const QString ply = dir.filePath(QStringLiteral("sphere.ply"));
        QVERIFY(w.exportMesh(ply, 0.36));
        QVERIFY(w.isExporting());
        QVERIFY(!w.exportMesh(dir.filePath(QStringLiteral("twice.ply")), 0.36)); // one at a time
        QCOMPARE(failed.count(), 1);
        QVERIFY(finished.wait(20000));
        QCOMPARE(finished.count(), 1);
        QCOMPARE(failed.count(), 1);
        QVERIFY(!w.isExporting());
        QCOMPARE(finished.at(0).at(0).toString(), ply);
        const qint64 vertices = finished.at(0).at(1).toLongLong(), triangles = finished.at(0).at(2).toLongLong();
        QVERIFY(vertices > 1000);
        QCOMPARE(triangles, 2 * vertices - 4); // closed, genus 0
        int last = -1;
        for (const auto& args : progress) {
            QVERIFY(args.at(0).toInt() >= last);
            last = args.at(0).toInt();
        }
        QCOMPARE(last, 100);
        QFile f(ply);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QVERIFY(f.readLine().startsWith("ply"));
        QVERIFY(f.readLine().startsWith("format binary_little_endian"));

        // With a chord tolerance: more vertices, still closed and genus 0; a bad tolerance is refused.
        finished.clear();
        QVERIFY(w.exportMesh(dir.filePath(QStringLiteral("fine.ply")), 0.36, 0.01));
        QVERIFY(finished.wait(20000));
        QVERIFY(finished.at(0).at(1).toLongLong() > vertices);
        QCOMPARE(finished.at(0).at(2).toLongLong(), 2 * finished.at(0).at(1).toLongLong() - 4);
        failed.clear();
        QVERIFY(!w.exportMesh(dir.filePath(QStringLiteral("bad-tolerance.ply")), 0.36, -1.0));
        QCOMPARE(failed.count(), 1);
        QVERIFY(!QFile::exists(dir.filePath(QStringLiteral("bad-tolerance.ply"))));

        // Clipped on screen: the export is cut at the clip box (fewer vertices, an open mesh).
        w.setClipEnabled(true);
        w.setClipMax(QVector3D(0.5f, 1.0f, 1.0f));
        finished.clear();
        QVERIFY(w.exportMesh(dir.filePath(QStringLiteral("half.stl")), 0.36));
        QVERIFY(finished.wait(20000));
        const qint64 half = finished.at(0).at(1).toLongLong();
        QVERIFY(half < vertices && half > vertices / 3);
        QVERIFY(finished.at(0).at(2).toLongLong() != 2 * half - 4);
        w.setClipEnabled(false);

        // An isovalue outside the field: exportFailed with the reason, no file.
        failed.clear();
        const QString bad = dir.filePath(QStringLiteral("bad.obj"));
        QVERIFY(w.exportMesh(bad, 42.0));
        QVERIFY(failed.wait(20000));
        QVERIFY2(failed.at(0).at(0).toString().contains(QStringLiteral("outside")), qPrintable(failed.at(0).at(0).toString()));
        QVERIFY(!QFile::exists(bad));
        // An unwritable path.
        failed.clear();
        QVERIFY(w.exportMesh(dir.filePath(QStringLiteral("no/such/dir/s.ply")), 0.36));
        QVERIFY(failed.wait(20000));
        QVERIFY(failed.at(0).at(0).toString().contains(QStringLiteral("cannot write")));
    }

    void cancelLeavesNoFile()
    {
        PolyIsoWidget w;
        QTemporaryDir dir;
        w.setGridResolution(160);
        QSignalSpy built(&w, &PolyIsoWidget::buildFinished);
        w.setSource(QStringLiteral("analytic:marschner-lobb"));
        QVERIFY(built.wait(60000));
        QSignalSpy finished(&w, &PolyIsoWidget::exportFinished);
        QSignalSpy failed(&w, &PolyIsoWidget::exportFailed);
        const QString path = dir.filePath(QStringLiteral("ml.ply"));
        QVERIFY(w.exportMesh(path, 0.5));
        w.cancelExport();
        QVERIFY(failed.wait(20000));
        QCOMPARE(failed.at(0).at(0).toString(), QStringLiteral("cancelled"));
        QTest::qWait(50);
        QCOMPARE(finished.count(), 0);
        QVERIFY(QDir(dir.path()).entryList(QDir::Files).isEmpty());
        QVERIFY(!w.isExporting());
    }
};

QTEST_MAIN(TestWidgetExport)
#include "tst_widget_export.moc"
