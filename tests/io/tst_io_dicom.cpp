// DICOM series written through GDCM: axial, coronal (flipped axis) and oblique MR
// series with files named out of order and slice thickness different from the slice step,
// CT with rescale slope/intercept, uncompressed (explicit, implicit, big endian) and compressed
// (JPEG-LS, RLE, JPEG 2000, JPEG lossless, a deflated data set) transfer syntaxes, several
// series in one folder, dicom:UID|PATH;
// dimensions, spacing (within 0.2%) and every voxel against what was written, --info, a frame
// traced by the CPU reference tracer, and one clear error for every broken series, including
// the header values and codec streams that Debian's GDCM (built with assertions) aborts or
// overflows a buffer on.
#include "formatwriters.h"
#include "iotest.h"
#include "testwriters.h"

#include "core/build.h"
#include "core/camera.h"
#include "core/tracer.h"
#include "io/open.h"

#include <QtTest>

#include <cmath>

using namespace polyiso;
using namespace polyiso::testio;

namespace {

/// Names that sort neither by slice nor by position: "IM_<scrambled>" without extension.
std::string scrambled(int k) { return "IM_" + std::to_string((k * 37 + 11) % 101); }

/// Overwrites bytes of `file` at the first occurrence of `marker` plus `offset` (fails the test
/// through the empty result if the marker is absent).
bool patchAfter(const std::string& file, const std::string& marker, std::size_t offset, const std::string& bytes)
{
    auto b = readBytes(file);
    const std::string all(b.begin(), b.end());
    const std::size_t at = all.find(marker);
    if (at == std::string::npos || at + offset + bytes.size() > b.size())
        return false;
    std::copy(bytes.begin(), bytes.end(), b.begin() + std::ptrdiff_t(at + offset));
    writeBytes(file, b);
    return true;
}

} // namespace

class TestIoDicom : public ScratchTest {
    Q_OBJECT
    std::string folder(const std::string& name)
    {
        const std::string d = path(name);
        QDir().mkpath(QString::fromStdString(d));
        return d;
    }

private slots:
    void axialSeriesOutOfOrder()
    {
        DicomSeriesSpec s;
        s.thickness = 3.0; // differs from the 2.5 mm step: positions win
        const std::string dir = folder("axial");
        const auto files = writeDicomSeries(dir, s, scrambled);
        for (const std::string& spec : {dir, files[2]}) {
            VolumeInfo info;
            const FieldInput in = openInput(spec, {}, &info);
            QVERIFY(in.volume);
            QCOMPARE(info.format, std::string("DICOM"));
            QCOMPARE(info.dims, s.dims);
            QVERIFY(near(info.spacing.x, 0.7) && near(info.spacing.y, 0.8) && near(info.spacing.z, 2.5));
            QVERIFY(glm::length(info.origin - s.origin) < 1e-6);
            QCOMPARE(info.sliceCount, 4);
            QCOMPARE(info.modality, std::string("MR"));
            QCOMPARE(info.seriesUid, s.seriesUid);
            QCOMPARE(info.valueType, std::string("int16"));
            const std::string err = checkVoxels(*in.volume, s.dims, diag(0.7, 0.8, 2.5), s.origin,
                                                [&](int i, int j, int k) { return dicomStored(s, i, j, k); });
            QVERIFY2(err.empty(), err.c_str());
            QVERIFY2(joined(info.warnings).find("Slice Thickness (3 mm) differs") != std::string::npos, joined(info.warnings).c_str());
            const std::string text = formatInfo(info);
            for (const char* want : {"modality:     MR", "series UID:   1.2.826.0.1.3680043.9.7433.1.1", "slices:       4", "unit:         mm",
                                     "dimensions:   6 x 5 x 4", "value type:   int16"})
                QVERIFY2(text.find(want) != std::string::npos, text.c_str());
        }
    }

