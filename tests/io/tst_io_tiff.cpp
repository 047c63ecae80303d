// TIFF stacks written through libtiff: multi-page files and folders of single pages
// (natural sort), every sample type, strips and tiles, LZW/deflate/PackBits, ImageJ, OME-TIFF
// and centimetre-resolution calibration; dimensions, spacing (within 0.2%) and every voxel
// against what was written, a reference-traced frame, and one clear error per broken stack.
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
#include <cstring>

using namespace polyiso;
using namespace polyiso::testio;
using polyiso::test::addColumns;

class TestIoTiff : public ScratchTest {
    Q_OBJECT

private slots:
    void multiPage_data()
    {
        addColumns<int, QString, bool, QString>("type", "compression", "tiled", "metadata");
        const ValueType types[] = {ValueType::UInt8,  ValueType::Int8,  ValueType::UInt16,  ValueType::Int16,
                                   ValueType::UInt32, ValueType::Int32, ValueType::Float32, ValueType::Float64};
        for (ValueType t : types)
            QTest::newRow(valueTypeName(t)) << int(t) << "none" << false << "imagej";
        QTest::newRow("lzw") << int(ValueType::UInt16) << "lzw" << false << "imagej";
        QTest::newRow("deflate tiled") << int(ValueType::Float32) << "deflate" << true << "imagej";
        QTest::newRow("packbits") << int(ValueType::UInt8) << "packbits" << false << "ome";
        QTest::newRow("ome") << int(ValueType::UInt16) << "none" << false << "ome";
        QTest::newRow("cm") << int(ValueType::Int16) << "lzw" << true << "cm";
    }
    void multiPage()
    {
        QFETCH(int, type);
        QFETCH(QString, compression);
        QFETCH(bool, tiled);
        QFETCH(QString, metadata);
        TiffSpec s;
        s.type = ValueType(type);
        s.compression = compression.toStdString();
        s.tiled = tiled;
        s.metadata = metadata.toStdString();
        s.dims = tiled ? glm::ivec3(37, 21, 3) : glm::ivec3(7, 4, 3); // tiles: partial edge tiles
        if (tiled)
            s.value = [](int i, int j, int k) { return i + 40 * j + 1000 * k; };
        const std::string file = path(std::string("stack-") + QTest::currentDataTag() + ".tif");
        writeTiff(file, s);
        VolumeInfo info;
        const FieldInput in = openInput(file, {}, &info);
        QCOMPARE(info.dims, s.dims);
        QCOMPARE(info.sliceCount, s.dims.z);
        QCOMPARE(info.valueType, std::string(valueTypeName(s.type)));
        QVERIFY2(near(info.spacing.x, 0.5) && near(info.spacing.y, 0.25) && (near(info.spacing.z, 2.0) || metadata == "cm"),
                 formatInfo(info).c_str());
        QCOMPARE(info.spatialUnit, std::string(metadata == "cm" ? "mm" : "\xC2\xB5m"));
        if (metadata == "cm")
            QVERIFY(joined(info.warnings).find("no slice spacing") != std::string::npos);
        const std::string err = checkVoxels(*in.volume, s.dims, diag(info.spacing.x, info.spacing.y, info.spacing.z), info.origin,
                                            [&](int i, int j, int k) { return tiffValue(s, i, j, k); });
        QVERIFY2(err.empty(), err.c_str());
        QVERIFY(formatInfo(info).find("pages:        3") != std::string::npos);
    }

    void folderOfPagesNaturalSort()
    {
        const std::string dir = path("folder");
        QDir().mkpath(QString::fromStdString(dir));
        TiffSpec s;
        s.dims = {6, 5, 12};
        for (int k = 0; k < s.dims.z; ++k)
            writeTiff(dir + "/z" + std::to_string(k) + ".tif", s, k, k + 1); // z10 after z9, not after z1
        writeText(dir + "/README.txt", "not an image");
        VolumeInfo info;
        const FieldInput in = openInput(dir, {}, &info);
        QCOMPARE(info.dims, s.dims);
        QCOMPARE(info.format, std::string("TIFF stack (folder)"));
        const std::string err = checkVoxels(*in.volume, s.dims, diag(0.5, 0.25, 2.0), info.origin,
                                            [&](int i, int j, int k) { return tiffValue(s, i, j, k); });
        QVERIFY2(err.empty(), err.c_str());
    }

