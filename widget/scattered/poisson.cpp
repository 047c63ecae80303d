// CGAL's Poisson reconstruction as a ScatteredSource. The only translation unit that includes
// CGAL (its templates take most of a minute to compile); it is built as its own object library
// with CGAL's flags (-frounding-math, CGAL_EIGEN3_ENABLED), see CMakeLists.txt.
#include "scattered/poisson.h"

#include "scattered/kdtree.h"
#include "scattered/pointset.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Poisson_reconstruction_function.h>
#include <CGAL/property_map.h>
#include <CGAL/version.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <mutex>
#include <sstream>
#include <utility>

namespace polyiso {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_3;
using CgalVector = Kernel::Vector_3;
using Function = CGAL::Poisson_reconstruction_function<Kernel>;
using Triangulation = Function::Triangulation;
using CellHandle = Triangulation::Cell_handle;
using Solver = CGAL::Eigen_solver_traits<Eigen::ConjugateGradient<CGAL::Eigen_sparse_symmetric_matrix<double>::EigenType>>;

// CGAL calls before_insertion() before every batch of points it inserts: between the passes of
// its Delaunay refinement. That is where a cancelled build stops.
struct CancelVisitor {
    Interrupter* intr = nullptr;
    void before_insertion() const
    {
        if (intr && intr->cancelled())
            throw BuildCancelled();
    }
};

// CGAL writes diagnostics to std::cerr during every fit ("N out of M cells have NULL_VECTOR as
// normal", "Error: cannot solve Poisson equation"). They are collected here and reported through
// InputError when the fit fails, instead of reaching the tools' stderr. std::cerr is process-wide,
// so fits are serialised while it is redirected.
class CerrCapture {
public:
    CerrCapture() : m_lock(mutex()), m_old(std::cerr.rdbuf(m_buf.rdbuf())) {}
    ~CerrCapture() { std::cerr.rdbuf(m_old); }
    CerrCapture(const CerrCapture&) = delete;
    CerrCapture& operator=(const CerrCapture&) = delete;
    std::string text() const { return m_buf.str(); }

private:
    static std::mutex& mutex()
    {
        static std::mutex m;
        return m;
    }
    std::lock_guard<std::mutex> m_lock;
    std::ostringstream m_buf;
    std::streambuf* m_old;
};

std::atomic<std::uint64_t> g_serial{0};

std::string lastLine(const std::string& s)
{
    std::istringstream in(s);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty())
            last = line;
    return last;
}

} // namespace

struct PoissonSource::Impl {
    std::unique_ptr<Function> function;
    std::uint64_t serial = 0; // never reused, unlike an address: tags the thread-local hints
    std::size_t vertices = 0;
    std::size_t cells = 0;

    const Triangulation& tr() const { return function->tr(); }

    // The cell that holds p, walked from this thread's last cell of this function.
    CellHandle locate(const glm::dvec3& p) const
    {
        struct Hint {
            std::uint64_t serial = 0;
            CellHandle cell;
        };
        thread_local Hint hint;
        const CellHandle start = hint.serial == serial ? hint.cell : CellHandle();
        const CellHandle c = tr().locate(CgalPoint(p.x, p.y, p.z), start);
        hint.serial = serial;
        hint.cell = c;
        return c;
    }

    // Linear interpolation of the vertex values over the tetrahedron c (finite): value and
    // gradient, in coordinates relative to its fourth vertex.
    static bool interpolate(CellHandle c, const glm::dvec3& p, double& value, glm::dvec3& grad)
    {
        glm::dvec3 q[4];
        double f[4];
        for (int i = 0; i < 4; ++i) {
            const CgalPoint& v = c->vertex(i)->point();
            q[i] = {v.x(), v.y(), v.z()};
            f[i] = c->vertex(i)->f();
        }
        const glm::dmat3 m(q[0] - q[3], q[1] - q[3], q[2] - q[3]); // columns
        const double det = glm::determinant(m);
        if (!(std::abs(det) > 0.0))
            return false;
        const glm::dmat3 inv = glm::inverse(m);
        const glm::dvec3 bary = inv * (p - q[3]);
        const glm::dvec3 df(f[0] - f[3], f[1] - f[3], f[2] - f[3]);
        value = f[3] + glm::dot(bary, df);
        grad = glm::transpose(inv) * df;
        return std::isfinite(value) && std::isfinite(grad.x) && std::isfinite(grad.y) && std::isfinite(grad.z);
    }

    void evaluate(const glm::dvec3& p, double& value, glm::dvec3& grad) const
    {
        const CellHandle c = locate(p);
        grad = glm::dvec3(0.0);
        if (tr().is_infinite(c)) { // outside the convex hull: CGAL's rule, one hull vertex's value
            const int i = c->index(tr().infinite_vertex());
            value = c->vertex((i + 1) & 3)->f();
            return;
        }
        if (!interpolate(c, p, value, grad)) { // a flat tetrahedron: the mean of its corners
            value = 0.25 * (c->vertex(0)->f() + c->vertex(1)->f() + c->vertex(2)->f() + c->vertex(3)->f());
            grad = glm::dvec3(0.0);
        }
    }
};

