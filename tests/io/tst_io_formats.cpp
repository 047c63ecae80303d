// Every reader against files the test writes byte by byte from the format specification: values
// (all value types, both byte orders, compressed encodings), spacing, origin and orientation
// (every file voxel must land on the cell centre at its world position with its value).
#include "iotest.h"
#include "testwriters.h"

#include "core/build.h"
#include "io/open.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cmath>
#include <limits>

using namespace polyiso;
using namespace polyiso::testio;
using polyiso::test::addColumns;
using polyiso::test::addRows;

Q_DECLARE_METATYPE(polyiso::ValueType)
Q_DECLARE_METATYPE(glm::dmat3)
Q_DECLARE_METATYPE(glm::ivec3)

namespace {
const ValueType kAllTypes[] = {ValueType::Int8,  ValueType::UInt8,  ValueType::Int16,   ValueType::UInt16,  ValueType::Int32,
                               ValueType::UInt32, ValueType::Int64, ValueType::UInt64, ValueType::Float32, ValueType::Float64};

std::function<double(int, int, int)> known(ValueType t)
{
    return [t](int i, int j, int k) { return knownValue(t, i, j, k); };
}
} // namespace

class TestIoFormats : public ScratchTest {
    Q_OBJECT

private slots:
    // ---------------------------------------------------------------- NRRD
    void nrrdEncodings_data()
    {
        addColumns<QString, bool, bool, ValueType>("encoding", "big", "detached", "type");
        for (const char* enc : {"raw", "gzip", "bzip2", "ascii"})
            for (bool big : {false, true})
                for (bool det : {false, true})
                    for (ValueType t : {ValueType::Int16, ValueType::Float32, ValueType::Float64}) {
                        if (std::string(enc) == "ascii" && big)
                            continue;
                        QTest::addRow("%s-%s-%s-%s", enc, big ? "be" : "le", det ? "nhdr" : "nrrd", valueTypeName(t))
                            << QString(enc) << big << det << t;
                    }
    }
    void nrrdEncodings()
    {
        QFETCH(QString, encoding);
        QFETCH(bool, big);
        QFETCH(bool, detached);
        QFETCH(ValueType, type);
        NrrdSpec s;
        s.type = type;
        s.encoding = encoding.toStdString();
        s.bigEndian = big;
        s.detached = detached;
        s.spacing = glm::dvec3(0.5, 2.0, 1.25);
        const std::string p = path(std::string("enc-") + QTest::currentDataTag() + (detached ? ".nhdr" : ".nrrd"));
        writeNrrd(p, s);
        VolumeInfo info;
        const FieldInput in = openInput(p, {}, &info);
        QVERIFY(in.volume && !in.source);
        QCOMPARE(info.dims, s.dims);
        QCOMPARE(info.valueType, std::string(valueTypeName(type)));
        QVERIFY(info.format.find(s.encoding) != std::string::npos);
        const std::string err = checkVoxels(*in.volume, s.dims, diag(0.5, 2.0, 1.25), glm::dvec3(0.0), known(type));
        QVERIFY2(err.empty(), err.c_str());
        // Samples at voxel centres: box = [origin - spacing/2, origin + (dims - 1/2) spacing].
        QCOMPARE(in.volume->grid.box.lo.x, -0.25);
        QCOMPARE(in.volume->grid.box.hi.y, 7.0);
        QCOMPARE(in.volume->grid.box.hi.z, 3.125);
    }

    void nrrdAllValueTypes()
    {
        for (ValueType t : kAllTypes)
            for (bool big : {false, true}) {
                NrrdSpec s;
                s.type = t;
                s.bigEndian = big;
                const std::string p = path(std::string("type-") + valueTypeName(t) + (big ? "-be" : "-le") + ".nrrd");
                writeNrrd(p, s);
                VolumeInfo info;
                const FieldInput in = openInput(p, {}, &info);
                QCOMPARE(info.valueType, std::string(valueTypeName(t)));
                const std::string err = checkVoxels(*in.volume, s.dims, glm::dmat3(1.0), glm::dvec3(0.0), known(t));
                QVERIFY2(err.empty(), (p + ": " + err).c_str());
                QCOMPARE(info.valueRange.x, double(float(knownValue(t, 0, 0, 0))));
                QCOMPARE(info.valueRange.y, double(float(knownValue(t, 4, 3, 2))));
            }
    }

