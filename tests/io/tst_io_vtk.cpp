// VTK image data: .vti written from VTK's file-format specification (ascii, base64,
// appended raw and base64, zlib blocks, UInt32/UInt64 headers, both byte orders, a Direction
// matrix, an extent that does not start at 0, several arrays with active scalars or
// vti:ARRAY|PATH) and legacy .vtk STRUCTURED_POINTS (ascii, binary); dimensions, spacing,
// origin and every voxel against what was written, a reference-traced frame, and one clear
// error for every broken file.
#include "formatwriters.h"
#include "iotest.h"
#include "testwriters.h"

#include "core/build.h"
#include "core/camera.h"
#include "core/tracer.h"
#include "io/open.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cmath>

using namespace polyiso;
using namespace polyiso::testio;
using polyiso::test::addColumns;

namespace {

std::string replaceOnce(std::string s, const std::string& from, const std::string& to)
{
    const std::size_t p = s.find(from);
    if (p != std::string::npos)
        s.replace(p, from.size(), to);
    return s;
}

} // namespace

class TestIoVtk : public ScratchTest {
    Q_OBJECT

private slots:
    void vti_data()
    {
        addColumns<QString, bool, bool, bool, int>("format", "zlib", "big", "header64", "type");
        for (const char* f : {"ascii", "binary", "appended", "appended-base64"})
            for (bool z : {false, true}) {
                if (std::string(f) == "ascii" && z)
                    continue;
                QTest::newRow((std::string(f) + (z ? " zlib" : "")).c_str()) << QString(f) << z << false << false << int(ValueType::Float32);
            }
        QTest::newRow("appended big-endian uint64 header int16") << "appended" << false << true << true << int(ValueType::Int16);
        QTest::newRow("binary zlib uint64 header float64") << "binary" << true << false << true << int(ValueType::Float64);
        QTest::newRow("appended zlib big-endian uint16") << "appended" << true << true << false << int(ValueType::UInt16);
        QTest::newRow("ascii int8") << "ascii" << false << false << false << int(ValueType::Int8);
        QTest::newRow("binary uint32") << "binary" << false << false << false << int(ValueType::UInt32);
    }
    void vti()
    {
        QFETCH(QString, format);
        QFETCH(bool, zlib);
        QFETCH(bool, big);
        QFETCH(bool, header64);
        QFETCH(int, type);
        VtiSpec s;
        s.format = format.toStdString();
        s.zlib = zlib;
        s.bigEndian = big;
        s.header64 = header64;
        s.type = ValueType(type);
        s.blockSize = 40; // several zlib blocks and a short last one
        s.extentStart = {2, -1, 0};
        s.arrays = {"first", "density"};
        s.activeScalars = "density";
        const std::string file = path(std::string(QTest::currentDataTag()) + ".vti");
        writeVti(file, s);
        VolumeInfo info;
        const FieldInput in = openInput(file, {}, &info);
        QCOMPARE(info.dims, s.dims);
        QCOMPARE(info.valueType, std::string(valueTypeName(s.type)));
        const glm::dvec3 origin = s.origin + s.spacing * glm::dvec3(s.extentStart);
        QVERIFY(glm::length(info.origin - origin) < 1e-9);
        QVERIFY(glm::length(info.spacing - s.spacing) < 1e-9);
        const std::string err = checkVoxels(*in.volume, s.dims, diag(s.spacing.x, s.spacing.y, s.spacing.z), origin,
                                            [&](int i, int j, int k) { return vtiValue(s, i, j, k) + 1000.0; });
        QVERIFY2(err.empty(), err.c_str());
        // vti:ARRAY|PATH picks the other array.
        const FieldInput first = openInput("vti:first|" + file);
        const std::string err2 = checkVoxels(*first.volume, s.dims, diag(s.spacing.x, s.spacing.y, s.spacing.z), origin,
                                             [&](int i, int j, int k) { return vtiValue(s, i, j, k); });
        QVERIFY2(err2.empty(), err2.c_str());
    }