PoissonSource::PoissonSource(const std::vector<glm::dvec3>& points, const std::vector<glm::dvec3>& normals,
                             Interrupter* intr)
    : m_impl(std::make_unique<Impl>())
{
    const auto t0 = std::chrono::steady_clock::now();
    if (points.size() != normals.size())
        throw InputError("Poisson: point and normal counts differ");
    // CGAL's average spacing uses 6 neighbours; fewer points than that make its refinement fail.
    constexpr std::size_t kMinPoints = 10;
    if (points.size() < kMinPoints)
        throw InputError("Poisson reconstruction needs at least " + std::to_string(kMinPoints) + " oriented points, got "
                         + std::to_string(points.size()));
    const ShapeInfo shape = analyseShape(points);
    if (shape.dimension < 3)
        throw InputError(std::string("Poisson reconstruction needs points that enclose a volume; these ")
                         + (shape.dimension == 2 ? "lie in one plane" : shape.dimension == 1 ? "lie on one line" : "coincide")
                         + " (use --method mls for an open or flat surface)");
    for (const glm::dvec3& n : normals)
        if (!(std::abs(glm::length(n) - 1.0) < 1e-6))
            throw InputError("Poisson: normals must be unit vectors (PointSet::validate normalises them)");
    if (intr)
        intr->progress("fitting", 0.0);

    std::vector<std::pair<CgalPoint, CgalVector>> data;
    data.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        data.emplace_back(CgalPoint(points[i].x, points[i].y, points[i].z), CgalVector(normals[i].x, normals[i].y, normals[i].z));

    const CancelVisitor visitor{intr};
    bool solved = false;
    std::string diagnostics;
    {
        CerrCapture capture;
        m_impl->function = std::make_unique<Function>(data.begin(), data.end(),
                                                      CGAL::First_of_pair_property_map<std::pair<CgalPoint, CgalVector>>(),
                                                      CGAL::Second_of_pair_property_map<std::pair<CgalPoint, CgalVector>>(),
                                                      visitor);
        solved = m_impl->function->compute_implicit_function<Solver, CancelVisitor>(Solver(), visitor);
        diagnostics = capture.text();
    }
    if (!solved) {
        const std::string why = lastLine(diagnostics);
        throw InputError("Poisson: CGAL could not solve the Poisson equation" + (why.empty() ? std::string() : " (" + why + ")"));
    }
    if (intr && intr->cancelled())
        throw BuildCancelled();
    m_impl->serial = ++g_serial;
    m_impl->vertices = m_impl->tr().number_of_vertices();
    m_impl->cells = m_impl->tr().number_of_finite_cells();

    // Units: CGAL's indicator function has no length scale. Its slope along the normals at the
    // points (central differences over half the median spacing, at up to 2000 evenly spread
    // points) is made 1 by the median, so that values near the surface are world distances.
    double spacing = 0.0;
    {
        PointIndex index(points);
        std::vector<double> nn;
        const std::size_t step = std::max<std::size_t>(1, points.size() / 2000);
        for (std::size_t i = 0; i < points.size(); i += step) {
            std::uint32_t idx[2];
            double d2[2];
            if (index.knn(points[i], 2, idx, d2) == 2)
                nn.push_back(std::sqrt(d2[1]));
        }
        std::nth_element(nn.begin(), nn.begin() + std::ptrdiff_t(nn.size() / 2), nn.end());
        spacing = nn[nn.size() / 2];
    }
    if (!(spacing > 0.0))
        spacing = 1e-3 * std::max(shape.spread.x, 1e-300);
    const double delta = 0.5 * spacing;
    std::vector<double> slopes;
    const std::size_t step = std::max<std::size_t>(1, points.size() / 2000);
    for (std::size_t i = 0; i < points.size(); i += step) {
        double a, b;
        glm::dvec3 g;
        m_impl->evaluate(points[i] + delta * normals[i], a, g);
        m_impl->evaluate(points[i] - delta * normals[i], b, g);
        const double s = (a - b) / (2.0 * delta);
        if (std::isfinite(s))
            slopes.push_back(s);
    }
    double slope = 0.0;
    if (!slopes.empty()) {
        std::nth_element(slopes.begin(), slopes.begin() + std::ptrdiff_t(slopes.size() / 2), slopes.end());
        slope = slopes[slopes.size() / 2];
    }
    const bool inward = slope < 0.0; // CGAL flipped its sign by the convex-hull rule
    if (!(std::abs(slope) > 0.0) || !std::isfinite(slope))
        throw InputError("Poisson: the reconstructed function is flat at the points (are the normals consistent?)");
    m_scale = 1.0 / std::abs(slope);

    m_stats.constraints = points.size();
    m_stats.bytes = std::int64_t(m_impl->vertices) * std::int64_t(sizeof(Triangulation::Vertex))
        + std::int64_t(m_impl->tr().number_of_cells()) * std::int64_t(sizeof(Triangulation::Cell));
    m_stats.fitMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::ostringstream d;
    d << "CGAL " << CGAL_VERSION_STR << " Poisson, " << m_impl->vertices << " triangulation vertices, " << m_impl->cells
      << " tetrahedra, scaled by " << m_scale << " (unit slope at the points)";
    if (inward)
        d << ", normals point inwards (sign taken from the convex hull)";
    m_stats.detail = d.str();
    if (intr)
        intr->progress("fitting", 1.0);
}

PoissonSource::~PoissonSource() = default;

double PoissonSource::value(const glm::dvec3& p) const
{
    double v;
    glm::dvec3 g;
    m_impl->evaluate(p, v, g);
    return m_scale * v;
}

glm::dvec3 PoissonSource::gradient(const glm::dvec3& p) const
{
    double v;
    glm::dvec3 g;
    m_impl->evaluate(p, v, g);
    return m_scale * g;
}

std::size_t PoissonSource::vertexCount() const { return m_impl->vertices; }

} // namespace polyiso
