// Sparse bricked grids on the GPU: for isovalues inside the range of interest the
// sparse frame (brick atlas + slot texture, empty bricks skipped by the pyramid) equals the
// dense frame within float tolerance and matches the CPU reference; GPU bytes follow the
// kept bricks; PaperMarch refuses a sparse grid with a message; dense uploads still work after.
#include "glhelpers.h"

#include "core/bounds.h"
#include "gl/colormaps.h"
#include "sparse/sparsegrid.h"
#include "../common/datatable.h"

#include <QTest>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace polyiso;
using namespace polyiso::gl;
using namespace polyiso::test;

class TstGlSparse : public RendererTest {
    Q_OBJECT

    // The table of the sparse frame tests: analytic field `field` at `cells` cells along the
    // longest axis, the bricks of the isovalues [lo, hi] kept, drawn at `iso` (inside [lo, hi]).
    static void addCaseColumns() { addColumns<QString, int, double, double, double>("field", "cells", "lo", "hi", "iso"); }
    struct Case {
        BuiltGrid dense;
        SparseGrid sparse;
        double iso;
    };
    /// The current row's dense grid, its sparse grid and isovalue.
    static Case currentCase()
    {
        QFETCH(QString, field);
        QFETCH(int, cells);
        QFETCH(double, lo);
        QFETCH(double, hi);
        QFETCH(double, iso);
        BuiltGrid g = analyticGrid(field.toStdString(), cells);
        RangeOfInterest roi;
        roi.isoRange = {lo, hi};
        SparseGrid s = SparseGrid::build(*g.grid, roi);
        return Case{std::move(g), std::move(s), iso};
    }

private slots:
    void sparseEqualsDense_data()
    {
        addCaseColumns();
        QTest::newRow("sphere") << "sphere" << 40 << 0.3 << 0.45 << 0.42;
        QTest::newRow("thin-shell") << "thin-shell" << 48 << 0.0 << 1e-3 << 1e-4;
        QTest::newRow("marschner-lobb") << "marschner-lobb" << 48 << 0.45 << 0.55 << 0.5;
        QTest::newRow("tangle (edge bricks)") << "tangle" << 36 << -1.0 << 1.0 << 0.0;
    }
    void sparseEqualsDense()
    {
        const auto [g, s, iso] = currentCase();
        QVERIFY(s.covers(iso));
        QVERIFY2(s.storedCount() < s.brickCount(), "the case must drop bricks");

        FrameParams p = orbitFrame(g, 96, iso);
        QVERIFY2(m_renderer.setGrid(*g.grid, *g.pyramid), m_renderer.errorString().c_str());
        RenderImage dense;
        QVERIFY(render(p, dense));
        const std::int64_t denseCoeff = m_renderer.gpuMemory().coefficients + m_renderer.gpuMemory().cellBounds;

        QVERIFY2(m_renderer.setSparseGrid(s), m_renderer.errorString().c_str());
        QVERIFY(m_renderer.isSparse());
        const GpuMemory mem = m_renderer.gpuMemory();
        QCOMPARE(mem.brickSlots, s.brickCount() * 8);
        QVERIFY(mem.cellBounds >= s.storedCount() * s.brickCells() * s.brickCells() * s.brickCells() * 4);
        QVERIFY(mem.coefficients >= s.storedCount() * s.slotEdge() * s.slotEdge() * s.slotEdge() * 4);
        RenderImage sparse;
        QVERIFY(render(p, sparse));

        const double diag = g.grid->grid().box.diagonal();
        const FrameDiff dd = compareFrames(sparse, dense);
        qInfo("%s: sparse vs dense %s; bricks %lld/%lld, coefficient bytes sparse %lld dense %lld", QTest::currentDataTag(),
              qPrintable(describe(dd)), (long long)s.storedCount(), (long long)s.brickCount(),
              (long long)(mem.coefficients + mem.brickSlots), (long long)denseCoeff);
        const RenderImage ref = renderReference(*g.grid, g.pyramid.get(), p.camera, p.width, p.height, iso, p.shading);
        const FrameDiff dr = compareFrames(sparse, ref);
        const bool pass = dd.refHits > dd.pixels / 20 && dd.missed + dd.extra <= 2 && dd.depthMax <= 1e-4 * diag && dd.depthMean <= 5e-6 * diag
            && dd.colorMax <= 2.0 / 255 + 1e-12 && dr.outsideBand == 0 && double(dr.missed + dr.extra) <= 0.003 * dr.pixels
            && dr.depthMax <= 1e-4 * diag && dr.depthMean <= 5e-6 * diag;
        if (!pass) {
            writeFailureImages(QStringLiteral("gl-sparse-dense-") + QString::fromLatin1(QTest::currentDataTag()), sparse, dense);
            writeFailureImages(QStringLiteral("gl-sparse-ref-") + QString::fromLatin1(QTest::currentDataTag()), sparse, ref);
        }
        // Same float coefficients, same traversal and root search; the pyramid's base brick is 8
        // cells instead of 4, so skipped runs end at other t and the root is polished on other
        // segments: hit distances agree to the polish tolerance. Measured on llvmpipe: max
        // 6e-5 diag (thin shell), mean <= 2e-6 diag; the limits are tst_gl_frames' float
        // tolerances against the reference (the dense path is no closer to the truth).
        QVERIFY2(dd.refHits > dd.pixels / 20, "the view must show the surface");
        QVERIFY2(dd.missed + dd.extra <= 2, qPrintable(describe(dd)));
        QVERIFY2(dd.depthMax <= 1e-4 * diag, qPrintable(describe(dd)));
        QVERIFY2(dd.depthMean <= 5e-6 * diag, qPrintable(describe(dd)));
        QVERIFY2(dd.colorMax <= 2.0 / 255 + 1e-12, qPrintable(describe(dd)));
        // And against the double-precision reference, with tst_gl_frames' tolerances.
        QVERIFY2(dr.outsideBand == 0, qPrintable(describe(dr)));
        QVERIFY2(double(dr.missed + dr.extra) <= 0.003 * dr.pixels, qPrintable(describe(dr)));
        QVERIFY2(dr.depthMax <= 1e-4 * diag, qPrintable(describe(dr)));
        QVERIFY2(dr.depthMean <= 5e-6 * diag, qPrintable(describe(dr)));
    }

