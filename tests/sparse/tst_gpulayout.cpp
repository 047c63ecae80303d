// What the renderer uploads, checked without GL: outward rounding to float and half, the atlas
// layout, the memory model against the arrays actually built, the sparse pyramid, the slot table
// and the atlas texels with their cell ranges and sub-brick mips.
#include "core/analytic.h"
#include "core/bounds.h"
#include "core/build.h"
#include "sparse/gpulayout.h"
#include "sparse/sparsegrid.h"
#include "../common/datatable.h"

#include <QtTest>

#include <glm/gtc/packing.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace polyiso;
using polyiso::test::addColumns;
using polyiso::test::addRows;

namespace {
// A sphere grid bricked so that it has stored, empty and edge bricks (N = 20 is not a multiple
// of every brick size used).
SparseGrid sphereSparse(const BuiltGrid& b, int brick)
{
    RangeOfInterest roi;
    roi.isovalues = {0.36};
    return SparseGrid::build(*b.grid, roi, {brick, 0});
}

std::size_t at(const glm::ivec3& p, const glm::ivec3& d)
{
    return std::size_t(p.x) + std::size_t(d.x) * (std::size_t(p.y) + std::size_t(d.y) * std::size_t(p.z));
}

constexpr double kInf = std::numeric_limits<double>::infinity();
} // namespace

class TestGpuLayout : public QObject {
    Q_OBJECT
    BuiltGrid m_sphere; // 20^3 cells
    BuiltGrid m_ml;     // Marschner-Lobb, 12^3 cells

private slots:
    void initTestCase()
    {
        FieldInput sphere, ml;
        sphere.source = std::shared_ptr<const FieldSource>(makeAnalytic("sphere"));
        ml.source = std::shared_ptr<const FieldSource>(makeAnalytic("marschner-lobb"));
        m_sphere = buildGrid(sphere, BuildOptions{20});
        m_ml = buildGrid(ml, BuildOptions{12});
    }

    void floatOutwardContainsTheDoubleRange_data()
    {
        addRows<double>("v", {
            {"0.1", 0.1},
            {"-0.1", -0.1},
            {"exact 0.5", 0.5},
            {"zero", 0.0},
            {"1/3", 1.0 / 3.0},
            {"denormal", 1e-320},
            {"past float max", 1e39},
            {"-1e39", -1e39}
        });
    }
    void floatOutwardContainsTheDoubleRange()
    {
        QFETCH(double, v);
        const float lo = floatBelow(v), hi = floatAbove(v);
        QVERIFY(double(lo) <= v && v <= double(hi));
        // Tight: the next float inwards is on the wrong side (or v is a float).
        QVERIFY(double(std::nextafter(lo, std::numeric_limits<float>::infinity())) > v || double(lo) == v);
        QVERIFY(double(std::nextafter(hi, -std::numeric_limits<float>::infinity())) < v || double(hi) == v);
        if (double(float(v)) == v)
            QVERIFY(lo == hi);
        const glm::vec2 r = floatOutward({v, v});
        QCOMPARE(r.x, lo);
        QCOMPARE(r.y, hi);
        QVERIFY(std::isnan(floatBelow(std::nan(""))));
    }

    void halfOutwardContainsTheValue_data()
    {
        addRows<double>("v", {
            {"0.1", 0.1},
            {"-0.1", -0.1},
            {"exact 1.5", 1.5},
            {"+0", 0.0},
            {"tiny positive", 1e-9}, // below the smallest half denormal
            {"tiny negative", -1e-9},
            {"half max", 65504.0},
            {"past half max", 70000.0},
            {"-70000", -70000.0}
        });
    }
    void halfOutwardContainsTheValue()
    {
        QFETCH(double, v);
        const std::uint16_t lo = gpu::halfBelow(v), hi = gpu::halfAbove(v);
        QVERIFY(gpu::halfValue(lo) <= v && v <= gpu::halfValue(hi));
        QCOMPARE(gpu::toHalf(v), glm::packHalf1x16(float(v)));
        if (gpu::halfValue(gpu::toHalf(v)) == v)
            QCOMPARE(gpu::halfValue(lo), gpu::halfValue(hi));
        // Tight: no half lies strictly between lo and v (checked with the nearest half of v).
        const double nearest = gpu::halfValue(gpu::toHalf(v));
        QVERIFY(gpu::halfValue(lo) == nearest || gpu::halfValue(hi) == nearest);
        if (v > 65504.0)
            QCOMPARE(hi, gpu::kHalfPosInf);
        if (v < -65504.0)
            QCOMPARE(lo, gpu::kHalfNegInf);
    }

