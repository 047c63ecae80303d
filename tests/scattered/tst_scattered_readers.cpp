// Point-file readers: text, CSV and PLY (ascii, binary little/big endian), a corpus of bad
// inputs that must give clear errors, and a fuzz loop over mutated and truncated files.
#include "scattered/ply.h"
#include "scattered/pointset.h"
#include "scattered/scattered.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cstring>
#include <random>

using namespace polyiso;
using polyiso::test::addColumns;
using polyiso::test::addRows;

namespace {

PointSet sampleValues()
{
    PointSet s;
    s.kind = PointSet::Kind::Values;
    s.source = "sample";
    for (int i = 0; i < 7; ++i) {
        s.positions.emplace_back(0.1 * i, -0.25 * i + 1.0 / 3.0, 1e-7 * i * i);
        s.values.push_back(std::pow(-1.5, i));
    }
    return s;
}

PointSet sampleOriented()
{
    PointSet s;
    s.kind = PointSet::Kind::Oriented;
    s.source = "sample";
    for (int i = 0; i < 5; ++i) {
        const double a = 0.7 * i;
        s.positions.emplace_back(std::cos(a), std::sin(a), 0.5 * i);
        s.normals.emplace_back(std::cos(a), std::sin(a), 0.0);
    }
    return s;
}

void appendBytes(std::string& out, const void* p, std::size_t n, bool bigEndian)
{
    std::string b(static_cast<const char*>(p), n);
    if (bigEndian)
        std::reverse(b.begin(), b.end()); // the machines we run on are little-endian
    out += b;
}

template <class T>
void put(std::string& out, T v, bool bigEndian = false)
{
    appendBytes(out, &v, sizeof v, bigEndian);
}

// A binary PLY with a face element (lists) before the vertices, float positions, uchar
// colours and a float scalar "temperature".
std::string mixedBinaryPly(bool bigEndian)
{
    std::string s = std::string("ply\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian")
        + " 1.0\ncomment mixed types\nelement face 2\nproperty list uchar int vertex_indices\n"
          "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
          "property uchar green\nproperty uchar blue\nproperty float temperature\nend_header\n";
    put<std::uint8_t>(s, 3);
    for (int i : {0, 1, 2})
        put<std::int32_t>(s, i, bigEndian);
    put<std::uint8_t>(s, 4);
    for (int i : {0, 1, 2, 0})
        put<std::int32_t>(s, i, bigEndian);
    const float v[3][4] = {{0.5f, 1.5f, -2.0f, 10.0f}, {1.0f, 0.0f, 0.25f, 20.0f}, {-3.0f, 2.0f, 1.0f, 30.0f}};
    for (const auto& r : v) {
        put<float>(s, r[0], bigEndian);
        put<float>(s, r[1], bigEndian);
        put<float>(s, r[2], bigEndian);
        put<std::uint8_t>(s, 200);
        put<std::uint8_t>(s, 100);
        put<std::uint8_t>(s, 50);
        put<float>(s, r[3], bigEndian);
    }
    return s;
}

} // namespace

class TestScatteredReaders : public QObject {
    Q_OBJECT
private slots:
    void scatteredPaths()
    {
        QVERIFY(isScatteredPath("a/b/points.xyz"));
        QVERIFY(isScatteredPath("C:\\data\\cube.PWN"));
        QVERIFY(isScatteredPath("scan.ply"));
        QVERIFY(isScatteredPath("sph.csv"));
        QVERIFY(isScatteredPath("samples.txt"));
        QVERIFY(isScatteredPath("x.pts"));
        QVERIFY(!isScatteredPath("brain.nii.gz"));
        QVERIFY(!isScatteredPath("grid.vdb"));
        QVERIFY(!isScatteredPath("dir.xyz/file"));
        QVERIFY(!isScatteredPath("noext"));
    }

    void textValues()
    {
        const PointSet s = parsePointText("# x y z value\n\n1 2 3 4.5\n  -1e-3\t+2 3.25 -7 # trailing\n0,0,0,1\n", "v.txt");
        QCOMPARE(s.kind, PointSet::Kind::Values);
        QCOMPARE(s.size(), std::size_t(3));
        QCOMPARE(s.positions[1], glm::dvec3(-1e-3, 2, 3.25));
        QCOMPARE(s.values[1], -7.0);
        QCOMPARE(s.values[2], 1.0);
    }