    void sliceThroughKeptBricks()
    {
        const BuiltGrid g = analyticGrid("sphere", 32);
        RangeOfInterest roi;
        roi.isovalues = {0.36};
        roi.slices.push_back(SlicePlaneWS{{0.0, 0.0, 1.0}, 0.1});
        const SparseGrid s = SparseGrid::build(*g.grid, roi);
        FrameParams p;
        p.width = p.height = 64;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
        p.opaqueEnabled = false;
        p.slices.push_back(Slice::axisAligned(2, 0.1));
        p.slices.back().window = {0.0, 3.0};
        p.outputHitDepth = true;
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        RenderImage dense, sparse;
        QVERIFY(render(p, dense));
        QVERIFY(m_renderer.setSparseGrid(s));
        QVERIFY(render(p, sparse));
        int differ = 0, coloured = 0;
        for (std::size_t i = 0; i < dense.rgba.size(); i += 4) {
            differ += maxChannelDiff(dense, sparse, i / 4) > 1;
            coloured += dense.rgba[i] != dense.rgba[0] || dense.rgba[i + 1] != dense.rgba[1] || dense.rgba[i + 2] != dense.rgba[2];
        }
        QVERIFY2(coloured > 64 * 64 / 10, "the slice must cover the view");
        QCOMPARE(differ, 0);
    }

