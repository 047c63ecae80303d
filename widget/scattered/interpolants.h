// Interpolants of scattered values, each a thread-safe FieldSource: value(p) everywhere around
// the data, and an analytic gradient where it is cheap. Oriented point sets reach them as value
// constraints (pointset.h, implicitConstraints), so every method serves both kinds of input.
//
//  ThinPlateRbf        global polyharmonic spline phi(r) = r^3 plus a linear polynomial; dense
//                      solve, exact interpolation; for small sets (<= kMaxPoints constraints).
//  WendlandRbf         compactly supported Wendland C2 phi(r) = (1 - r/h)^4 (4 r/h + 1) on top
//                      of a base field (the least-squares linear trend, or a given source),
//                      multilevel (Floater & Iske 1996: nested subsets, each 8x sparser with a
//                      support twice as wide, fitted to what the coarser levels leave); sparse
//                      SPD solves (direct LDLT for small systems, conjugate gradients with an
//                      incomplete-Cholesky preconditioner above);
//                      exact interpolation at the finest level; scales to 10^6 points.
//  MlsSource           moving least squares, k nearest neighbours (nanoflann), linear or
//                      quadratic basis, Wendland or Gaussian weights, radius = distance to the
//                      (k+1)-th neighbour (so the field stays continuous). Reproduces the
//                      polynomials of its basis exactly; approximates, does not interpolate.
//                      For oriented points it is the implicit MLS of the tangent planes
//                      (Shen et al. 2004, Kolluri 2005): f = sum w_i n_i.(x - p_i) / sum w_i,
//                      which reproduces a plane exactly and keeps its sign far from the data.
//  PartitionOfUnity    multi-level partition of unity over an adaptive octree (Ohtake et al.,
//                      MPU 2003): local quadratic least-squares fits, subdivided where the fit
//                      error exceeds the tolerance, blended with Wendland weights.
#pragma once

#include "core/field.h"
#include "scattered/kdtree.h"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace polyiso {

/// What every interpolant reports about its fit.
struct FitStats {
    std::size_t constraints = 0; ///< data values it was fitted to
    double fitMs = 0.0;          ///< time to fit (not to evaluate)
    std::int64_t bytes = 0;      ///< memory it holds (approximate)
    std::string detail;          ///< method-specific summary (support radius, iterations, leaves)
    /// Set by fitScattered: the method that ran ("mls", "pu", ...), its main parameters, and the
    /// fit's own residual: the share of data points where |g| <= residualTolerance (oriented
    /// points: world units; values: |g - value|); residual < 0 = not measured.
    std::string method;
    std::vector<std::pair<std::string, double>> parameters;
    double residual = -1.0;
    double residualTolerance = 0.0;
};

/// Base class: domain, default isovalue and description are set by the code that fits it.
class ScatteredSource : public FieldSource {
public:
    Box3 domain() const override { return m_domain; }
    /// The interpolants are defined everywhere around the data, so the prefilter may use exact
    /// values on the domain faces.
    bool definedOutside() const override { return true; }
    double defaultIsovalue() const override { return m_iso; }
    std::string description() const override { return m_description; }

    /// World-space gradient. The base implementation uses central differences with a step of
    /// 1e-6 domain diagonals; subclasses override it where an analytic gradient is cheap.
    virtual glm::dvec3 gradient(const glm::dvec3& pWS) const;
    virtual bool hasAnalyticGradient() const { return false; }

    const FitStats& stats() const { return m_stats; }
    void setStats(FitStats s) { m_stats = std::move(s); }
    void setDetail(std::string d) { m_stats.detail = std::move(d); }
    void setDomain(const Box3& box) { m_domain = box; }
    void setDefaultIsovalue(double iso) { m_iso = iso; }
    void setDescription(std::string d) { m_description = std::move(d); }

protected:
    FitStats m_stats;

private:
    Box3 m_domain;
    double m_iso = 0.0;
    std::string m_description;
};