    void nrrdDetachedByteSkip()
    {
        NrrdSpec s;
        s.type = ValueType::UInt16;
        s.detached = true;
        s.byteSkip = 62;
        s.bigEndian = true;
        writeNrrd(path("skip.nhdr"), s);
        const FieldInput in = openInput(path("skip.nhdr"));
        const std::string err = checkVoxels(*in.volume, s.dims, glm::dmat3(1.0), glm::dvec3(0.0), known(s.type));
        QVERIFY2(err.empty(), err.c_str());
    }

    void nrrdSpaceDirectionsFlipAndPermute_data()
    {
        addColumns<glm::dmat3, QString>("dirs", "orientation");
        QTest::newRow("identity") << diag(1.0, 2.0, 3.0) << "x=+i y=+j z=+k";
        QTest::newRow("flip-x") << diag(-2.0, 1.5, 3.0) << "x=-i y=+j z=+k";
        QTest::newRow("flip-xz") << diag(-2.0, 1.5, -0.5) << "x=-i y=+j z=-k";
        QTest::newRow("permuted")
            << glm::dmat3(glm::dvec3(0, 0, 2), glm::dvec3(1, 0, 0), glm::dvec3(0, -3, 0)) << "x=+j y=-k z=+i";
    }
    void nrrdSpaceDirectionsFlipAndPermute()
    {
        QFETCH(glm::dmat3, dirs);
        QFETCH(QString, orientation);
        NrrdSpec s;
        s.type = ValueType::Float32;
        s.spaceDirections = true;
        s.directions = dirs;
        s.origin = glm::dvec3(10.0, -4.0, 5.5);
        const std::string p = path(std::string("dirs-") + QTest::currentDataTag() + ".nrrd");
        writeNrrd(p, s);
        VolumeInfo info;
        const FieldInput in = openInput(p, {}, &info);
        QCOMPARE(QString::fromStdString(info.orientation), orientation);
        const std::string err = checkVoxels(*in.volume, s.dims, dirs, s.origin, known(s.type));
        QVERIFY2(err.empty(), err.c_str());
        for (const auto& w : info.warnings)
            QVERIFY2(w.find("oblique") == std::string::npos, w.c_str());
    }

    void nrrdObliqueDirectionsWarn()
    {
        NrrdSpec s;
        s.spaceDirections = true;
        const double c = std::cos(0.2), sn = std::sin(0.2);
        s.directions = glm::dmat3(glm::dvec3(c, sn, 0), glm::dvec3(-sn, c, 0), glm::dvec3(0, 0, 1));
        writeNrrd(path("oblique.nrrd"), s);
        VolumeInfo info;
        openInput(path("oblique.nrrd"), {}, &info);
        bool warned = false;
        for (const auto& w : info.warnings)
            warned = warned || w.find("oblique") != std::string::npos;
        QVERIFY(warned);
        QCOMPARE(info.spacing.x, 1.0);
    }

    void nonFiniteVoxelsAreReplaced()
    {
        NrrdSpec s;
        s.type = ValueType::Float32;
        s.values = knownValues(s.type, s.dims);
        const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
        s.values[1] = nan;  // (1,0,0): neighbours along x are (0,0,0) and (2,0,0)
        s.values[7] = inf;  // (2,1,0)
        s.values[8] = -inf; // (3,1,0)
        writeNrrd(path("nan.nrrd"), s);
        VolumeInfo info;
        const FieldInput in = openInput(path("nan.nrrd"), {}, &info);
        QCOMPARE(info.nonFiniteReplaced, std::int64_t(3));
        for (float v : in.volume->values)
            QVERIFY(std::isfinite(v));
        // Replaced by a finite neighbour along x.
        const float v100 = in.volume->at(1, 0, 0);
        QVERIFY(v100 == float(knownValue(s.type, 0, 0, 0)) || v100 == float(knownValue(s.type, 2, 0, 0)));
        const float v210 = in.volume->at(2, 1, 0);
        QVERIFY(v210 == float(knownValue(s.type, 1, 1, 0)) || v210 == float(knownValue(s.type, 4, 1, 0)));
        bool warned = false;
        for (const auto& w : info.warnings)
            warned = warned || w.find("3 NaN/Inf") != std::string::npos;
        QVERIFY(warned);
        QVERIFY(formatInfo(info).find("3 voxels replaced") != std::string::npos);
    }

