// Chord refinement (MeshOptions::chordTolerance, meshrefine.h) against the exact spline: every
// chord of the refined mesh within the tolerance of the surface (measured by an independent
// root search, not the refiner's estimate), every new vertex on the surface with its analytic
// normal, the mesh still closed, manifold, consistently oriented and of the same topology,
// boundary chords left in the clip face, the same mesh for any thread count and for a sparse
// store, and bad options refused.
#include "core/analytic.h"
#include "core/build.h"
#include "core/mesher.h"
#include "core/meshrefine.h"
#include "sparse/sparsegrid.h"
#include "sparse/sparsemesh.h"
#include "../common/analyticgrid.h"
#include "../common/datatable.h"
#include "../common/meshcheck.h"

#include <QtTest>

#include <cmath>
#include <limits>
#include <set>

using namespace polyiso;
using polyiso::test::addColumns;
using polyiso::test::buildAnalytic;
using polyiso::test::components;
using polyiso::test::edgeStats;
using polyiso::test::EdgeStats;

namespace {

/// Distance from p to the spline's isosurface along the gradient at p: the nearest sign change
/// of g - iso on p + t grad/|grad|, |t| <= reach, found by stepping out in reach / 64 steps and
/// bisecting (an independent measure, not the refiner's Newton). +inf when none within reach.
double surfaceDistance(const CoefficientGrid& g, double iso, const glm::dvec3& p, double reach)
{
    const double v0 = g.evalWS(p) - iso;
    if (v0 == 0.0)
        return 0.0;
    const glm::dvec3 d = glm::normalize(g.gradWS(p));
    const double step = reach / 64.0;
    for (int i = 1; i <= 64; ++i)
        for (const double sgn : {1.0, -1.0}) {
            const double t = sgn * step * i;
            if ((g.evalWS(p + t * d) - iso) * v0 > 0.0)
                continue;
            double a = sgn * step * (i - 1), b = t;
            for (int k = 0; k < 60; ++k) {
                const double m = 0.5 * (a + b);
                ((g.evalWS(p + m * d) - iso) * v0 > 0.0 ? a : b) = m;
            }
            return std::abs(0.5 * (a + b));
        }
    return std::numeric_limits<double>::infinity();
}

struct Deviation {
    double maxEdge = 0.0, maxCentroid = 0.0, meanCentroid = 0.0;
    std::size_t edges = 0;
};

/// The chords' largest distance to the surface (at edge midpoints and triangle centroids).
Deviation deviation(const CoefficientGrid& g, double iso, const Mesh& m, double reach)
{
    Deviation d;
    std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const std::uint32_t* v = &m.indices[3 * t];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = std::min(v[k], v[(k + 1) % 3]), b = std::max(v[k], v[(k + 1) % 3]);
            if (!seen.insert({a, b}).second)
                continue;
            const glm::dvec3 mid = 0.5 * (glm::dvec3(m.positions[a]) + glm::dvec3(m.positions[b]));
            const double de = surfaceDistance(g, iso, mid, reach);
            d.maxEdge = std::max(d.maxEdge, de);
        }
        const glm::dvec3 c = (glm::dvec3(m.positions[v[0]]) + glm::dvec3(m.positions[v[1]]) + glm::dvec3(m.positions[v[2]])) / 3.0;
        const double dc = surfaceDistance(g, iso, c, reach);
        d.maxCentroid = std::max(d.maxCentroid, dc);
        d.meanCentroid += dc;
    }
    d.edges = seen.size();
    d.meanCentroid /= double(m.triangleCount());
    return d;
}

/// V - E + F.
std::int64_t euler(const Mesh& m)
{
    std::set<std::pair<std::uint32_t, std::uint32_t>> e;
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = m.indices[3 * t + std::size_t(k)], b = m.indices[3 * t + std::size_t((k + 1) % 3)];
            e.insert({std::min(a, b), std::max(a, b)});
        }
    return std::int64_t(m.vertexCount()) - std::int64_t(e.size()) + std::int64_t(m.triangleCount());
}

} // namespace