    // Half-float atlas. With |g - g_h| <= eps everywhere in the stored bricks (eps =
    // halfFloatError(): the B-spline weights are non-negative and sum to 1), the first root t_h
    // of g_h = iso along a ray is sandwiched between the first hits of the exact spline at
    // iso - eps and iso + eps, with no assumption on the gradient: for a ray that enters with
    // g < iso - eps, g_h < iso before g reaches iso - eps, and g_h >= iso where g first reaches
    // iso + eps, so t(iso - eps) <= t_h <= t(iso + eps) (mirrored for rays entering above).
    // The same argument gives the hit mask: when the reference hits both iso +- eps the half
    // frame hits, when it hits neither it does not; pixels where it hits only one are the rays
    // that graze the band, and are not judged. The float GPU path adds its own tolerance
    // against the double reference (tst_gl_frames: 1e-4 of the diagonal).
    void halfFloatAtlas_data()
    {
        addCaseColumns();
        QTest::newRow("sphere") << "sphere" << 40 << 0.3 << 0.45 << 0.42;
        QTest::newRow("tangle") << "tangle" << 36 << -1.0 << 1.0 << 0.0;
        QTest::newRow("marschner-lobb") << "marschner-lobb" << 40 << 0.45 << 0.55 << 0.5;
    }
    void halfFloatAtlas()
    {
        const auto [g, s, iso] = currentCase();
        const double eps = s.halfFloatError();
        QVERIFY(std::isfinite(eps) && eps > 0.0);
        // Dropped bricks must exclude the whole band, so that g_h is near iso only where stored.
        QVERIFY(s.covers(iso - eps) && s.covers(iso + eps));

        FrameParams p = orbitFrame(g, 96, iso);
        QVERIFY2(m_renderer.setSparseGrid(s), m_renderer.errorString().c_str());
        QVERIFY(!m_renderer.isSparseHalfFloat());
        const GpuMemory memF = m_renderer.gpuMemory();
        RenderImage fl;
        QVERIFY(render(p, fl));
        QVERIFY2(m_renderer.setSparseGrid(s, SparseUpload{true}), m_renderer.errorString().c_str());
        QVERIFY(m_renderer.isSparseHalfFloat());
        QVERIFY(m_renderer.halfFloatError().empty());
        const GpuMemory memH = m_renderer.gpuMemory();
        QCOMPARE(2 * memH.coefficients, memF.coefficients);
        QCOMPARE(memH.cellBounds, memF.cellBounds);
        RenderImage half;
        QVERIFY(render(p, half));

        const RenderImage below = renderReference(*g.grid, g.pyramid.get(), p.camera, p.width, p.height, iso - eps, p.shading);
        const RenderImage above = renderReference(*g.grid, g.pyramid.get(), p.camera, p.width, p.height, iso + eps, p.shading);
        const double tol = 1e-4 * g.grid->grid().box.diagonal();
        std::int64_t judged = 0, grazing = 0, hits = 0, bad = 0, badFloat = 0;
        double worstBand = 0.0, worstHalfFloat = 0.0, maxHalfFloat = 0.0;
        for (std::size_t i = 0; i < half.depth.size(); ++i) {
            const double t0 = below.depth[i], t1 = above.depth[i], th = half.depth[i], tf = fl.depth[i];
            const bool h0 = std::isfinite(t0), h1 = std::isfinite(t1);
            if (h0 != h1) {
                ++grazing;
                continue;
            }
            ++judged;
            if (!h0) {
                bad += std::isfinite(th);
                badFloat += std::isfinite(tf);
                continue;
            }
            ++hits;
            if (!std::isfinite(th) || !std::isfinite(tf)) {
                bad += !std::isfinite(th);
                badFloat += !std::isfinite(tf);
                continue;
            }
            const double bmin = std::min(t0, t1), bmax = std::max(t0, t1);
            const double outside = std::max({0.0, bmin - th, th - bmax});
            worstBand = std::max(worstBand, outside);
            bad += outside > tol;
            // Both frames lie in the band (up to tol), so they differ by at most its width + 2 tol.
            const double dhf = std::abs(th - tf);
            maxHalfFloat = std::max(maxHalfFloat, dhf);
            worstHalfFloat = std::max(worstHalfFloat, dhf - (bmax - bmin));
            badFloat += dhf > (bmax - bmin) + 2.0 * tol;
        }
        qInfo("%s: eps %.3g; %lld judged (%lld hits), %lld grazing; half outside the band by <= %.3g (tol %.3g); "
              "|t_half - t_float| <= %.3g; atlas bytes half %lld float %lld",
              QTest::currentDataTag(), eps, (long long)judged, (long long)hits, (long long)grazing, worstBand, tol,
              maxHalfFloat, (long long)memH.coefficients, (long long)memF.coefficients);
        if (bad || badFloat)
            writeFailureImages(QStringLiteral("gl-sparse-half-") + QString::fromLatin1(QTest::currentDataTag()), half, fl);
        QVERIFY2(hits > std::int64_t(half.depth.size()) / 20, "the view must show the surface");
        QVERIFY2(grazing < judged / 10, "the band must be thin enough to judge most pixels");
        QCOMPARE(bad, std::int64_t(0));
        QCOMPARE(badFloat, std::int64_t(0));
        QVERIFY2(worstHalfFloat <= 2.0 * tol, qPrintable(QString::number(worstHalfFloat)));
    }

