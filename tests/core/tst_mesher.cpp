// The mesher against analytic surfaces: vertices on the spline and on the true
// surface, closed and consistently oriented meshes, thin shells kept connected, cuts at the clip
// box, the topology report, the writers read back, and clear errors that leave no file.
#include "core/analytic.h"
#include "core/build.h"
#include "core/mesher.h"
#include "core/memory.h"
#include "core/mesherimpl.h"
#include "core/meshio.h"
#include "sparse/sparsegrid.h"
#include "sparse/sparsemesh.h"
#include "../common/analyticgrid.h"
#include "../common/datatable.h"
#include "../common/meshcheck.h"

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <random>

using namespace polyiso;
using polyiso::test::addColumns;
using polyiso::test::buildAnalytic;
using polyiso::test::components;
using polyiso::test::edgeStats;
using polyiso::test::EdgeStats;
using polyiso::test::signedVolume;

namespace {

struct MeshCase {
    BuiltGrid grid;
    MeshOptions options;
};
/// The current data row's analytic grid (field "name" at "n" cells) and the mesh options of
/// its isovalue "iso".
MeshCase currentCase()
{
    QFETCH(QString, name);
    QFETCH(int, n);
    QFETCH(double, iso);
    MeshCase c{buildAnalytic(name.toLatin1().constData(), n), MeshOptions{}};
    c.options.isovalue = iso;
    return c;
}

double maxResidual(const CoefficientGrid& g, const Mesh& m, double iso)
{
    double r = 0.0;
    for (const glm::vec3& p : m.positions)
        r = std::max(r, std::abs(g.evalWS(glm::dvec3(p)) - iso));
    return r;
}

class CancelAfter : public Interrupter {
public:
    void progress(const char*, double) override { m_calls.fetch_add(1); }
    bool cancelled() const override { return m_calls.load() >= 1; }

private:
    std::atomic<int> m_calls{0};
};

/// The dense grid seen as an incomplete store that copies its planes: the mesher then evaluates
/// every lattice point (no brick is skipped) through its generic path.
class UnskippedField : public DenseMeshField {
public:
    using DenseMeshField::DenseMeshField;
    const double* storedPlane(int, std::size_t& rowStride) const override
    {
        rowStride = 0;
        return nullptr;
    }
    bool complete() const override { return false; }
};

bool sameMesh(const MeshResult& a, const MeshResult& b)
{
    return a.mesh.positions == b.mesh.positions && a.mesh.normals == b.mesh.normals && a.mesh.indices == b.mesh.indices
        && a.report.refine == b.report.refine && a.report.topologyCubes == b.report.topologyCubes
        && a.report.unresolvedCubes == b.report.unresolvedCubes && a.report.maxResidual == b.report.maxResidual
        && a.report.topologyCells == b.report.topologyCells;
}

QByteArray readAll(const QString& path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return f.readAll();
}

} // namespace

class TestMesher : public QObject {
    Q_OBJECT
private slots:
    void sphereOnSurfaceClosedOutward()
    {
        const BuiltGrid b = buildAnalytic("sphere", 48);
        MeshOptions opt;
        opt.isovalue = 0.36;
        const MeshResult r = extractMesh(*b.grid, opt);
        const Mesh& m = r.mesh;
        QVERIFY2(m.triangleCount() > 4000, qPrintable(QString::number(m.triangleCount())));
        double worst = 0.0, worstNormal = 1.0;
        for (std::size_t v = 0; v < m.vertexCount(); ++v) {
            const glm::dvec3 p(m.positions[v]);
            worst = std::max(worst, std::abs(glm::length(p) - 0.6));
            worstNormal = std::min(worstNormal, glm::dot(glm::dvec3(m.normals[v]), glm::normalize(p)));
        }
        QVERIFY2(worst <= 1e-5, qPrintable(QString::number(worst)));
        QVERIFY2(worstNormal > 0.9999, qPrintable(QString::number(worstNormal)));
        const EdgeStats e = edgeStats(m);
        QCOMPARE(e.boundary, 0);
        QCOMPARE(e.nonManifold, 0);
        QCOMPARE(e.misoriented, 0);
        // Outward: positive enclosed volume, just under the ball's (the vertices are on the
        // sphere, so the mesh is inscribed).
        const double vol = signedVolume(m), ball = 4.0 / 3.0 * M_PI * 0.6 * 0.6 * 0.6;
        QVERIFY2(vol < ball && vol > 0.99 * ball, qPrintable(QString::number(vol)));
        QCOMPARE(components(m), 1);
        QVERIFY(!r.report.insideAbove);
        QCOMPARE(r.report.refine, 1);
        QCOMPARE(r.report.topologyCubes, 0);
        QVERIFY(r.report.maxResidual < 1e-6);
        QVERIFY(maxResidual(*b.grid, m, 0.36) < 1e-6);
    }