    // ---------------------------------------------------------------- NIfTI
    void niftiVariants_data()
    {
        addColumns<int, bool, bool, ValueType>("version", "gz", "big", "type");
        for (int v : {1, 2})
            for (bool gz : {false, true})
                for (bool big : {false, true})
                    for (ValueType t : kAllTypes)
                        QTest::addRow("nifti%d-%s-%s-%s", v, gz ? "gz" : "plain", big ? "be" : "le", valueTypeName(t)) << v << gz << big << t;
    }
    void niftiVariants()
    {
        QFETCH(int, version);
        QFETCH(bool, gz);
        QFETCH(bool, big);
        QFETCH(ValueType, type);
        NiftiSpec s;
        s.version = version;
        s.gzip = gz;
        s.bigEndian = big;
        s.type = type;
        s.sformCode = 1;
        s.sformAxes = glm::dmat3(glm::dvec3(-2, 0, 0), glm::dvec3(0, 0, 3), glm::dvec3(0, 1.5, 0)); // coronal, x flipped
        s.sformOrigin = glm::dvec3(40, -100, 20);
        const std::string p = path(std::string(QTest::currentDataTag()) + (gz ? ".nii.gz" : ".nii"));
        writeNifti(p, s);
        VolumeInfo info;
        const FieldInput in = openInput(p, {}, &info);
        QCOMPARE(QString::fromStdString(info.format), QString(version == 1 ? "NIfTI-1" : "NIfTI-2"));
        QCOMPARE(info.valueType, std::string(valueTypeName(type)));
        QCOMPARE(info.dims, glm::ivec3(5, 3, 4));
        QCOMPARE(info.spacing, glm::dvec3(2, 1.5, 3));
        QCOMPARE(QString::fromStdString(info.orientation), QString("x=-i y=+k z=+j"));
        const std::string err = checkVoxels(*in.volume, s.dims, s.sformAxes, s.sformOrigin, known(type));
        QVERIFY2(err.empty(), err.c_str());
    }

    void niftiQform()
    {
        // qfac = -1 flips k; quaternion (0,0,1) is a 180-degree turn about z (flips i and j).
        NiftiSpec s;
        s.type = ValueType::Float32;
        s.qformCode = 1;
        s.quatern = glm::dvec3(0, 0, 1);
        s.qfac = -1;
        s.pixdim = glm::dvec3(0.5, 0.75, 2.0);
        s.qoffset = glm::dvec3(1, 2, 3);
        writeNifti(path("qform.nii"), s);
        const FieldInput in = openInput(path("qform.nii"));
        const std::string err = checkVoxels(*in.volume, s.dims, diag(-0.5, -0.75, -2.0), s.qoffset, known(s.type));
        QVERIFY2(err.empty(), err.c_str());
    }

    void niftiScalingAndFourD()
    {
        NiftiSpec s;
        s.type = ValueType::Int16;
        s.slope = 0.5;
        s.inter = -10;
        s.volumes = 3;
        s.pixdim = glm::dvec3(1, 2, 3);
        writeNifti(path("scaled4d.nii"), s);
        VolumeInfo info;
        const FieldInput in = openInput(path("scaled4d.nii"), {}, &info);
        // No sform/qform: pixdim spacing, origin 0, first volume only.
        const std::string err = checkVoxels(*in.volume, s.dims, diag(1, 2, 3), glm::dvec3(0.0),
                                            [](int i, int j, int k) { return knownValue(ValueType::Int16, i, j, k) * 0.5 - 10; });
        QVERIFY2(err.empty(), err.c_str());
        bool warned = false;
        for (const auto& w : info.warnings)
            warned = warned || w.find("3 volumes") != std::string::npos;
        QVERIFY(warned);
    }