    void halfFloatRefusedOnOverflow()
    {
        // Coefficients beyond the half range (|c| > 65504): the atlas stays R32F, with a message.
        const BuiltGrid g0 = analyticGrid("sphere", 24);
        std::vector<double> c = g0.grid->coefficients();
        for (double& v : c)
            v *= 1e5;
        const CoefficientGrid grid = CoefficientGrid::fromCoefficients(g0.grid->grid(), c);
        const BoundsPyramid pyr = BoundsPyramid::build(grid);
        RangeOfInterest roi;
        roi.isoRange = {0.3e5, 0.45e5};
        const SparseGrid s = SparseGrid::build(grid, roi);
        QVERIFY(std::isinf(s.halfFloatError()));
        QVERIFY2(m_renderer.setSparseGrid(s), m_renderer.errorString().c_str());
        const std::int64_t floatBytes = m_renderer.gpuMemory().coefficients;
        QVERIFY2(m_renderer.setSparseGrid(s, SparseUpload{true}), m_renderer.errorString().c_str());
        QVERIFY(m_renderer.isSparse());
        QVERIFY(!m_renderer.isSparseHalfFloat());
        QVERIFY2(QString::fromStdString(m_renderer.halfFloatError()).contains("65504"), m_renderer.halfFloatError().c_str());
        QCOMPARE(m_renderer.gpuMemory().coefficients, floatBytes);
        // The fallback renders the float frame (against the dense one).
        FrameParams p;
        p.width = p.height = 64;
        p.camera = Camera::orbit(grid.grid().box, 30.0, 20.0, 1.6);
        p.isovalue = 0.36e5;
        p.outputHitDepth = true;
        RenderImage sparse, dense;
        QVERIFY(render(p, sparse));
        QVERIFY(m_renderer.setGrid(grid, pyr));
        QVERIFY(m_renderer.halfFloatError().empty());
        QVERIFY(render(p, dense));
        const FrameDiff dd = compareFrames(sparse, dense);
        QVERIFY2(dd.refHits > dd.pixels / 20 && dd.missed + dd.extra <= 2 && dd.depthMax <= 1e-4 * grid.grid().box.diagonal(),
                 qPrintable(describe(dd)));
    }