/// Global polyharmonic spline s(x) = sum_j w_j |x - x_j|^3 + a0 + a . x, with
/// sum_j w_j = 0 and sum_j w_j x_j = 0. Needs points that are not all coplanar.
class ThinPlateRbf : public ScatteredSource {
public:
    /// Largest constraint count accepted (dense (n+4)^2 matrix, O(n^3) solve).
    static constexpr std::size_t kMaxPoints = 5000;
    /// Throws InputError if there are more than kMaxPoints points, fewer than 4, or the system
    /// is singular (coplanar points). Honours cancellation (BuildCancelled).
    ThinPlateRbf(std::vector<glm::dvec3> points, const std::vector<double>& values, Interrupter* intr = nullptr);
    double value(const glm::dvec3& pWS) const override;
    glm::dvec3 gradient(const glm::dvec3& pWS) const override;
    bool hasAnalyticGradient() const override { return true; }

private:
    std::vector<glm::dvec3> m_points; // normalised coordinates
    std::vector<double> m_weights;
    std::array<double, 4> m_poly{};
    glm::dvec3 m_center{0.0};
    double m_scale = 1.0;
};

/// Least-squares linear function a0 + a . (x - c).
struct LinearTrend {
    glm::dvec3 center{0.0};
    double a0 = 0.0;
    glm::dvec3 a{0.0};
    double operator()(const glm::dvec3& p) const { return a0 + glm::dot(a, p - center); }
    static LinearTrend fit(const std::vector<glm::dvec3>& points, const std::vector<double>& values);
};

class WendlandRbf : public ScatteredSource {
public:
    struct Options {
        /// Support radius h of the finest level (world units; coarser levels double it per
        /// level); 0 = auto: per level, the median distance to the `neighbours`-th nearest
        /// point of that level, so that a support holds about that many points.
        double supportRadius = 0.0;
        int neighbours = 50;
        /// Levels; 0 = auto: add a coarser level (8x fewer points) while it keeps at least 250
        /// points, at most 6 levels.
        int levels = 0;
        /// Relative residual at which conjugate gradients stop (direct solves ignore it).
        double tolerance = 1e-12;
        /// Systems up to this size are solved directly (sparse LDLT), larger ones by CG.
        std::size_t directLimit = 5000;
        /// Field the RBF corrects; null = the least-squares linear trend of the values.
        std::shared_ptr<const FieldSource> base;
    };
    /// Throws InputError for fewer than 1 point or a solve that does not converge.
    WendlandRbf(std::vector<glm::dvec3> points, std::vector<double> values, const Options& opt,
                Interrupter* intr = nullptr);
    double value(const glm::dvec3& pWS) const override;
    glm::dvec3 gradient(const glm::dvec3& pWS) const override;
    bool hasAnalyticGradient() const override { return !m_base; }

    /// Support radius of the finest level.
    double supportRadius() const { return m_levels.back()->h; }
    int levelCount() const { return int(m_levels.size()); }
    /// Conjugate-gradient iterations over all levels (0 where every level was solved directly).
    int iterations() const { return m_iterations; }
    /// Wendland C2 phi(r) for r = distance / support in [0, 1]; 0 beyond.
    static double phi(double r) { return r >= 1.0 ? 0.0 : (1.0 - r) * (1.0 - r) * (1.0 - r) * (1.0 - r) * (4.0 * r + 1.0); }

private:
    struct Level {
        std::vector<glm::dvec3> points;
        std::vector<double> coeffs;
        std::unique_ptr<PointIndex> index; // over `points`, which never move once it exists
        double h = 0.0;
    };
    double baseValue(const glm::dvec3& p) const { return m_base ? m_base->value(p) : m_trend(p); }
    static double levelValue(const Level& l, const glm::dvec3& p, std::vector<PointIndex::Match>& near);

    std::vector<std::unique_ptr<Level>> m_levels;
    std::shared_ptr<const FieldSource> m_base;
    LinearTrend m_trend;
    int m_iterations = 0;
};