    // ---------------------------------------------------------------- MetaImage
    void metaImage_data()
    {
        addColumns<bool, bool, bool, ValueType>("local", "compressed", "msb", "type");
        for (bool local : {true, false})
            for (bool comp : {false, true})
                for (bool msb : {false, true})
                    for (ValueType t : {ValueType::Int8, ValueType::UInt16, ValueType::Int32, ValueType::Float32, ValueType::Float64})
                        QTest::addRow("%s-%s-%s-%s", local ? "mha" : "mhd", comp ? "zlib" : "raw", msb ? "msb" : "lsb", valueTypeName(t))
                            << local << comp << msb << t;
    }
    void metaImage()
    {
        QFETCH(bool, local);
        QFETCH(bool, compressed);
        QFETCH(bool, msb);
        QFETCH(ValueType, type);
        MetaSpec s;
        s.type = type;
        s.local = local;
        s.compressed = compressed;
        s.msb = msb;
        s.spacing = glm::dvec3(0.3, 0.3, 2.5); // anisotropic
        s.offset = glm::dvec3(-5, 7, 1);
        const std::string p = path(std::string("meta-") + QTest::currentDataTag() + (local ? ".mha" : ".mhd"));
        writeMetaImage(p, s);
        VolumeInfo info;
        const FieldInput in = openInput(p, {}, &info);
        QCOMPARE(info.valueType, std::string(valueTypeName(type)));
        const std::string err = checkVoxels(*in.volume, s.dims, diag(0.3, 0.3, 2.5), s.offset, known(type));
        QVERIFY2(err.empty(), err.c_str());
    }

    void metaImageTransformMatrix()
    {
        MetaSpec s;
        s.writeTransform = true;
        s.directions = glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
        s.spacing = glm::dvec3(1, 2, 3);
        writeMetaImage(path("meta-rot.mha"), s);
        const FieldInput in = openInput(path("meta-rot.mha"));
        glm::dmat3 cols = s.directions;
        for (int a = 0; a < 3; ++a)
            cols[a] *= s.spacing[a];
        const std::string err = checkVoxels(*in.volume, s.dims, cols, s.offset, known(s.type));
        QVERIFY2(err.empty(), err.c_str());
    }

    // ---------------------------------------------------------------- MRC / CCP4
    void mrc_data()
    {
        addColumns<int, glm::ivec3, bool, int>("mode", "mapcrs", "big", "nsymbt");
        const glm::ivec3 orders[] = {{1, 2, 3}, {3, 1, 2}, {2, 3, 1}, {1, 3, 2}, {2, 1, 3}, {3, 2, 1}};
        for (int mode : {0, 1, 2, 6})
            for (const auto& o : orders)
                for (bool big : {false, true})
                    QTest::addRow("mode%d-%d%d%d-%s", mode, o.x, o.y, o.z, big ? "be" : "le") << mode << o << big << (mode == 2 ? 160 : 0);
    }
    void mrc()
    {
        QFETCH(int, mode);
        QFETCH(glm::ivec3, mapcrs);
        QFETCH(bool, big);
        QFETCH(int, nsymbt);
        MrcSpec s;
        s.mode = mode;
        s.mapcrs = mapcrs;
        s.bigEndian = big;
        s.nsymbt = nsymbt;
        s.start = glm::ivec3(-2, 3, 1); // column/row/section start indices
        const std::string p = path(std::string(QTest::currentDataTag()) + (big ? ".map" : ".mrc"));
        writeMrc(p, s);
        VolumeInfo info;
        const FieldInput in = openInput(p, {}, &info);
        QCOMPARE(info.valueType, std::string(valueTypeName(mrcModeType(mode))));
        // Voxel size along world X/Y/Z is CELLA / (count along that axis).
        glm::ivec3 along;
        for (int a = 0; a < 3; ++a)
            along[mapcrs[a] - 1] = s.n[a];
        const glm::dvec3 step = s.cell / glm::dvec3(along);
        glm::dmat3 cols(0.0);
        glm::dvec3 origin(0.0);
        for (int a = 0; a < 3; ++a) {
            const int x = mapcrs[a] - 1;
            cols[a][x] = step[x];
            origin[x] = s.start[a] * step[x];
        }
        QCOMPARE(info.dims, along);
        const std::string err = checkVoxels(*in.volume, s.n, cols, origin, known(mrcModeType(mode)));
        QVERIFY2(err.empty(), err.c_str());
    }

    void mrcOriginWords()
    {
        MrcSpec s;
        s.origin = glm::dvec3(12.5, -3, 4);
        s.start = glm::ivec3(5, 5, 5); // ignored when ORIGIN is set (MRC2014, as ChimeraX)
        s.sampling = glm::ivec3(10, 8, 3);
        writeMrc(path("origin.mrc"), s);
        const FieldInput in = openInput(path("origin.mrc"));
        const glm::dvec3 step = s.cell / glm::dvec3(s.sampling);
        const std::string err = checkVoxels(*in.volume, s.n, diag(step.x, step.y, step.z), s.origin, known(ValueType::Float32));
        QVERIFY2(err.empty(), err.c_str());
    }