    void torusOnTrueSurface()
    {
        const BuiltGrid b = buildAnalytic("torus", 64);
        MeshOptions opt;
        opt.isovalue = 0.0625;
        const Mesh m = extractMesh(*b.grid, opt).mesh;
        double worst = 0.0;
        for (const glm::vec3& pf : m.positions) {
            const glm::dvec3 p(pf);
            const double d = std::hypot(std::hypot(p.x, p.y) - 0.6, p.z) - 0.25;
            worst = std::max(worst, std::abs(d));
        }
        QVERIFY2(worst <= 3e-3, qPrintable(QString::number(worst)));
        const EdgeStats e = edgeStats(m);
        QCOMPARE(e.boundary + e.nonManifold + e.misoriented, 0);
        QCOMPARE(components(m), 1);
        QVERIFY(signedVolume(m) > 0.0);
    }

    void thinShellAndHydrogenClosed_data()
    {
        addColumns<QString, int, double, int>("name", "n", "iso", "parts");
        QTest::newRow("thin-shell N=64") << "thin-shell" << 64 << 1e-4 << 2;
        QTest::newRow("hydrogen N=64") << "hydrogen" << 64 << 0.02 << 3;
    }
    void thinShellAndHydrogenClosed()
    {
        QFETCH(int, parts);
        const auto [b, opt] = currentCase();
        const double iso = opt.isovalue;
        const MeshResult r = extractMesh(*b.grid, opt);
        const EdgeStats e = edgeStats(r.mesh);
        QCOMPARE(e.boundary, 0);
        QCOMPARE(e.nonManifold, 0);
        QCOMPARE(e.misoriented, 0);
        const double range = b.sampleRange.y - b.sampleRange.x;
        const double res = maxResidual(*b.grid, r.mesh, iso) / range;
        QVERIFY2(res <= 1e-6, qPrintable(QString::number(res)));
        QVERIFY(r.report.maxResidual / range <= 1e-6);
        QCOMPARE(r.report.topologyCubes, 0);
        // Connected where the ray caster shows it: the shell's two sides, the orbital's lobes
        // and torus (two lobes and the ring).
        QCOMPARE(components(r.mesh), parts);
        QVERIFY(signedVolume(r.mesh) > 0.0);
    }

    void thinShellNeedsRefinementAndIsReported()
    {
        const BuiltGrid b = buildAnalytic("thin-shell", 64);
        MeshOptions opt;
        opt.isovalue = 1e-4;
        opt.refine = 1;
        const MeshResult r = extractMesh(*b.grid, opt);
        // The cell corners miss parts of the 0.02-thick shell (cells are 0.031): the report
        // names the cubes where the mesh and the spline's surface disagree.
        QVERIFY(r.report.topologyCubes > 0);
        QVERIFY(!r.report.topologyCells.empty());
        MeshOptions autoOpt;
        autoOpt.isovalue = 1e-4;
        const MeshResult a = extractMesh(*b.grid, autoOpt);
        QCOMPARE(a.report.topologyCubesAtRefine1, r.report.topologyCubes);
        QVERIFY(a.report.refine > 1);
        QCOMPARE(a.report.topologyCubes, 0);
    }

