// polyiso-render as a user runs it: bad arguments exit 2 with one line, good runs write what
// they promise (JSON, PNG, PFM depth matching the analytic sphere).
#include <QtTest>

#include <QDir>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include "../common/runtool.h"

#include <cmath>
#include <cstring>

namespace {
using Result = polyiso::test::ToolResult;
Result runTool(const QStringList& args) { return polyiso::test::runTool(QStringLiteral(POLYISO_RENDER_EXE), args); }
} // namespace

class TestRenderCli : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT)); }

    void badInputExitsTwoWithOneLine_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("mentions");
        QTest::newRow("unknown analytic") << QStringList{"analytic:teapot"} << "teapot";
        QTest::newRow("grid 0") << QStringList{"analytic:sphere", "--grid", "0"} << "--grid";
        QTest::newRow("grid negative") << QStringList{"analytic:sphere", "--grid", "-5"} << "--grid";
        QTest::newRow("grid absurd") << QStringList{"analytic:sphere", "--grid", "1000000"} << "--grid";
        QTest::newRow("grid over cell limit") << QStringList{"analytic:sphere", "--grid", "4000"} << "limit";
        QTest::newRow("grid over memory") << QStringList{"analytic:sphere", "--grid", "256", "--memory-limit", "1000000"} << "memory";
        QTest::newRow("bad size") << QStringList{"analytic:sphere", "--size", "12by7"} << "--size";
        QTest::newRow("zero size") << QStringList{"analytic:sphere", "--size", "0x10"} << "--size";
        QTest::newRow("bad iso") << QStringList{"analytic:sphere", "--iso", "nan"} << "--iso";
        QTest::newRow("no input") << QStringList{} << "INPUT";
        QTest::newRow("unknown option") << QStringList{"analytic:sphere", "--frobnicate"} << "frobnicate";
        QTest::newRow("bad camera") << QStringList{"analytic:sphere", "--camera", "1,2"} << "--camera";
        QTest::newRow("field error on nothing") << QStringList{"nofile.xyz123", "--field-error"} << "nofile.xyz123";
        QTest::newRow("missing volume") << QStringList{"/nonexistent/head.nii.gz", "--info"} << "head.nii.gz";
        QTest::newRow("bad raw layout") << QStringList{POLYISO_TEST_DATA "/volumes/skull_2.9.inr", "--raw", "12x3:float"} << "raw layout";
        QTest::newRow("bad method") << QStringList{POLYISO_TEST_DATA "/points/sphere_20k_normal.xyz", "--method", "magic"} << "magic";
        QTest::newRow("bad reconstruction") << QStringList{"analytic:sphere", "--reconstruct", "blur"} << "blur";
        QTest::newRow("bad smoothing") << QStringList{"analytic:sphere", "--reconstruct", "smooth:-2"} << "smooth:-2";
        QTest::newRow("label of a source") << QStringList{"analytic:sphere", "--label", "3"} << "label";
        QTest::newRow("bad expr box") << QStringList{"expr:x+y", "--expr-box", "1,1,1,0,0,0"} << "--expr-box";
    }
    void badInputExitsTwoWithOneLine()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, mentions);
        const Result r = runTool(args);
        QCOMPARE(r.code, 2);
        const QByteArray err = r.err.trimmed();
        QVERIFY2(!err.isEmpty() && !err.contains('\n'), err.constData());
        QVERIFY2(err.contains(mentions.toUtf8()), err.constData());
    }

    /// A mask file: --json and --info say that auto smoothed it as a label map, and why;
    /// --reconstruct interpolate keeps it as it is; --label 7 picks the one label.
    void reconstructionOfAMaskFile()
    {
        const QString path = QStringLiteral(POLYISO_TEST_OUT "/cli_mask.nrrd");
        {
            QFile f(path);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 20 20 20\nspacings: 1 1 1\nencoding: raw\n\n");
            QByteArray data;
            for (int k = 0; k < 20; ++k)
                for (int j = 0; j < 20; ++j)
                    for (int i = 0; i < 20; ++i) {
                        const double r = std::sqrt((i - 9.6) * (i - 9.6) + (j - 10.1) * (j - 10.1) + (k - 9.8) * (k - 9.8));
                        data.append(char(r < 4.0 ? 7 : r < 7.0 ? 3 : 0));
                    }
            f.write(data);
        }
        auto recon = [&](const QStringList& extra) {
            const Result r = runTool(QStringList{path, "--reference", "--size", "32x32", "--json"} + extra);
            if (r.code != 0)
                qWarning("%s", r.err.constData());
            return QJsonDocument::fromJson(r.out.trimmed().split('\n').last()).object().value("reconstruction").toObject();
        };
        const QJsonObject a = recon({});
        QCOMPARE(a.value("requested").toString(), QString("auto"));
        QCOMPARE(a.value("used").toString(), QString("labels"));
        QVERIFY(a.value("reason").toString().contains("label map"));
        QCOMPARE(a.value("levels").toArray().size(), 3);
        const QJsonObject i = recon({"--reconstruct", "interpolate"});
        QCOMPARE(i.value("used").toString(), QString("interpolate"));
        const QJsonObject s = recon({"--reconstruct", "smooth:2"});
        QCOMPARE(s.value("used").toString(), QString("smooth"));
        QCOMPARE(s.value("smoothing").toDouble(), 2.0);
        const QJsonObject l = recon({"--label", "7"});
        QCOMPARE(l.value("label").toDouble(), 7.0);
        QCOMPARE(l.value("used").toString(), QString("labels"));
        const Result missing = runTool({path, "--label", "5", "--reference", "--size", "8x8"});
        QCOMPARE(missing.code, 2);
        QVERIFY2(missing.err.contains("label 5") && missing.err.contains("0, 3, 7"), missing.err.constData());
        const Result info = runTool({path, "--info"});
        QCOMPARE(info.code, 0);
        QVERIFY2(info.out.contains("reconstruction: labels (3 values"), info.out.constData());
    }

    void jsonPngAndDepth()
    {
        const QString png = QStringLiteral(POLYISO_TEST_OUT "/cli_sphere.png");
        const QString pfm = QStringLiteral(POLYISO_TEST_OUT "/cli_sphere.pfm");
        QFile::remove(png);
        QFile::remove(pfm);
        const Result r = runTool({"analytic:sphere", "--reference", "--grid", "16", "--size", "48x32", "--ortho", "--out", png,
                                  "--depth", pfm, "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject j = QJsonDocument::fromJson(r.out).object();
        QCOMPARE(j.value("renderer").toString(), QStringLiteral("reference"));
        QCOMPARE(j.value("grid").toArray().at(0).toInt(), 16);
        QCOMPARE(j.value("coefficient_bytes").toDouble(), 18.0 * 18 * 18 * 4);
        QCOMPARE(j.value("isovalues").toArray().at(0).toDouble(), 0.36);
        QVERIFY(j.value("build_ms").toDouble() >= 0.0);
        QVERIFY(j.contains("render_ms"));
        const QImage img(png);
        QCOMPARE(img.size(), QSize(48, 32));
        // PFM: bottom-up rows; compare the depth at every pixel with the analytic sphere.
        QFile f(pfm);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readLine(), QByteArray("Pf\n"));
        QCOMPARE(f.readLine(), QByteArray("48 32\n"));
        QCOMPARE(f.readLine(), QByteArray("-1.0\n"));
        const QByteArray data = f.readAll();
        QCOMPARE(data.size(), 48 * 32 * 4);
        int hits = 0;
        for (int row = 0; row < 32; ++row)
            for (int i = 0; i < 48; ++i) {
                float d;
                std::memcpy(&d, data.constData() + (row * 48 + i) * 4, 4);
                const double x = -1.0 + (i + 0.5) / 48 * 2.0, y = -1.0 + (row + 0.5) / 32 * 2.0; // row 0 = bottom
                const double q = 0.36 - x * x - y * y;
                QCOMPARE(std::isfinite(d), q > 0);
                if (q > 0) {
                    ++hits;
                    QVERIFY(std::abs(double(d) - (1.0 - std::sqrt(q))) < 1e-5);
                }
            }
        QCOMPARE(j.value("hit_pixels").toInt(), hits);
    }

    void fileInputsAndInfo()
    {
        // --info on a real CT header: the NRRD's own dimensions and spacing.
        const Result info = runTool({POLYISO_TEST_DATA "/volumes/skull_2.9.nhdr", "--info"});
        QCOMPARE(info.code, 0);
        QVERIFY2(info.out.contains("64 x 64 x 64"), info.out.constData());
        QVERIFY2(info.out.contains("3.94305 x 3.94305 x 3.65079"), info.out.constData());
        // The same volume read as raw through --raw (256-byte INRIMAGE header skipped) renders
        // the same hit pixels as the NRRD header describes it.
        const QStringList common{"--reference", "--iso", "2.9", "--size", "40x40", "--ortho", "--json"};
        const Result nrrd = runTool(QStringList{POLYISO_TEST_DATA "/volumes/skull_2.9.nhdr"} + common);
        const Result raw = runTool(QStringList{POLYISO_TEST_DATA "/volumes/skull_2.9.inr", "--raw",
                                               "64x64x64:float:le:spacing=3.94305,3.94305,3.65079:offset=256"} + common);
        QCOMPARE(nrrd.code, 0);
        QCOMPARE(raw.code, 0);
        const int hits = QJsonDocument::fromJson(nrrd.out).object().value("hit_pixels").toInt();
        QVERIFY(hits > 200);
        QCOMPARE(QJsonDocument::fromJson(raw.out).object().value("hit_pixels").toInt(), hits);
        // A point set goes through the scattered-data interpolants.
        const Result pts = runTool({POLYISO_TEST_DATA "/points/sphere_20k_normal.xyz", "--reference", "--grid", "24", "--size",
                                    "32x32", "--ortho", "--json"});
        QCOMPARE(pts.code, 0);
        QVERIFY(QJsonDocument::fromJson(pts.out).object().value("hit_pixels").toInt() > 100);
    }

    void fieldErrorTable()
    {
        const Result r = runTool({"analytic:sphere", "--field-error", "--grid", "12", "--samples", "20000", "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject j = QJsonDocument::fromJson(r.out).object();
        // The sphere field is quadratic: reproduced to rounding error.
        QVERIFY(j.value("field_error_max").toDouble() < 1e-12);
        const Result m = runTool({"analytic:marschner-lobb", "--field-error", "--grid", "16", "--samples", "20000", "--json"});
        QCOMPARE(m.code, 0);
        const double ml = QJsonDocument::fromJson(m.out).object().value("field_error_max").toDouble();
        QVERIFY(ml > 1e-3 && ml < 1.0); // Marschner-Lobb is badly under-resolved at N=16
    }

    void exportMesh()
    {
        // --export-mesh renders nothing (no GL context): the mesh on the spline and its numbers.
        const QString ply = QStringLiteral(POLYISO_TEST_OUT "/cli-sphere.ply");
        QFile::remove(ply);
        const Result r = runTool({"analytic:sphere", "--grid", "24", "--export-mesh", ply, "--json"});
        QCOMPARE(r.code, 0);
        const QJsonObject m = QJsonDocument::fromJson(r.out).object().value("mesh").toObject();
        QVERIFY(m.value("vertices").toDouble() > 500);
        QCOMPARE(m.value("triangles").toDouble(), 2 * m.value("vertices").toDouble() - 4); // a closed genus-0 mesh
        QVERIFY(m.value("max_residual_rel").toDouble() < 1e-6);
        QCOMPARE(m.value("inside").toString(), QStringLiteral("below"));
        QVERIFY(m.value("export_ms").toDouble() > 0.0);
        QVERIFY(QFile(ply).size() > 1000);
        // Cut at the clip box; OBJ and STL by extension.
        const QString obj = QStringLiteral(POLYISO_TEST_OUT "/cli-half.obj");
        QCOMPARE(runTool({"analytic:sphere", "--grid", "16", "--clip", "-1,-1,-1,0,1,1", "--export-mesh", obj}).code, 0);
        QVERIFY(QFile(obj).size() > 1000);
        // Bad requests: one line, exit 2, no file.
        const QString bad = QStringLiteral(POLYISO_TEST_OUT "/cli-bad.stl");
        QFile::remove(bad);
        const Result outside = runTool({"analytic:sphere", "--grid", "8", "--iso", "9", "--export-mesh", bad});
        QCOMPARE(outside.code, 2);
        QVERIFY2(outside.err.contains("outside"), outside.err.constData());
        const Result empty = runTool({"analytic:sphere", "--grid", "8", "--clip", "0.8,0.8,0.8,1,1,1", "--export-mesh", bad});
        QCOMPARE(empty.code, 2);
        QVERIFY2(empty.err.contains("empty"), empty.err.constData());
        const Result unwritable = runTool({"analytic:sphere", "--grid", "8", "--export-mesh", "/nonexistent-dir/s.stl"});
        QCOMPARE(unwritable.code, 2);
        QVERIFY2(unwritable.err.contains("cannot write"), unwritable.err.constData());
        QVERIFY(!QFile::exists(bad));
        QCOMPARE(runTool({"analytic:sphere", "--export-mesh", "s.vtk"}).code, 2);
        QCOMPARE(runTool({"analytic:sphere", "--export-mesh", bad, "--reference"}).code, 2);
        QCOMPARE(runTool({"analytic:sphere", "--mesh-refine", "2"}).code, 2);
        QCOMPARE(runTool({"analytic:sphere", "--mesh-tolerance", "0.01"}).code, 2);
        QCOMPARE(runTool({"analytic:sphere", "--export-mesh", ply, "--mesh-tolerance", "-1"}).code, 2);
        QCOMPARE(runTool({"analytic:sphere", "--export-mesh", ply, "--mesh-tolerance", "0cells"}).code, 2);
        // Chord refinement: a tolerance in grid cells (2 / 24 world units each here), the sphere
        // stays closed and genus 0 with more vertices.
        const Result c = runTool({"analytic:sphere", "--grid", "24", "--export-mesh", ply, "--mesh-tolerance", "0.01cells", "--json"});
        QCOMPARE(c.code, 0);
        const QJsonObject cm = QJsonDocument::fromJson(c.out).object().value("mesh").toObject();
        const QJsonObject chords = cm.value("chords").toObject();
        QVERIFY2(std::abs(chords.value("tolerance").toDouble() - 0.01 * 2.0 / 24.0) < 1e-12, c.out.constData());
        QVERIFY(chords.value("split_edges").toDouble() > 0);
        QVERIFY(chords.value("converged").toBool());
        QCOMPARE(cm.value("vertices").toDouble(), m.value("vertices").toDouble() + chords.value("split_edges").toDouble());
        QCOMPARE(cm.value("triangles").toDouble(), 2 * cm.value("vertices").toDouble() - 4);
        QVERIFY(cm.value("max_residual_rel").toDouble() < 1e-6);
    }
};

QTEST_GUILESS_MAIN(TestRenderCli)
#include "tst_render_cli.moc"
