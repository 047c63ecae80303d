// OpenVDB grids written with OpenVDB's own API: dense and sparse float grids, a level-set
// sphere, double grids, grids chosen by name, a flipped transform, and clear errors.
// OpenVDB first: Qt's foreach macro would break its headers.
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include "iotest.h"

#include "io/open.h"

#include <QtTest>

using namespace polyiso;
using namespace polyiso::testio;

namespace {
double fogValue(int i, int j, int k) { return 0.5 * i - 0.25 * j + 2.0 * k + 0.125; }

void writeGrids(const std::string& path, const openvdb::GridPtrVec& grids) { openvdb::io::File(path).write(grids); }

openvdb::FloatGrid::Ptr denseFog(const openvdb::Coord& lo, const openvdb::Coord& dims)
{
    auto g = openvdb::FloatGrid::create(0.0f);
    auto acc = g->getAccessor();
    for (int k = 0; k < dims.z(); ++k)
        for (int j = 0; j < dims.y(); ++j)
            for (int i = 0; i < dims.x(); ++i)
                acc.setValue(lo + openvdb::Coord(i, j, k), float(fogValue(i, j, k)));
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    return g;
}
} // namespace

class TestIoVdb : public QObject {
    Q_OBJECT
    std::string m_dir;
    std::string path(const std::string& n) const { return m_dir + "/" + n; }

private slots:
    void initTestCase()
    {
        openvdb::initialize();
        m_dir = scratchDir("vdb");
    }

    void denseFogWithTransform()
    {
        const openvdb::Coord lo(-3, 2, 10), dims(6, 5, 4);
        auto g = denseFog(lo, dims);
        g->setName("density");
        auto xf = openvdb::math::Transform::createLinearTransform(0.5);
        xf->postTranslate(openvdb::Vec3d(1, 2, 3));
        g->setTransform(xf);
        writeGrids(path("fog.vdb"), {g});
        VolumeInfo info;
        const FieldInput in = openInput(path("fog.vdb"), {}, &info);
        QCOMPARE(info.format, std::string("OpenVDB"));
        QCOMPARE(info.vdbGrid, std::string("density"));
        QCOMPARE(info.dims, glm::ivec3(6, 5, 4));
        QCOMPARE(info.spacing, glm::dvec3(0.5));
        const openvdb::Vec3d o = xf->indexToWorld(lo);
        const std::string err = checkVoxels(*in.volume, info.dims, diag(0.5, 0.5, 0.5), glm::dvec3(o.x(), o.y(), o.z()), fogValue);
        QVERIFY2(err.empty(), err.c_str());
    }

    void sparseGridFillsBackground()
    {
        auto g = openvdb::FloatGrid::create(-2.5f);
        g->setName("sparse");
        g->tree().setValue(openvdb::Coord(0, 0, 0), 7.0f);
        g->tree().setValue(openvdb::Coord(7, 3, 5), 9.0f);
        writeGrids(path("sparse.vdb"), {g});
        const FieldInput in = openInput(path("sparse.vdb"));
        const SampledField& f = *in.volume;
        QCOMPARE(f.grid.dims, glm::ivec3(8, 4, 6)); // active bounding box
        QCOMPARE(f.at(0, 0, 0), 7.0f);
        QCOMPARE(f.at(7, 3, 5), 9.0f);
        int background = 0;
        for (float v : f.values)
            background += v == -2.5f;
        QCOMPARE(background, 8 * 4 * 6 - 2);
    }