    void clipBoxCutsTheSurface()
    {
        const BuiltGrid b = buildAnalytic("sphere", 32);
        MeshOptions opt;
        opt.isovalue = 0.36;
        opt.regionWS = Box3{{-1.0, -1.0, -1.0}, {0.1, 1.0, 1.0}};
        const Mesh m = extractMesh(*b.grid, opt).mesh;
        const EdgeStats e = edgeStats(m);
        QVERIFY(e.boundary > 0);
        QCOMPARE(e.nonManifold + e.misoriented, 0);
        for (const auto& be : e.boundaryEdges) {
            QVERIFY(std::abs(m.positions[be.first].x - 0.1f) < 1e-6f);
            QVERIFY(std::abs(m.positions[be.second].x - 0.1f) < 1e-6f);
        }
        for (const glm::vec3& p : m.positions) {
            QVERIFY(p.x <= 0.1f + 1e-6f);
            QVERIFY(std::abs(glm::length(glm::dvec3(p)) - 0.6) < 1e-5);
        }
    }

    void explicitInsideFlipsOrientation()
    {
        const BuiltGrid b = buildAnalytic("sphere", 24);
        MeshOptions opt;
        opt.isovalue = 0.36;
        opt.inside = MeshInside::Above;
        const MeshResult r = extractMesh(*b.grid, opt);
        QVERIFY(r.report.insideAbove);
        QVERIFY(signedVolume(r.mesh) < 0.0);
        QVERIFY(glm::dot(glm::dvec3(r.mesh.normals[0]), glm::dvec3(r.mesh.positions[0])) < 0.0);
        QCOMPARE(edgeStats(r.mesh).misoriented, 0);
    }

    void sparseMatchesDense()
    {
        const BuiltGrid b = buildAnalytic("torus", 40);
        RangeOfInterest roi;
        roi.isovalues = {0.0625};
        const SparseGrid sg = SparseGrid::build(*b.grid, roi, SparseOptions{});
        QVERIFY(sg.storedCount() < sg.brickCount());
        MeshOptions opt;
        opt.isovalue = 0.0625;
        const Mesh d = extractMesh(*b.grid, opt).mesh;
        const Mesh s = extractMesh(sg, opt).mesh;
        QCOMPARE(s.vertexCount(), d.vertexCount());
        QCOMPARE(s.triangleCount(), d.triangleCount());
        QVERIFY(s.indices == d.indices);
        for (std::size_t v = 0; v < d.vertexCount(); ++v)
            QVERIFY(glm::length(s.positions[v] - d.positions[v]) < 1e-6f);
        // An isovalue outside the bricked range is refused.
        opt.isovalue = 0.5;
        QVERIFY_THROWS_EXCEPTION(InputError, extractMesh(sg, opt));
    }

    void skippedBricksChangeNothing_data()
    {
        addColumns<QString, int, double, bool>("name", "n", "iso", "clip");
        QTest::newRow("torus N=40 (topology cubes)") << "torus" << 40 << 0.0625 << false;
        QTest::newRow("thin-shell N=48 (refined)") << "thin-shell" << 48 << 0.0001 << false;
        QTest::newRow("tangle N=40 clipped") << "tangle" << 40 << 0.0 << true;
    }

    void skippedBricksChangeNothing()
    {
        // Skipping bricks by their coefficient hull and reading planes in place must give the
        // mesh that evaluating every lattice point gives, bit for bit.
        QFETCH(bool, clip);
        auto [b, opt] = currentCase();
        if (clip)
            opt.regionWS = Box3{{-1.3, -2.0, -0.77}, {2.0, 0.41, 2.0}};
        const MeshResult skipped = extractMesh(*b.grid, opt);
        const MeshResult all = extractMesh(UnskippedField(*b.grid), opt);
        QVERIFY(skipped.mesh.triangleCount() > 0);
        QVERIFY(sameMesh(skipped, all));
    }

