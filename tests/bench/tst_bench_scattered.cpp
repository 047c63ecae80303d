// polyiso-bench-scattered --fidelity smoke test: a quick run (one shape, two methods and the
// unbanded peer, one scan) must write the Markdown and JSON it promises, with every measure in
// its range and the numbers that need no tool to know (rows per shape x noise x method, the
// points sampled, a clean torus fitted by MLS covering most of its true silhouette). Bad
// arguments exit with status 2 and a message naming the problem. No timing is asserted.
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

#include "../common/runtool.h"

namespace {

using Run = polyiso::test::ToolText;

Run runBench(const QStringList& args) { return polyiso::test::runToolText(QStringLiteral(POLYISO_BENCH_SCATTERED_EXE), args, 150000); }

} // namespace

class TestBenchScattered : public QObject {
    Q_OBJECT
private slots:
    void quickFidelityRun()
    {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        const Run r = runBench({QStringLiteral("--fidelity"), QStringLiteral("--quick"), QStringLiteral("--out"), dir.path(),
                                QStringLiteral("--shapes"), QStringLiteral("torus"), QStringLiteral("--methods"),
                                QStringLiteral("mls,poisson"), QStringLiteral("--scan-files"), QStringLiteral("oni.pwn")});
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QFile js(dir.filePath(QStringLiteral("scattered-fidelity.json")));
        QVERIFY(js.open(QIODevice::ReadOnly));
        QJsonParseError perr;
        const QJsonDocument doc = QJsonDocument::fromJson(js.readAll(), &perr);
        QVERIFY2(perr.error == QJsonParseError::NoError, qPrintable(perr.errorString()));
        const QJsonObject root = doc.object();
        QCOMPARE(root.value(QStringLiteral("settings")).toObject().value(QStringLiteral("quick")).toBool(), true);
        const int points = root.value(QStringLiteral("settings")).toObject().value(QStringLiteral("points")).toInt();
        QCOMPARE(points, 3000);
        const QJsonArray rows = root.value(QStringLiteral("rows")).toArray();
        QCOMPARE(rows.size(), 6); // clean and noisy x mls, poisson and poisson with the data band off
        for (const auto& v : rows) {
            const QJsonObject o = v.toObject();
            QVERIFY2(!o.contains(QStringLiteral("error")), qPrintable(o.value(QStringLiteral("error")).toString()));
            QCOMPARE(o.value(QStringLiteral("shape")).toString(), QStringLiteral("torus"));
            QCOMPARE(o.value(QStringLiteral("set")).toString(), QStringLiteral("tune"));
            QCOMPARE(o.value(QStringLiteral("points")).toInt(), points);
            const double iou = o.value(QStringLiteral("iou")).toDouble(-1);
            const double p99 = o.value(QStringLiteral("dist_p99")).toDouble(-1);
            const double far = o.value(QStringLiteral("far_share")).toDouble(-1);
            QVERIFY(iou >= 0.0 && iou <= 1.0);
            QVERIFY(p99 >= 0.0 && p99 <= 2.0);
            QVERIFY(far >= 0.0 && far <= 1.0);
            QVERIFY(o.value(QStringLiteral("hit_pixels")).toInt() > 0);
            QVERIFY(o.value(QStringLiteral("fit_ms")).toDouble() > 0.0);
            QVERIFY(o.value(QStringLiteral("build_ms")).toDouble() > 0.0);
            QVERIFY(!o.value(QStringLiteral("description")).toString().isEmpty());
            // A torus of 3000 exact points: any sound fit covers most of the true silhouette.
            QVERIFY2(iou > 0.8, qPrintable(QString::number(iou)));
        }
        QCOMPARE(rows.at(1).toObject().value(QStringLiteral("method")).toString(), QStringLiteral("poisson"));
        QCOMPARE(rows.at(2).toObject().value(QStringLiteral("method")).toString(), QStringLiteral("poisson (no band)"));
        QCOMPARE(rows.at(2).toObject().value(QStringLiteral("noise")).toDouble(), 0.0);
        QVERIFY(rows.at(3).toObject().value(QStringLiteral("noise")).toDouble() > 0.0);
        const QJsonArray scans = root.value(QStringLiteral("scans")).toArray();
        QCOMPARE(scans.size(), 3);
        for (const auto& v : scans) {
            const QJsonObject o = v.toObject();
            QCOMPARE(o.value(QStringLiteral("file")).toString(), QStringLiteral("oni.pwn"));
            QCOMPARE(o.value(QStringLiteral("points")).toInt(), 1435);
            QVERIFY(o.value(QStringLiteral("spacing_h")).toDouble() > 0.0);
            const double b4 = o.value(QStringLiteral("beyond_4h")).toDouble(-1), b10 = o.value(QStringLiteral("beyond_10h")).toDouble(-1);
            QVERIFY(b4 >= 0.0 && b4 <= 1.0);
            QVERIFY(b10 >= 0.0 && b10 <= b4);
        }
        QFile md(dir.filePath(QStringLiteral("scattered-fidelity.md")));
        QVERIFY(md.open(QIODevice::ReadOnly));
        const QString text = QString::fromUtf8(md.readAll());
        QVERIFY(text.contains(QStringLiteral("| poisson |")));
        QVERIFY(text.contains(QStringLiteral("| oni.pwn | 1435 | mls |")));
        QVERIFY(text.contains(QStringLiteral("Tuning shapes")));
    }

    void badArguments_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("names");
        QTest::newRow("set") << QStringList{QStringLiteral("--fidelity"), QStringLiteral("--set"), QStringLiteral("all-of-them")}
                             << QStringLiteral("--set");
        QTest::newRow("method") << QStringList{QStringLiteral("--fidelity"), QStringLiteral("--methods"), QStringLiteral("mls,bogus")}
                                << QStringLiteral("bogus");
        QTest::newRow("shape") << QStringList{QStringLiteral("--fidelity"), QStringLiteral("--shapes"), QStringLiteral("teapot")}
                               << QStringLiteral("teapot");
        QTest::newRow("points") << QStringList{QStringLiteral("--fidelity"), QStringLiteral("--points"), QStringLiteral("5")}
                                << QStringLiteral("--points");
        QTest::newRow("value missing") << QStringList{QStringLiteral("--fidelity"), QStringLiteral("--grid")} << QStringLiteral("--grid");
        QTest::newRow("unknown") << QStringList{QStringLiteral("--fidelity"), QStringLiteral("--fast")} << QStringLiteral("--fast");
    }
    void badArguments()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, names);
        const Run r = runBench(args);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(names), qPrintable(r.err));
    }
};

QTEST_GUILESS_MAIN(TestBenchScattered)
#include "tst_bench_scattered.moc"