    void coronalSeriesFlipsAxis()
    {
        // Rows run along +x, columns along -z: normal +y. Every voxel keeps its world position.
        DicomSeriesSpec s;
        s.rowDir = {1, 0, 0};
        s.colDir = {0, 0, -1};
        s.sliceStep = 1.25;
        s.seriesUid = "1.2.826.0.1.3680043.9.7433.2";
        const std::string dir = folder("coronal");
        writeDicomSeries(dir, s, [](int k) { return "slice" + std::to_string(3 - k) + ".dcm"; });
        VolumeInfo info;
        const FieldInput in = openInput(dir, {}, &info);
        const glm::dmat3 cols(s.rowDir * s.colSpacing, s.colDir * s.rowSpacing, glm::dvec3(0, 1, 0) * s.sliceStep);
        const std::string err =
            checkVoxels(*in.volume, s.dims, cols, s.origin, [&](int i, int j, int k) { return dicomStored(s, i, j, k); });
        QVERIFY2(err.empty(), err.c_str());
        QCOMPARE(info.orientation, std::string("x=+i y=+k z=-j"));
        QVERIFY(near(info.spacing.y, 1.25) && near(info.spacing.z, 0.8));
    }

    void obliqueSeries()
    {
        // 20 degrees about z, then 10 about x: the rotation is reported and ignored like NIfTI's.
        const double a = 20 * M_PI / 180, b = 10 * M_PI / 180;
        DicomSeriesSpec s;
        s.rowDir = {std::cos(a), std::sin(a), 0};
        s.colDir = {-std::sin(a) * std::cos(b), std::cos(a) * std::cos(b), std::sin(b)};
        s.sliceStep = 3.3;
        s.thickness = 3.0;
        s.seriesUid = "1.2.826.0.1.3680043.9.7433.3";
        const std::string dir = folder("oblique");
        const auto files = writeDicomSeries(dir, s, scrambled);
        VolumeInfo info;
        const FieldInput in = openInput(files[0], {}, &info);
        QCOMPARE(info.dims, s.dims);
        QVERIFY(near(info.spacing.x, 0.7) && near(info.spacing.y, 0.8) && near(info.spacing.z, 3.3));
        QVERIFY2(joined(info.warnings).find("oblique") != std::string::npos, joined(info.warnings).c_str());
        for (int k = 0; k < s.dims.z; ++k)
            for (int j = 0; j < s.dims.y; ++j)
                for (int i = 0; i < s.dims.x; ++i)
                    QCOMPARE(double(in.volume->at(i, j, k)), dicomStored(s, i, j, k));
    }

    void rescaleAndTransferSyntaxes_data()
    {
        QTest::addColumn<QString>("ts");
        QTest::addColumn<int>("type");
        for (const char* ts : {"explicit", "implicit", "bigendian", "jpegls", "rle", "j2k", "jpeg", "deflate"})
            QTest::newRow(ts) << QString(ts) << int(ValueType::UInt16);
        QTest::newRow("jpeg uint8") << QString("jpeg") << int(ValueType::UInt8);
        QTest::newRow("rle uint8") << QString("rle") << int(ValueType::UInt8);
        QTest::newRow("jpegls int16") << QString("jpegls") << int(ValueType::Int16);
    }
    void rescaleAndTransferSyntaxes()
    {
        QFETCH(QString, ts);
        QFETCH(int, type);
        DicomSeriesSpec s;
        s.dims = {24, 20, 5}; // JPEG 2000 needs more than a few pixels
        s.modality = "CT";
        s.type = ValueType(type);
        s.slope = 2.0;
        s.intercept = -1024;
        s.transferSyntax = ts.toStdString();
        s.value = [&](int i, int j, int k) { return type == int(ValueType::UInt8) ? (i * 5 + j * 3 + k * 17) % 256 : 40.0 * i + 97.0 * j + 1000.0 * k + (type == int(ValueType::Int16) ? -900.0 : 0.0); };
        const std::string dir = folder("ct-" + s.transferSyntax + std::to_string(type));
        const auto files = writeDicomSeries(dir, s, scrambled);
        if (ts == "deflate") { // the data set after the meta group really is deflated
            const auto b = readBytes(files[0]);
            const std::string bytes(b.begin(), b.end());
            QVERIFY(bytes.find("1.2.840.10008.1.2.1.99") != std::string::npos);
            QVERIFY(bytes.find(s.description) == std::string::npos);
        }
        VolumeInfo info;
        const FieldInput in = openInput(dir, {}, &info);
        QCOMPARE(info.modality, std::string("CT"));
        QCOMPARE(info.valueType, std::string(valueTypeName(s.type)));
        const std::string err = checkVoxels(*in.volume, s.dims, diag(0.7, 0.8, 2.5), s.origin,
                                            [&](int i, int j, int k) { return dicomStored(s, i, j, k) * 2.0 - 1024.0; });
        QVERIFY2(err.empty(), err.c_str());
    }