    void atlasLayoutHoldsEverySlotWithinTheLimit_data()
    {
        addColumns<qint64, int, int, bool>("stored", "edge", "max3D", "fits");
        QTest::newRow("none") << qint64(0) << 10 << 2048 << true;
        QTest::newRow("one") << qint64(1) << 10 << 2048 << true;
        QTest::newRow("cube 100") << qint64(100) << 10 << 2048 << true;
        QTest::newRow("101") << qint64(101) << 10 << 2048 << true;
        QTest::newRow("many") << qint64(20000) << 10 << 2048 << true;
        QTest::newRow("flat: 4 slots per axis") << qint64(60) << 10 << 40 << true;
        QTest::newRow("too many") << qint64(65) << 10 << 40 << false;
        QTest::newRow("slot over the limit") << qint64(1) << 66 << 64 << false;
    }
    void atlasLayoutHoldsEverySlotWithinTheLimit()
    {
        QFETCH(qint64, stored);
        QFETCH(int, edge);
        QFETCH(int, max3D);
        QFETCH(bool, fits);
        const gpu::AtlasLayout l = gpu::atlasLayout(stored, edge, max3D);
        QCOMPARE(l.fits, fits);
        if (!fits)
            return;
        QVERIFY(l.slotCount() >= std::max<qint64>(1, stored));
        QVERIFY(glm::all(glm::lessThanEqual(l.texels(), glm::ivec3(max3D))));
        QCOMPARE(l.texels(), l.slotsPerAxis * edge);
        // Close to a cube: the last layer is needed, and x is the cube root rounded up (or the limit).
        QVERIFY(std::int64_t(l.slotsPerAxis.x) * l.slotsPerAxis.y * (l.slotsPerAxis.z - 1) < std::max<qint64>(1, stored));
        // Slot origins are distinct and inside the layout.
        for (std::int64_t s = 0; s < l.slotCount(); s += std::max<std::int64_t>(1, l.slotCount() / 97)) {
            const glm::ivec3 o = l.slotOrigin(s);
            QVERIFY(glm::all(glm::lessThan(o, l.slotsPerAxis)) && glm::all(glm::greaterThanEqual(o, glm::ivec3(0))));
            QCOMPARE(std::int64_t(at(o, l.slotsPerAxis)), s);
        }
    }

