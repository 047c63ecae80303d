// Smoke test of polyiso-bench-reconstruct --quick: it runs, writes its table and JSON, and the
// numbers say what the reconstructions promise (auto smooths the mask within 2 degrees without a voxel on
// the wrong side, and leaves the smooth float volume exactly as the interpolating spline).
#include <QtTest>

#include "../common/runtool.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>

class TestBenchReconstruct : public QObject {
    Q_OBJECT
private slots:
    void quickRun()
    {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        const auto r = polyiso::test::runTool(QStringLiteral(POLYISO_BENCH_RECONSTRUCT_EXE), {"--quick", "--out", dir.path()}, 170000);
        QVERIFY2(r.code == 0, r.err.constData());
        QVERIFY(r.out.contains("| reconstruction |"));
        QFile f(dir.filePath("reconstruct.json"));
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QJsonArray rows = QJsonDocument::fromJson(f.readAll()).object().value("rows").toArray();
        auto row = [&](const QString& ds, const QString& rc) {
            for (const QJsonValue& v : rows)
                if (v["dataset"].toString().startsWith(ds) && v["reconstruction"].toString() == rc)
                    return v.toObject();
            return QJsonObject();
        };
        const QJsonObject mask = row("sphere", "auto");
        QVERIFY(mask["summary"].toString().startsWith("labels"));
        QVERIFY(mask["normal_mean_deg"].toDouble() <= 2.0);
        QCOMPARE(mask["violations"].toDouble(), 0.0);
        QVERIFY(std::abs(mask["bias_voxels"].toDouble()) <= 0.15);
        QVERIFY(row("sphere", "interpolate")["normal_mean_deg"].toDouble() > 10.0);
        const QJsonObject smooth = row("hydrogen", "auto");
        QVERIFY(smooth["summary"].toString().startsWith("interpolate"));
        QCOMPARE(smooth["changed_rays"].toDouble(), 0.0);
        QCOMPARE(smooth["sample_error_max"].toDouble(), row("hydrogen", "interpolate")["sample_error_max"].toDouble());
    }
};

QTEST_GUILESS_MAIN(TestBenchReconstruct)
#include "tst_bench_reconstruct.moc"
