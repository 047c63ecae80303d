// OpenVDB grids written with OpenVDB's own API: dense and sparse float grids, a level-set
// sphere, double grids, grids chosen by name, a flipped transform, and clear errors. The grids
// stay sparse (FieldInput::blocks): their samples, uniform regions and statistics are checked
// against the tree itself and against the whole box read at once.
// OpenVDB first: Qt's foreach macro would break its headers.
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include "iotest.h"
#include "testwriters.h"

#include "core/build.h"
#include "io/open.h"

#include <QtTest>

#include <cstring>
#include <random>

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

/// The samples of a VDB input, read whole through its block volume (which it must have).
SampledField samplesOf(const FieldInput& in)
{
    if (!in.blocks || in.volume)
        throw std::runtime_error("the OpenVDB input is not a block volume");
    return readAllBlocks(*in.blocks);
}

/// First difference between readBlock(lo, hi) and the same part of the whole volume, or "".
std::string compareBlock(const BlockVolume& b, const SampledField& whole, const glm::ivec3& lo, const glm::ivec3& hi)
{
    const glm::ivec3 n = hi - lo;
    std::vector<float> part(std::size_t(n.x) * n.y * n.z, -12345.0f);
    b.readBlock(lo, hi, part.data());
    std::size_t t = 0;
    for (int k = lo.z; k < hi.z; ++k)
        for (int j = lo.y; j < hi.y; ++j)
            for (int i = lo.x; i < hi.x; ++i, ++t)
                if (part[t] != whole.at(i, j, k)) {
                    std::ostringstream os;
                    os << "readBlock [" << lo.x << "," << lo.y << "," << lo.z << ")-[" << hi.x << "," << hi.y << "," << hi.z << ") cell ("
                       << i << "," << j << "," << k << "): " << part[t] << " vs " << whole.at(i, j, k);
                    return os.str();
                }
    return {};
}

/// A random box of cells inside `dims`, edges in [1, maxEdge].
std::pair<glm::ivec3, glm::ivec3> randomBox(std::mt19937& rng, const glm::ivec3& dims, int maxEdge)
{
    glm::ivec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
        const int e = std::uniform_int_distribution<int>(1, std::min(maxEdge, dims[a]))(rng);
        lo[a] = std::uniform_int_distribution<int>(0, dims[a] - e)(rng);
        hi[a] = lo[a] + e;
    }
    return {lo, hi};
}
} // namespace

class TestIoVdb : public ScratchTest {
    Q_OBJECT

private slots:
    void initTestCase() { openvdb::initialize(); }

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
        const std::string err = checkVoxels(samplesOf(in), info.dims, diag(0.5, 0.5, 0.5), glm::dvec3(o.x(), o.y(), o.z()), fogValue);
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
        const SampledField f = samplesOf(in);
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
        const SampledField f = samplesOf(in);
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
        const SampledField tf = samplesOf(t);
        QCOMPARE(tf.grid.dims, glm::ivec3(3, 1, 1));
        QCOMPARE(tf.at(2, 0, 0), 300.25f);
        QCOMPARE(tf.at(0, 0, 0), 1e-3f);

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
        const std::string err = checkVoxels(samplesOf(in), glm::ivec3(4, 3, 5), diag(-0.5, 1, 2), glm::dvec3(3, 0, 0), fogValue);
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