    void severalSeriesInOneFolder()
    {
        const std::string dir = folder("two");
        DicomSeriesSpec big;
        big.seriesUid = "1.2.826.0.1.3680043.9.7433.10";
        big.dims = {6, 5, 5};
        DicomSeriesSpec small;
        small.seriesUid = "1.2.826.0.1.3680043.9.7433.11";
        small.dims = {4, 3, 3};
        small.value = [](int i, int j, int k) { return 500 + i + j + k; };
        writeDicomSeries(dir, big, [](int k) { return "a" + std::to_string(k); });
        const auto smallFiles = writeDicomSeries(dir, small, [](int k) { return "b" + std::to_string(k); });
        writeDicomNonImage(dir + "/report.dcm");
        writeText(dir + "/notes.txt", "not DICOM");
        VolumeInfo info;
        openInput(dir, {}, &info);
        QCOMPARE(info.seriesUid, big.seriesUid);
        QCOMPARE(info.sliceCount, 5);
        QVERIFY2(joined(info.warnings).find("2 DICOM series") != std::string::npos &&
                     joined(info.warnings).find(small.seriesUid + " (3 slices") != std::string::npos,
                 joined(info.warnings).c_str());
        // A file of the smaller series opens that series; dicom:UID|PATH picks one explicitly.
        QCOMPARE(inspectInput(smallFiles[1]).seriesUid, small.seriesUid);
        const VolumeInfo chosen = inspectInput("dicom:" + small.seriesUid + "|" + dir);
        QCOMPARE(chosen.dims, small.dims);
        QCOMPARE(chosen.valueRange, glm::dvec2(500, 507));
        const std::string err = openError("dicom:1.2.3|" + dir);
        QVERIFY2(err.find("two: has no DICOM series with Series Instance UID \"1.2.3\"") != std::string::npos &&
                     err.find(big.seriesUid + " (5 slices") != std::string::npos,
                 err.c_str());
        QVERIFY(openError("dicom:" + dir).find("SERIES_UID|PATH") != std::string::npos);
    }

    void frameRenders()
    {
        // A sphere of radius 9 mm in an anisotropic series: the orthographic frame's hits cover
        // pi r^2 of the box's x-y extent.
        DicomSeriesSpec s;
        s.dims = {32, 28, 12};
        s.colSpacing = 0.9;
        s.rowSpacing = 1.0;
        s.sliceStep = 2.4;
        s.thickness = 2.0;
        s.origin = {0, 0, 0};
        const glm::dvec3 c(0.9 * 15.5, 1.0 * 13.5, 2.4 * 5.5);
        s.value = [&](int i, int j, int k) { return 100.0 * glm::length(glm::dvec3(0.9 * i, 1.0 * j, 2.4 * k) - c); };
        s.slope = 0.01; // GDCM writes MR with a fractional slope as Enhanced MR (functional groups)
        const std::string dir = folder("sphere");
        writeDicomSeries(dir, s, scrambled);
        const FieldInput in = openInput(dir);
        const std::string err = checkSphereFrame(in, 9.0);
        QVERIFY2(err.empty(), err.c_str());
    }