    void memoryModelCountsWhatIsBuilt()
    {
        // Sub-brick levels and cell-range bytes, by hand.
        QCOMPARE(gpu::subBrickLevels(8), 2);
        QCOMPARE(gpu::subBrickLevels(4), 2);
        QCOMPARE(gpu::subBrickLevels(6), 1);
        QCOMPARE(gpu::subBrickLevels(5), 0);
        QCOMPARE(gpu::cellRangeBytesPerSlot(8), (512 + 64 + 8) * 4);
        QCOMPARE(gpu::cellRangeBytesPerSlot(6), (216 + 27) * 4);
        QCOMPARE(gpu::sparseSlotBytes(8), 1000 * 4 + (512 + 64 + 8) * 4);
        QCOMPARE(gpu::sparseSlotBytes(8, true), 1000 * 2 + (512 + 64 + 8) * 4);
        QCOMPARE(gpu::pyramidTexels({1, 1, 1}), std::int64_t(1));
        QCOMPARE(gpu::pyramidTexels({5, 3, 2}), std::int64_t(30 + 3 * 2 * 1 + 2 * 1 * 1 + 1));

        // Dense: the model's pyramid equals the pyramid BoundsPyramid builds, the coefficients
        // the float texture, PaperMarch 27 floats per cell.
        const BuiltGrid& b = m_sphere;
        const glm::ivec3 d = b.grid->dims();
        const gpu::DenseGpuBytes dense = gpu::denseGpuBytes(d);
        QCOMPARE(dense.pyramid, b.pyramid->bytes());
        QCOMPARE(dense.pyramid, std::int64_t(gpu::flattenPyramid(*b.pyramid).texels.size()) * gpu::kPyramidTexelBytes);
        QCOMPARE(dense.coefficients, b.grid->floatBytes());
        QCOMPARE(dense.cellBounds, std::int64_t(d.x) * d.y * d.z * 8);
        QCOMPARE(dense.paperMonomials, std::int64_t(d.x) * d.y * d.z * 27 * 4);
        QCOMPARE(dense.total(), dense.exact() + dense.paperMonomials);

        // Sparse: SparseGrid::gpuBytes is the model at the stored count; the arrays built for
        // the upload have exactly the model's sizes at the layout's slot count.
        const SparseGrid s = sphereSparse(b, 4);
        QVERIFY(s.storedCount() > 0);
        const gpu::SparseGpuBytes model = gpu::sparseGpuBytes(s.storedCount(), 4, s.brickDims());
        QCOMPARE(s.gpuBytes(), model.total());
        QCOMPARE(s.gpuBytesHalf(), gpu::sparseGpuBytes(s.storedCount(), 4, s.brickDims(), true).total());
        QCOMPARE(model.atlas, s.coefficientBytes());
        const gpu::AtlasLayout layout = gpu::atlasLayout(s.storedCount(), s.slotEdge(), 2048);
        const gpu::SparseGpuBytes held = gpu::sparseGpuBytes(layout.slotCount(), 4, s.brickDims());
        const gpu::SparseAtlasTexels t = gpu::sparseAtlasTexels(s, layout, false);
        QCOMPARE(std::int64_t(t.atlasFloat.size()) * gpu::kCoefficientBytes, held.atlas);
        std::int64_t rangeBytes = 0;
        for (const auto& level : t.cellRanges)
            rangeBytes += std::int64_t(level.size()) * 2;
        QCOMPARE(rangeBytes, held.cellBounds);
        QCOMPARE(std::int64_t(gpu::flattenPyramid(gpu::sparsePyramid(s, 0.0)).texels.size()) * gpu::kPyramidTexelBytes, held.pyramid);
        QCOMPARE(std::int64_t(gpu::brickSlotTexels(s).size()) * gpu::kBrickSlotBytes, held.brickSlots);
        QCOMPARE(kDefaultGpuBudget, std::int64_t(4) << 30);
    }

    /// The dense cell ranges (computed a row of cells at a time, sharing the Bernstein net's
    /// points between neighbours) are exactly each cell's own net, rounded outward: on
    /// Marschner-Lobb 12^3 and on random coefficients over 7 x 5 x 3 cells, whose unequal axes
    /// catch a stride or axis mix-up.
    void denseCellRangesContainEveryCell()
    {
        std::mt19937 rng(11);
        std::uniform_real_distribution<float> u(-3.0f, 5.0f);
        GridSpec odd;
        odd.dims = {7, 5, 3};
        odd.box = Box3{glm::dvec3(0.0), glm::dvec3(7.0, 5.0, 3.0)};
        std::vector<double> rc(std::size_t(9 * 7 * 5));
        for (double& v : rc)
            v = double(u(rng));
        const CoefficientGrid random = CoefficientGrid::fromCoefficients(odd, rc);
        for (const CoefficientGrid* gp : {m_ml.grid.get(), &random}) {
            const CoefficientGrid& g = *gp;
            const std::vector<float> cf = g.toFloat();
            const std::vector<glm::vec2> r = cellRangesOutward(g, cf);
            const glm::ivec3 d = g.dims();
            QCOMPARE(r.size(), std::size_t(d.x) * d.y * d.z);
            for (int z = 0; z < d.z; ++z)
                for (int y = 0; y < d.y; ++y)
                    for (int x = 0; x < d.x; ++x) {
                        double c[27], bz[27];
                        for (int k = 0; k < 3; ++k)
                            for (int j = 0; j < 3; ++j)
                                for (int i = 0; i < 3; ++i)
                                    c[i + 3 * j + 9 * k] = double(cf[g.index(x + i, y + j, z + k)]);
                        cellBernstein27(c, bz);
                        const glm::vec2 got = r[at({x, y, z}, d)];
                        QCOMPARE(got, floatOutward({*std::min_element(bz, bz + 27), *std::max_element(bz, bz + 27)}));
                    }
        }
    }