class MlsSource : public ScatteredSource {
public:
    enum class Basis { Linear, Quadratic };
    enum class Weight { Wendland, Gaussian };
    struct Options {
        Basis basis = Basis::Linear;
        Weight weight = Weight::Wendland;
        int k = 0; ///< neighbours with positive weight; 0 = auto (20 linear, 40 quadratic)
        /// Oriented points: robust implicit MLS (RIMLS, Oztireli, Guennebaud and Gross 2009):
        /// iteratively reweighted, each point's weight scaled by exp(-(r_i / sigmaR)^2) for its
        /// residual r_i = n_i.(x - p_i) - f and exp(-(|n_i - grad f| / sigmaN)^2) for its normal
        /// against the current gradient, so outliers and the far side of a sharp edge lose
        /// their pull.
        bool robust = false;
        double sigmaR = 0.5; ///< residual scale, relative to the support radius
        double sigmaN = 0.8; ///< normal scale
        int iterations = 4;  ///< at most; stops earlier when f changes by < 1e-4 of the support
    };
    /// Values. Throws InputError if there are fewer points than the basis needs.
    MlsSource(std::vector<glm::dvec3> points, std::vector<double> values, const Options& opt, Interrupter* intr = nullptr);
    /// Oriented points (unit normals): implicit MLS of the tangent planes; opt.basis is
    /// ignored, k = 0 means 30.
    MlsSource(std::vector<glm::dvec3> points, std::vector<glm::dvec3> normals, const Options& opt,
              Interrupter* intr = nullptr);
    double value(const glm::dvec3& pWS) const override;
    int k() const { return m_k; }

private:
    void init(Interrupter* intr);
    std::vector<glm::dvec3> m_points;
    std::vector<double> m_values;
    std::vector<glm::dvec3> m_normals; // oriented mode when not empty
    std::unique_ptr<PointIndex> m_index;
    Options m_opt;
    int m_k = 0;
};

class PartitionOfUnity : public ScatteredSource {
public:
    struct Options {
        int minPoints = 0;      ///< points per local fit at least; 0 = auto (30)
        /// Weighted RMS fit error (absolute) below which a cell is not subdivided; 0 = auto
        /// (1e-3 x value range).
        double tolerance = 0.0;
        int maxDepth = 10;      ///< octree depth limit
        double supportFactor = 0.75; ///< support radius = factor x cell diagonal (MPU's alpha)
        /// Oriented points (optional, read during the fit only): the surface points and their
        /// unit normals. Then every local fit also matches MPU's auxiliary points (the cell's
        /// centre and corners, valued by the signed distance to the nearest points' tangent
        /// planes where those agree), so no local quadric invents a zero set in the cell where
        /// there are no data.
        const std::vector<glm::dvec3>* surfacePoints = nullptr;
        const std::vector<glm::dvec3>* normals = nullptr;
    };
    /// `box` is covered by the octree's root cube (enlarged by 1% so the faces are inside).
    PartitionOfUnity(std::vector<glm::dvec3> points, std::vector<double> values, const Box3& box, const Options& opt,
                     Interrupter* intr = nullptr);
    double value(const glm::dvec3& pWS) const override;
    glm::dvec3 gradient(const glm::dvec3& pWS) const override;
    bool hasAnalyticGradient() const override { return true; }

    std::size_t leafCount() const { return m_leafCount; }
    int depth() const { return m_depth; }

private:
    struct Node {
        glm::dvec3 center{0.0};
        double half = 0.0;       // half edge of the cube
        double radius = 0.0;     // support radius of the fit (possibly grown)
        glm::dvec3 reachLo{0.0}, reachHi{0.0}; // box of all leaf supports below
        std::int32_t firstChild = -1; // 8 consecutive children, or -1 for a leaf
        std::int32_t degree = 2;
        double weight = 1.0;     // blend weight factor: lower for fits extrapolated from far data
        std::array<double, 10> q{}; // polynomial in y = (x - center) / radius
    };
    void evaluate(const glm::dvec3& p, double& sumW, double& sumWF, glm::dvec3* gW, glm::dvec3* gWF) const;
    void fitNode(Node& node, const PointIndex& index, const PointIndex* surface, std::vector<PointIndex::Match>& scratch,
                 bool& subdivide) const;

    std::vector<glm::dvec3> m_points;
    std::vector<double> m_values;
    std::vector<Node> m_nodes;
    Options m_opt;
    std::size_t m_leafCount = 0;
    int m_depth = 0;
};

} // namespace polyiso