    void levelSetSphere()
    {
        auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.5f, 0, -0.5f), 0.1f, 3.0f);
        g->setName("sphere");
        writeGrids(path("sphere.vdb"), {g});
        VolumeInfo info;
        const FieldInput in = openInput(path("sphere.vdb"), {}, &info);
        QCOMPARE(in.defaultIsovalue, 0.0); // level set: iso 0
        const SampledField& f = *in.volume;
        // Active band around |p - c| = 1; the interior (inactive) holds -background.
        const glm::dvec3 c(0.5, 0, -0.5);
        int checked = 0;
        double worst = 0;
        for (int k = 0; k < f.grid.dims.z; ++k)
            for (int j = 0; j < f.grid.dims.y; ++j)
                for (int i = 0; i < f.grid.dims.x; ++i) {
                    const double d = glm::length(f.grid.cellCenterWS(i, j, k) - c) - 1.0;
                    const double v = f.at(i, j, k);
                    if (std::fabs(d) < 0.15) {
                        worst = std::max(worst, std::fabs(v - d));
                        ++checked;
                    }
                    if (d < -0.4)
                        QVERIFY(v < 0);
                    if (d > 0.4)
                        QVERIFY(v > 0);
                }
        QVERIFY(checked > 1000);
        QVERIFY2(worst < 0.02, std::to_string(worst).c_str());
        const glm::dvec3 lo = f.grid.box.lo, hi = f.grid.box.hi;
        QVERIFY(lo.x < -0.5 && hi.x > 1.5 && lo.z < -1.5 && hi.z > 0.5);
    }

    void gridsByNameAndTypes()
    {
        auto vel = openvdb::Vec3SGrid::create();
        vel->setName("vel");
        vel->tree().setValue(openvdb::Coord(1, 1, 1), openvdb::Vec3s(1, 0, 0));
        auto dens = denseFog(openvdb::Coord(0), openvdb::Coord(3, 3, 3));
        dens->setName("density");
        auto temp = openvdb::DoubleGrid::create(0.0);
        temp->setName("temperature");
        temp->tree().setValue(openvdb::Coord(2, 0, 0), 300.25);
        temp->tree().setValue(openvdb::Coord(0, 0, 0), 1e-3);
        writeGrids(path("multi.vdb"), {vel, dens, temp});

        VolumeInfo info;
        openInput(path("multi.vdb"), {}, &info);
        QCOMPARE(int(info.vdbGrids.size()), 3);
        // The default is the first float/double grid in the file's order.
        std::size_t firstReadable = 3;
        for (std::size_t g = 0; g < 3; ++g) {
            QCOMPARE(info.vdbGrids[g].readable, info.vdbGrids[g].name != "vel");
            if (info.vdbGrids[g].readable && firstReadable == 3)
                firstReadable = g;
        }
        QCOMPARE(info.vdbGrid, info.vdbGrids[firstReadable].name);
        const std::string text = formatInfo(info);
        for (const char* want : {"\"vel\"", "\"density\"", "\"temperature\""})
            QVERIFY2(text.find(want) != std::string::npos, text.c_str());

        OpenOptions opt;
        opt.vdbGrid = "temperature";
        const FieldInput t = openInput(path("multi.vdb"), opt, &info);
        QCOMPARE(info.valueType, std::string("double"));
        QCOMPARE(t.volume->grid.dims, glm::ivec3(3, 1, 1));
        QCOMPARE(t.volume->at(2, 0, 0), 300.25f);
        QCOMPARE(t.volume->at(0, 0, 0), 1e-3f);

        opt.vdbGrid = "vel";
        std::string err = openError(path("multi.vdb"), opt);
        QVERIFY2(err.find("multi.vdb") != std::string::npos && err.find("no float or double grid named \"vel\"") != std::string::npos,
                 err.c_str());
        opt.vdbGrid = "nope";
        err = openError(path("multi.vdb"), opt);
        QVERIFY2(err.find("\"temperature\"") != std::string::npos, err.c_str()); // lists the grids
    }

    void flippedTransformKeepsWorldPositions()
    {
        const openvdb::Coord lo(0, 0, 0), dims(4, 3, 5);
        auto g = denseFog(lo, dims);
        openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
        m.setToScale(openvdb::Vec3d(-0.5, 1.0, 2.0));
        m.setTranslation(openvdb::Vec3d(3, 0, 0));
        g->setTransform(openvdb::math::Transform::createLinearTransform(m));
        g->setName("flipped");
        writeGrids(path("flipped.vdb"), {g});
        VolumeInfo info;
        const FieldInput in = openInput(path("flipped.vdb"), {}, &info);
        QCOMPARE(QString::fromStdString(info.orientation), QString("x=-i y=+j z=+k"));
        const std::string err = checkVoxels(*in.volume, glm::ivec3(4, 3, 5), diag(-0.5, 1, 2), glm::dvec3(3, 0, 0), fogValue);
        QVERIFY2(err.empty(), err.c_str());
    }

    void errors()
    {
        auto empty = openvdb::FloatGrid::create(1.0f);
        empty->setName("empty");
        writeGrids(path("empty.vdb"), {empty});
        std::string err = openError(path("empty.vdb"));
        QVERIFY2(err.find("no active voxels") != std::string::npos, err.c_str());

        auto vel = openvdb::Vec3SGrid::create();
        vel->setName("v");
        writeGrids(path("vec.vdb"), {vel});
        err = openError(path("vec.vdb"));
        QVERIFY2(err.find("no float or double grid") != std::string::npos, err.c_str());

        // Two voxels 3000 apart: the dense box would be 3001^3 voxels.
        auto far = openvdb::FloatGrid::create(0.0f);
        far->setName("far");
        far->tree().setValue(openvdb::Coord(0, 0, 0), 1.0f);
        far->tree().setValue(openvdb::Coord(3000, 3000, 3000), 1.0f);
        writeGrids(path("far.vdb"), {far});
        err = openError(path("far.vdb"));
        QVERIFY2(err.find("far.vdb") != std::string::npos && err.find("3001x3001x3001") != std::string::npos, err.c_str());
    }
};

QTEST_GUILESS_MAIN(TestIoVdb)
#include "tst_io_vdb.moc"