    void vtiDirectionAndNoActiveScalars()
    {
        // Direction: file axis i along -y, j along +x (a permutation with a flip), no Scalars=:
        // the first array is read.
        VtiSpec s;
        s.direction = true;
        s.directionMatrix = glm::dmat3(glm::dvec3(0, -1, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1));
        writeVti(path("direction.vti"), s);
        VolumeInfo info;
        const FieldInput in = openInput(path("direction.vti"), {}, &info);
        glm::dmat3 cols;
        for (int a = 0; a < 3; ++a)
            cols[a] = s.directionMatrix[a] * s.spacing[a];
        const std::string err = checkVoxels(*in.volume, s.dims, cols, s.origin, [&](int i, int j, int k) { return vtiValue(s, i, j, k); });
        QVERIFY2(err.empty(), err.c_str());
        QCOMPARE(info.orientation, std::string("x=+j y=-i z=+k"));
    }

    void legacy_data()
    {
        addColumns<bool, int, bool>("binary", "type", "aspect");
        for (ValueType t : {ValueType::UInt8, ValueType::Int16, ValueType::UInt16, ValueType::Int32, ValueType::Float32, ValueType::Float64})
            for (bool b : {false, true})
                QTest::newRow((std::string(valueTypeName(t)) + (b ? " binary" : " ascii")).c_str()) << b << int(t) << false;
        QTest::newRow("aspect ratio") << true << int(ValueType::Float32) << true;
    }
    void legacy()
    {
        QFETCH(bool, binary);
        QFETCH(int, type);
        QFETCH(bool, aspect);
        VtkLegacySpec s;
        s.binary = binary;
        s.type = ValueType(type);
        s.aspectRatio = aspect;
        const std::string file = path(std::string(QTest::currentDataTag()) + ".vtk");
        writeVtkLegacy(file, s);
        VolumeInfo info;
        const FieldInput in = openInput(file, {}, &info);
        QCOMPARE(info.dims, s.dims);
        const std::string err = checkVoxels(*in.volume, s.dims, diag(s.spacing.x, s.spacing.y, s.spacing.z), s.origin,
                                            [&](int i, int j, int k) { return vtkLegacyValue(s, i, j, k); });
        QVERIFY2(err.empty(), err.c_str());
        QVERIFY(formatInfo(info).find(binary ? "legacy VTK (binary)" : "legacy VTK (ascii)") != std::string::npos);
    }

    void frameRenders()
    {
        VtiSpec s;
        s.dims = {36, 32, 28};
        s.spacing = {0.25, 0.25, 0.3};
        s.origin = {0, 0, 0};
        s.zlib = true;
        const glm::dvec3 c(0.25 * 17.5, 0.25 * 15.5, 0.3 * 13.5);
        s.value = [&](int i, int j, int k) { return glm::length(glm::dvec3(0.25 * i, 0.25 * j, 0.3 * k) - c); };
        writeVti(path("sphere.vti"), s);
        const std::string err = checkSphereFrame(openInput(path("sphere.vti")), 3.0);
        QVERIFY2(err.empty(), err.c_str());
    }

