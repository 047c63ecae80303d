// Sparse bricked coefficient grids: the bricks kept are exactly those whose Bernstein bounds
// reach the range of interest (or that a slice crosses), values in kept bricks equal the dense
// grid's bit for bit, constant bricks evaluate to their constant, re-bricking follows the
// isovalue, the memory budget is enforced with a clear message, and memory on real data.
#include "../common/analyticgrid.h"
#include "../common/randompoints.h"
#include "core/analytic.h"
#include "core/build.h"
#include "io/open.h"
#include "sparse/sparsegrid.h"
#include "../common/datatable.h"

#include <QtTest>

#include <cmath>
#include <random>

using namespace polyiso;
using polyiso::test::buildAnalytic;
using polyiso::test::addColumns;

namespace {
// Bricks over every level of a pyramid with `b` level-0 bricks per axis, each level halving
// (rounded up) down to one brick.
std::int64_t pyramidBricks(glm::ivec3 b)
{
    std::int64_t n = std::int64_t(b.x) * b.y * b.z;
    while (b.x > 1 || b.y > 1 || b.z > 1) {
        b = (b + 1) / 2;
        n += std::int64_t(b.x) * b.y * b.z;
    }
    return n;
}

// Independent bounds of a brick: min/max over the 27 Bernstein control points of every cell,
// gathered straight from the dense coefficient array.
glm::dvec2 bruteBounds(const CoefficientGrid& g, const glm::ivec3& c0, const glm::ivec3& c1)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int k = c0.z; k < c1.z; ++k)
        for (int j = c0.y; j < c1.y; ++j)
            for (int i = c0.x; i < c1.x; ++i) {
                double c[27], b[27];
                for (int q = 0; q < 27; ++q)
                    c[q] = g.coeff(i - 1 + q % 3, j - 1 + (q / 3) % 3, k - 1 + q / 9);
                cellBernstein27(c, b);
                for (double v : b)
                    lo = std::min(lo, v), hi = std::max(hi, v);
            }
    return {lo, hi};
}
} // namespace

class TestSparseGrid : public QObject {
    Q_OBJECT
private slots:
    void rangeOfInterestHull()
    {
        RangeOfInterest roi;
        QVERIFY(!roi.covers(0.0));
        roi.isovalues = {0.5, 0.2};
        QCOMPARE(roi.valueRange(), glm::dvec2(0.2, 0.5));
        roi.isoRange = {0.3, 0.9};
        QCOMPARE(roi.valueRange(), glm::dvec2(0.2, 0.9));
        QVERIFY(roi.covers(0.9) && roi.covers(0.2) && !roi.covers(0.95) && !roi.covers(0.1));
    }