    void sparsePyramidAndSlotTable()
    {
        const BuiltGrid& b = m_sphere;
        const SparseGrid s = sphereSparse(b, 4);
        const double halfErr = 1e-3;
        const BoundsPyramid p = gpu::sparsePyramid(s, halfErr);
        const std::vector<glm::vec2> slotTable = gpu::brickSlotTexels(s);
        const glm::ivec3 bd = s.brickDims();
        QCOMPARE(p.levels()[0].dims, bd);
        QCOMPARE(p.levels()[0].brickCells, 4);
        QCOMPARE(p.levels().back().dims, glm::ivec3(1));
        int empty = 0, stored = 0;
        for (int z = 0; z < bd.z; ++z)
            for (int y = 0; y < bd.y; ++y)
                for (int x = 0; x < bd.x; ++x) {
                    const glm::ivec3 bi(x, y, z);
                    const glm::vec2 r = p.levels()[0].minMax[at(bi, bd)];
                    const glm::vec2 slot = slotTable[at(bi, bd)];
                    const glm::dvec2 exact = s.brickBounds(bi);
                    switch (s.kind(bi)) {
                    case BrickKind::Empty:
                        ++empty;
                        QVERIFY(r.x > r.y); // the traversal skips it for every isovalue
                        QCOMPARE(slot.x, -1.0f);
                        break;
                    case BrickKind::Constant:
                        QCOMPARE(r, floatOutward(exact));
                        QCOMPARE(slot, glm::vec2(-2.0f, float(exact.x)));
                        break;
                    case BrickKind::Stored:
                        ++stored;
                        QCOMPARE(r, floatOutward(exact + glm::dvec2(-halfErr, halfErr)));
                        QCOMPARE(slot, glm::vec2(float(s.indirection()[at(bi, bd)]), 0.0f));
                        break;
                    }
                    // Every coarser level holds its children's ranges.
                    for (std::size_t l = 1; l < p.levels().size(); ++l) {
                        const glm::vec2 c = p.levels()[l].minMax[at(bi >> int(l), p.levels()[l].dims)];
                        if (r.x <= r.y)
                            QVERIFY(c.x <= r.x && r.y <= c.y);
                    }
                }
        QVERIFY2(empty > 0 && stored > 0, "the case must both keep and drop bricks");
        const gpu::PyramidTexels flat = gpu::flattenPyramid(p);
        QCOMPARE(flat.levelDims.size(), p.levels().size());
        QCOMPARE(flat.levelOffset[1], bd.x * bd.y * bd.z);
        QCOMPARE(flat.levelBrick[1], 8);
    }