    void textOrientedWithCount()
    {
        const PointSet s = parsePointText("2\n0 0 0 0 0 1\n1 0 0 0 0 2\n", "o.pts");
        QCOMPARE(s.kind, PointSet::Kind::Oriented);
        QCOMPARE(s.size(), std::size_t(2));
        QCOMPARE(s.normals[1], glm::dvec3(0, 0, 2)); // normalised later, by validate()
    }

    void textErrors_data()
    {
        addColumns<QString, QString>("text", "message");
        QTest::newRow("empty") << "" << "no points";
        QTest::newRow("only comments") << "# nothing\n\n" << "no points";
        QTest::newRow("three columns") << "1 2 3\n" << "line 1: expected 4 numbers";
        QTest::newRow("five columns") << "1 2 3 4 5\n" << "found 5 fields";
        QTest::newRow("ragged") << "1 2 3 4\n1 2 3 4 5 6\n" << "line 2: expected 4 fields";
        QTest::newRow("word") << "1 2 3 4\n1 2 x 4\n" << "line 2: field 3 ('x') is not a number";
        QTest::newRow("nan") << "1 2 3 4\nnan 2 3 4\n" << "line 2: field 1 is not a finite number";
        QTest::newRow("inf value") << "1 2 3 inf\n" << "line 1: field 4 is not a finite number";
        QTest::newRow("count mismatch") << "3\n1 2 3 4\n" << "declares 3 points but the file has 1";
        QTest::newRow("bad count") << "-2\n1 2 3 4\n" << "expected a point count";
        QTest::newRow("nul byte") << QString::fromLatin1("1 2 3 4\n\0\n", 10) << "NUL";
    }
    void textErrors()
    {
        QFETCH(QString, text);
        QFETCH(QString, message);
        try {
            parsePointText(text.toStdString(), "bad.xyz");
            QFAIL("no error");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.startsWith("bad.xyz: "), qPrintable(what));
            QVERIFY2(what.contains(message), qPrintable(what));
        }
    }

    void csvValuesAndNormals()
    {
        const PointSet v = parsePointCsv("\"X\",\"Y\",\"Z\",\"Density\"\n1,2,3,4\n# c\n5, 6 ,7,8\n", "v.csv");
        QCOMPARE(v.kind, PointSet::Kind::Values);
        QCOMPARE(v.size(), std::size_t(2));
        QCOMPARE(v.positions[1], glm::dvec3(5, 6, 7));
        QCOMPARE(v.values[1], 8.0);
        const PointSet o = parsePointCsv("nx,ny,nz,x,y,z\n0,0,1,1,2,3\n", "o.csv");
        QCOMPARE(o.kind, PointSet::Kind::Oriented);
        QCOMPARE(o.positions[0], glm::dvec3(1, 2, 3));
        QCOMPARE(o.normals[0], glm::dvec3(0, 0, 1));
        const PointSet t = parsePointCsv("x,y,z,pressure\n1,2,3,9\n", "t.csv"); // the only other column
        QCOMPARE(t.values[0], 9.0);
        const PointSet c = parsePointCsv("x,y,z,a,b\n1,2,3,9,10\n", "c.csv", "b"); // named column
        QCOMPARE(c.values[0], 10.0);
    }

    void csvErrors_data()
    {
        addColumns<QString, QString, QString>("text", "column", "message");
        QTest::newRow("empty") << "" << "" << "empty CSV";
        QTest::newRow("no z") << "x,y,value\n1,2,3\n" << "" << "must name columns x, y and z";
        QTest::newRow("ambiguous") << "x,y,z,a,b\n1,2,3,4,5\n" << "" << "cannot tell which CSV column";
        QTest::newRow("missing named") << "x,y,z,a\n1,2,3,4\n" << "q" << "no column 'q'";
        QTest::newRow("short row") << "x,y,z,value\n1,2,3\n" << "" << "line 2: expected 4 columns";
        QTest::newRow("empty cell") << "x,y,z,value\n1,,3,4\n" << "" << "line 2: column 'y' ('') is not a number";
        QTest::newRow("no rows") << "x,y,z,value\n" << "" << "no data rows";
    }
    void csvErrors()
    {
        QFETCH(QString, text);
        QFETCH(QString, column);
        QFETCH(QString, message);
        try {
            parsePointCsv(text.toStdString(), "bad.csv", column.toStdString());
            QFAIL("no error");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.startsWith("bad.csv: ") && what.contains(message), qPrintable(what));
        }
    }

    void plyRoundTrip_data()
    {
        addColumns<int, bool>("format", "oriented");
        for (int f = 0; f < 3; ++f)
            for (bool o : {false, true})
                QTest::newRow(qPrintable(QStringLiteral("format %1 %2").arg(f).arg(o ? "oriented" : "values"))) << f << o;
    }
    void plyRoundTrip()
    {
        QFETCH(int, format);
        QFETCH(bool, oriented);
        const PointSet s = oriented ? sampleOriented() : sampleValues();
        const std::string bytes = writePly(s, PlyHeader::Format(format));
        const PointSet r = parsePly(bytes, "rt.ply");
        QCOMPARE(r.kind, s.kind);
        QCOMPARE(r.size(), s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            QCOMPARE(r.positions[i], s.positions[i]); // doubles written with shortest round-trip text or raw bytes
            if (oriented)
                QCOMPARE(r.normals[i], s.normals[i]);
            else
                QCOMPARE(r.values[i], s.values[i]);
        }
    }

    void plyMixedTypesAndLists_data()
    {
        addRows<bool>("bigEndian", {{"little endian", false}, {"big endian", true}});
    }
    void plyMixedTypesAndLists()
    {
        QFETCH(bool, bigEndian);
        const PointSet s = parsePly(mixedBinaryPly(bigEndian), "mixed.ply");
        QCOMPARE(s.kind, PointSet::Kind::Values); // colours are not values; temperature is the only scalar
        QCOMPARE(s.size(), std::size_t(3));
        QCOMPARE(s.positions[0], glm::dvec3(0.5, 1.5, -2.0));
        QCOMPARE(s.positions[2], glm::dvec3(-3.0, 2.0, 1.0));
        QCOMPARE(s.values[1], 20.0);
    }

    void plyAsciiWithFaces()
    {
        const std::string text = "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty double x\r\nproperty double y\r\n"
                                 "property double z\r\nproperty float nx\r\nproperty float ny\r\nproperty float nz\r\n"
                                 "property float value\r\nelement face 1\r\nproperty list uchar uint vertex_indices\r\n"
                                 "end_header\r\n1 2 3 0 0 1 5\r\n4 5 6 1 0 0 6\r\n3 0 1 1\r\n";
        const PointSet o = parsePly(text, "a.ply");
        QCOMPARE(o.kind, PointSet::Kind::Oriented); // normals win by default
        QCOMPARE(o.positions[1], glm::dvec3(4, 5, 6));
        QCOMPARE(o.normals[1], glm::dvec3(1, 0, 0));
        const PointSet v = parsePly(text, "a.ply", "value");
        QCOMPARE(v.kind, PointSet::Kind::Values);
        QCOMPARE(v.values[1], 6.0);
    }

    // Bad inputs: every one must throw InputError naming the file and the problem.
    void plyBadCorpus_data()
    {
        addColumns<QByteArray, QString>("bytes", "message");
        const std::string good = writePly(sampleValues(), PlyHeader::Format::BinaryLittleEndian);
        const std::size_t hdr = good.find("end_header\n") + 11;
        const std::string head = "ply\nformat binary_little_endian 1.0\n";
        auto row = [](const char* name, const std::string& b, const char* msg) {
            QTest::newRow(name) << QByteArray(b.data(), int(b.size())) << QString(msg);
        };
        row("empty", "", "not a PLY file");
        row("not ply", "plx\nformat ascii 1.0\n", "not a PLY file");
        row("no end_header", head + "element vertex 1\nproperty float x\n", "no 'end_header'");
        row("no format", "ply\nelement vertex 0\nproperty float x\nend_header\n", "no 'format' line");
        row("bad format", "ply\nformat binary_middle_endian 1.0\nend_header\n", "unknown format");
        row("bad version", "ply\nformat ascii 2.0\nend_header\n", "expected 'format");
        row("negative count", head + "element vertex -5\nproperty float x\nend_header\n", "out of range");
        row("huge count", head + "element vertex 99999999999999999999\nproperty float x\nend_header\n",
            "expected 'element <name> <count>'");
        row("count beyond 2^40", head + "element vertex 2000000000000\nproperty float x\nend_header\n", "out of range");
        row("unknown type", head + "element vertex 1\nproperty float128 x\nend_header\n", "unknown property type");
        row("float list count", head + "element face 1\nproperty list float int v\nend_header\n", "not an integer type");
        row("property first", head + "property float x\nelement vertex 1\nend_header\n", "before any 'element'");
        row("duplicate property", head + "element vertex 1\nproperty float x\nproperty float x\nend_header\n",
            "declared twice");
        row("unknown keyword", head + "elemnt vertex 1\nend_header\n", "unknown keyword");
        row("no vertex element", head + "element face 0\nproperty list uchar int v\nend_header\n", "no 'vertex' element");
        row("no z", head + "element vertex 1\nproperty float x\nproperty float y\nproperty float value\nend_header\n",
            "needs properties x, y and z");
        row("x is a list", head + "element vertex 1\nproperty list uchar float x\nproperty float y\nproperty float z\n"
                                  "property float value\nend_header\n",
            "is a list");
        row("no values no normals", head + "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                           "end_header\n",
            "neither normals");
        row("lying vertex count", good.substr(0, hdr).replace(good.find("vertex 7"), 8, "vertex 9000") + good.substr(hdr),
            "declares 9000 'vertex' elements but the file holds data for at most 7");
        row("truncated binary", good.substr(0, good.size() - 5), "holds data for at most 6");
        row("truncated list", head + "element face 1\nproperty list uint int v\nelement vertex 0\nproperty float x\n"
                                     "property float y\nproperty float z\nproperty float value\nend_header\n"
                                     + std::string("\xff\xff\xff\x7f\0\0\0\0", 8),
            "ends in the middle of the face data");
        row("negative list count", head + "element face 1\nproperty list int int v\nelement vertex 0\nproperty float x\n"
                                          "property float y\nproperty float z\nproperty float value\nend_header\n"
                                          + std::string("\xff\xff\xff\xff\0\0\0\0", 8),
            "negative list count");
        row("no vertices", head + "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                                  "property float value\nend_header\n",
            "has no vertices");
        const std::string ah = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                               "property float z\nproperty float value\nend_header\n";
        row("ascii truncated", ah + "1 2 3 4\n", "holds data for at most 1");
        row("ascii too few numbers", ah + "1 2 3 4\n1 2 3         \n", "too few numbers");
        row("ascii too many numbers", ah + "1 2 3 4\n1 2 3 4 5\n", "more numbers than the header");
        row("ascii word", ah + "1 2 3 4\n1 two 3 4\n", "'two' is not a number");
        row("ascii extra line", ah + "1 2 3 4\n1 2 3 4\n5 5 5 5\n", "more data than the header declares");
        row("ascii missing line", ah + "1 2 3 4\n\n\n\n\n\n\n\n\n", "data ends after 1 of 2");
    }
    void plyBadCorpus()
    {
        QFETCH(QByteArray, bytes);
        QFETCH(QString, message);
        try {
            parsePly(std::string(bytes.constData(), std::size_t(bytes.size())), "bad.ply");
            QFAIL("no error");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.startsWith("bad.ply: ") && what.contains(message), qPrintable(what));
        }
    }

    void nanInPlyIsRejectedByValidate()
    {
        PointSet s = sampleValues();
        s.positions[3].y = std::nan("");
        PointSet r = parsePly(writePly(s, PlyHeader::Format::BinaryBigEndian), "nan.ply");
        try {
            r.validate();
            QFAIL("no error");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()), QString("nan.ply: point 4 has a coordinate that is not a finite number"));
        }
    }

    // Mutated and truncated files: each must parse or throw InputError, never crash or hang.
    void plyFuzz()
    {
        std::mt19937 rng(2026);
        const std::string seeds[] = {writePly(sampleValues(), PlyHeader::Format::BinaryLittleEndian),
                                     writePly(sampleOriented(), PlyHeader::Format::BinaryBigEndian),
                                     writePly(sampleValues(), PlyHeader::Format::Ascii), mixedBinaryPly(false),
                                     mixedBinaryPly(true)};
        int parsed = 0, rejected = 0;
        for (int iter = 0; iter < 6000; ++iter) {
            std::string b = seeds[iter % 5];
            const int kind = int(rng() % 4);
            if (kind == 0) {
                b.resize(rng() % (b.size() + 1)); // truncate anywhere
            } else {
                const int edits = 1 + int(rng() % 8);
                for (int e = 0; e < edits; ++e) {
                    const std::size_t at = rng() % b.size();
                    if (kind == 1)
                        b[at] = char(rng() % 256); // random byte
                    else if (kind == 2)
                        b[at] = "0123456789 -\n."[rng() % 14]; // plausible text edits (counts, types)
                    else
                        b.insert(at, std::string(1 + rng() % 4, char(rng() % 256)));
                }
            }
            try {
                PointSet s = parsePly(b, "fuzz.ply");
                QVERIFY(s.size() > 0);
                QCOMPARE(s.kind == PointSet::Kind::Oriented ? s.normals.size() : s.values.size(), s.size());
                ++parsed;
            } catch (const InputError& e) {
                QVERIFY(QString(e.what()).startsWith("fuzz.ply: "));
                ++rejected;
            }
        }
        QVERIFY(parsed > 100);   // the fuzzer reached the data readers...
        QVERIFY(rejected > 1000); // ...and the error paths
    }

    void sharedDataFiles_data()
    {
        addColumns<QString, int>("file", "count");
        QTest::newRow("sphere") << "sphere_20k_normal.xyz" << 21000;
        QTest::newRow("cube") << "cube.pwn" << 50000;
        QTest::newRow("fin90") << "fin90_with_PCA_normals.xyz" << 757;
    }
    void sharedDataFiles()
    {
        QFETCH(QString, file);
        QFETCH(int, count);
        PointSet s = readPointSet(std::string(POLYISO_TEST_DATA) + "/points/" + file.toStdString());
        s.validate();
        QCOMPARE(s.kind, PointSet::Kind::Oriented);
        QCOMPARE(int(s.size()), count);
        for (const auto& n : s.normals)
            QVERIFY(std::abs(glm::length(n) - 1.0) < 1e-12);
    }

    // Normals of any scale are normalised exactly: subnormal components (whose squares
    // underflow) and huge ones (whose squares overflow) give unit normals along the same
    // direction; only an all-zero normal is refused.
    void normalsOfAnyScale()
    {
        PointSet s;
        s.kind = PointSet::Kind::Oriented;
        s.source = "scales";
        s.positions = {glm::dvec3(0), glm::dvec3(1), glm::dvec3(2), glm::dvec3(3)};
        s.normals = {glm::dvec3(-5e-160, -5e-160, 0.0), glm::dvec3(1e-320, 0.0, 0.0), glm::dvec3(1e200, 0.0, -1e200),
                     glm::dvec3(0.0, 3.0, 4.0)};
        s.validate();
        const glm::dvec3 expect[] = {glm::dvec3(-1.0, -1.0, 0.0) / std::sqrt(2.0), glm::dvec3(1.0, 0.0, 0.0),
                                     glm::dvec3(1.0, 0.0, -1.0) / std::sqrt(2.0), glm::dvec3(0.0, 0.6, 0.8)};
        for (std::size_t i = 0; i < 4; ++i)
            QVERIFY2(glm::length(s.normals[i] - expect[i]) < 1e-15, qPrintable(QString::number(i)));
        PointSet z = s;
        z.normals[2] = glm::dvec3(0.0);
        try {
            z.validate();
            QFAIL("a zero normal was accepted");
        } catch (const InputError& e) {
            QVERIFY2(std::string(e.what()).find("point 3 has a zero-length normal") != std::string::npos, e.what());
        }
    }

    void missingFile()
    {
        try {
            readPointSet("/nonexistent/dir/points.ply");
            QFAIL("no error");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()), QString("/nonexistent/dir/points.ply: cannot open the file"));
        }
    }
};

QTEST_APPLESS_MAIN(TestScatteredReaders)
#include "tst_scattered_readers.moc"