    void brokenSeriesGiveOneClearError()
    {
        struct Bad {
            std::string name, phrase;
            std::function<void(const std::string&)> make;
        };
        DicomSeriesSpec s;
        const std::vector<Bad> cases = {
            {"missing", "uneven slice spacing",
             [&](const std::string& d) {
                 DicomSeriesSpec m = s;
                 m.dims.z = 6;
                 m.skip = {3};
                 writeDicomSeries(d, m, scrambled);
             }},
            {"mixed", "mixed sizes",
             [&](const std::string& d) {
                 writeDicomSeries(d, s, scrambled);
                 DicomSeriesSpec m = s;
                 m.dims = {7, 5, 1};
                 m.origin += glm::dvec3(0, 0, 10);
                 writeDicomSeries(d, m, [](int) { return "extra"; });
             }},
            {"single", "single 2D DICOM image",
             [&](const std::string& d) {
                 DicomSeriesSpec m = s;
                 m.dims.z = 1;
                 writeDicomSeries(d, m, scrambled);
             }},
            {"samepos", "same position",
             [&](const std::string& d) {
                 writeDicomSeries(d, s, scrambled);
                 DicomSeriesSpec m = s;
                 m.dims.z = 1;
                 writeDicomSeries(d, m, [](int) { return "echo2"; });
             }},
            {"nonimage", "no image slices", [&](const std::string& d) { writeDicomNonImage(d + "/sr.dcm"); }},
            {"nodicom", "without DICOM files or TIFF images", [&](const std::string& d) { writeText(d + "/a.txt", "hello"); }},
            {"truncated", "runs past the end of the file",
             [&](const std::string& d) {
                 const auto f = writeDicomSeries(d, s, scrambled);
                 auto b = readBytes(f[1]);
                 b.resize(b.size() - 20);
                 writeBytes(f[1], b);
             }},
            {"cutheader", "is a damaged DICOM file",
             [&](const std::string& d) {
                 const auto f = writeDicomSeries(d, s, scrambled);
                 auto b = readBytes(f[2]);
                 b.resize(400);
                 writeBytes(f[2], b);
             }},
            {"cutcompressed", "is a damaged DICOM file",
             [&](const std::string& d) {
                 DicomSeriesSpec m = s;
                 m.dims = {24, 20, 3};
                 m.transferSyntax = "jpegls";
                 const auto f = writeDicomSeries(d, m, scrambled);
                 auto b = readBytes(f[1]);
                 b.resize(b.size() - 60);
                 writeBytes(f[1], b);
             }},
        };
        for (const Bad& c : cases) {
            const std::string d = folder("bad-" + c.name);
            c.make(d);
            const std::string err = openError(d);
            QVERIFY2(err.find("bad-" + c.name) != std::string::npos && err.find(c.phrase) != std::string::npos,
                     (c.name + ": " + err).c_str());
        }
        // A single non-image file, and a file that is not DICOM at all.
        const std::string d = folder("bad-files");
        writeDicomNonImage(d + "/sr.dcm");
        QVERIFY2(openError(d + "/sr.dcm").find("sr.dcm: is a DICOM file without image data") != std::string::npos,
                 openError(d + "/sr.dcm").c_str());
        writeText(d + "/fake.dcm", std::string(200, 'x'));
        QVERIFY2(openError(d + "/fake.dcm").find("fake.dcm: is not a DICOM file") != std::string::npos, openError(d + "/fake.dcm").c_str());
    }