    void droppedBricksAreExactlyThoseWhoseBoundsExcludeTheRange_data()
    {
        addColumns<QString, int, int, double, double>("field", "n", "brick", "lo", "hi");
        QTest::newRow("thin-shell 8") << "thin-shell" << 48 << 8 << 0.0 << 0.01;
        QTest::newRow("hydrogen 8") << "hydrogen" << 40 << 8 << 0.02 << 0.1;
        QTest::newRow("marschner-lobb 5") << "marschner-lobb" << 37 << 5 << 0.45 << 0.55;
        QTest::newRow("tangle 8 (edge bricks)") << "tangle" << 30 << 8 << 100.0 << 130.0;
    }
    void droppedBricksAreExactlyThoseWhoseBoundsExcludeTheRange()
    {
        QFETCH(QString, field);
        QFETCH(int, n);
        QFETCH(int, brick);
        QFETCH(double, lo);
        QFETCH(double, hi);
        const BuiltGrid b = buildAnalytic(field.toLatin1().constData(), n);
        const CoefficientGrid& dense = *b.grid;
        RangeOfInterest roi;
        roi.isoRange = {lo, hi};
        const SparseGrid s = SparseGrid::build(dense, roi, {brick, 0});
        const glm::ivec3 d = dense.dims();
        QCOMPARE(s.brickDims(), (d + brick - 1) / brick);
        std::int64_t stored = 0, empty = 0;
        for (int bz = 0; bz < s.brickDims().z; ++bz)
            for (int by = 0; by < s.brickDims().y; ++by)
                for (int bx = 0; bx < s.brickDims().x; ++bx) {
                    const glm::ivec3 bi(bx, by, bz);
                    const glm::ivec3 c0 = bi * brick, c1 = glm::min(c0 + brick, d);
                    const glm::dvec2 r = bruteBounds(dense, c0, c1);
                    QCOMPARE(s.brickBounds(bi), r);
                    const bool reaches = r.x <= hi && r.y >= lo;
                    const BrickKind want = r.x == r.y ? BrickKind::Constant : reaches ? BrickKind::Stored : BrickKind::Empty;
                    QCOMPARE(int(s.kind(bi)), int(want));
                    stored += want == BrickKind::Stored;
                    empty += want == BrickKind::Empty;
                }
        QCOMPARE(s.storedCount(), stored);
        QVERIFY2(stored > 0 && empty > 0, "the case must both keep and drop bricks");
        // Memory, hand-checked: (B+2)^3 floats and the RG16F cell ranges (B^3 + (B/2)^3 + (B/4)^3
        // when B divides, else fewer levels) per stored brick, an RG32F slot texel per brick and
        // the RG32F pyramid over the bricks.
        const std::int64_t rangeCells = brick == 8 ? 512 + 64 + 8 : brick == 4 ? 64 + 8 + 1 : brick == 5 ? 125 : -1;
        QVERIFY2(rangeCells > 0, "hand-checked sizes exist for bricks of 4, 5 and 8 cells");
        QCOMPARE(gpu::cellRangeBytesPerSlot(brick), rangeCells * 4);
        QCOMPARE(s.gpuBytes(), stored * ((brick + 2) * (brick + 2) * (brick + 2) * 4 + rangeCells * 4) + s.brickCount() * 8
                                   + pyramidBricks(s.brickDims()) * 8);
        QCOMPARE(s.coefficientBytes(), stored * (brick + 2) * (brick + 2) * (brick + 2) * 4);

        // Every dense sample whose value lies in the range sits in a stored brick, and there the
        // sparse value is bit-identical to the dense one.
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        int inRange = 0, inStored = 0;
        for (int i = 0; i < 20000; ++i) {
            const glm::dvec3 p(u(rng) * d.x, u(rng) * d.y, u(rng) * d.z);
            const double v = dense.evalGS(p);
            glm::dvec3 local;
            const glm::ivec3 cell = dense.cellOfGS(p, local);
            const BrickKind k = s.kind(s.brickOfCell(cell));
            if (v >= lo && v <= hi) {
                ++inRange;
                QVERIFY(k == BrickKind::Stored);
            }
            if (k == BrickKind::Stored) {
                ++inStored;
                QCOMPARE(s.evalGS(p), v);
                QCOMPARE(s.gradGS(p), dense.gradGS(p));
            } else if (k == BrickKind::Empty) {
                QVERIFY(std::isnan(s.evalGS(p)));
                QVERIFY(v < lo || v > hi);
            }
        }
        QVERIFY(inRange > 0 && inStored >= inRange);
    }

    void constantBricksEvaluateToTheirConstant()
    {
        // A 24^3 grid whose coefficients are 2 except a bump in the corner: far bricks are
        // exactly constant, so neither stored nor dropped as out-of-range.
        GridSpec spec;
        spec.dims = glm::ivec3(24);
        spec.box = Box3{glm::dvec3(0.0), glm::dvec3(1.0)};
        std::vector<double> c(26 * 26 * 26, 2.0);
        for (int k = 0; k < 6; ++k)
            for (int j = 0; j < 6; ++j)
                for (int i = 0; i < 6; ++i)
                    c[std::size_t(i + 26 * (j + 26 * k))] = 2.0 + (i + j + k) * 0.25;
        const CoefficientGrid dense = CoefficientGrid::fromCoefficients(spec, c);
        RangeOfInterest roi;
        roi.isovalues = {2.0}; // even the plateau value itself: a constant brick needs no coefficients
        roi.isoRange = {1.5, 2.5};
        const SparseGrid s = SparseGrid::build(dense, roi, {8, 0});
        QCOMPARE(s.brickCount(), std::int64_t(27));
        QCOMPARE(s.storedCount(), std::int64_t(1)); // cells 0..7 read coefficients 0..9: the bump
        QCOMPARE(s.constantCount(), std::int64_t(26));
        QCOMPARE(int(s.kind({0, 0, 0})), int(BrickKind::Stored));
        QCOMPARE(s.evalGS({20.3, 12.1, 4.4}), 2.0);
        QCOMPARE(s.gradGS({20.3, 12.1, 4.4}), glm::dvec3(0.0));
        QVERIFY(std::abs(dense.evalGS({20.3, 12.1, 4.4}) - 2.0) < 1e-14);
        QCOMPARE(s.evalGS({1.3, 2.7, 0.2}), dense.evalGS({1.3, 2.7, 0.2}));
    }

