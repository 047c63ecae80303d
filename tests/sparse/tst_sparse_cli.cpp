// polyiso-render --sparse builds without the dense grid: a thin shell whose dense build is over
// --memory-limit renders sparse (tiles) with the same depths as the dense grid rendered without
// that limit, --sparse-build chooses the method, the GPU budget is enforced during the tiled
// build with a clear message.
#include <QtTest>

#include <QDir>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include "../common/runtool.h"

#include <cmath>
#include <cstring>
#include <vector>

using namespace polyiso::test;

class TstSparseCli : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT)); }

    void overTheMemoryLimitRendersSparse()
    {
        // N = 160: the dense build needs about 66 MiB; the limit is 32 MiB.
        const QStringList base{"analytic:thin-shell", "--grid", "160", "--size", "64x64", "--json", "--frames", "1"};
        const ToolResult d = runRender(base + QStringList{"--dense", "--depth", testOutput("sparse-cli-dense.pfm")});
        if (noGlAllowed(d))
            QSKIP("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1)");
        QVERIFY2(d.code == 0, d.err.constData());
        const QStringList limit{"--memory-limit", QString::number(32 << 20)};
        const ToolResult refused = runRender(base + limit + QStringList{"--dense"});
        QCOMPARE(refused.code, 2);
        QVERIFY2(refused.err.contains("over the memory limit") && refused.err.contains("--sparse"), refused.err.constData());

        const ToolResult s = runRender(base + limit + QStringList{"--sparse", "--depth", testOutput("sparse-cli-tiled.pfm")});
        QVERIFY2(s.code == 0, s.err.constData());
        const QJsonObject j = QJsonDocument::fromJson(s.out).object();
        QCOMPARE(j.value("sparse_build").toString(), QString("tiled"));
        QCOMPARE(j.value("tiles_sampled").toInt(), 27); // 64^3-cell tiles over 160^3 cells
        QCOMPARE(j.value("bricks_total").toInt(), 20 * 20 * 20);
        QVERIFY(!j.contains("coefficient_bytes")); // no dense grid was built
        QVERIFY(j.value("sparse_bytes").toDouble() < 0.3 * j.value("dense_bytes").toDouble());
        const std::vector<float> a = readPfm(testOutput("sparse-cli-dense.pfm"), 64, 64), b = readPfm(testOutput("sparse-cli-tiled.pfm"), 64, 64);
        QVERIFY(!a.empty() && a.size() == b.size());
        int hits = 0;
        const float diag = 2.0f * std::sqrt(3.0f); // the thin shell's domain is [-1, 1]^3
        for (std::size_t i = 0; i < a.size(); ++i) {
            QCOMPARE(std::isfinite(a[i]), std::isfinite(b[i]));
            if (std::isfinite(a[i])) {
                ++hits;
                QVERIFY2(std::abs(a[i] - b[i]) <= 1e-4f * diag, qPrintable(QString::number(std::abs(a[i] - b[i]))));
            }
        }
        QVERIFY(hits > 500);
    }

    void methodAndBudget()
    {
        const QStringList base{"analytic:tangle", "--grid", "48", "--size", "32x32", "--json", "--frames", "1", "--sparse"};
        const ToolResult dense = runRender(base + QStringList{"--sparse-build", "dense"});
        if (noGlAllowed(dense))
            QSKIP("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1)");
        QVERIFY2(dense.code == 0, dense.err.constData());
        const ToolResult tiled = runRender(base + QStringList{"--sparse-build", "tiled"});
        QVERIFY2(tiled.code == 0, tiled.err.constData());
        const QJsonObject jd = QJsonDocument::fromJson(dense.out).object(), jt = QJsonDocument::fromJson(tiled.out).object();
        QCOMPARE(jd.value("sparse_build").toString(), QString("dense"));
        QCOMPARE(jt.value("sparse_build").toString(), QString("tiled"));
        QCOMPARE(jt.value("bricks_stored").toInt(), jd.value("bricks_stored").toInt());
        QCOMPARE(jt.value("hit_pixels").toInt(), jd.value("hit_pixels").toInt());
        // A budget below what the kept bricks need stops the tiled build.
        const qint64 need = qint64(jt.value("sparse_bytes").toDouble());
        const ToolResult tight = runRender(base + QStringList{"--sparse-build", "tiled", "--memory-budget", QString::number(need / 2)});
        QCOMPARE(tight.code, 2);
        QVERIFY2(tight.err.contains("memory budget") && tight.err.contains("bricks"), tight.err.constData());
        // --half: the atlas in half floats, half the coefficient bytes, its error bound reported.
        const ToolResult half = runRender(base + QStringList{"--sparse-build", "tiled", "--half"});
        QVERIFY2(half.code == 0, half.err.constData());
        const QJsonObject jh = QJsonDocument::fromJson(half.out).object();
        QVERIFY(jh.value("half_float").toBool() && !jt.value("half_float").toBool());
        QCOMPARE(2.0 * jh.value("sparse_coefficient_bytes").toDouble(), jt.value("sparse_coefficient_bytes").toDouble());
        QVERIFY(jh.value("gpu_bytes_coefficients").toDouble() < jt.value("gpu_bytes_coefficients").toDouble());
        // The tangle's coefficients stay below 256 on [-3, 3]^3: half's spacing there is at most
        // 1/8, so rounding to nearest errs by at most 1/16.
        QVERIFY(jh.value("half_float_error_bound").toDouble() > 0.0 && jh.value("half_float_error_bound").toDouble() <= 0.0625);
        QVERIFY(std::abs(jh.value("hit_pixels").toInt() - jt.value("hit_pixels").toInt()) <= jt.value("hit_pixels").toInt() / 50);
        const ToolResult bad = runRender(base + QStringList{"--sparse-build", "sometimes"});
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains("--sparse-build"), bad.err.constData());
        const ToolResult noSparse = runRender({"analytic:tangle", "--grid", "8", "--sparse-build", "tiled"});
        QCOMPARE(noSparse.code, 2);
        QVERIFY2(noSparse.err.contains("need --sparse"), noSparse.err.constData());
        const ToolResult halfDense = runRender({"analytic:tangle", "--grid", "8", "--half"});
        QCOMPARE(halfDense.code, 2);
        QVERIFY2(halfDense.err.contains("need --sparse"), halfDense.err.constData());
    }
};

QTEST_GUILESS_MAIN(TstSparseCli)
#include "tst_sparse_cli.moc"