    // ---------------------------------------------------------------- Gaussian cube
    void cube_data()
    {
        addColumns<bool, int, int>("angstrom", "orbital", "orbitals");
        QTest::newRow("density-bohr") << false << 0 << 0;
        QTest::newRow("density-angstrom") << true << 0 << 0;
        QTest::newRow("orbitals-first") << false << 0 << 3;
        QTest::newRow("orbitals-third") << false << 2 << 3;
    }
    void cube()
    {
        QFETCH(bool, angstrom);
        QFETCH(int, orbital);
        QFETCH(int, orbitals);
        CubeSpec s;
        s.angstrom = angstrom;
        for (int m = 0; m < orbitals; ++m)
            s.orbitals.push_back(20 + m);
        const std::string p = path(std::string("cube-") + QTest::currentDataTag() + ".cube");
        writeCube(p, s);
        OpenOptions opt;
        opt.cubeOrbital = orbital;
        const FieldInput in = openInput(p, opt);
        // Always Bohr; data stored last-axis-fastest in the file.
        const std::string err = checkVoxels(*in.volume, s.n, s.axes, s.origin,
                                            [&](int i, int j, int k) { return knownValue(ValueType::Float64, i, j, k) + 1000.0 * orbital; },
                                            angstrom ? 1e-9 : 0.0);
        QVERIFY2(err.empty(), err.c_str());
        if (angstrom)
            QVERIFY(std::fabs(in.volume->grid.box.lo.x - (-1.25)) < 1e-9);
    }

    void cubeOrbitalOutOfRange()
    {
        CubeSpec s;
        s.orbitals = {7, 8};
        writeCube(path("two.cube"), s);
        OpenOptions opt;
        opt.cubeOrbital = 2;
        const std::string err = openError(path("two.cube"), opt);
        QVERIFY2(err.find("two.cube") != std::string::npos && err.find("orbitals 7 8") != std::string::npos, err.c_str());
    }

    // ---------------------------------------------------------------- raw
    void rawAllTypes()
    {
        for (ValueType t : kAllTypes)
            for (bool big : {false, true}) {
                const glm::ivec3 dims(5, 4, 3);
                auto bytes = encode(t, knownValues(t, dims), big);
                bytes.insert(bytes.begin(), 17, 0x5A); // 17 junk header bytes
                const std::string p = path(std::string("raw-") + valueTypeName(t) + (big ? "-be" : "-le") + ".raw");
                writeBytes(p, bytes);
                RawLayout l;
                l.dims = dims;
                l.type = t;
                l.bigEndian = big;
                l.spacing = glm::dvec3(1, 0.5, 4);
                l.origin = glm::dvec3(-1, -2, -3);
                l.byteOffset = 17;
                OpenOptions opt;
                opt.raw = l;
                VolumeInfo info;
                const FieldInput in = openInput(p, opt, &info);
                QCOMPARE(info.format, std::string("raw"));
                const std::string err = checkVoxels(*in.volume, dims, diag(1, 0.5, 4), l.origin, known(t));
                QVERIFY2(err.empty(), (p + ": " + err).c_str());
                // The same through the textual layout.
                opt.raw = parseRawLayout(std::string("5x4x3:") + valueTypeName(t) + (big ? ":be" : ":le") +
                                         ":spacing=1,0.5,4:origin=-1,-2,-3:offset=17");
                const FieldInput in2 = openInput(p, opt);
                QCOMPARE(in2.volume->values, in.volume->values);
                QCOMPARE(in2.volume->grid.box.lo, in.volume->grid.box.lo);
            }
        QVERIFY(openError(path("raw-uint8-le.raw")).find("raw layout") != std::string::npos);
    }

    void rawLayoutSyntaxErrors_data()
    {
        addRows<QString>("text", {
            {"no type", "5x4x3"},
            {"two dims", "5x4:uint8"},
            {"zero dim", "5x0x3:uint8"},
            {"huge dim", "1000000x1000000x1000000:uint8"},
            {"bad type", "5x4x3:uint9"},
            {"bad spacing", "5x4x3:uint8:spacing=1,0,1"},
            {"negative offset", "5x4x3:uint8:offset=-4"},
            {"unknown field", "5x4x3:uint8:colour=red"}
        });
    }
    void rawLayoutSyntaxErrors()
    {
        QFETCH(QString, text);
        bool threw = false;
        try {
            parseRawLayout(text.toStdString());
        } catch (const InputError& e) {
            threw = std::string(e.what()).find(text.toStdString()) != std::string::npos;
        }
        QVERIFY(threw);
    }