class TestMeshRefine : public QObject {
    Q_OBJECT
private slots:
    void chordsMeetTheTolerance_data()
    {
        addColumns<QString, int, double, double>("name", "n", "iso", "cells");
        QTest::newRow("sphere N=48, 0.01 cells") << "sphere" << 48 << 0.36 << 0.01;
        QTest::newRow("sphere N=48, 0.002 cells") << "sphere" << 48 << 0.36 << 0.002;
        QTest::newRow("torus N=40, 0.005 cells") << "torus" << 40 << 0.0625 << 0.005;
        QTest::newRow("hydrogen N=48 (inside above), 0.01 cells") << "hydrogen" << 48 << 0.02 << 0.01;
    }
    void chordsMeetTheTolerance()
    {
        QFETCH(QString, name);
        QFETCH(int, n);
        QFETCH(double, iso);
        QFETCH(double, cells);
        const BuiltGrid b = buildAnalytic(name.toLatin1().constData(), n);
        const CoefficientGrid& g = *b.grid;
        const double h = g.grid().cellSizeWS().x, tol = cells * h;
        MeshOptions opt;
        opt.isovalue = iso;
        opt.refine = 1;
        const MeshResult plain = extractMesh(g, opt);
        opt.chordTolerance = tol;
        const MeshResult r = extractMesh(g, opt);
        const Mesh& m = r.mesh;
        const ChordRefineReport& c = r.report.chords;
        QVERIFY(c.splitEdges > 0);
        QCOMPARE(c.keptEdges, 0);
        QCOMPARE(c.limitedEdges, 0);
        QVERIFY(c.converged());
        QCOMPARE(std::int64_t(m.vertexCount()), std::int64_t(plain.mesh.vertexCount()) + c.splitEdges);
        // The old vertices stay as they were, in their order.
        for (std::size_t v = 0; v < plain.mesh.vertexCount(); ++v)
            QVERIFY(m.positions[v] == plain.mesh.positions[v] && m.normals[v] == plain.mesh.normals[v]);

        // Every vertex on the spline, its normal the outward unit gradient.
        const glm::dvec2 range = g.coefficientRange();
        const double outward = r.report.insideAbove ? -1.0 : 1.0;
        double residual = 0.0, worstNormal = 1.0;
        for (std::size_t v = 0; v < m.vertexCount(); ++v) {
            const glm::dvec3 p(m.positions[v]);
            residual = std::max(residual, std::abs(g.evalWS(p) - iso));
            worstNormal = std::min(worstNormal, glm::dot(glm::dvec3(m.normals[v]), outward * glm::normalize(g.gradWS(p))));
        }
        QVERIFY2(residual <= 1e-6 * (range.y - range.x), qPrintable(QString::number(residual)));
        QVERIFY(r.report.maxResidual <= 1e-6 * (range.y - range.x));
        QVERIFY2(worstNormal > 0.9999, qPrintable(QString::number(worstNormal)));

        // Closed, manifold, oriented, the same topology; triangles facing their vertex normals.
        const EdgeStats e = edgeStats(m);
        QCOMPARE(e.boundary, 0);
        QCOMPARE(e.nonManifold, 0);
        QCOMPARE(e.misoriented, 0);
        QCOMPARE(euler(m), euler(plain.mesh));
        QCOMPARE(components(m), components(plain.mesh));
        for (std::size_t t = 0; t < m.triangleCount(); ++t) {
            const std::uint32_t* v = &m.indices[3 * t];
            const glm::dvec3 a(m.positions[v[0]]), bb(m.positions[v[1]]), cc(m.positions[v[2]]);
            const glm::dvec3 nsum = glm::dvec3(m.normals[v[0]]) + glm::dvec3(m.normals[v[1]]) + glm::dvec3(m.normals[v[2]]);
            QVERIFY(glm::dot(glm::cross(bb - a, cc - a), nsum) > 0.0);
        }

        // The chords: every edge midpoint within the tolerance (the estimate is exact on a circle;
        // 10 % for the other surfaces' shape), every triangle within 4/3 of it (the bound for a
        // quadratic patch), far closer than before on average.
        const Deviation before = deviation(g, iso, plain.mesh, 2.0 * h), after = deviation(g, iso, m, 2.0 * h);
        QVERIFY2(after.maxEdge <= 1.1 * tol, qPrintable(QStringLiteral("%1 of %2").arg(after.maxEdge).arg(tol)));
        QVERIFY2(after.maxCentroid <= 1.1 * 4.0 / 3.0 * tol, qPrintable(QStringLiteral("%1 of %2").arg(after.maxCentroid).arg(tol)));
        QVERIFY2(before.maxEdge > 2.0 * tol, qPrintable(QString::number(before.maxEdge))); // the case needs refinement
        QVERIFY2(after.meanCentroid < 0.5 * before.meanCentroid,
                 qPrintable(QStringLiteral("%1 against %2").arg(after.meanCentroid).arg(before.meanCentroid)));
    }

