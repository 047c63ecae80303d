// Memory of a narrow-band OpenVDB level set (made here from an analytic sphere with OpenVDB's
// own tools) as a sparse grid: the reader densifies the band (step 4 of issue 9, keeping VDB
// sparse end to end, is not done), then the bricks that can reach the zero level are kept.
#include "core/build.h"
#include "io/open.h"
#include "sparse/sparsegrid.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <QDir>
#include <QtTest>

using namespace polyiso;

class TestSparseVdb : public QObject {
    Q_OBJECT
private slots:
    void levelSetMemory()
    {
        openvdb::initialize();
        // Radius 1 sphere, voxel 0.01 (about 200 voxels across), half band 3 voxels.
        auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), 0.01f, 3.0f);
        g->setName("sphere");
        QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT));
        const std::string path = POLYISO_TEST_OUT "/sparse-levelset.vdb";
        openvdb::io::File(path).write({g});
        const FieldInput in = openInput(path);
        const BuiltGrid b = buildGrid(in, BuildOptions{0, 4});
        RangeOfInterest roi;
        roi.isovalues = {0.0};
        roi.isoRange = {-0.005, 0.005}; // half a voxel either side of the surface
        const SparseGrid s = SparseGrid::build(*b.grid, roi);
        const double frac = double(s.gpuBytes()) / double(s.denseGpuBytes());
        qInfo("level set: dims %dx%dx%d, bricks stored %lld / %lld (constant %lld), GPU bytes sparse %lld vs dense %lld = %.1f%%",
              s.dims().x, s.dims().y, s.dims().z, (long long)s.storedCount(), (long long)s.brickCount(), (long long)s.constantCount(),
              (long long)s.gpuBytes(), (long long)s.denseGpuBytes(), 100.0 * frac);
        // The surface itself is in stored bricks: a point on the sphere evaluates to ~0.
        const double v = s.evalWS({1.0, 0.0, 0.0});
        QVERIFY2(std::abs(v) < 0.005, qPrintable(QString::number(v)));
        // Measured 36.9% (3222 of 17576 bricks, each with its (10/8)^3 apron): a regression limit
        // just above it. The target (<= 10% of dense) is not met by 8^3 bricks here.
        QVERIFY2(frac <= 0.42, qPrintable(QString::number(frac)));
    }
};

QTEST_APPLESS_MAIN(TestSparseVdb)
#include "tst_sparse_vdb.moc"