    void frameRenders()
    {
        TiffSpec s;
        s.type = ValueType::Float32;
        s.dims = {40, 36, 20};
        s.spacing = {0.5, 0.5, 1.0};
        const glm::dvec3 c(0.5 * 19.5, 0.5 * 17.5, 9.5);
        s.value = [&](int i, int j, int k) { return glm::length(glm::dvec3(0.5 * i, 0.5 * j, 1.0 * k) - c); };
        writeTiff(path("sphere.tif"), s);
        const FieldInput in = openInput(path("sphere.tif"));
        const std::string err = checkSphereFrame(in, 7.0);
        QVERIFY2(err.empty(), err.c_str());
    }

    void brokenStacksGiveOneClearError()
    {
        TiffSpec s;
        writeTiff(path("good.tif"), s);
        const auto good = readBytes(path("good.tif"));
        std::vector<BadFile> cases;
        auto cut = [&](const std::string& name, std::size_t n) {
            auto b = good;
            b.resize(n);
            writeBytes(path(name), b);
            cases.push_back({name, ""});
        };
        cut("cut0.tif", 0);
        cut("cut6.tif", 6);
        cut("cut100.tif", 100);
        cut("cuthalf.tif", good.size() / 2);
        cut("cutend.tif", good.size() - 3);
        writeBytes(path("notiff.tif"), std::vector<unsigned char>(100, 'x'));
        cases.push_back({"notiff.tif", "is not a TIFF file"});
        {
            const std::string dir = path("mixed");
            QDir().mkpath(QString::fromStdString(dir));
            writeTiff(dir + "/a1.tif", s, 0, 1);
            TiffSpec o = s;
            o.dims = {9, 5, 1};
            writeTiff(dir + "/a2.tif", o);
            cases.push_back({"mixed", "mixed sizes"});
        }
        {
            TiffSpec o = s;
            o.channels = 2;
            writeTiff(path("hyper.tif"), o);
            cases.push_back({"hyper.tif", "hyperstack with 2 channels"});
            o.metadata = "ome";
            writeTiff(path("hyper.ome.tif"), o);
            cases.push_back({"hyper.ome.tif", "2 channels"});
        }
        {
            // A header that lies: width and length raised to 3000 (the strips hold 6x5 pixels).
            TiffSpec o = s;
            o.dims.z = 1;
            writeTiff(path("one.tif"), o);
            auto b = readBytes(path("one.tif"));
            std::uint32_t ifd = 0;
            std::memcpy(&ifd, &b[4], 4);
            std::uint16_t n = 0;
            std::memcpy(&n, &b[ifd], 2);
            for (std::uint16_t e = 0; e < n; ++e) {
                unsigned char* entry = &b[ifd + 2 + 12 * std::size_t(e)];
                std::uint16_t tag = 0, kind = 0;
                std::memcpy(&tag, entry, 2);
                std::memcpy(&kind, entry + 2, 2);
                if (tag == 256 || tag == 257) {
                    const std::uint32_t v = 3000;
                    if (kind == 3)
                        std::memcpy(entry + 8, &v, 2);
                    else
                        std::memcpy(entry + 8, &v, 4);
                }
            }
            writeBytes(path("lying.tif"), b);
            cases.push_back({"lying.tif", ""});
        }
        {
            // Only thumbnails: every page a reduced-resolution copy (a fuzz find: the reader
            // then had no page and read the first of none).
            TiffSpec o = s;
            o.reducedPages = true;
            writeTiff(path("thumbs.tif"), o);
            cases.push_back({"thumbs.tif", "only reduced-resolution pages"});
            const std::string dir = path("thumbfolder");
            QDir().mkpath(QString::fromStdString(dir));
            writeTiff(dir + "/t1.tif", o);
            cases.push_back({"thumbfolder", "t1.tif: has only reduced-resolution pages"});
        }
        {
            const std::string dir = path("emptyfolder");
            QDir().mkpath(QString::fromStdString(dir));
            writeText(dir + "/x.txt", "no images");
            cases.push_back({"emptyfolder", "directory without DICOM files or TIFF images"});
        }
        const std::string failures = unclearErrors(dir(), cases);
        QVERIFY2(failures.empty(), failures.c_str());
    }

    void memoryLimitBeforeDecoding()
    {
        TiffSpec s;
        s.dims = {64, 64, 4};
        writeTiff(path("limit.tif"), s);
        OpenOptions opt;
        opt.memoryLimitBytes = 32 * 1024;
        const std::string err = openError(path("limit.tif"), opt);
        QVERIFY2(err.find("limit.tif: the volume (64x64x4 voxels) needs") != std::string::npos, err.c_str());
    }
};

QTEST_GUILESS_MAIN(TestIoTiff)
#include "tst_io_tiff.moc"