    void boundaryChordsStayInTheClipFace()
    {
        // Chords on the cut stay whole (in the face), so the mesh stays inside the clip box and its
        // boundary is the unrefined one's.
        const BuiltGrid b = buildAnalytic("sphere", 32);
        MeshOptions opt;
        opt.isovalue = 0.36;
        opt.regionWS = Box3{{-1.0, -1.0, -1.0}, {0.1, 1.0, 1.0}};
        const Mesh plain = extractMesh(*b.grid, opt).mesh;
        opt.chordTolerance = 0.005 * b.grid->grid().cellSizeWS().x;
        const MeshResult r = extractMesh(*b.grid, opt);
        const Mesh& m = r.mesh;
        QVERIFY(r.report.chords.splitEdges > 0);
        const EdgeStats e = edgeStats(m), e0 = edgeStats(plain);
        QCOMPARE(e.boundary, e0.boundary);
        QCOMPARE(e.nonManifold + e.misoriented, 0);
        QVERIFY(e.boundaryEdges == e0.boundaryEdges); // the same vertex pairs: old ids are kept
        for (const glm::vec3& p : m.positions)
            QVERIFY(p.x <= 0.1f + 1e-6f);
    }

    void sameMeshForAnyThreadCountAndStore()
    {
        // Marschner-Lobb at 96^3: 135k triangles, 9 fixed chunks of the sweep, so the threads
        // really share the work.
        const QByteArray saved = qgetenv("POLYISO_THREADS");
        const BuiltGrid ml = buildAnalytic("marschner-lobb", 96);
        MeshOptions opt;
        opt.isovalue = 0.5;
        opt.refine = 1;
        opt.chordTolerance = 0.02 * ml.grid->grid().cellSizeWS().x;
        std::vector<Mesh> meshes;
        for (const char* threads : {"1", "2", "7"}) {
            qputenv("POLYISO_THREADS", threads);
            meshes.push_back(extractMesh(*ml.grid, opt).mesh);
        }
        if (saved.isNull())
            qunsetenv("POLYISO_THREADS");
        else
            qputenv("POLYISO_THREADS", saved);
        QVERIFY(meshes[0].triangleCount() > 3 * 16384);
        for (std::size_t i = 1; i < meshes.size(); ++i)
            QVERIFY(meshes[i].positions == meshes[0].positions && meshes[i].normals == meshes[0].normals &&
                    meshes[i].indices == meshes[0].indices);
        const BuiltGrid torus = buildAnalytic("torus", 40);
        opt.isovalue = 0.0625;
        opt.refine = 0;
        opt.chordTolerance = 0.003 * torus.grid->grid().cellSizeWS().x;
        meshes = {extractMesh(*torus.grid, opt).mesh};
        // A sparse store of the same coefficients: the same refined mesh.
        RangeOfInterest roi;
        roi.isovalues = {0.0625};
        const SparseGrid sg = SparseGrid::build(*torus.grid, roi, SparseOptions{});
        QVERIFY(sg.storedCount() < sg.brickCount());
        const Mesh s = extractMesh(sg, opt).mesh;
        QCOMPARE(s.vertexCount(), meshes[0].vertexCount());
        QVERIFY(s.indices == meshes[0].indices);
        for (std::size_t v = 0; v < s.vertexCount(); ++v)
            QVERIFY(glm::length(s.positions[v] - meshes[0].positions[v]) < 1e-6f);
    }

    void fewFoldsWhereTheFieldOutrunsTheGrid()
    {
        // Marschner-Lobb at 96^3: its outer rings are narrower than two cells, the surface has
        // creases the lattice does not resolve. Triangles facing more than 120 degrees away from
        // one of their vertex normals: 1496 unrefined; splitting the templates' inner edges
        // across creases onto another fold made 10852 at 0.02 cells, refusing that 3964.
        const BuiltGrid ml = buildAnalytic("marschner-lobb", 96);
        MeshOptions opt;
        opt.isovalue = 0.5;
        opt.refine = 1;
        auto folds = [](const Mesh& m) {
            std::int64_t n = 0;
            for (std::size_t t = 0; t < m.triangleCount(); ++t) {
                const std::uint32_t* v = &m.indices[3 * t];
                const glm::dvec3 a(m.positions[v[0]]), b(m.positions[v[1]]), c(m.positions[v[2]]);
                const glm::dvec3 f = glm::cross(b - a, c - a);
                if (glm::length(f) == 0.0)
                    continue;
                bool fold = false;
                for (int k = 0; k < 3; ++k)
                    fold = fold || glm::dot(glm::normalize(f), glm::dvec3(m.normals[v[k]])) < -0.5;
                n += fold;
            }
            return n;
        };
        const std::int64_t before = folds(extractMesh(*ml.grid, opt).mesh);
        opt.chordTolerance = 0.02 * ml.grid->grid().cellSizeWS().x;
        const MeshResult r = extractMesh(*ml.grid, opt);
        const std::int64_t after = folds(r.mesh);
        QVERIFY2(r.report.chords.splitEdges > 20000, qPrintable(QString::number(r.report.chords.splitEdges)));
        QVERIFY2(before > 0 && after <= 3 * before, qPrintable(QStringLiteral("%1 -> %2").arg(before).arg(after)));
        const EdgeStats e = edgeStats(r.mesh);
        QCOMPARE(e.nonManifold + e.misoriented, 0);
    }