    // ---------------------------------------------------------------- dispatch, info, build
    void formatByMagicWithoutExtension()
    {
        writeNrrd(path("volume-nrrd.dat"), NrrdSpec{});
        MrcSpec m;
        writeMrc(path("volume-mrc.bin"), m);
        NiftiSpec n;
        writeNifti(path("volume-nifti.bin"), n);
        MetaSpec ms;
        writeMetaImage(path("volume-meta.bin"), ms);
        for (const char* f : {"volume-nrrd.dat", "volume-mrc.bin", "volume-meta.bin"})
            QVERIFY2(openError(path(f)).empty(), openError(path(f)).c_str());
        // nifticlib finds header and image by extension: a clear message instead.
        QVERIFY(openError(path("volume-nifti.bin")).find("must be named .nii") != std::string::npos);
        QVERIFY(inspectInput(path("volume-nrrd.dat")).format.find("NRRD") == 0);
        QCOMPARE(inspectInput(path("volume-mrc.bin")).format, std::string("MRC"));
        QCOMPARE(inspectInput(path("volume-meta.bin")).format, std::string("MetaImage"));
    }

    void inspectAndFormatInfo()
    {
        NrrdSpec s;
        s.type = ValueType::Int16;
        s.spacing = glm::dvec3(0.5, 0.5, 2);
        writeNrrd(path("info.nrrd"), s);
        const VolumeInfo info = inspectInput(path("info.nrrd"));
        QCOMPARE(info.dims, glm::ivec3(5, 4, 3));
        QCOMPARE(info.spacing, glm::dvec3(0.5, 0.5, 2));
        QCOMPARE(info.valueRange, glm::dvec2(knownValue(s.type, 0, 0, 0), knownValue(s.type, 4, 3, 2)));
        QCOMPARE(int(info.histogram.size()), kInfoHistogramBins);
        std::int64_t total = 0;
        for (auto c : info.histogram)
            total += c;
        QCOMPARE(total, std::int64_t(60));
        QCOMPARE(info.histogram.front(), std::int64_t(1));
        QCOMPARE(info.histogram.back(), std::int64_t(1));
        const std::string text = formatInfo(info);
        for (const char* want : {"5 x 4 x 3 voxels", "0.5 x 0.5 x 2", "int16", "-2000 .. -1739", "NRRD"})
            QVERIFY2(text.find(want) != std::string::npos, (std::string(want) + " missing in:\n" + text).c_str());
    }

    void defaultIsovalueSplitsTwoModes()
    {
        // Half the voxels near 10, half near 200: Otsu's threshold lies between the modes.
        NrrdSpec s;
        s.type = ValueType::UInt8;
        s.dims = glm::ivec3(8, 8, 8);
        for (int k = 0; k < 8; ++k)
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i)
                    s.values.push_back(i < 4 ? 10 + (j % 3) : 200 - (k % 5));
        writeNrrd(path("bimodal.nrrd"), s);
        const FieldInput in = openInput(path("bimodal.nrrd"));
        QVERIFY2(in.defaultIsovalue > 12 && in.defaultIsovalue < 196, std::to_string(in.defaultIsovalue).c_str());
    }

    void openedVolumeBuildsAnInterpolatingSpline()
    {
        NrrdSpec s;
        s.type = ValueType::Float32;
        s.spaceDirections = true;
        s.directions = diag(-0.5, 1, 2);
        s.origin = glm::dvec3(3, 1, -2);
        writeNrrd(path("build.nrrd"), s);
        const FieldInput in = openInput(path("build.nrrd"));
        const BuiltGrid b = buildGrid(in, BuildOptions{});
        double worst = 0;
        for (int k = 0; k < s.dims.z; ++k)
            for (int j = 0; j < s.dims.y; ++j)
                for (int i = 0; i < s.dims.x; ++i) {
                    const glm::dvec3 p = s.origin + s.directions * glm::dvec3(i, j, k);
                    worst = std::max(worst, std::fabs(b.grid->evalWS(p) - knownValue(s.type, i, j, k)));
                }
        QVERIFY2(worst < 1e-4, std::to_string(worst).c_str());
    }
};

QTEST_GUILESS_MAIN(TestIoFormats)
#include "tst_io_formats.moc"