    void slicesKeepTheBricksTheyCross()
    {
        const BuiltGrid b = buildAnalytic("sphere", 32); // x^2+y^2+z^2 on [-1,1]^3
        RangeOfInterest roi;                              // no isovalues: only the slice
        roi.slices.push_back(SlicePlaneWS{{0.0, 0.0, 1.0}, 0.1}); // z = 0.1: cells 17 (brick 2)
        const SparseGrid s = SparseGrid::build(*b.grid, roi, {8, 0});
        QCOMPARE(s.storedCount(), std::int64_t(16));
        for (std::int64_t slot = 0; slot < s.storedCount(); ++slot)
            QCOMPARE(s.slotBricks()[std::size_t(slot)] / 16, std::int64_t(2));
        // An oblique plane x + y + z = 0 through the centre crosses brick (k,l,m) iff the box
        // straddles it: count them by hand from the brick corners.
        roi.slices = {SlicePlaneWS{{1.0, 1.0, 1.0}, 0.0}};
        const SparseGrid o = SparseGrid::build(*b.grid, roi, {8, 0});
        int want = 0;
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x) {
                    const double lo = -3.0 + 0.5 * (x + y + z), hi = lo + 1.5;
                    want += lo <= 0.0 && hi >= 0.0;
                }
        QCOMPARE(o.storedCount(), std::int64_t(want));
    }

    void coversSliceOnlyWhereEveryCrossedBrickIsKept()
    {
        // Only the slice z = 0.1 is of interest: the bricks of layer 2 (z in [0, 0.5]) are kept,
        // every other brick of the sphere's field is empty.
        const BuiltGrid b = buildAnalytic("sphere", 32);
        RangeOfInterest roi;
        roi.slices.push_back(SlicePlaneWS{{0.0, 0.0, 1.0}, 0.1});
        const SparseGrid s = SparseGrid::build(*b.grid, roi, {8, 0});
        QVERIFY(s.coversSlice(2, 0.1));
        QVERIFY(s.coversSlice(2, 0.3));   // the same brick layer
        QVERIFY(s.coversSlice(2, 0.49));
        QVERIFY(!s.coversSlice(2, -0.5)); // layer 1: empty bricks
        QVERIFY(!s.coversSlice(2, 0.0));  // on the face of layers 1 and 2: both are crossed (closed boxes)
        QVERIFY(!s.coversSlice(2, 0.5));  // on the face of layers 2 and 3
        QVERIFY(!s.coversSlice(0, 0.1));  // an x slice crosses every z layer
        QVERIFY(s.coversSlice(2, 2.0));   // outside the domain: no brick is crossed
    }

    void rebrickingWhenTheIsovalueLeavesTheRange()
    {
        const BuiltGrid b = buildAnalytic("sphere", 40);
        RangeOfInterest roi;
        roi.isovalues = {0.36};
        roi.isoRange = {0.3, 0.45};
        const SparseGrid s = SparseGrid::build(*b.grid, roi);
        QVERIFY(s.covers(0.36) && s.covers(0.45));
        // |p|^2 = 2.2 at (1, 1, sqrt(0.2)): outside the range, and its brick (x, y in [0.6, 1],
        // z in [0.2, 0.6]) has |p|^2 >= 0.76 > 0.45, so it was dropped.
        const double newIso = 2.2;
        QVERIFY(!s.covers(newIso));
        const glm::dvec3 onNewSurface = b.grid->grid().worldToGrid({1.0, 1.0, std::sqrt(0.2)});
        QVERIFY(std::isnan(s.evalGS(onNewSurface)));
        roi.isovalues = {newIso};
        roi.isoRange = {2.0, 2.4};
        const SparseGrid r = SparseGrid::build(*b.grid, roi);
        QVERIFY(r.covers(newIso) && !r.covers(0.36));
        QCOMPARE(r.evalGS(onNewSurface), b.grid->evalGS(onNewSurface));
        QVERIFY(std::abs(r.evalGS(onNewSurface) - newIso) < 1e-9); // the spline reproduces quadratics
    }

    void memoryBudgetIsEnforced()
    {
        const BuiltGrid b = buildAnalytic("thin-shell", 64);
        RangeOfInterest roi;
        roi.isoRange = {0.0, 1e-3};
        const SparseGrid s = SparseGrid::build(*b.grid, roi);
        QVERIFY(s.gpuBytes() < s.denseGpuBytes());
        // The same budget that the sparse grid fits in is too small for the dense texture.
        const SparseGrid fits = SparseGrid::build(*b.grid, roi, {8, s.gpuBytes()});
        QCOMPARE(fits.storedCount(), s.storedCount());
        QVERIFY(s.gpuBytes() < s.denseGpuBytes());
        try {
            SparseGrid::build(*b.grid, roi, {8, s.gpuBytes() - 1});
            QFAIL("a budget one byte short must be refused");
        } catch (const InputError& e) {
            const QString m = QString::fromUtf8(e.what());
            QVERIFY2(m.contains("memory budget") && m.contains("64x64x64") && m.contains(QString::number(s.storedCount())),
                     e.what());
        }
        QVERIFY_THROWS_EXCEPTION(InputError, SparseGrid::build(*b.grid, roi, {0, 0}));
        QVERIFY_THROWS_EXCEPTION(InputError, SparseGrid::build(CoefficientGrid(), roi));
        roi.slices = {SlicePlaneWS{{0.0, 0.0, 0.0}, 0.0}};
        QVERIFY_THROWS_EXCEPTION(InputError, SparseGrid::build(*b.grid, roi));
    }

    void atlasHoldsTheDenseCoefficients()
    {
        const BuiltGrid b = buildAnalytic("torus", 20); // 20 = 2 full bricks + 1 partial of 4
        RangeOfInterest roi;
        roi.isoRange = {0.0, 0.1};
        const SparseGrid s = SparseGrid::build(*b.grid, roi, {8, 0});
        const int e = s.slotEdge();
        const glm::ivec3 cd = b.grid->coeffDims();
        const std::vector<float> f = s.atlasFloat();
        QCOMPARE(f.size(), std::size_t(s.storedCount() * e * e * e));
        for (std::int64_t slot = 0; slot < s.storedCount(); ++slot) {
            const std::int64_t bi = s.slotBricks()[std::size_t(slot)];
            QCOMPARE(s.indirection()[std::size_t(bi)], std::int32_t(slot));
            const glm::ivec3 base = glm::ivec3(int(bi % 3), int((bi / 3) % 3), int(bi / 9)) * 8;
            for (int k = 0; k < e; ++k)
                for (int j = 0; j < e; ++j)
                    for (int i = 0; i < e; ++i) {
                        const glm::ivec3 q = glm::min(base + glm::ivec3(i, j, k), cd - 1);
                        QCOMPARE(f[std::size_t(slot * e * e * e + i + e * (j + e * k))],
                                 float(b.grid->coefficients()[b.grid->index(q.x, q.y, q.z)]));
                    }
        }
    }

    void halfFloatErrorBoundsTheField()
    {
        const BuiltGrid b = buildAnalytic("hydrogen", 32);
        RangeOfInterest roi;
        roi.isoRange = {0.02, 0.2};
        const SparseGrid s = SparseGrid::build(*b.grid, roi);
        const double bound = s.halfFloatError();
        // Half has an 11-bit significand: relative rounding <= 2^-11 of the largest |c| (<= ~1 here).
        QVERIFY(bound > 0.0 && bound <= std::ldexp(1.0, -11) * 1.1);
        // The field of half-rounded coefficients stays within the bound (evaluated by hand here).
        double worst = 0.0;
        for (const glm::dvec3& p : polyiso::test::randomPoints(3, 5000, 0.0, 1.0, 32)) {
            glm::dvec3 local;
            const glm::ivec3 cell = b.grid->cellOfGS(p, local);
            double c[27];
            if (!s.cellCoefficients(cell, c))
                continue;
            const double exact = evalCell27(c, local);
            for (double& v : c) {
                const float f = float(v);
                // round to 11 significant bits = IEEE half for these normal magnitudes
                int e = 0;
                const double m = std::frexp(double(f), &e);
                v = std::ldexp(std::nearbyint(std::ldexp(m, 11)), e - 11);
            }
            worst = std::max(worst, std::abs(evalCell27(c, local) - exact));
        }
        QVERIFY2(worst <= bound, qPrintable(QString::number(worst) + " > " + QString::number(bound)));
        QVERIFY(s.gpuBytesHalf() < s.gpuBytes());
    }

    void memoryDenseVsSparse_data()
    {
        addColumns<QString, int, double, double, double, double, int>( //
            "spec", "n", "lo", "hi",
            "maxTotal", // GPU bytes as the Exact renderer holds them, sparse / dense
            "maxCoeff", // coefficient textures alone, sparse / dense
            "brick");
        // MRI brain (colin27 ch2bet, uint8 0..133) at its native 181x217x181: the Otsu isovalue
        // 46 with +-5 around it (a typical range), and the 80..100 band (grey/white matter, a
        // large part of the brain); thin shell at N = 128 and 256. Totals are the issue's
        // comparison (<= 30% on the MRI); the coefficient texture alone is not within 30% on the
        // MRI: the apron costs (10/8)^3 = 1.95x per brick. Limits just above what was measured.
        const QString mri = QString::fromLatin1(POLYISO_TEST_DATA "/volumes/ch2bet.nii.gz");
        QTest::newRow("ch2bet 41..51") << mri << 0 << 41.0 << 51.0 << 0.30 << 0.52 << 8; // measured 26.7% / 49.2%
        QTest::newRow("ch2bet 80..100") << mri << 0 << 80.0 << 100.0 << 0.35 << 0.62 << 8; // 32.4% / 59.7%
        QTest::newRow("ch2bet 80..100 b16") << mri << 0 << 80.0 << 100.0 << 0.36 << 0.57 << 16; // 33.7% / 54.9%
        QTest::newRow("thin-shell 128") << "analytic:thin-shell" << 128 << 0.0 << 1e-3 << 0.16 << 0.28 << 8; // 14.7% / 26.6%
        QTest::newRow("thin-shell 256") << "analytic:thin-shell" << 256 << 0.0 << 1e-3 << 0.11 << 0.19 << 8; // 9.7% / 17.7%
    }
    void memoryDenseVsSparse()
    {
        QFETCH(QString, spec);
        QFETCH(int, n);
        QFETCH(double, lo);
        QFETCH(double, hi);
        QFETCH(double, maxTotal);
        QFETCH(double, maxCoeff);
        QFETCH(int, brick);
        // The rows on one volume share its grid (built once: the sanitizer runs spend most of
        // this test building the 181x217x181 MRI grid).
        static std::pair<QString, int> builtFor;
        static BuiltGrid b;
        if (!b.grid || builtFor != std::make_pair(spec, n)) {
            b = buildGrid(openInput(spec.toStdString()), BuildOptions{n});
            builtFor = {spec, n};
        }
        RangeOfInterest roi;
        roi.isoRange = {lo, hi};
        const SparseGrid s = SparseGrid::build(*b.grid, roi, {brick, 0});
        const double total = double(s.gpuBytes()) / double(s.denseGpuBytes());
        const double coeff = double(s.coefficientBytes()) / double(s.denseCoefficientBytes());
        const double half = double(s.gpuBytesHalf()) / double(s.denseGpuBytes());
        qInfo("%s [%g, %g] B=%d: dims %dx%dx%d, bricks stored %lld / %lld (constant %lld); GPU bytes sparse %lld vs dense %lld "
              "= %.1f%% (half atlas %.1f%%, error bound %.3g); coefficients %.1f%%",
              qPrintable(spec), lo, hi, brick, s.dims().x, s.dims().y, s.dims().z, (long long)s.storedCount(), (long long)s.brickCount(),
              (long long)s.constantCount(), (long long)s.gpuBytes(), (long long)s.denseGpuBytes(), 100.0 * total, 100.0 * half,
              s.halfFloatError(), 100.0 * coeff);
        QVERIFY2(total <= maxTotal, qPrintable(QString::number(total)));
        QVERIFY2(coeff <= maxCoeff, qPrintable(QString::number(coeff)));
        // Independent totals: the dense renderer's (N+2)^3 floats, 8 bytes per cell and the
        // pyramid over bricks of 2 cells.
        const glm::ivec3 d = s.dims();
        QCOMPARE(s.denseGpuBytes(), std::int64_t(d.x + 2) * (d.y + 2) * (d.z + 2) * 4 + std::int64_t(d.x) * d.y * d.z * 8
                                        + pyramidBricks((d + 1) / 2) * 8);
    }
};

QTEST_APPLESS_MAIN(TestSparseGrid)
#include "tst_sparsegrid.moc"
