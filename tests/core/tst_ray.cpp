// Ray/box intersection and the cell DDA against dense sampling of the ray.
#include "core/ray.h"

#include <QtTest>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace polyiso;

namespace {

std::vector<CellSpan> traverse(const Ray& r, const glm::ivec3& dims, int* steps = nullptr)
{
    std::vector<CellSpan> out;
    double t0, t1;
    const Box3 box{glm::dvec3(0.0), glm::dvec3(dims)};
    if (!intersectBox(r, box, 0.0, std::numeric_limits<double>::infinity(), t0, t1))
        return out;
    CellDDA dda(r, dims, t0, t1);
    CellSpan s;
    int n = 0;
    while (dda.next(s)) {
        out.push_back(s);
        ++n;
    }
    if (steps)
        *steps = n;
    return out;
}

// Cells found by sampling the ray densely, with the same floor convention, at span midpoints.
void checkAgainstSampling(const Ray& r, const glm::ivec3& dims)
{
    int steps = 0;
    const std::vector<CellSpan> spans = traverse(r, dims, &steps);
    QVERIFY(steps <= dims.x + dims.y + dims.z + 3);
    for (std::size_t i = 0; i < spans.size(); ++i) {
        const CellSpan& s = spans[i];
        QVERIFY(s.tOut >= s.tIn);
        for (int a = 0; a < 3; ++a)
            QVERIFY(s.cell[a] >= 0 && s.cell[a] < dims[a]);
        if (i > 0) {
            QCOMPARE(s.tIn, spans[i - 1].tOut); // contiguous
            const glm::ivec3 d = glm::abs(s.cell - spans[i - 1].cell);
            QCOMPARE(d.x + d.y + d.z, 1); // 6-connected, in order
        }
        if (s.tOut - s.tIn > 1e-9) {
            // Every interior point of a non-empty span lies in that cell.
            for (double f : {0.01, 0.5, 0.99}) {
                const glm::dvec3 p = r.at(s.tIn + f * (s.tOut - s.tIn));
                for (int a = 0; a < 3; ++a) {
                    if (r.dir[a] == 0.0)
                        QCOMPARE(s.cell[a], std::clamp(int(std::floor(p[a])), 0, dims[a] - 1));
                    else
                        QVERIFY2(p[a] >= s.cell[a] - 1e-9 && p[a] <= s.cell[a] + 1 + 1e-9, "point outside its span's cell");
                }
            }
        }
    }
    // Dense sampling: every sampled cell appears among the spans, in the same order.
    double t0, t1;
    if (!intersectBox(r, Box3{glm::dvec3(0.0), glm::dvec3(dims)}, 0.0, 1e300, t0, t1))
        return;
    std::vector<glm::ivec3> sampled;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const glm::dvec3 p = r.at(t0 + (t1 - t0) * (i + 0.5) / n);
        glm::ivec3 c;
        for (int a = 0; a < 3; ++a)
            c[a] = std::clamp(int(std::floor(p[a])), 0, dims[a] - 1);
        if (sampled.empty() || sampled.back() != c)
            sampled.push_back(c);
    }
    std::size_t j = 0;
    for (const glm::ivec3& c : sampled) {
        while (j < spans.size() && spans[j].cell != c)
            ++j;
        QVERIFY2(j < spans.size(), "DDA missed a cell the ray crosses");
    }
}

} // namespace

class TestRay : public QObject {
    Q_OBJECT
private slots:
    void boxIntersection()
    {
        const Box3 b{glm::dvec3(-1.0), glm::dvec3(1.0)};
        double t0, t1;
        QVERIFY(intersectBox(Ray{{0.0, 0.0, 5.0}, {0.0, 0.0, -1.0}}, b, 0.0, 1e9, t0, t1));
        QCOMPARE(t0, 4.0);
        QCOMPARE(t1, 6.0);
        // Zero direction components: inside the slab hits, outside misses.
        QVERIFY(intersectBox(Ray{{0.5, -0.5, 5.0}, {0.0, 0.0, -2.0}}, b, 0.0, 1e9, t0, t1));
        QCOMPARE(t0, 2.0);
        QVERIFY(!intersectBox(Ray{{1.5, 0.0, 5.0}, {0.0, 0.0, -1.0}}, b, 0.0, 1e9, t0, t1));
        // Grazing along a face counts as inside the closed box.
        QVERIFY(intersectBox(Ray{{1.0, 0.0, 5.0}, {0.0, 0.0, -1.0}}, b, 0.0, 1e9, t0, t1));
        // Starting inside: the range begins at tMin.
        QVERIFY(intersectBox(Ray{{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}}, b, 0.0, 1e9, t0, t1));
        QCOMPARE(t0, 0.0);
        QCOMPARE(t1, 1.0);
        // Pointing away, and behind tMax.
        QVERIFY(!intersectBox(Ray{{0.0, 0.0, 5.0}, {0.0, 0.0, 1.0}}, b, 0.0, 1e9, t0, t1));
        QVERIFY(!intersectBox(Ray{{0.0, 0.0, 5.0}, {0.0, 0.0, -1.0}}, b, 0.0, 3.0, t0, t1));
        // A zero direction inside the box gives an unbounded range; the DDA must not run.
        QVERIFY(intersectBox(Ray{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}, b, 0.0, std::numeric_limits<double>::infinity(), t0, t1));
        CellDDA dda(Ray{{0.5, 0.5, 0.5}, {0.0, 0.0, 0.0}}, glm::ivec3(4), t0, t1);
        CellSpan s;
        QVERIFY(!dda.next(s));
    }

