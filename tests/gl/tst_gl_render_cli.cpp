// polyiso-render's GL path (the default) and its options: --mode, --max-steps, repeated --iso
// with colour and opacity, --slice, --slice-plane, --clip, --frames and the --json additions.
#include <QtTest>

#include <QDir>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include "../common/runtool.h"

#include <cmath>
#include <cstring>
#include <vector>

using namespace polyiso::test;

class TstGlRenderCli : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT)); }

    void glIsTheDefaultAndMatchesReference()
    {
        const QStringList common{"analytic:torus", "--grid", "24", "--size", "64x48", "--json"};
        const ToolResult g = runRender(common + QStringList{"--out", testOutput("cli-gl.png"), "--depth", testOutput("cli-gl.pfm"), "--frames", "3"});
        if (noGlAllowed(g))
            QSKIP("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1)");
        QVERIFY2(g.code == 0, g.err.constData());
        const ToolResult r = runRender(common + QStringList{"--reference", "--depth", testOutput("cli-ref.pfm")});
        QVERIFY2(r.code == 0, r.err.constData());
        const QJsonObject j = QJsonDocument::fromJson(g.out).object();
        QCOMPARE(j.value("renderer").toString(), QStringLiteral("gl"));
        QVERIFY2(j.value("gl_renderer").toString().contains("4.5"), qPrintable(j.value("gl_renderer").toString()));
        QCOMPARE(j.value("mode").toString(), QStringLiteral("exact"));
        QCOMPARE(j.value("frames").toInt(), 3);
        QVERIFY(j.value("frame_ms_median").toDouble() > 0.0);
        QCOMPARE(j.value("gpu_bytes_coefficients").toDouble(), 26.0 * 26 * 26 * 4);
        QCOMPARE(j.value("gpu_bytes_paper_monomials").toDouble(), 24.0 * 24 * 24 * 27 * 4);
        QVERIFY(j.value("gpu_bytes").toDouble() >= j.value("gpu_bytes_coefficients").toDouble() + j.value("gpu_bytes_paper_monomials").toDouble());
        QCOMPARE(QImage(testOutput("cli-gl.png")).size(), QSize(64, 48));
        const std::vector<float> dg = readPfm(testOutput("cli-gl.pfm"), 64, 48), dr = readPfm(testOutput("cli-ref.pfm"), 64, 48);
        QVERIFY(!dg.empty() && !dr.empty());
        int hits = 0, mismatch = 0;
        for (std::size_t i = 0; i < dg.size(); ++i) {
            if (std::isfinite(dg[i]) != std::isfinite(dr[i])) {
                ++mismatch;
                continue;
            }
            if (std::isfinite(dr[i])) {
                ++hits;
                QVERIFY(std::abs(dg[i] - dr[i]) < 1e-3f);
            }
        }
        QVERIFY(hits > 200);
        QVERIFY(mismatch <= 3); // silhouette pixels
        QCOMPARE(j.value("hit_pixels").toInt(), int(std::count_if(dg.begin(), dg.end(), [](float v) { return std::isfinite(v); })));
    }

    void newOptions()
    {
        const ToolResult p = runRender({"analytic:sphere", "--grid", "16", "--size", "32x32", "--json", "--mode", "paper", "--max-steps", "50"});
        if (noGlAllowed(p))
            QSKIP("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1)");
        QVERIFY2(p.code == 0, p.err.constData());
        const QJsonObject jp = QJsonDocument::fromJson(p.out).object();
        QCOMPARE(jp.value("mode").toString(), QStringLiteral("paper"));
        QCOMPARE(jp.value("max_steps").toInt(), 50);
        QVERIFY(jp.value("hit_pixels").toInt() > 50);

        // Fig. 7 in one pass: opaque surface, two transparent ones, a slice, a plane, a clip box.
        const ToolResult f = runRender({"analytic:sphere", "--grid", "16", "--size", "48x48", "--json", "--out", testOutput("cli-fig7.png"),
                                  "--iso", "0.09:#ff8000", "--iso", "0.36:#2080ff:0.3", "--iso", "0.64::0.2", "--slice", "z:0",
                                  "--slice-plane", "1,0,1,0.2", "--clip", "-1,-1,-1,1,1,0.5"});
        QVERIFY2(f.code == 0, f.err.constData());
        const QJsonObject jf = QJsonDocument::fromJson(f.out).object();
        QCOMPARE(jf.value("isovalues").toArray().size(), 3);
        QCOMPARE(jf.value("isovalues").toArray().at(0).toDouble(), 0.09);
        const QImage img(testOutput("cli-fig7.png"));
        QCOMPARE(img.size(), QSize(48, 48));
        // The opaque surface's colour (#ff8000, shaded) dominates the centre: red > green > blue.
        const QColor c = img.pixelColor(24, 24);
        QVERIFY2(c.red() > c.green() && c.green() >= c.blue(), qPrintable(c.name()));
    }

    // --heatmap: the work counters of the Exact frame as an image and as JSON totals.
    void heatmap()
    {
        const QStringList base{"analytic:sphere", "--grid", "16", "--size", "48x48", "--json"};
        const ToolResult h = runRender(base + QStringList{"--heatmap", "cells", "--out", testOutput("cli-heat.png")});
        if (noGlAllowed(h))
            QSKIP("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1)");
        QVERIFY2(h.code == 0, h.err.constData());
        const QJsonObject j = QJsonDocument::fromJson(h.out).object();
        const QJsonObject work = j.value("work").toObject();
        for (const char* k : {"cells", "polys", "roots", "pyramid"})
            QVERIFY2(work.value(QLatin1String(k)).toObject().contains("per_hit_pixel"), k);
        const double cells = work.value("cells").toObject().value("total").toDouble();
        const double polys = work.value("polys").toObject().value("total").toDouble();
        QVERIFY(cells > 0);
        QVERIFY(polys > 0 && polys <= cells); // a polynomial is built only in a visited cell
        QVERIFY(work.value("cells").toObject().value("block_spread").toDouble() >= 1.0);
        // Every pixel that hits the sphere visited a cell: it is not black in the heat map.
        const QImage img(testOutput("cli-heat.png"));
        QCOMPARE(img.size(), QSize(48, 48));
        int worked = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x)
                worked += (img.pixel(x, y) & 0xffffff) != 0;
        QVERIFY2(worked >= j.value("hit_pixels").toInt() && j.value("hit_pixels").toInt() > 100,
                 qPrintable(QStringLiteral("%1 pixels with work, %2 hits").arg(worked).arg(j.value("hit_pixels").toInt())));

        // An isovalue outside the field's range: no cell, no polynomial, a black heat map.
        const ToolResult none = runRender(base + QStringList{"--iso", "100", "--heatmap", "polys:4", "--out", testOutput("cli-heat-none.png")});
        QVERIFY2(none.code == 0, none.err.constData());
        const QJsonObject jn = QJsonDocument::fromJson(none.out).object().value("work").toObject();
        QCOMPARE(jn.value("cells").toObject().value("total").toDouble(), 0.0);
        QCOMPARE(jn.value("polys").toObject().value("total").toDouble(), 0.0);
        const QImage black(testOutput("cli-heat-none.png"));
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x)
                QCOMPARE(black.pixel(x, y) & 0xffffff, 0u);
    }

    // --sparse renders the same picture as the dense grid from fewer GPU bytes, the
    // JSON reports bricks and both runs' bytes and frame times, the budget is enforced.
    void sparseOptions()
    {
        const QStringList base{"analytic:thin-shell", "--grid", "48", "--size", "48x48", "--json"};
        const ToolResult d = runRender(base + QStringList{"--dense", "--depth", testOutput("cli-dense.pfm")});
        if (noGlAllowed(d))
            QSKIP("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1)");
        QVERIFY2(d.code == 0, d.err.constData());
        const ToolResult r = runRender(base + QStringList{"--sparse", "--iso-range", "0:0.001", "--compare-dense", "--depth", testOutput("cli-sparse.pfm")});
        QVERIFY2(r.code == 0, r.err.constData());
        const QJsonObject j = QJsonDocument::fromJson(r.out).object();
        QVERIFY(j.value("sparse").toBool());
        QCOMPARE(j.value("bricks_total").toInt(), 216);
        QVERIFY(j.value("bricks_stored").toInt() > 0 && j.value("bricks_stored").toInt() < 216);
        QCOMPARE(j.value("iso_range").toArray().at(1).toDouble(), 0.001);
        QVERIFY(j.value("gpu_bytes").toDouble() < j.value("dense_gpu_bytes").toDouble());
        QVERIFY(j.value("frame_ms_median").toDouble() > 0.0 && j.value("dense_frame_ms_median").toDouble() > 0.0);
        const std::vector<float> a = readPfm(testOutput("cli-dense.pfm"), 48, 48), b = readPfm(testOutput("cli-sparse.pfm"), 48, 48);
        QVERIFY(!a.empty() && a.size() == b.size());
        int hits = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            QCOMPARE(std::isfinite(a[i]), std::isfinite(b[i]));
            if (std::isfinite(a[i])) {
                ++hits;
                QVERIFY2(std::abs(a[i] - b[i]) <= 1e-4f * 3.47f, qPrintable(QString::number(std::abs(a[i] - b[i]))));
            }
        }
        QVERIFY(hits > 100);
        // --error-target chooses N and reports it with its estimate.
        const ToolResult e = runRender({"analytic:marschner-lobb", "--error-target", "0.02", "--size", "16x16", "--json"});
        QVERIFY2(e.code == 0, e.err.constData());
        const QJsonObject je = QJsonDocument::fromJson(e.out).object();
        QVERIFY(je.value("chosen_n").toInt() > 8 && je.value("error_estimate").toDouble() <= 0.02);
        QCOMPARE(je.value("grid").toArray().at(0).toInt(), je.value("chosen_n").toInt());
        const ToolResult tight = runRender(base + QStringList{"--sparse", "--memory-budget", "10000"});
        QCOMPARE(tight.code, 2);
        QVERIFY2(tight.err.contains("memory budget") && tight.err.contains("of 216 bricks"), tight.err.constData());
    }

    void badOptions_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("needle");
        const QStringList s{"analytic:sphere", "--grid", "8", "--size", "16x16"};
        QTest::newRow("mode") << (s + QStringList{"--mode", "fast"}) << "--mode";
        QTest::newRow("max-steps") << (s + QStringList{"--max-steps", "0"}) << "--max-steps";
        QTest::newRow("iso colour") << (s + QStringList{"--iso", "0.3:#zzzzzz:0.5"}) << "colour";
        QTest::newRow("iso opacity") << (s + QStringList{"--iso", "0.3:#ff0000:1.5"}) << "opacity";
        QTest::newRow("iso parts") << (s + QStringList{"--iso", "0.3:#ff0000:0.5:1"}) << "--iso";
        QTest::newRow("two opaque") << (s + QStringList{"--iso", "0.3", "--iso", "0.4"}) << "opaque";
        QTest::newRow("slice axis") << (s + QStringList{"--slice", "w:0"}) << "--slice";
        QTest::newRow("slice plane") << (s + QStringList{"--slice-plane", "0,0,0,1"}) << "zero";
        QTest::newRow("clip") << (s + QStringList{"--clip", "1,1,1,0,0,0"}) << "--clip";
        QTest::newRow("frames") << (s + QStringList{"--frames", "0"}) << "--frames";
        QTest::newRow("sparse dense") << (s + QStringList{"--sparse", "--dense"}) << "exclude";
        QTest::newRow("iso-range order") << (s + QStringList{"--sparse", "--iso-range", "2:1"}) << "--iso-range";
        QTest::newRow("iso-range form") << (s + QStringList{"--sparse", "--iso-range", "1"}) << "--iso-range";
        QTest::newRow("iso-range dense") << (s + QStringList{"--iso-range", "0:1"}) << "need --sparse";
        QTest::newRow("sparse paper") << (s + QStringList{"--sparse", "--mode", "paper"}) << "--sparse";
        QTest::newRow("error-target range") << (s + QStringList{"--error-target", "2"}) << "--error-target";
        QTest::newRow("error-target grid") << (QStringList{"analytic:sphere", "--grid", "8", "--error-target", "0.1"}) << "excludes --grid";
        QTest::newRow("memory-budget") << (s + QStringList{"--memory-budget", "0"}) << "--memory-budget";
        QTest::newRow("heatmap kind") << (s + QStringList{"--heatmap", "time"}) << "--heatmap";
        QTest::newRow("heatmap max") << (s + QStringList{"--heatmap", "cells:0"}) << "MAX";
        QTest::newRow("heatmap paper") << (s + QStringList{"--heatmap", "cells", "--mode", "paper"}) << "--mode exact";
        QTest::newRow("reference slice") << (s + QStringList{"--reference", "--slice", "x:0"}) << "GL renderer";
        QStringList many = s;
        for (int i = 0; i < 8; ++i)
            many << "--iso" << QStringLiteral("0.%1::0.3").arg(i + 1);
        QTest::newRow("too many") << many << "at most";
    }
    void badOptions()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, needle);
        const ToolResult r = runRender(args);
        QCOMPARE(r.code, 2);
        QVERIFY2(QString::fromUtf8(r.err).contains(needle), r.err.constData());
        QCOMPARE(r.err.count('\n'), 1);
    }
};

QTEST_GUILESS_MAIN(TstGlRenderCli)
#include "tst_gl_render_cli.moc"