    /// Header values that GDCM's image reader asserts on (gdcm::Attribute's VR check, the
    /// Recognition Code's prefix): a value under another VR is read for what it holds, an unknown
    /// Recognition Code is ignored, and a pixel module the reader cannot decode gives an error that
    /// names the file and the element. Each case edits slice 1 of a 3-slice series.
    void pixelModuleValues()
    {
        DicomSeriesSpec s;
        s.dims = {6, 5, 3};
        s.type = ValueType::UInt16;
        auto us = [](std::uint16_t v) { return std::string(reinterpret_cast<const char*>(&v), 2); };
        struct Case {
            std::string name;
            std::uint16_t group, element;
            std::string vr, value, phrase; ///< phrase "" = opens with the series' values
        };
        const std::vector<Case> cases = {
            {"storedvr", 0x0028, 0x0101, "SS", us(16), ""},
            {"recognition", 0x0008, 0x0010, "SH", "XYZ ", ""},
            {"nosamples", 0x0028, 0x0002, "", "", ""},
            {"allocated12", 0x0028, 0x0100, "US", us(12), "Bits Allocated (0028,0100) is 12"},
            {"allocatedlong", 0x0028, 0x0100, "UL", std::string("\x10\0\0\0", 4), "Bits Allocated (0028,0100) is missing or malformed"},
            {"highbit", 0x0028, 0x0102, "US", us(11), "High Bit must be Bits Stored - 1"},
            {"palette", 0x0028, 0x0004, "CS", "PALETTE COLOR ", "Photometric Interpretation (0028,0004) is 'PALETTE COLOR'"},
            {"representation", 0x0028, 0x0103, "US", us(2), "Pixel Representation (0028,0103)"},
        };
        for (const Case& c : cases) {
            const std::string d = folder("pm-" + c.name);
            const auto files = writeDicomSeries(d, s, scrambled);
            editDicomElement(files[1], c.group, c.element, c.vr, c.value);
            if (c.phrase.empty()) {
                const FieldInput in = openInput(d, {});
                QVERIFY2(in.volume, c.name.c_str());
                const std::string err = checkVoxels(*in.volume, s.dims, diag(0.7, 0.8, 2.5), s.origin,
                                                    [&](int i, int j, int k) { return dicomStored(s, i, j, k); });
                QVERIFY2(err.empty(), (c.name + ": " + err).c_str());
            } else {
                const std::string err = openError(d);
                QVERIFY2(err.find("pm-" + c.name) != std::string::npos && err.find(c.phrase) != std::string::npos,
                         (c.name + ": " + err).c_str());
            }
        }
        // 12 of 16 bits stored (High Bit 11), as CT scanners write, signed and unsigned: values
        // within 12 bits read back unchanged, negative ones included (GDCM masks the unused
        // bits: -2097 would read as 1999).
        for (const ValueType t : {ValueType::UInt16, ValueType::Int16}) {
            DicomSeriesSpec c = s;
            c.type = t;
            c.value = [&](int i, int j, int k) { return t == ValueType::Int16 ? 150.0 * i - 97.0 * j + 300.0 * k - 1500.0 : 150.0 * i + 97.0 * j + 300.0 * k; };
            const std::string d = folder(std::string("pm-stored12-") + valueTypeName(t));
            for (const std::string& f : writeDicomSeries(d, c, scrambled)) {
                editDicomElement(f, 0x0028, 0x0101, "US", us(12));
                editDicomElement(f, 0x0028, 0x0102, "US", us(11));
            }
            const FieldInput in = openInput(d, {});
            QVERIFY(in.volume);
            const std::string err = checkVoxels(*in.volume, c.dims, diag(0.7, 0.8, 2.5), c.origin,
                                                [&](int i, int j, int k) { return dicomStored(c, i, j, k); });
            QVERIFY2(err.empty(), err.c_str());
        }
    }