    void ddaRandomRays()
    {
        std::mt19937 rng(9);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        const glm::ivec3 dims(7, 5, 9);
        for (int i = 0; i < 300; ++i) {
            const glm::dvec3 c = glm::dvec3(dims) * 0.5;
            const glm::dvec3 o = c + 12.0 * glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
            const glm::dvec3 target = c + glm::dvec3(u(rng), u(rng), u(rng)) * glm::dvec3(dims) * 0.5;
            checkAgainstSampling(Ray{o, target - o}, dims);
        }
        // Rays starting inside the grid.
        for (int i = 0; i < 100; ++i) {
            const glm::dvec3 o = (glm::dvec3(u(rng), u(rng), u(rng)) * 0.5 + 0.5) * glm::dvec3(dims);
            checkAgainstSampling(Ray{o, glm::dvec3(u(rng), u(rng), u(rng))}, dims);
        }
    }

    void ddaAxisParallelFacesAndEdges()
    {
        const glm::ivec3 dims(6, 6, 6);
        // Axis-parallel through cell interiors.
        checkAgainstSampling(Ray{{2.5, 3.5, 10.0}, {0.0, 0.0, -1.0}}, dims);
        checkAgainstSampling(Ray{{-3.0, 0.25, 5.75}, {1.0, 0.0, 0.0}}, dims);
        // Exactly on a face (y = 2) and on an edge (x = 3, y = 2): floor convention.
        checkAgainstSampling(Ray{{0.5, 2.0, 10.0}, {0.0, 0.0, -1.0}}, dims);
        checkAgainstSampling(Ray{{3.0, 2.0, -4.0}, {0.0, 0.0, 1.0}}, dims);
        // On the outer faces of the grid.
        checkAgainstSampling(Ray{{0.0, 0.0, 10.0}, {0.0, 0.0, -1.0}}, dims);
        checkAgainstSampling(Ray{{6.0, 6.0, 10.0}, {0.0, 0.0, -1.0}}, dims);
        // Through lattice points (exact diagonal): all three axes tie at every corner.
        checkAgainstSampling(Ray{{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}}, dims);
        checkAgainstSampling(Ray{{7.0, -1.0, 3.0}, {-1.0, 1.0, 0.0}}, dims);
        // The axis-parallel ray visits exactly the 6 cells of its column, in order.
        const auto spans = traverse(Ray{{2.5, 3.5, 10.0}, {0.0, 0.0, -1.0}}, dims);
        QCOMPARE(int(spans.size()), 6);
        for (int i = 0; i < 6; ++i)
            QCOMPARE(spans[std::size_t(i)].cell, glm::ivec3(2, 3, 5 - i));
        // Negative direction on a face: the ray along x = 3 going -y from inside.
        const auto down = traverse(Ray{{3.0, 4.5, 2.5}, {0.0, -1.0, 0.0}}, dims);
        QCOMPARE(down.front().cell, glm::ivec3(3, 4, 2));
        QCOMPARE(down.back().cell, glm::ivec3(3, 0, 2));
    }

    void ddaTerminatesOnDegenerateInput()
    {
        // Non-finite parameters or tiny directions never loop forever.
        CellSpan s;
        CellDDA a(Ray{{0.5, 0.5, 0.5}, {1e-300, 0.0, 0.0}}, glm::ivec3(4), 0.0, std::numeric_limits<double>::infinity());
        QVERIFY(!a.next(s));
        CellDDA b(Ray{{0.5, 0.5, 0.5}, {1.0, 1e-17, 0.0}}, glm::ivec3(100000, 3, 3), 0.0, 3.0);
        int n = 0;
        while (b.next(s))
            ++n;
        QVERIFY(n <= 4);
        CellDDA c(Ray{{0.5, 0.5, 0.5}, {1.0, 0.0, 0.0}}, glm::ivec3(4), std::nan(""), 1.0);
        QVERIFY(!c.next(s));
    }
};

QTEST_APPLESS_MAIN(TestRay)
#include "tst_ray.moc"