    // A slice that is not part of the range of interest, through empty, constant and stored
    // bricks: over empty bricks the slice is not drawn (the surface or background behind shows:
    // the dense frame without the slice), over constant bricks it shows the colour map of the
    // constant, over stored bricks the value (the dense frame with the slice).
    void sliceOverDroppedBricks()
    {
        const BuiltGrid g0 = analyticGrid("sphere", 32);
        const double kConst = 0.9;
        // Every coefficient of the x = 0 layer of bricks (stored x index < B + 2) set to a
        // constant: those bricks are Constant, g = 0.9 there exactly.
        std::vector<double> c = g0.grid->coefficients();
        const glm::ivec3 cd = g0.grid->coeffDims();
        for (int k = 0; k < cd.z; ++k)
            for (int j = 0; j < cd.y; ++j)
                for (int i = 0; i < 10; ++i)
                    c[g0.grid->index(i, j, k)] = kConst;
        const CoefficientGrid grid = CoefficientGrid::fromCoefficients(g0.grid->grid(), c);
        const BoundsPyramid pyr = BoundsPyramid::build(grid);
        RangeOfInterest roi;
        roi.isovalues = {0.36};
        const SparseGrid s = SparseGrid::build(grid, roi);
        QVERIFY(s.constantCount() > 0 && s.storedCount() > 0 && s.constantCount() + s.storedCount() < s.brickCount());

        const double zSlice = 0.1;
        FrameParams p;
        p.width = p.height = 96;
        p.camera = Camera::orbit(grid.grid().box, 30.0, 20.0, 1.6);
        p.isovalue = 0.36;
        p.outputHitDepth = true;
        Slice sl = Slice::axisAligned(2, zSlice);
        sl.window = {0.0, 1.5};
        QVERIFY(m_renderer.setGrid(grid, pyr));
        RenderImage noSlice, withSlice, sparse;
        QVERIFY(render(p, noSlice));
        p.slices.push_back(sl);
        QVERIFY(render(p, withSlice));
        QVERIFY2(m_renderer.setSparseGrid(s), m_renderer.errorString().c_str());
        QVERIFY(render(p, sparse));

        const glm::dvec3 constColor = colorMapValue(sl.colorMap, kConst / 1.5) * 255.0;
        const GridSpec& spec = grid.grid();
        const glm::dvec3 cs = spec.cellSizeWS();
        int counts[3] = {0, 0, 0}, bad[3] = {0, 0, 0}, constShown = 0, constBad = 0;
        for (int y = 0; y < p.height; ++y)
            for (int x = 0; x < p.width; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(p.width) + std::size_t(x);
                const Ray r = p.camera.rayForPixel(x, y, p.width, p.height);
                const double t = (zSlice - r.origin.z) / r.dir.z;
                const glm::dvec3 pt = r.origin + t * r.dir;
                const glm::dvec3 sGS = (pt - spec.box.lo) / cs;
                if (!(t > 0.0) || sGS.x < 0.0 || sGS.y < 0.0 || sGS.x > spec.dims.x || sGS.y > spec.dims.y)
                    continue; // the ray misses the slice
                // Skip pixels whose slice point is within 0.05 cells of a brick face.
                const glm::dvec3 inBrick = glm::mod(sGS, double(s.brickCells()));
                if (std::min({inBrick.x, inBrick.y, s.brickCells() - inBrick.x, s.brickCells() - inBrick.y}) < 0.05)
                    continue;
                const glm::ivec3 cell = glm::clamp(glm::ivec3(glm::floor(sGS)), glm::ivec3(0), spec.dims - 1);
                const BrickKind kind = s.kind(s.brickOfCell(cell));
                const int k = int(kind);
                ++counts[k];
                bad[k] += maxChannelDiff(sparse, kind == BrickKind::Empty ? noSlice : withSlice, i) > 1;
                if (kind == BrickKind::Constant && !(double(noSlice.depth[i]) < t)) {
                    // Nothing in front of the slice: the constant's colour.
                    ++constShown;
                    double m = 0.0;
                    for (int ch = 0; ch < 3; ++ch)
                        m = std::max(m, std::abs(double(sparse.rgba[4 * i + std::size_t(ch)]) - constColor[ch]));
                    constBad += m > 2.0;
                }
            }
        qInfo("slice pixels over empty %d, constant %d (%d unoccluded), stored %d bricks", counts[0], counts[1], constShown, counts[2]);
        QVERIFY(counts[int(BrickKind::Empty)] > 100 && counts[int(BrickKind::Constant)] > 100 && counts[int(BrickKind::Stored)] > 100);
        QVERIFY(constShown > 100);
        if (bad[0] + bad[1] + bad[2] + constBad)
            writeFailureImages(QStringLiteral("gl-sparse-slice-dropped"), sparse, withSlice);
        QCOMPARE(bad[int(BrickKind::Empty)], 0);
        QCOMPARE(bad[int(BrickKind::Constant)], 0);
        QCOMPARE(bad[int(BrickKind::Stored)], 0);
        QCOMPARE(constBad, 0);
    }

    void paperMarchRefusesSparse()
    {
        const BuiltGrid g = analyticGrid("sphere", 24);
        RangeOfInterest roi;
        roi.isoRange = {0.3, 0.4};
        QVERIFY(m_renderer.setSparseGrid(SparseGrid::build(*g.grid, roi)));
        FrameParams p;
        p.width = p.height = 16;
        p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
        p.mode = RenderMode::PaperMarch;
        p.isovalue = 0.36;
        QVERIFY(!m_renderer.draw(p));
        QVERIFY2(QString::fromStdString(m_renderer.errorString()).contains("sparse"), m_renderer.errorString().c_str());
        // A dense grid afterwards is dense again (PaperMarch works, no slot texture counted).
        QVERIFY(m_renderer.setGrid(*g.grid, *g.pyramid));
        QVERIFY(!m_renderer.isSparse());
        QCOMPARE(m_renderer.gpuMemory().brickSlots, std::int64_t(0));
        QVERIFY2(m_renderer.draw(p), m_renderer.errorString().c_str());
    }

    void budgetRefusesSparseWithTheNumbers()
    {
        const BuiltGrid g = analyticGrid("thin-shell", 32);
        RangeOfInterest roi;
        roi.isoRange = {0.0, 1e-3};
        const SparseGrid s = SparseGrid::build(*g.grid, roi);
        m_renderer.setMemoryBudget(1024);
        const bool ok = m_renderer.setSparseGrid(s);
        m_renderer.setMemoryBudget(std::int64_t(4) << 30);
        QVERIFY(!ok);
        const QString e = QString::fromStdString(m_renderer.errorString());
        QVERIFY2(e.contains("budget") && e.contains(QString::number(s.storedCount()) + " of " + QString::number(s.brickCount())),
                 qPrintable(e));
    }
};

QTEST_APPLESS_MAIN(TstGlSparse)
#include "tst_gl_sparse.moc"
