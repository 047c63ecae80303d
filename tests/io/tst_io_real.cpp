// Real volumes from Debian packages (tests/data/volumes, licences there). The expected voxel
// values are read here directly from the files' bytes (zlib for .nii.gz), independently of the
// readers, and every voxel is checked at its world position.
#include "iotest.h"
#include "testwriters.h"

#include "io/open.h"

#include <QtTest>

#include <zlib.h>

#include <cstring>

using namespace polyiso;
using namespace polyiso::testio;

namespace {
const std::string kData = std::string(POLYISO_TEST_DATA) + "/volumes/";

std::vector<unsigned char> gunzip(const std::string& path)
{
    std::vector<unsigned char> out;
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f)
        return out;
    unsigned char buf[1 << 16];
    int n;
    while ((n = gzread(f, buf, sizeof buf)) > 0)
        out.insert(out.end(), buf, buf + n);
    gzclose(f);
    return out;
}

template <class T>
T le(const std::vector<unsigned char>& b, std::size_t off)
{
    T v;
    std::memcpy(&v, b.data() + off, sizeof(T));
    return v;
}
} // namespace

class TestIoReal : public QObject {
    Q_OBJECT
private slots:
    void colin27BrainNifti()
    {
        const std::string p = kData + "ch2bet.nii.gz";
        const auto bytes = gunzip(p);
        QCOMPARE(bytes.size(), std::size_t(352 + 181 * 217 * 181));
        VolumeInfo info;
        const FieldInput in = openInput(p, {}, &info);
        QCOMPARE(info.format, std::string("NIfTI-1"));
        QCOMPARE(info.valueType, std::string("uint8"));
        QCOMPARE(info.dims, glm::ivec3(181, 217, 181));
        QCOMPARE(info.spacing, glm::dvec3(1.0));
        QCOMPARE(info.origin, glm::dvec3(-90, -125, -71)); // sform translation
        QCOMPARE(in.volume->grid.box.lo, glm::dvec3(-90.5, -125.5, -71.5));
        const std::string err = checkVoxels(*in.volume, glm::ivec3(181, 217, 181), glm::dmat3(1.0), glm::dvec3(-90, -125, -71),
                                            [&](int i, int j, int k) { return double(bytes[352 + i + 181 * (j + 217 * std::size_t(k))]); });
        QVERIFY2(err.empty(), err.c_str());
        QVERIFY(info.valueRange.x >= 0 && info.valueRange.y <= 255 && info.valueRange.y > 100);
        QVERIFY(in.defaultIsovalue > info.valueRange.x && in.defaultIsovalue < info.valueRange.y);
    }

    void kmeansCoronalNifti()
    {
        // sform: i -> -x (2 mm), j -> +z (2 mm), k -> +y (3 mm), origin (0, -254, 0).
        const std::string p = kData + "KmeansTest_T1UCharRaw.nii.gz";
        const auto bytes = gunzip(p);
        QCOMPARE(bytes.size(), std::size_t(352 + 2 * 128 * 128 * 62));
        VolumeInfo info;
        const FieldInput in = openInput(p, {}, &info);
        QCOMPARE(info.valueType, std::string("int16"));
        QCOMPARE(info.fileDims, glm::ivec3(128, 128, 62));
        QCOMPARE(info.dims, glm::ivec3(128, 62, 128));
        QCOMPARE(info.spacing, glm::dvec3(2, 3, 2));
        QCOMPARE(QString::fromStdString(info.orientation), QString("x=-i y=+k z=+j"));
        const glm::dmat3 cols(glm::dvec3(-2, 0, 0), glm::dvec3(0, 0, 2), glm::dvec3(0, 3, 0));
        const std::string err = checkVoxels(*in.volume, glm::ivec3(128, 128, 62), cols, glm::dvec3(0, -254, 0), [&](int i, int j, int k) {
            return double(le<std::int16_t>(bytes, 352 + 2 * (i + 128 * (j + 128 * std::size_t(k)))));
        });
        QVERIFY2(err.empty(), err.c_str());
    }

    void volpackBrainDetachedNrrd()
    {
        const auto den = readBytes(kData + "brainsmall.den");
        QCOMPARE(den.size(), std::size_t(62 + 128 * 128 * 84));
        VolumeInfo info;
        const FieldInput in = openInput(kData + "brainsmall.nhdr", {}, &info);
        QCOMPARE(info.dims, glm::ivec3(128, 128, 84));
        QCOMPARE(info.valueType, std::string("uint8"));
        const std::string err = checkVoxels(*in.volume, info.dims, glm::dmat3(1.0), glm::dvec3(0.0),
                                            [&](int i, int j, int k) { return double(den[62 + i + 128 * (j + 128 * std::size_t(k))]); });
        QVERIFY2(err.empty(), err.c_str());
    }

    void cgalSkullDetachedNrrd()
    {
        const auto inr = readBytes(kData + "skull_2.9.inr");
        QCOMPARE(inr.size(), std::size_t(256 + 4 * 64 * 64 * 64));
        VolumeInfo info;
        const FieldInput in = openInput(kData + "skull_2.9.nhdr", {}, &info);
        QCOMPARE(info.dims, glm::ivec3(64));
        QCOMPARE(info.valueType, std::string("float"));
        QCOMPARE(info.spacing, glm::dvec3(3.94305, 3.94305, 3.65079));
        const std::string err = checkVoxels(*in.volume, info.dims, diag(3.94305, 3.94305, 3.65079), glm::dvec3(0.0), [&](int i, int j, int k) {
            return double(le<float>(inr, 256 + 4 * (i + 64 * (j + 64 * std::size_t(k)))));
        });
        QVERIFY2(err.empty(), err.c_str());
        // The data README: values 0 ... 5.43, CGAL meshes it at 2.9.
        QCOMPARE(info.valueRange.x, 0.0);
        QVERIFY(std::fabs(info.valueRange.y - 5.43) < 0.01);
        const std::string text = formatInfo(info);
        QVERIFY2(text.find("64 x 64 x 64 voxels") != std::string::npos && text.find("3.94305 x 3.94305 x 3.65079") != std::string::npos,
                 text.c_str());
    }

    void memoryLimitRefusesBeforeReading()
    {
        OpenOptions opt;
        opt.memoryLimitBytes = 1 << 20; // 1 MiB: ch2bet needs 181*217*181*(4+1) bytes
        const std::string err = openError(kData + "ch2bet.nii.gz", opt);
        QVERIFY2(err.find("ch2bet.nii.gz") != std::string::npos && err.find("memory limit") != std::string::npos, err.c_str());
    }
};

QTEST_GUILESS_MAIN(TestIoReal)
#include "tst_io_real.moc"
