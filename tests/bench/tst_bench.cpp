// polyiso-bench smoke test: a tiny run (sphere, N = 8, 32x32, 2 frames) whose results.json must
// follow docs/bench/schema.md, whose numbers must match answers known without the tool (the
// spline reproduces x^2+y^2+z^2 exactly; PaperMarch holds 27 floats per cell; Exact misses no
// hit of the reference tracer), and whose Markdown and plot must be written. Bad arguments must
// exit with status 2 and a message that names the problem. No timing is asserted.
#include <QDir>
#include <QFile>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMap>
#include <QProcess>
#include <QRegularExpression>
#include <QtTest>

#include "../common/runtool.h"

namespace {

using Run = polyiso::test::ToolText;

Run runBench(const QStringList& args)
{
    return polyiso::test::runToolText(QStringLiteral(POLYISO_BENCH_EXE), args, 150000, polyiso::test::offscreenEnvironment());
}

/// section name -> (key -> type) from the tables of schema.md.
QMap<QString, QMap<QString, QString>> readSchema()
{
    QMap<QString, QMap<QString, QString>> s;
    QFile f(QStringLiteral(POLYISO_BENCH_SCHEMA));
    if (!f.open(QIODevice::ReadOnly))
        return s;
    QString section;
    const QRegularExpression rowRe(QStringLiteral("^\\| `([a-z0-9_]+)` \\| ([a-z|\\\\]+) \\|"));
    for (const QString& line : QString::fromUtf8(f.readAll()).split(QLatin1Char('\n'))) {
        if (line.startsWith(QLatin1String("## ")))
            section = line.mid(3).trimmed();
        const auto m = rowRe.match(line);
        if (m.hasMatch() && !section.isEmpty())
            s[section][m.captured(1)] = m.captured(2).remove(QLatin1Char('\\'));
    }
    return s;
}

bool hasType(const QJsonValue& v, const QString& type)
{
    if (type == QLatin1String("number"))
        return v.isDouble();
    if (type == QLatin1String("string"))
        return v.isString();
    if (type == QLatin1String("array"))
        return v.isArray();
    if (type == QLatin1String("number|null"))
        return v.isDouble() || v.isNull();
    return false;
}

QString checkObject(const QJsonObject& o, const QMap<QString, QString>& keys, const QString& where)
{
    for (auto it = keys.begin(); it != keys.end(); ++it) {
        if (!o.contains(it.key()))
            return where + QStringLiteral(": missing key ") + it.key();
        if (!hasType(o.value(it.key()), it.value()))
            return where + QStringLiteral(": key ") + it.key() + QStringLiteral(" is not of type ") + it.value();
    }
    for (auto it = o.begin(); it != o.end(); ++it)
        if (!keys.contains(it.key()))
            return where + QStringLiteral(": key ") + it.key() + QStringLiteral(" is not documented in schema.md");
    return {};
}

} // namespace

class TestBench : public QObject {
    Q_OBJECT