    void atlasTexelsAndCellRanges_data()
    {
        addColumns<int, bool>("brick", "half");
        QTest::newRow("B=4 float") << 4 << false;
        QTest::newRow("B=4 half") << 4 << true;
        QTest::newRow("B=6 float (one sub-brick level)") << 6 << false;
        QTest::newRow("B=5 half (none)") << 5 << true;
    }
    void atlasTexelsAndCellRanges()
    {
        QFETCH(int, brick);
        QFETCH(bool, half);
        const BuiltGrid& b = m_sphere;
        const SparseGrid s = sphereSparse(b, brick);
        const gpu::AtlasLayout layout = gpu::atlasLayout(s.storedCount(), s.slotEdge(), 2048);
        const gpu::SparseAtlasTexels t = gpu::sparseAtlasTexels(s, layout, half);
        const int e = s.slotEdge();
        const glm::ivec3 ad = layout.texels();
        QCOMPARE(int(t.cellRanges.size()), gpu::subBrickLevels(brick) + 1);
        QCOMPARE(t.cellRangeDims[0], layout.slotsPerAxis * brick);
        auto uploaded = [&](std::int64_t slot, const glm::ivec3& q) {
            const std::size_t ai = at(layout.slotOrigin(slot) * e + q, ad);
            return half ? gpu::halfValue(t.atlasHalf[ai]) : double(t.atlasFloat[ai]);
        };
        const std::vector<glm::ivec3> uniq = {{0, 0, 0}, {1, 2, 3}, {e - 1, e - 1, e - 1}};
        for (std::int64_t slot = 0; slot < s.storedCount(); ++slot) {
            const std::size_t base = std::size_t(slot) * std::size_t(e * e * e);
            // Texels: the stored coefficients rounded to float (or to the nearest half).
            for (const glm::ivec3& q : uniq) {
                const double c = s.atlas()[base + std::size_t(q.x + e * (q.y + e * q.z))];
                QCOMPARE(uploaded(slot, q), half ? gpu::halfValue(gpu::toHalf(c)) : double(float(c)));
            }
            // Cell ranges: the Bernstein hull of the uploaded coefficients, outward to half.
            const std::int64_t brickIdx = s.slotBricks()[std::size_t(slot)];
            const glm::ivec3 bd = s.brickDims();
            const glm::ivec3 c0 = glm::ivec3(int(brickIdx % bd.x), int((brickIdx / bd.x) % bd.y), int(brickIdx / (std::int64_t(bd.x) * bd.y))) * brick;
            const glm::ivec3 n = glm::min(glm::ivec3(brick), s.dims() - c0);
            for (int z = 0; z < brick; ++z)
                for (int y = 0; y < brick; ++y)
                    for (int x = 0; x < brick; ++x) {
                        const std::size_t ri = 2 * at(layout.slotOrigin(slot) * brick + glm::ivec3(x, y, z), t.cellRangeDims[0]);
                        const double lo = gpu::halfValue(t.cellRanges[0][ri]), hi = gpu::halfValue(t.cellRanges[0][ri + 1]);
                        if (x >= n.x || y >= n.y || z >= n.z) {
                            QCOMPARE(lo, kInf); // outside the grid: the empty range
                            QCOMPARE(hi, -kInf);
                            continue;
                        }
                        double c[27], bz[27];
                        for (int k = 0; k < 3; ++k)
                            for (int j = 0; j < 3; ++j)
                                for (int i = 0; i < 3; ++i)
                                    c[i + 3 * j + 9 * k] = uploaded(slot, {x + i, y + j, z + k});
                        cellBernstein27(c, bz);
                        const double mn = *std::min_element(bz, bz + 27), mx = *std::max_element(bz, bz + 27);
                        QCOMPARE(t.cellRanges[0][ri], gpu::halfBelow(mn));
                        QCOMPARE(t.cellRanges[0][ri + 1], gpu::halfAbove(mx));
                    }
        }
        // Unused slots hold the empty range; each mip texel is the hull of its 8 children.
        for (std::size_t l = 1; l < t.cellRanges.size(); ++l) {
            const glm::ivec3 ld = t.cellRangeDims[l], pd = t.cellRangeDims[l - 1];
            QCOMPARE(ld, pd / 2);
            for (int z = 0; z < ld.z; ++z)
                for (int y = 0; y < ld.y; ++y)
                    for (int x = 0; x < ld.x; ++x) {
                        double lo = kInf, hi = -kInf;
                        for (int q = 0; q < 8; ++q) {
                            const std::size_t pi = 2 * at({2 * x + (q & 1), 2 * y + ((q >> 1) & 1), 2 * z + (q >> 2)}, pd);
                            lo = std::min(lo, gpu::halfValue(t.cellRanges[l - 1][pi]));
                            hi = std::max(hi, gpu::halfValue(t.cellRanges[l - 1][pi + 1]));
                        }
                        const std::size_t ci = 2 * at({x, y, z}, ld);
                        QCOMPARE(gpu::halfValue(t.cellRanges[l][ci]), lo);
                        QCOMPARE(gpu::halfValue(t.cellRanges[l][ci + 1]), hi);
                    }
        }
    }
};

QTEST_APPLESS_MAIN(TestGpuLayout)
#include "tst_gpulayout.moc"