        // Two voxels 3000 apart: the box is 3001^3 voxels, more than a dense build accepts
        // (kMaxTotalCells), but the tree stays sparse: opening succeeds, the block volume reads
        // it, and only a dense build fails, naming the size and the limit.
        auto far = openvdb::FloatGrid::create(0.0f);
        far->setName("far");
        far->tree().setValue(openvdb::Coord(0, 0, 0), 1.0f);
        far->tree().setValue(openvdb::Coord(3000, 3000, 3000), 1.0f);
        writeGrids(path("far.vdb"), {far});
        VolumeInfo info;
        const FieldInput in = openInput(path("far.vdb"), {}, &info);
        QVERIFY(in.blocks && !in.volume);
        QCOMPARE(in.nativeGrid().dims, glm::ivec3(3001));
        QCOMPARE(in.nativeGrid().box.lo, glm::dvec3(-0.5));
        QCOMPARE(in.nativeGrid().box.hi, glm::dvec3(3000.5));
        float corner[8];
        in.blocks->readBlock({2999, 2999, 2999}, {3001, 3001, 3001}, corner);
        for (int t = 0; t < 8; ++t)
            QCOMPARE(corner[t], t == 7 ? 1.0f : 0.0f);
        in.blocks->readBlock({0, 0, 0}, {2, 2, 2}, corner);
        for (int t = 0; t < 8; ++t)
            QCOMPARE(corner[t], t == 0 ? 1.0f : 0.0f);
        QCOMPARE(in.blocks->uniformValue({8, 0, 0}, {2992, 3001, 3001}), std::optional<float>(0.0f));
        QCOMPARE(in.blocks->uniformValue({0, 0, 0}, {3001, 3001, 3001}), std::optional<float>());
        QCOMPARE(info.valueRange, glm::dvec2(0.0, 1.0));
        const std::int64_t total = 3001LL * 3001 * 3001;
        QCOMPARE(info.histogram.front(), total - 2);
        QCOMPARE(info.histogram.back(), std::int64_t(2));
        for (const std::string what : {"readAllBlocks", "buildGrid"}) {
            err.clear();
            try {
                if (what == "readAllBlocks")
                    readAllBlocks(*in.blocks);
                else
                    buildGrid(in, {});
            } catch (const InputError& e) {
                err = e.what();
            }
            QVERIFY2(err.find("3001x3001x3001") != std::string::npos && err.find("exceeds the limit") != std::string::npos,
                     (what + ": " + err).c_str());
        }
        // The memory limit bounds what the block volume holds: here the coarse table
        // (376^3 blocks of 4 bytes = 202 MiB) does not fit in 100 MiB.
        OpenOptions small;
        small.memoryLimitBytes = 100LL << 20;
        err = openError(path("far.vdb"), small);
        QVERIFY2(err.find("far.vdb") != std::string::npos && err.find("coarse table") != std::string::npos &&
                     err.find("memory limit of 100 MiB") != std::string::npos,
                 err.c_str());
        // Voxels at the edge of the 32-bit index space (fuzz_vdb: the box's size overflowed).
        auto edge = openvdb::FloatGrid::create(0.0f);
        edge->setName("edge");
        edge->tree().setValue(openvdb::Coord(std::numeric_limits<std::int32_t>::max() - 1, 0, 0), 1.0f);
        writeGrids(path("edge.vdb"), {edge});
        err = openError(path("edge.vdb"));
        QVERIFY2(err.find("edge.vdb") != std::string::npos && err.find("beyond +-2^30") != std::string::npos, err.c_str());
        // A box longer than the per-axis limit still fails before anything is read.
        auto longer = openvdb::FloatGrid::create(0.0f);
        longer->setName("long");
        longer->tree().setValue(openvdb::Coord(0, 0, 0), 1.0f);
        longer->tree().setValue(openvdb::Coord(5000, 0, 0), 1.0f);
        writeGrids(path("long.vdb"), {longer});
        err = openError(path("long.vdb"));
        QVERIFY2(err.find("long.vdb") != std::string::npos && err.find("5001x1x1") != std::string::npos &&
                     err.find("at most 4096 voxels per axis") != std::string::npos,
                 err.c_str());
    }

    /// readBlock of sub-blocks equals the same part of the whole volume, and the whole volume
    /// holds, at each cell centre, the tree's value at the index point of that world position
    /// (identity, flipped and permuted transforms).
    void readBlockMatchesTree()
    {
        auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.2f, -0.1f, 0.3f), 0.05f, 3.0f);
        openvdb::math::Mat4d permuted = openvdb::math::Mat4d::zero();
        permuted[0][2] = 0.05;  // index i -> world +z
        permuted[1][0] = -0.05; // index j -> world -x
        permuted[2][1] = 0.1;   // index k -> world +y (twice the step)
        permuted[3][3] = 1.0;
        permuted.setTranslation(openvdb::Vec3d(1, 2, -3));
        openvdb::math::Mat4d flipped = openvdb::math::Mat4d::identity();
        flipped.setToScale(openvdb::Vec3d(-0.05, 0.05, -0.05));
        const std::pair<const char*, openvdb::math::Transform::Ptr> cases[] = {
            {"x=+i y=+j z=+k", openvdb::math::Transform::createLinearTransform(0.05)},
            {"x=-i y=+j z=-k", openvdb::math::Transform::createLinearTransform(flipped)},
            {"x=-j y=+k z=+i", openvdb::math::Transform::createLinearTransform(permuted)},
        };
        std::mt19937 rng(7);
        for (const auto& [orientation, xf] : cases) {
            sphere->setTransform(xf);
            sphere->setName("s");
            writeGrids(path("oriented.vdb"), {sphere});
            VolumeInfo info;
            const FieldInput in = openInput(path("oriented.vdb"), {}, &info);
            QCOMPARE(QString::fromStdString(info.orientation), QString(orientation));
            const SampledField whole = samplesOf(in);
            auto acc = sphere->getConstAccessor();
            for (int k = 0; k < whole.grid.dims.z; ++k)
                for (int j = 0; j < whole.grid.dims.y; ++j)
                    for (int i = 0; i < whole.grid.dims.x; ++i) {
                        const glm::dvec3 p = whole.grid.cellCenterWS(i, j, k);
                        const openvdb::Vec3d s = xf->worldToIndex(openvdb::Vec3d(p.x, p.y, p.z));
                        const openvdb::Coord c(int(std::lround(s.x())), int(std::lround(s.y())), int(std::lround(s.z())));
                        for (int a = 0; a < 3; ++a)
                            QVERIFY2(std::fabs(s[a] - c[a]) < 1e-6, orientation);
                        if (acc.getValue(c) != whole.at(i, j, k))
                            QFAIL(qPrintable(QString("%1: cell (%2,%3,%4)").arg(orientation).arg(i).arg(j).arg(k)));
                    }
            // blockPhase: every leaf of the tree is the 8^3 cell block that starts at the phase.
            const glm::ivec3 phase = in.blocks->blockPhase();
            int leaves = 0;
            for (auto leaf = sphere->tree().cbeginLeaf(); leaf; ++leaf, ++leaves) {
                glm::ivec3 lo(std::numeric_limits<int>::max());
                for (const openvdb::Coord c : {leaf->origin(), leaf->origin().offsetBy(7)}) {
                    const openvdb::Vec3d w = xf->indexToWorld(c);
                    lo = glm::min(lo, glm::ivec3(glm::floor(whole.grid.worldToGrid(glm::dvec3(w.x(), w.y(), w.z())))));
                }
                for (int r = 0; r < 3; ++r)
                    QVERIFY2(((lo[r] - phase[r]) % 8 + 8) % 8 == 0,
                             qPrintable(QString("%1: leaf starts at cell %2 on axis %3, phase %4").arg(orientation).arg(lo[r]).arg(r).arg(phase[r])));
            }
            QVERIFY(leaves > 10);
            QVERIFY(phase != glm::ivec3(0)); // this sphere's box does not start on a leaf
            for (int t = 0; t < 300; ++t) {
                const auto [lo, hi] = randomBox(rng, whole.grid.dims, 20);
                const std::string err = compareBlock(*in.blocks, whole, lo, hi);
                QVERIFY2(err.empty(), (std::string(orientation) + ": " + err).c_str());
            }
            const std::string err = compareBlock(*in.blocks, whole, glm::ivec3(0), whole.grid.dims);
            QVERIFY2(err.empty(), err.c_str());
        }
    }

    /// uniformValue never claims a value for a region that is not uniform, and claims the
    /// inside / outside value for boxes far from the narrow band.
    void uniformValueIsConservative()
    {
        const double voxel = 1.0 / 60.0; // radius 60 voxels, half band 3 voxels
        const glm::dvec3 centre(0.1, 0.0, -0.2);
        auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.1f, 0.0f, -0.2f), float(voxel), 3.0f);
        g->setName("sphere");
        writeGrids(path("uniform.vdb"), {g});
        const FieldInput in = openInput(path("uniform.vdb"));
        const SampledField whole = samplesOf(in);
        const float outside = g->background(), inside = -g->background();
        std::mt19937 rng(11);
        int claimed = 0, farBoxes = 0;
        for (int t = 0; t < 3000; ++t) {
            const auto [lo, hi] = randomBox(rng, whole.grid.dims, 24);
            const std::optional<float> u = in.blocks->uniformValue(lo, hi);
            if (u) {
                ++claimed;
                for (int k = lo.z; k < hi.z; ++k)
                    for (int j = lo.y; j < hi.y; ++j)
                        for (int i = lo.x; i < hi.x; ++i)
                            if (whole.at(i, j, k) != *u)
                                QFAIL(qPrintable(QString("box claimed uniform %1 holds %2 at (%3,%4,%5)")
                                                     .arg(*u)
                                                     .arg(whole.at(i, j, k))
                                                     .arg(i)
                                                     .arg(j)
                                                     .arg(k)));
            }
            // Far from the band (more than the band + a leaf diagonal + a block diagonal), no
            // leaf block is touched: the box must be claimed, with the right sign.
            const glm::dvec3 pLo = whole.grid.cellCenterWS(lo.x, lo.y, lo.z);
            const glm::dvec3 pHi = whole.grid.cellCenterWS(hi.x - 1, hi.y - 1, hi.z - 1);
            const glm::dvec3 nearest = glm::clamp(centre, pLo, pHi);
            double farthest = 0;
            for (int c = 0; c < 8; ++c)
                farthest = std::max(farthest,
                                    glm::length(glm::dvec3(c & 1 ? pHi.x : pLo.x, c & 2 ? pHi.y : pLo.y, c & 4 ? pHi.z : pLo.z) - centre));
            const double margin = (3.0 + 2.0 * 8.0 * std::sqrt(3.0) + 2.0) * voxel;
            const bool farInside = farthest < 1.0 - margin, farOutside = glm::length(nearest - centre) > 1.0 + margin;
            if (farInside || farOutside) {
                ++farBoxes;
                QVERIFY2(u && *u == (farInside ? inside : outside),
                         qPrintable(QString("box at (%1,%2,%3) far from the band not claimed").arg(lo.x).arg(lo.y).arg(lo.z)));
            }
        }
        QVERIFY2(farBoxes > 40 && claimed >= farBoxes, qPrintable(QString("%1 far, %2 claimed").arg(farBoxes).arg(claimed)));
        qInfo("uniformValue: %d of 3000 random boxes claimed uniform, %d far from the band", claimed, farBoxes);
        // The corners of the box are outside, its centre inside.
        const glm::ivec3 d = whole.grid.dims;
        for (int c = 0; c < 8; ++c) {
            const glm::ivec3 lo(c & 1 ? d.x - 10 : 0, c & 2 ? d.y - 10 : 0, c & 4 ? d.z - 10 : 0);
            QCOMPARE(in.blocks->uniformValue(lo, lo + 10), std::optional<float>(outside));
        }
        const glm::ivec3 mid = glm::ivec3(glm::round(whole.grid.worldToGrid(centre)));
        QCOMPARE(in.blocks->uniformValue(mid - 16, mid + 16), std::optional<float>(inside));
        // A line across the band is never uniform.
        QCOMPARE(in.blocks->uniformValue(glm::ivec3(0, d.y / 2, d.z / 2), glm::ivec3(d.x, d.y / 2 + 1, d.z / 2 + 1)),
                 std::optional<float>());
    }

    /// valueRange() and histogram() are exact over every voxel of the box: equal to those of the
    /// whole box read at once, for a level set and for a double grid with tiles, leaves that
    /// reach out of the box, a leaf wholly outside it and background inside it.
    void statisticsMatchWholeBox()
    {
        auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), 0.04f, 3.0f);
        sphere->setName("sphere");
        auto tiles = openvdb::DoubleGrid::create(5.0);
        tiles->setName("tiles");
        tiles->tree().fill(openvdb::CoordBBox(openvdb::Coord(-64), openvdb::Coord(63)), 2.0, false); // inactive tiles
        tiles->tree().setValue(openvdb::Coord(-21, -3, 5), -1.5);
        tiles->tree().setValue(openvdb::Coord(30, 80, 17), 4.25); // y > 63: background inside the box
        tiles->tree().setValue(openvdb::Coord(3, 4, 5), 3.0);
        tiles->tree().setValueOff(openvdb::Coord(100, 0, 0), 7.0); // a leaf outside the box
        tiles->tree().setValueOff(openvdb::Coord(-20, 0, 6), 6.0); // an inactive voxel inside it
        writeGrids(path("stats.vdb"), {sphere, tiles});
        for (const char* name : {"sphere", "tiles"}) {
            OpenOptions opt;
            opt.vdbGrid = name;
            VolumeInfo info;
            const FieldInput in = openInput(path("stats.vdb"), opt, &info);
            const SampledField whole = samplesOf(in);
            const glm::dvec2 range = whole.valueRange();
            QCOMPARE(in.blocks->valueRange(), range);
            QCOMPARE(info.valueRange, range);
            for (int bins : {1, 7, 256}) {
                const auto h = in.blocks->histogram(bins);
                QVERIFY2(h == histogram(whole.values, range, bins), name);
                std::int64_t sum = 0;
                for (auto c : h)
                    sum += c;
                QCOMPARE(sum, whole.grid.cellCount());
            }
            QVERIFY(info.histogram == histogram(whole.values, range, kInfoHistogramBins));
            if (std::string(name) == "tiles") {
                QCOMPARE(range, glm::dvec2(-1.5, 6.0));
                QVERIFY(std::count(whole.values.begin(), whole.values.end(), 5.0f) > 0);
                QVERIFY(std::count(whole.values.begin(), whole.values.end(), 2.0f) > 0);
            }
        }
    }

    /// io::File writes DelayedLoadMetadata into every grid: per-leaf masks and compressed sizes,
    /// raw for a few leaves and Blosc-compressed for many. Both forms read; a leaf count or an
    /// array length that does not fit the metadata's bytes is refused, naming the file, before
    /// OpenVDB allocates the count it reads (fuzz_vdb: a count of 2^32 - 2^16 + 1 allocated 4 GiB).
    void delayedLoadMetadata()
    {
        auto few = denseFog(openvdb::Coord(0), openvdb::Coord(3, 2, 2));
        few->setName("few");
        auto many = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), 0.02f, 3.0f);
        many->setName("many");
        QVERIFY(many->tree().leafCount() > 1000);
        // 8 leaves: a raw mask array (8 bytes), and 64 bytes of sizes that OpenVDB pads to 128
        // before Blosc compresses them (its header then says 128).
        auto padded = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0.0f), 0.5f, 2.0f);
        padded->setName("padded");
        QCOMPARE(int(padded->tree().leafCount()), 8);
        const std::string tag = "__delayedload";
        // The metadata's value: its length, then the leaf count and the mask array's length
        // (0 = raw), read from a file written by OpenVDB.
        struct Value {
            std::size_t at = 0; // offset of the length field
            std::uint32_t n = 0, count = 0, maskBytes = 0;
        };
        const auto find = [&](const std::string& bytes) {
            Value v;
            const std::size_t t = bytes.find(tag);
            if (t == std::string::npos)
                return v;
            v.at = t + tag.size();
            std::memcpy(&v.n, bytes.data() + v.at, 4);
            std::memcpy(&v.count, bytes.data() + v.at + 4, 4);
            std::memcpy(&v.maskBytes, bytes.data() + v.at + 8, 4);
            return v;
        };
        for (const auto& grid : {openvdb::GridBase::Ptr(few), openvdb::GridBase::Ptr(many), openvdb::GridBase::Ptr(padded)}) {
            const std::string name = grid->getName(), file = path("delayed-" + name + ".vdb");
            writeGrids(file, {grid});
            const std::vector<unsigned char> raw = readBytes(file);
            const std::string bytes(raw.begin(), raw.end());
            const Value v = find(bytes);
            QVERIFY2(v.at > 0, name.c_str());
            QCOMPARE(std::size_t(v.count), std::size_t(openvdb::gridPtrCast<openvdb::FloatGrid>(grid)->tree().leafCount()));
            if (name == "many") {
                QVERIFY2(v.maskBytes > 0, "many leaves: a Blosc-compressed mask array");
            } else {
                QCOMPARE(v.maskBytes, 0u); // raw
            }
            if (name == "padded") {
                std::uint32_t sizesBytes = 0, sizesUncompressed = 0;
                std::memcpy(&sizesBytes, bytes.data() + v.at + 12 + v.count, 4);
                std::memcpy(&sizesUncompressed, bytes.data() + v.at + 16 + v.count + 4, 4);
                QVERIFY2(sizesBytes > 0 && sizesBytes != 0xffffffffu, "a Blosc-compressed size array");
                QCOMPARE(sizesUncompressed, 128u); // 8 sizes of 8 bytes, padded
            }
            QVERIFY(!samplesOf(openInput(file, {})).values.empty());

            // A leaf count beyond what the file can hold, and (raw) one leaf more than the bytes carry.
            for (const std::uint32_t count : {0xffff0001u, v.count + (v.maskBytes == 0 ? 1u : 0u)}) {
                if (count == v.count)
                    continue; // a Blosc array names its own length: checked below
                std::string bad = bytes;
                std::memcpy(bad.data() + v.at + 4, &count, 4);
                const std::string badPath = path("delayed-count-" + name + ".vdb");
                writeBytes(badPath, {bad.begin(), bad.end()});
                const std::string err = openError(badPath);
                QVERIFY2(err.find(badPath) != std::string::npos && err.find("corrupt OpenVDB") != std::string::npos &&
                             (err.find("delayed-load") != std::string::npos || err.find("Blosc") != std::string::npos),
                         err.c_str());
            }
            if (v.maskBytes > 0) {
                // The Blosc header's uncompressed size must be one byte per leaf.
                std::string bad = bytes;
                const std::uint32_t lie = v.count * 2;
                std::memcpy(bad.data() + v.at + 12 + 4, &lie, 4);
                const std::string badPath = path("delayed-blosc-" + name + ".vdb");
                writeBytes(badPath, {bad.begin(), bad.end()});
                const std::string err = openError(badPath);
                QVERIFY2(err.find(badPath) != std::string::npos && err.find("Blosc mask array") != std::string::npos, err.c_str());
            }
        }
    }

    /// A tree with a non-finite voxel in the box (NaN, or a double too large for float) is read
    /// densely so that the NaN policy applies: replaced by the nearest finite value along x.
    void nonFiniteFallsBackToDense()
    {
        auto nan = openvdb::FloatGrid::create(0.0f);
        nan->setName("nan");
        for (int i = 0; i < 4; ++i)
            nan->tree().setValue(openvdb::Coord(i, 0, 0), float(i + 1));
        nan->tree().setValue(openvdb::Coord(1, 0, 0), std::numeric_limits<float>::quiet_NaN());
        auto huge = openvdb::DoubleGrid::create(0.0);
        huge->setName("huge");
        for (int i = 0; i < 4; ++i)
            huge->tree().setValue(openvdb::Coord(i, 0, 0), double(i + 1));
        huge->tree().setValue(openvdb::Coord(2, 0, 0), 1e300);
        writeGrids(path("nonfinite.vdb"), {nan, huge});
        const std::pair<const char*, std::vector<float>> cases[] = {{"nan", {1, 1, 3, 4}}, {"huge", {1, 2, 2, 4}}};
        for (const auto& [name, want] : cases) {
            OpenOptions opt;
            opt.vdbGrid = name;
            VolumeInfo info;
            const FieldInput in = openInput(path("nonfinite.vdb"), opt, &info);
            QVERIFY2(in.volume && !in.blocks, name);
            QCOMPARE(info.nonFiniteReplaced, std::int64_t(1));
            QVERIFY(!info.warnings.empty() && info.warnings.back().find("NaN/Inf") != std::string::npos);
            QCOMPARE(in.volume->values, want);
            QCOMPARE(info.valueRange, glm::dvec2(1.0, 4.0));
        }
    }
};

QTEST_GUILESS_MAIN(TestIoVdb)
#include "tst_io_vdb.moc"