    QString m_out;
    QJsonObject m_json;

private slots:
    void initTestCase()
    {
        m_out = QStringLiteral(POLYISO_TEST_OUT "/bench-smoke");
        QDir(m_out).removeRecursively();
        const Run r = runBench({QStringLiteral("--datasets"), QStringLiteral("analytic:sphere"), QStringLiteral("--grids"), QStringLiteral("8"),
                                QStringLiteral("--frames"), QStringLiteral("2"), QStringLiteral("--size"), QStringLiteral("32x32"),
                                QStringLiteral("--views"), QStringLiteral("oblique"), QStringLiteral("--iso-sweep"), QStringLiteral("3"),
                                QStringLiteral("--field-samples"), QStringLiteral("20000"), QStringLiteral("--out"), m_out});
        // Like the GL tests: no GL context is a failure unless POLYISO_ALLOW_NO_GL=1 says this
        // machine cannot have one.
        if (r.code == 1 && r.err.contains(QLatin1String("no offscreen GL")) && qgetenv("POLYISO_ALLOW_NO_GL") == "1")
            QSKIP(qPrintable(QStringLiteral("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1): ") + r.err.trimmed()));
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QFile f(m_out + QStringLiteral("/results.json"));
        QVERIFY(f.open(QIODevice::ReadOnly));
        QJsonParseError pe;
        const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &pe);
        QVERIFY2(pe.error == QJsonParseError::NoError, qPrintable(pe.errorString()));
        m_json = doc.object();
    }

    void followsSchema()
    {
        const auto schema = readSchema();
        for (const char* sec : {"machine", "rows", "iso_sweep", "skipped"})
            QVERIFY2(schema.contains(QLatin1String(sec)) && !schema[QLatin1String(sec)].isEmpty(), sec);
        QCOMPARE(m_json.value(QLatin1String("schema")).toString(), QStringLiteral("polyiso-bench/1"));
        QVERIFY(m_json.value(QLatin1String("settings")).isObject());
        QVERIFY(m_json.value(QLatin1String("wall_s")).toDouble() > 0.0);
        QVERIFY(m_json.value(QLatin1String("cpu_s")).toDouble() > 0.0);
        QString e = checkObject(m_json.value(QLatin1String("machine")).toObject(), schema[QStringLiteral("machine")], QStringLiteral("machine"));
        QVERIFY2(e.isEmpty(), qPrintable(e));
        for (const char* sec : {"rows", "iso_sweep", "skipped"}) {
            const QJsonValue v = m_json.value(QLatin1String(sec));
            QVERIFY2(v.isArray(), sec);
            int i = 0;
            for (const QJsonValue& o : v.toArray()) {
                QVERIFY(o.isObject());
                e = checkObject(o.toObject(), schema[QLatin1String(sec)], QStringLiteral("%1[%2]").arg(QLatin1String(sec)).arg(i++));
                QVERIFY2(e.isEmpty(), qPrintable(e));
            }
        }
        QVERIFY(!m_json.value(QLatin1String("machine")).toObject().value(QLatin1String("gl_renderer")).toString().isEmpty());
    }

    void knownAnswers()
    {
        const QJsonArray rows = m_json.value(QLatin1String("rows")).toArray();
        QCOMPARE(rows.size(), 3); // Exact, PaperMarch(100), PaperMarch(200)
        QMap<QString, QJsonObject> byMode;
        for (const QJsonValue& v : rows)
            byMode[v.toObject().value(QLatin1String("mode")).toString()] = v.toObject();
        QVERIFY(byMode.contains(QStringLiteral("Exact")));
        QVERIFY(byMode.contains(QStringLiteral("PaperMarch(100)")));
        QVERIFY(byMode.contains(QStringLiteral("PaperMarch(200)")));
        const QJsonObject ex = byMode[QStringLiteral("Exact")];
        // N = 8 on the cube [-1,1]^3 is 8x8x8 cells.
        QCOMPARE(ex.value(QLatin1String("grid")).toArray(), (QJsonArray{8, 8, 8}));
        QCOMPARE(ex.value(QLatin1String("cells")).toDouble(), 512.0);
        // The sphere (radius 0.6) covers part of the 32x32 frame, not all of it.
        const double refHits = ex.value(QLatin1String("reference_hits")).toDouble();
        QVERIFY2(refHits > 32 * 32 / 20 && refHits < 32 * 32, qPrintable(QString::number(refHits)));
        // Exact finds every hit the reference finds, at float precision.
        QCOMPARE(ex.value(QLatin1String("missed_pixels")).toDouble(), 0.0);
        QVERIFY(ex.value(QLatin1String("depth_error_max_cells")).toDouble() < 1e-3);
        QVERIFY(ex.value(QLatin1String("normal_error_max_deg")).toDouble() < 0.1);
        QVERIFY(ex.value(QLatin1String("max_steps")).isNull());
        // The quadratic B-spline reproduces x^2+y^2+z^2 exactly: the field error is rounding only.
        QVERIFY2(ex.value(QLatin1String("field_error_max")).toDouble() < 1e-12,
                 qPrintable(QString::number(ex.value(QLatin1String("field_error_max")).toDouble())));
        QCOMPARE(ex.value(QLatin1String("field_error_points")).toDouble(), 20000.0);
        // GPU bytes: Exact holds at least the (N+2)^3 float coefficients and 2 floats per cell;
        // PaperMarch exactly 27 floats per cell.
        QVERIFY(ex.value(QLatin1String("gpu_bytes")).toDouble() >= 4.0 * 10 * 10 * 10 + 8.0 * 512);
        for (const char* m : {"PaperMarch(100)", "PaperMarch(200)"}) {
            const QJsonObject p = byMode[QLatin1String(m)];
            QCOMPARE(p.value(QLatin1String("gpu_bytes")).toDouble(), 27.0 * 4.0 * 512.0);
            QCOMPARE(p.value(QLatin1String("gpu_bytes_per_cell")).toDouble(), 108.0);
            QCOMPARE(p.value(QLatin1String("reference_hits")).toDouble(), refHits);
            QVERIFY(p.value(QLatin1String("missed_pixels")).toDouble() <= refHits);
            QCOMPARE(p.value(QLatin1String("frames")).toDouble(), 2.0);
        }
        QCOMPARE(byMode[QStringLiteral("PaperMarch(200)")].value(QLatin1String("max_steps")).toInt(), 200);
        // Isovalue sweep: one entry per mode with the requested count.
        const QJsonArray sweep = m_json.value(QLatin1String("iso_sweep")).toArray();
        QCOMPARE(sweep.size(), 3);
        for (const QJsonValue& v : sweep)
            QCOMPARE(v.toObject().value(QLatin1String("isovalues")).toInt(), 3);
        QVERIFY(m_json.value(QLatin1String("skipped")).toArray().isEmpty());
    }

    void markdownAndPlot()
    {
        QFile md(m_out + QStringLiteral("/results.md"));
        QVERIFY(md.open(QIODevice::ReadOnly));
        const QString text = QString::fromUtf8(md.readAll());
        QVERIFY(text.contains(QLatin1String("## Frame time growth")));
        QVERIFY(text.contains(QLatin1String("## analytic:sphere")));
        QVERIFY(text.contains(QLatin1String("| Exact | ")));
        QVERIFY(text.contains(QLatin1String("](plot.png)")));
        QImage img(m_out + QStringLiteral("/plot.png"));
        QVERIFY(!img.isNull());
        QCOMPARE(img.size(), QSize(1200, 520));
        // Each mode's series is drawn in its colour (Exact first: (0,114,178)).
        int exactPixels = 0;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                exactPixels += img.pixel(x, y) == qRgb(0, 114, 178);
        QVERIFY2(exactPixels > 20, qPrintable(QString::number(exactPixels)));
    }

    // --report-only rebuilds the same tables from results.json alone.
    void reportFromJson()
    {
        QFile md(m_out + QStringLiteral("/results.md"));
        QVERIFY(md.open(QIODevice::ReadOnly));
        const QByteArray before = md.readAll();
        md.close();
        QVERIFY(QFile::remove(m_out + QStringLiteral("/results.md")));
        QVERIFY(QFile::remove(m_out + QStringLiteral("/plot.png")));
        const Run r = runBench({QStringLiteral("--report-only"), QStringLiteral("--out"), m_out});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(md.open(QIODevice::ReadOnly));
        QCOMPARE(md.readAll(), before);
        QVERIFY(!QImage(m_out + QStringLiteral("/plot.png")).isNull());
        const Run bad = runBench({QStringLiteral("--report-only"), QStringLiteral("--out"), QStringLiteral(POLYISO_TEST_OUT "/bench-nothing-here")});
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains(QLatin1String("bench-nothing-here/results.json")), qPrintable(bad.err));
    }

    void interactiveBench()
    {
        // A real widget on the test's display (Xvfb under ctest), a short drag and its refinement.
        const auto interactive = [](const QStringList& extra) {
            return polyiso::test::runToolText(QStringLiteral(POLYISO_BENCH_EXE),
                                              QStringList{QStringLiteral("--interactive"), QStringLiteral("--size"), QStringLiteral("200x120"),
                                                          QStringLiteral("--frames"), QStringLiteral("6"), QStringLiteral("--json")} +
                                                  extra,
                                              150000);
        };
        const Run r = interactive({});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QJsonParseError pe;
        const QJsonObject o = QJsonDocument::fromJson(r.out.toUtf8(), &pe).object();
        QVERIFY2(pe.error == QJsonParseError::NoError, qPrintable(r.out));
        for (const char* key : {"drag_frame_ms_median", "drag_frame_ms_p90", "drag_scale_median", "refine_ms", "full_frame_ms"})
            QVERIFY2(o.value(QLatin1String(key)).toDouble() > 0, key);
        QCOMPARE(o.value(QStringLiteral("frames")).toInt(), 6);
        QCOMPARE(o.value(QStringLiteral("size")).toString(), QStringLiteral("200x120"));
        QVERIFY(o.value(QStringLiteral("drag_frame_ms_p90")).toDouble() >= o.value(QStringLiteral("drag_frame_ms_median")).toDouble());
        QVERIFY(o.value(QStringLiteral("drag_scale_min")).toDouble() >= o.value(QStringLiteral("min_scale")).toDouble());
        QVERIFY(o.value(QStringLiteral("drag_scale_max")).toDouble() <= 1.0);
        const QJsonArray ladder = o.value(QStringLiteral("refine_scales")).toArray();
        QVERIFY(!ladder.isEmpty());
        QCOMPARE(ladder.last().toDouble(), 1.0);
        QVERIFY(o.value(QStringLiteral("refine_ms")).toDouble() >= o.value(QStringLiteral("refine_delay_ms")).toDouble());

        // No budget: every drag frame at exactly interactiveScale.
        const Run fixed = interactive({QStringLiteral("--target-ms"), QStringLiteral("0")});
        QVERIFY2(fixed.code == 0, qPrintable(fixed.err));
        const QJsonObject f = QJsonDocument::fromJson(fixed.out.toUtf8()).object();
        QCOMPARE(f.value(QStringLiteral("drag_scale_min")).toDouble(), f.value(QStringLiteral("min_scale")).toDouble());
        QCOMPARE(f.value(QStringLiteral("drag_scale_max")).toDouble(), f.value(QStringLiteral("min_scale")).toDouble());

        // Without a display: a clear error, not a crash.
        const Run headless = polyiso::test::runToolText(QStringLiteral(POLYISO_BENCH_EXE), {QStringLiteral("--interactive")}, 60000,
                                                        polyiso::test::offscreenEnvironment());
        QCOMPARE(headless.code, 1);
        QVERIFY2(headless.err.contains(QLatin1String("needs a display")), qPrintable(headless.err));
        const Run bad = interactive({QStringLiteral("--frames"), QStringLiteral("1")});
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains(QLatin1String("--frames")), qPrintable(bad.err));
    }

    void badArguments_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("message");
        QTest::newRow("missing file") << QStringList{QStringLiteral("--datasets"), QStringLiteral("/nonexistent/volume.nii.gz")}
                                      << QStringLiteral("/nonexistent/volume.nii.gz");
        QTest::newRow("unknown field") << QStringList{QStringLiteral("--datasets"), QStringLiteral("analytic:nosuch")} << QStringLiteral("nosuch");
        QTest::newRow("grid too small") << QStringList{QStringLiteral("--grids"), QStringLiteral("1")} << QStringLiteral("--grids");
        QTest::newRow("bad mode") << QStringList{QStringLiteral("--modes"), QStringLiteral("exact,paperX")} << QStringLiteral("paperX");
        QTest::newRow("bad view") << QStringList{QStringLiteral("--views"), QStringLiteral("sideways")} << QStringLiteral("sideways");
        QTest::newRow("bad size") << QStringList{QStringLiteral("--size"), QStringLiteral("32")} << QStringLiteral("--size");
    }
    void badArguments()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, message);
        args << QStringLiteral("--out") << QStringLiteral(POLYISO_TEST_OUT "/bench-bad");
        const Run r = runBench(args);
        QCOMPARE(r.code, 2);
        // One line "polyiso-bench: ..." that names the problem.
        const QStringList lines = r.err.split(QLatin1Char('\n'), Qt::SkipEmptyParts);
        QVERIFY2(lines.size() == 1, qPrintable(r.err));
        QVERIFY2(lines[0].startsWith(QLatin1String("polyiso-bench: ")) && lines[0].contains(message), qPrintable(r.err));
    }
};

QTEST_GUILESS_MAIN(TestBench)
#include "tst_bench.moc"