    void brokenFilesGiveOneClearError()
    {
        std::vector<BadFile> cases;
        auto add = [&](const std::string& name, const std::string& text, const std::string& phrase) {
            writeText(path(name), text);
            cases.push_back({name, phrase});
        };
        VtiSpec s;
        s.format = "appended";
        writeVti(path("good-appended.vti"), s);
        const auto ap = readBytes(path("good-appended.vti"));
        const std::string apt(ap.begin(), ap.end());
        add("vti-cut.vti", apt.substr(0, apt.size() - 40), "");
        add("vti-nodata.vti", apt.substr(0, apt.find("<AppendedData")), "");
        add("vti-huge.vti", replaceOnce(replaceOnce(apt, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 999999 0 999999 0 999999\""),
                                        "Extent=\"0 4 0 3 0 2\"", "Extent=\"0 999999 0 999999 0 999999\""),
            "1000000x1000000x1000000");
        add("vti-lie.vti", replaceOnce(replaceOnce(apt, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 4 0 3 0 3\""), "Extent=\"0 4 0 3 0 2\"",
                                       "Extent=\"0 4 0 3 0 3\""),
            "header claims");
        add("vti-offset.vti", replaceOnce(apt, "offset=\"0\"", "offset=\"999999\""), "offset");
        add("vti-type.vti", replaceOnce(apt, "type=\"Float32\"", "type=\"Bit\""), "type \"Bit\"");
        add("vti-comp.vti", replaceOnce(apt, "<DataArray", "<DataArray NumberOfComponents=\"3\""), "3 components");
        add("vti-poly.vti", replaceOnce(apt, "type=\"ImageData\"", "type=\"PolyData\""), "PolyData");
        add("vti-lz4.vti", replaceOnce(apt, "header_type=\"UInt32\"", "header_type=\"UInt32\" compressor=\"vtkLZ4DataCompressor\""), "LZ4");
        add("vti-badxml.vti", apt.substr(0, apt.find("<Piece")) + "<Piece", "not valid VTK XML");
        add("vti-noarray.vti", replaceOnce(apt, "Name=\"density\"", "Name=\"other\"").replace(apt.find("<DataArray"), 10, "<FieldData"),
            "no point-data array");
        {
            VtiSpec z = s;
            z.zlib = true;
            z.format = "binary";
            writeVti(path("z.vti"), z);
            const auto zb = readBytes(path("z.vti"));
            std::string zt(zb.begin(), zb.end());
            const std::size_t at = zt.find("format=\"binary\">") + 30;
            std::string corrupt = zt;
            corrupt[at] = corrupt[at] == 'A' ? 'B' : 'A';
            corrupt[at + 1] = corrupt[at + 1] == 'Q' ? 'R' : 'Q';
            add("vti-zcorrupt.vti", corrupt, "");
            add("vti-b64junk.vti", replaceOnce(zt, "format=\"binary\">\n          ", "format=\"binary\">\n          *!"), "base64");
        }
        VtkLegacySpec l;
        l.binary = true;
        writeVtkLegacy(path("good.vtk"), l);
        const auto lb = readBytes(path("good.vtk"));
        const std::string lt(lb.begin(), lb.end());
        add("vtk-cut.vtk", lt.substr(0, lt.size() - 10), "bytes of data follow");
        add("vtk-header.vtk", lt.substr(0, 60), "");
        add("vtk-huge.vtk", replaceOnce(lt, "DIMENSIONS 5 4 3", "DIMENSIONS 1000000 1000000 1000000"), "1000000x1000000x1000000");
        add("vtk-points.vtk", replaceOnce(lt, "POINT_DATA 60", "POINT_DATA 61"), "POINT_DATA 61");
        add("vtk-poly.vtk", replaceOnce(lt, "STRUCTURED_POINTS", "POLYDATA"), "only STRUCTURED_POINTS");
        add("vtk-type.vtk", replaceOnce(lt, "SCALARS scalars short", "SCALARS scalars bit"), "\"bit\"");
        add("vtk-magic.vtk", replaceOnce(lt, "# vtk DataFile", "# xyz DataFile"), "not a legacy VTK file");
        add("vtk-dims.vtk", replaceOnce(lt, "DIMENSIONS 5 4 3", "DIMENSIONS 5 four 3"), "DIMENSIONS");
        {
            VtkLegacySpec a = l;
            a.binary = false;
            writeVtkLegacy(path("a.vtk"), a);
            const auto ab = readBytes(path("a.vtk"));
            const std::string at(ab.begin(), ab.end());
            add("vtk-asciishort.vtk", at.substr(0, at.rfind(' ', at.size() - 12)), "values where the extent needs 60");
            add("vtk-asciiword.vtk", replaceOnce(at, "LOOKUP_TABLE default\n", "LOOKUP_TABLE default\nabc "), "not a number");
        }
        const std::string failures = unclearErrors(dir(), cases);
        QVERIFY2(failures.empty(), failures.c_str());
        QVERIFY(openError("vti:nosuch|" + path("good-appended.vti")).find("no point-data array \"nosuch\"; it has \"density\"") !=
                std::string::npos);
    }
};

QTEST_GUILESS_MAIN(TestIoVtk)
#include "tst_io_vtk.moc"