    void degenerateTrianglesAreLeftAlone()
    {
        // Needles (a, a, c): one on the sphere's edge a-c (that edge then has four sides), one
        // between two vertices that share no edge (its own two sides would pair up). Both edges
        // are left whole, the rest is refined, and the needles stay as they were.
        const BuiltGrid b = buildAnalytic("sphere", 24);
        MeshOptions opt;
        opt.isovalue = 0.36;
        Mesh m = extractMesh(*b.grid, opt).mesh;
        const std::uint32_t a = m.indices[0], c = m.indices[1], far = std::uint32_t(m.vertexCount() / 2);
        for (std::size_t t = 0; t < m.triangleCount(); ++t)
            for (int k = 0; k < 3; ++k)
                QVERIFY(m.indices[3 * t + std::size_t(k)] != far || (m.indices[3 * t + std::size_t((k + 1) % 3)] != a &&
                                                                      m.indices[3 * t + std::size_t((k + 2) % 3)] != a));
        m.indices.insert(m.indices.end(), {a, a, c, a, a, far});
        const EdgeStats e0 = edgeStats(m);
        const DenseMeshField f(*b.grid);
        const ChordRefineReport rep = refineChords(f, 0.36, false, 0.002 * b.grid->grid().cellSizeWS().x, 4, b.grid->grid().box, m);
        QVERIFY(rep.splitEdges > 0);
        const EdgeStats e1 = edgeStats(m);
        QCOMPARE(e1.nonManifold, e0.nonManifold);
        QCOMPARE(e1.misoriented, e0.misoriented);
        QCOMPARE(e1.boundary, e0.boundary);
        int needles = 0;
        for (std::size_t t = 0; t < m.triangleCount(); ++t)
            needles += m.indices[3 * t] == a && m.indices[3 * t + 1] == a && (m.indices[3 * t + 2] == c || m.indices[3 * t + 2] == far);
        QCOMPARE(needles, 2);
    }

    void depthLimitIsReported()
    {
        // One halving per edge cannot meet a tight tolerance: reported, and at most one new
        // vertex per mesh edge plus the templates' inner edges, each halved once.
        const BuiltGrid b = buildAnalytic("sphere", 24);
        MeshOptions opt;
        opt.isovalue = 0.36;
        opt.chordTolerance = 1e-4 * b.grid->grid().cellSizeWS().x;
        opt.chordDepth = 1;
        const MeshResult shallow = extractMesh(*b.grid, opt);
        QVERIFY(shallow.report.chords.limitedEdges > 0);
        QVERIFY(!shallow.report.chords.converged());
        opt.chordDepth = 3;
        const MeshResult deeper = extractMesh(*b.grid, opt);
        QVERIFY(deeper.report.chords.splitEdges > shallow.report.chords.splitEdges);
        const EdgeStats e = edgeStats(deeper.mesh);
        QCOMPARE(e.boundary + e.nonManifold + e.misoriented, 0);
    }

    void badOptionsAreRefused()
    {
        const BuiltGrid b = buildAnalytic("sphere", 16);
        MeshOptions opt;
        opt.isovalue = 0.36;
        for (const double t : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
            opt.chordTolerance = t;
            QVERIFY_THROWS_EXCEPTION(InputError, extractMesh(*b.grid, opt));
        }
        opt.chordTolerance = 0.01;
        for (const int d : {0, 8}) {
            opt.chordDepth = d;
            QVERIFY_THROWS_EXCEPTION(InputError, extractMesh(*b.grid, opt));
        }
        MeshOptions plain;
        plain.isovalue = 0.36;
        Mesh m = extractMesh(*b.grid, plain).mesh;
        const DenseMeshField f(*b.grid);
        QVERIFY_THROWS_EXCEPTION(InputError, refineChords(f, 0.36, false, 0.0, 4, b.grid->grid().box, m));
        QVERIFY_THROWS_EXCEPTION(InputError, refineChords(f, 0.36, false, 0.01, 0, b.grid->grid().box, m));
    }
};

QTEST_GUILESS_MAIN(TestMeshRefine)
#include "tst_meshrefine.moc"