    /// Compressed streams that disagree with their header, and structures that GDCM reads other
    /// than the bytes say: the JPEG 2000 ones overflowed the decode buffer, a JPEG precision of
    /// 20 dereferenced null, two equal tags made GDCM and the walk read different rows and
    /// columns. Each is a clear error naming the file now; slice 1 of 3 is edited.
    void streamsThatDisagreeWithTheirHeader()
    {
        struct Case {
            std::string name, ts, marker;
            std::size_t offset;
            std::string bytes, phrase;
        };
        const std::string soc("\xFF\x4F\xFF\x51", 4), sof3("\xFF\xC3", 2), sof55("\xFF\xF7", 2);
        const std::vector<Case> cases = {
            {"j2kwide", "j2k", soc, 8, std::string("\0\0\0\x19", 4), "stream is 25x20 pixels, its header says 24x20"},
            {"j2kcomponents", "j2k", soc, 40, std::string("\0\x03", 2), "3 components"},
            {"j2kprecision", "j2k", soc, 42, std::string("\x07", 1), "8-bit samples in 16 bits allocated"},
            {"j2kjp2", "j2k", soc, 0, std::string("\0\0\0\x0C", 4), "not a raw codestream"},
            {"jpegprecision", "jpeg", sof3, 4, std::string("\x14", 1), "20-bit samples in 16 bits allocated"},
            {"jpegtall", "jpeg", sof3, 5, std::string("\0\x15", 2), "stream is 24x21 pixels"},
            {"jpegextraneous", "jpeg", sof3, 13, std::string("\0", 1), "bytes between its segments"},
            {"jpeglswide", "jpegls", sof55, 7, std::string("\0\x20", 2), "stream is 32x20 pixels"},
            {"jpeglsprecision", "jpegls", sof55, 4, std::string("\x08", 1), "8-bit samples in 16 bits allocated"},
            // Columns (0028,0011) retagged as a second Rows (0028,0010).
            {"duplicate", "explicit", std::string("\x28\0\x11\0US", 6), 2, std::string("\x10", 1), "(0028,0010) appears twice"},
            // Modality's length made 13 in implicit VR, which GDCM reads as 10.
            {"length13", "implicit", std::string("\x08\0\x60\0\x02\0\0\0", 8), 4, std::string("\x0D", 1), "odd length of 13 bytes"},
        };
        for (const Case& c : cases) {
            DicomSeriesSpec s;
            s.dims = {24, 20, 3};
            s.type = ValueType::UInt16;
            s.transferSyntax = c.ts;
            const std::string d = folder("st-" + c.name);
            const auto files = writeDicomSeries(d, s, scrambled);
            QVERIFY2(patchAfter(files[1], c.marker, c.offset, c.bytes), c.name.c_str());
            const std::string err = openError(d);
            QVERIFY2(err.find("st-" + c.name) != std::string::npos && err.find(c.phrase) != std::string::npos,
                     (c.name + ": " + err).c_str());
        }
        // A private UL of 6 bytes in group 0009 (GDCM reads 4), and a deflated data set cut short.
        DicomSeriesSpec s;
        std::string d = folder("st-siemens");
        auto files = writeDicomSeries(d, s, scrambled);
        editDicomElement(files[1], 0x0009, 0x1001, "UL", std::string(6, '\1'));
        QVERIFY2(openError(d).find("is a UL of 6 bytes") != std::string::npos, openError(d).c_str());
        s.transferSyntax = "deflate";
        d = folder("st-deflatecut");
        files = writeDicomSeries(d, s, scrambled);
        auto b = readBytes(files[1]);
        b.resize(b.size() - 30);
        writeBytes(files[1], b);
        QVERIFY2(openError(d).find("deflated data set cannot be inflated") != std::string::npos, openError(d).c_str());
    }

    void memoryLimitBeforeDecoding()
    {
        DicomSeriesSpec s;
        s.dims = {64, 64, 4};
        const std::string dir = folder("limit");
        writeDicomSeries(dir, s, scrambled);
        OpenOptions opt;
        opt.memoryLimitBytes = 32 * 1024;
        const std::string err = openError(dir, opt);
        QVERIFY2(err.find("limit: the volume (64x64x4 voxels) needs") != std::string::npos, err.c_str());
    }
};

QTEST_GUILESS_MAIN(TestIoDicom)
#include "tst_io_dicom.moc"