    void sameMeshForAnyThreadCount()
    {
        // The slabs are meshed in parallel; the output is the same for any number of threads.
        const QByteArray saved = qgetenv("POLYISO_THREADS");
        const BuiltGrid torus = buildAnalytic("torus", 40), shell = buildAnalytic("thin-shell", 48);
        MeshOptions ot, os;
        ot.isovalue = 0.0625;
        os.isovalue = 0.0001;
        std::vector<MeshResult> t, s;
        for (const char* threads : {"1", "2", "3", "7"}) {
            qputenv("POLYISO_THREADS", threads);
            t.push_back(extractMesh(*torus.grid, ot));
            s.push_back(extractMesh(*shell.grid, os));
        }
        if (saved.isNull())
            qunsetenv("POLYISO_THREADS");
        else
            qputenv("POLYISO_THREADS", saved);
        QVERIFY(t[0].report.topologyCubes > 0);
        QVERIFY(s[0].report.refine > 1);
        for (std::size_t i = 1; i < t.size(); ++i) {
            QVERIFY(sameMesh(t[i], t[0]));
            QVERIFY(sameMesh(s[i], s[0]));
        }
    }

    void writersReadBack()
    {
        const BuiltGrid b = buildAnalytic("sphere", 12);
        MeshOptions opt;
        opt.isovalue = 0.36;
        const Mesh m = extractMesh(*b.grid, opt).mesh;
        QTemporaryDir dir;
        const std::size_t nv = m.vertexCount(), nt = m.triangleCount();

        const QString ply = dir.filePath(QStringLiteral("s.ply"));
        writeMesh(m, ply.toStdString());
        const QByteArray pb = readAll(ply);
        const int hdrEnd = pb.indexOf("end_header\n") + 11;
        const QByteArray header = pb.left(hdrEnd);
        QVERIFY(header.startsWith("ply\nformat binary_little_endian 1.0\n"));
        QVERIFY(header.contains(QByteArray("element vertex ") + QByteArray::number(qulonglong(nv)) + "\n"));
        QVERIFY(header.contains(QByteArray("element face ") + QByteArray::number(qulonglong(nt)) + "\n"));
        QVERIFY(header.contains("property float nz\n"));
        QCOMPARE(std::size_t(pb.size()), std::size_t(hdrEnd) + nv * 24 + nt * 13);
        for (std::size_t v = 0; v < nv; v += 97) {
            float rec[6];
            std::memcpy(rec, pb.constData() + hdrEnd + v * 24, sizeof rec);
            QCOMPARE(rec[0], m.positions[v].x);
            QCOMPARE(rec[5], m.normals[v].z);
        }
        for (std::size_t t = 0; t < nt; t += 31) {
            const char* rec = pb.constData() + hdrEnd + nv * 24 + t * 13;
            QCOMPARE(int(std::uint8_t(rec[0])), 3);
            std::uint32_t idx[3];
            std::memcpy(idx, rec + 1, sizeof idx);
            QCOMPARE(idx[2], m.indices[3 * t + 2]);
        }

        const QString obj = dir.filePath(QStringLiteral("s.OBJ"));
        writeMesh(m, obj.toStdString());
        const QList<QByteArray> lines = readAll(obj).split('\n');
        std::size_t v = 0, vn = 0, f = 0;
        for (const QByteArray& l : lines) {
            const QList<QByteArray> w = l.split(' ');
            if (w[0] == "v") {
                QCOMPARE(w.size(), 4);
                QVERIFY(std::abs(w[1].toFloat() - m.positions[v].x) < 1e-6f);
                ++v;
            } else if (w[0] == "vn") {
                ++vn;
            } else if (w[0] == "f") {
                QCOMPARE(w.size(), 4);
                const QList<QByteArray> ab = w[1].split('/');
                QCOMPARE(ab.size(), 3);
                QCOMPARE(ab[0].toULongLong(), m.indices[3 * f] + 1ull);
                QCOMPARE(ab[2].toULongLong(), m.indices[3 * f] + 1ull);
                ++f;
            }
        }
        QCOMPARE(v, nv);
        QCOMPARE(vn, nv);
        QCOMPARE(f, nt);

        const QString stl = dir.filePath(QStringLiteral("s.stl"));
        writeMesh(m, stl.toStdString());
        const QByteArray sb = readAll(stl);
        QCOMPARE(std::size_t(sb.size()), 84 + 50 * nt);
        std::uint32_t count;
        std::memcpy(&count, sb.constData() + 80, 4);
        QCOMPARE(std::size_t(count), nt);
        for (std::size_t t = 0; t < nt; t += 17) {
            float rec[12];
            std::memcpy(rec, sb.constData() + 84 + 50 * t, sizeof rec);
            const glm::vec3 n(rec[0], rec[1], rec[2]);
            const glm::vec3 p0(rec[3], rec[4], rec[5]);
            QCOMPARE(p0, m.positions[m.indices[3 * t]]);
            QVERIFY(std::abs(glm::length(n) - 1.0f) < 1e-5f);
            QVERIFY(glm::dot(n, p0) > 0.0f); // facets face outwards
        }
        // Nothing but the three files (no temporaries left behind).
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files).size(), 3);
    }

    void badRequestsLeaveNoFile()
    {
        const BuiltGrid b = buildAnalytic("sphere", 12);
        QTemporaryDir dir;
        MeshOptions opt;
        opt.isovalue = 7.0; // the field is at most 3 on [-1,1]^3
        try {
            extractMesh(*b.grid, opt);
            QFAIL("no error for an isovalue outside the range");
        } catch (const InputError& e) {
            QVERIFY2(QByteArray(e.what()).contains("outside the field's range"), e.what());
        }
        opt.isovalue = 0.36;
        opt.regionWS = Box3{{0.8, 0.8, 0.8}, {1.0, 1.0, 1.0}}; // a corner the sphere misses
        try {
            extractMesh(*b.grid, opt);
            QFAIL("no error for an empty surface");
        } catch (const InputError& e) {
            QVERIFY2(QByteArray(e.what()).contains("empty"), e.what());
        }
        opt.regionWS.reset();
        opt.refine = 9;
        QVERIFY_THROWS_EXCEPTION(InputError, extractMesh(*b.grid, opt));
        opt.refine = 0;
        const Mesh m = extractMesh(*b.grid, opt).mesh;
        const QString missing = dir.filePath(QStringLiteral("no/such/folder/s.ply"));
        try {
            writeMesh(m, missing.toStdString());
            QFAIL("no error for an unwritable path");
        } catch (const InputError& e) {
            QVERIFY2(QByteArray(e.what()).contains("cannot write"), e.what());
        }
        QVERIFY_THROWS_EXCEPTION(InputError, writeMesh(m, dir.filePath(QStringLiteral("s.vtk")).toStdString()));
        QVERIFY_THROWS_EXCEPTION(InputError, writeMesh(Mesh(), dir.filePath(QStringLiteral("e.ply")).toStdString()));
        // Cancelled while writing: neither the target nor a temporary remains; an existing
        // target is left as it was.
        const QString target = dir.filePath(QStringLiteral("keep.stl"));
        {
            QFile f(target);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("old");
        }
        CancelAfter cancel;
        QVERIFY_THROWS_EXCEPTION(BuildCancelled, writeMesh(m, target.toStdString(), &cancel));
        QCOMPARE(readAll(target), QByteArray("old"));
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{QStringLiteral("keep.stl")});
    }

    /// The chunks' output buffer: across its huge-page blocks, the runs from any start are the
    /// elements pushed, in order, and nothing else (a 2,000,000-vertex mesh crosses blocks; the
    /// tests' small meshes do not).
    void blockBufferRunsAreThePushedElements()
    {
        using VB = meshimpl::BlockBuffer<glm::vec3>;
        using UB = meshimpl::BlockBuffer<std::uint32_t>;
        VB v;
        UB u;
        QVERIFY(VB::kBlock * sizeof(glm::vec3) <= kHugePage && (VB::kBlock + 1) * sizeof(glm::vec3) > kHugePage);
        // Block 0 holds kFirst elements, block b >= 1 the kBlock from kFirst + (b - 1) kBlock.
        const std::size_t n = VB::kFirst + 2 * VB::kBlock + VB::kBlock / 2;
        for (std::size_t i = 0; i < n; ++i)
            v.push_back(glm::vec3(float(i), -float(i), 0.5f));
        const std::size_t m = UB::kFirst + UB::kBlock + 1;
        for (std::size_t i = 0; i < m; ++i)
            u.push_back(std::uint32_t(i * 7));
        QCOMPARE(v.size(), n);
        auto blockOf = [](std::size_t i) { return i < VB::kFirst ? std::size_t(0) : 1 + (i - VB::kFirst) / VB::kBlock; };
        for (const std::size_t from : {std::size_t(0), std::size_t(1), VB::kFirst - 1, VB::kFirst, VB::kFirst + 3,
                                       VB::kFirst + VB::kBlock, n - 1, n}) {
            std::size_t next = from, runs = 0;
            bool ok = true;
            v.forRuns(from, [&](const glm::vec3* p, std::size_t c) {
                ++runs;
                for (std::size_t i = 0; i < c; ++i, ++next)
                    ok = ok && p[i] == glm::vec3(float(next), -float(next), 0.5f);
            });
            QVERIFY2(ok && next == n, qPrintable(QString::number(from)));
            QCOMPARE(runs, from == n ? std::size_t(0) : blockOf(n - 1) - blockOf(from) + 1);
        }
        std::size_t next = UB::kFirst - 2;
        u.forRuns(next, [&](const std::uint32_t* p, std::size_t c) {
            for (std::size_t i = 0; i < c; ++i, ++next)
                QCOMPARE(p[i], std::uint32_t(next * 7));
        });
        QCOMPARE(next, m);
    }

    /// netMonotone lets the mesher skip a cell's k^3 topology checks: where it holds, g sampled
    /// densely in the cell must be strictly monotone along every axis (then the extremes of any
    /// sub-box, face and edge are at its corners); it must fail for a cell with an extremum or a
    /// saddle, and for a flat one. The random cells are a linear field plus noise, so both
    /// answers occur.
    void monotoneNetsAreMonotone()
    {
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> noise(-1.0, 1.0);
        int monotone = 0, notMonotone = 0;
        for (int trial = 0; trial < 400; ++trial) {
            const glm::dvec3 slope(noise(rng), noise(rng), noise(rng));
            const double amp = 0.02 + 0.3 * std::abs(noise(rng));
            double c[27], b[27];
            for (int z = 0; z < 3; ++z)
                for (int y = 0; y < 3; ++y)
                    for (int x = 0; x < 3; ++x)
                        c[x + 3 * y + 9 * z] = slope.x * x + slope.y * y + slope.z * z + amp * noise(rng);
            cellBernstein27(c, b);
            if (!meshimpl::netMonotone(b)) {
                ++notMonotone;
                continue;
            }
            ++monotone;
            constexpr int S = 12;
            for (int a = 0; a < 3; ++a) {
                double sign = 0.0;
                for (int i = 0; i <= S; ++i)
                    for (int j = 0; j <= S; ++j)
                        for (int m = 0; m < S; ++m) {
                            glm::dvec3 u0(0.0), u1(0.0);
                            u0[a] = double(m) / S;
                            u1[a] = double(m + 1) / S;
                            u0[(a + 1) % 3] = u1[(a + 1) % 3] = double(i) / S;
                            u0[(a + 2) % 3] = u1[(a + 2) % 3] = double(j) / S;
                            const double d = evalCell27(c, u1) - evalCell27(c, u0);
                            QVERIFY2(d != 0.0 && (sign == 0.0 || (d > 0.0) == (sign > 0.0)),
                                     qPrintable(QStringLiteral("trial %1 axis %2: not monotone").arg(trial).arg(a)));
                            sign = d;
                        }
            }
        }
        qInfo("%d monotone cells, %d not", monotone, notMonotone);
        QVERIFY(monotone > 50 && notMonotone > 50);
        // An extremum (x^2 + y^2 + z^2 about the cell's centre), a saddle (x^2 - y^2 + z) and a
        // constant: none is monotone along every axis.
        double c[27], b[27];
        for (int shape = 0; shape < 3; ++shape) {
            for (int z = 0; z < 3; ++z)
                for (int y = 0; y < 3; ++y)
                    for (int x = 0; x < 3; ++x) {
                        const double X = x - 1.0, Y = y - 1.0, Z = z - 1.0;
                        c[x + 3 * y + 9 * z] = shape == 0 ? X * X + Y * Y + Z * Z : shape == 1 ? X * X - Y * Y + Z : 5.0;
                    }
            cellBernstein27(c, b);
            QVERIFY2(!meshimpl::netMonotone(b), qPrintable(QString::number(shape)));
        }
    }

    /// The refined lattice's cubes in monotone cells are not checked one by one: the topology
    /// report must be what checking each cube gives (the mesh does not depend on it).
    void monotoneCellsKeepTheTopologyReport()
    {
        QFETCH(QString, name);
        QFETCH(int, n);
        QFETCH(double, iso);
        const BuiltGrid b = buildAnalytic(name.toLatin1().constData(), n);
        MeshOptions opt;
        opt.isovalue = iso;
        opt.refine = 2;
        const MeshResult r = extractMesh(*b.grid, opt);
        // Every cube of every cell checked by itself with the full checks (no netMonotone
        // shortcut, neither per cell nor per cube): the count of disagreeing cubes.
        const meshimpl::Side side{iso, r.report.insideAbove};
        const glm::ivec3 dims = b.grid->grid().dims;
        std::int64_t disagree = 0, unresolved = 0;
        for (int cz = 0; cz < dims.z; ++cz)
            for (int cy = 0; cy < dims.y; ++cy)
                for (int cx = 0; cx < dims.x; ++cx) {
                    double c[27];
                    b.grid->cellCoefficients({cx, cy, cz}, c);
                    bool in[27];
                    for (int q = 0; q < 27; ++q)
                        in[q] = side(evalCell27(c, glm::dvec3(0.5 * (q % 3), 0.5 * (q / 3 % 3), 0.5 * (q / 9))));
                    for (int sub = 0; sub < 8; ++sub) {
                        const int s3[3] = {sub & 1, (sub >> 1) & 1, (sub >> 2) & 1};
                        double ua[3], ub[3];
                        for (int a = 0; a < 3; ++a) {
                            ua[a] = 0.5 * s3[a];
                            ub[a] = ua[a] + 0.5;
                        }
                        int config = 0;
                        for (int corner = 0; corner < 8; ++corner)
                            config |= int(in[(s3[0] + (corner & 1)) + 3 * (s3[1] + ((corner >> 1) & 1))
                                             + 9 * (s3[2] + ((corner >> 2) & 1))])
                                << corner;
                        const int res = meshimpl::checkSubCube(side, c, ua, ub, std::uint8_t(config), false);
                        disagree += res == 1;
                        unresolved += res == 2;
                    }
                }
        qInfo("%s: %lld cubes disagree (mesher %lld), %lld unresolved (mesher %lld)", qPrintable(name), (long long)disagree,
              (long long)r.report.topologyCubes, (long long)unresolved, (long long)r.report.unresolvedCubes);
        QCOMPARE(r.report.topologyCubes, disagree);
        // Monotonicity can prove a cube that subdivision left undecided, never the reverse.
        QVERIFY(r.report.unresolvedCubes <= unresolved);
    }
    void monotoneCellsKeepTheTopologyReport_data()
    {
        addColumns<QString, int, double>("name", "n", "iso");
        QTest::newRow("thin-shell") << QStringLiteral("thin-shell") << 32 << 1e-4;
        QTest::newRow("torus") << QStringLiteral("torus") << 48 << 0.0625;
        QTest::newRow("marschner-lobb") << QStringLiteral("marschner-lobb") << 40 << 0.5;
    }

    void cancelStopsTheMesher()
    {
        const BuiltGrid b = buildAnalytic("sphere", 24);
        MeshOptions opt;
        opt.isovalue = 0.36;
        CancelAfter cancel;
        QVERIFY_THROWS_EXCEPTION(BuildCancelled, extractMesh(*b.grid, opt, &cancel));
    }
};

QTEST_APPLESS_MAIN(TestMesher)
#include "tst_mesher.moc"
