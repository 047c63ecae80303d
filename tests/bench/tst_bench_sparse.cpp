// Smoke test of polyiso-bench-sparse: one small case, its JSON and table, and its usage errors.
#include <QtTest>

#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include "../common/runtool.h"

class TstBenchSparse : public QObject {
    Q_OBJECT
private slots:
    void smallCase()
    {
        const QString out = QStringLiteral(POLYISO_TEST_OUT "/bench-sparse");
        QDir(out).removeRecursively();
        const auto r = polyiso::test::runTool(QStringLiteral(POLYISO_BENCH_SPARSE_EXE),
                                              {"--cases", "shell128", "--size", "48", "--frames", "1", "--out", out});
        if (polyiso::test::noGlAllowed(r))
            QSKIP("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1)");
        QVERIFY2(r.code == 0, r.err.constData());
        QFile jf(out + QStringLiteral("/sparse.json"));
        QVERIFY(jf.open(QIODevice::ReadOnly));
        const QJsonObject j = QJsonDocument::fromJson(jf.readAll()).object();
        QCOMPARE(j.value("schema").toString(), QString("polyiso-bench-sparse/1"));
        const QJsonArray rows = j.value("rows").toArray();
        QCOMPARE(rows.size(), 1);
        const QJsonObject row = rows.at(0).toObject();
        QVERIFY2(!row.contains("error"), qPrintable(row.value("error").toString()));
        QCOMPARE(row.value("bricks_total").toInt(), 16 * 16 * 16);
        QVERIFY(row.value("bricks_stored").toInt() > 0 && row.value("bricks_stored").toInt() < 4096);
        // Sparse frames equal dense ones: no pixel hit by one only, depths within float noise.
        QCOMPARE(row.value("mask_mismatch_pixels").toInt(), 0);
        QVERIFY(row.value("depth_diff_max_cells").toDouble() < 1e-2);
        QVERIFY(row.value("sparse_gpu_bytes").toDouble() < 0.5 * row.value("dense_gpu_bytes").toDouble());
        QVERIFY(row.value("frame_ratio_sparse_to_dense").toDouble() > 0.0);
        QVERIFY(row.value("half_float_error_bound").toDouble() > 0.0 && row.value("half_float_error_bound").toDouble() < 1e-3);
        // The half atlas: fewer bytes, and its frame within the error bound of the float one
        // (the thin shell's half error is ~1e-5 of a field that changes by ~1e-2 per cell).
        QVERIFY(row.value("sparse_half_gpu_bytes").toDouble() < row.value("sparse_gpu_bytes").toDouble());
        QVERIFY(row.value("half_mask_mismatch_pixels").toInt() <= 5);
        QVERIFY(row.value("sparse_half_frame_ms_median").toDouble() > 0.0);
        QFile mf(out + QStringLiteral("/sparse.md"));
        QVERIFY(mf.open(QIODevice::ReadOnly));
        QVERIFY(mf.readAll().contains("| thin shell N=128 | 128x128x128 |"));
    }

    void unknownCase()
    {
        const auto r = polyiso::test::runTool(QStringLiteral(POLYISO_BENCH_SPARSE_EXE), {"--cases", "teapot", "--out", QStringLiteral(POLYISO_TEST_OUT "/bench-sparse-bad")});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("unknown case 'teapot'"), r.err.constData());
    }
};

QTEST_GUILESS_MAIN(TstBenchSparse)
#include "tst_bench_sparse.moc"
