// polyiso-bench-scattered --fidelity: is the surface that a point-set fit renders the right one?
//
// Closed triangle meshes are made here from analytic shapes (no downloads): star-shaped solids on
// a cube-sphere grid (a rounded box and sharp-edged superquadrics, two-lobed solids) and tubes
// around closed curves (a torus, a trefoil knot), each turned by a fixed rotation so that no
// face is axis-aligned. Two sets: the "tune" shapes are the ones a method may be tuned on, the
// "judge" shapes (other shapes, other parameters) are the ones a method is judged by.
//
// From each mesh, oriented points are sampled as the external surface-metrics tool mesh_points.py
// does: area-weighted, face normals (outwards), optionally Gaussian noise of F times the mesh's
// bounding-box diagonal on every coordinate; and a dense sample of the true surface (1.5M
// points). Each method fits the points through fitScattered, the N = 64 grid is built, and the
// CPU reference tracer renders the `polyiso-render --ortho` view (along -z, covering the domain's
// x-y extent, image plane on its max-z face): the same rays and measures as surface_fidelity.py:
//   IoU        hit mask against the true silhouette (pixels that dense surface points project into)
//   p99        99th percentile (linear, as numpy) of the hit points' distance to the dense sample,
//              as a fraction of the dense sample's bounding-box diagonal
//   far        share of hit pixels farther than 2% of that diagonal
//   fit ms     fitScattered (validation, merging, orientation, constraints, the fit itself)
//   build ms   buildGrid at N (sampling, prefilter, bounds)
// and on the real scans the measure of spurious.py: the share of hit points (512^2) farther than
// 4 (and 10) point spacings h from every input point, h the median nearest-neighbour distance.
#include "scattered_fidelity.h"
#include "scattered_shapes.h"

#include "common/tool.h"

#include "core/build.h"
#include "core/parallel.h"
#include "core/tracer.h"
#include "scattered/kdtree.h"
#include "scattered/scattered.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#ifndef POLYISO_POINTS_DIR
#define POLYISO_POINTS_DIR "tests/data/points"
#endif

namespace polyiso {

namespace {

using fidelity::boundsOf;
using fidelity::Mesh;
using fidelity::Shape;
using fidelity::sampleMesh;
using fidelity::shapes;

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// numpy.percentile's default (linear between order statistics).
double percentile(std::vector<double> a, double q)
{
    std::sort(a.begin(), a.end());
    const double rank = q / 100.0 * double(a.size() - 1);
    const auto lo = std::size_t(std::floor(rank));
    const std::size_t hi = std::min(lo + 1, a.size() - 1);
    return a[lo] + (rank - double(lo)) * (a[hi] - a[lo]);
}

double median(std::vector<double> a) { return percentile(std::move(a), 50.0); }

// Nearest-point distances of `q` to the points of `index` (parallel).
std::vector<double> nearestDistances(const PointIndex& index, const std::vector<glm::dvec3>& q)
{
    std::vector<double> d(q.size());
    parallelFor(std::int64_t(q.size()), [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) {
            std::uint32_t idx;
            double d2;
            index.knn(q[std::size_t(i)], 1, &idx, &d2);
            d[std::size_t(i)] = std::sqrt(d2);
        }
    }, nullptr, "", 1024);
    return d;
}

// ---- One fit, rendered -------------------------------------------------------------------------

struct Rendered {
    std::string error;
    std::string description;
    double fitMs = 0.0, buildMs = 0.0;
    Box3 domain;
    int size = 0;
    std::vector<char> hit;           // size^2, row 0 = top
    std::vector<glm::dvec3> points;  // world positions of the hits
};

Rendered fitAndRender(const PointSet& input, ScatteredMethod method, double band, int grid, int size)
{
    Rendered r;
    r.size = size;
    PointSet set = input; // fitScattered merges and may re-orient in place
    ScatteredOptions opt;
    opt.method = method;
    opt.band = band;
    try {
        const auto t0 = Clock::now();
        const std::shared_ptr<ScatteredSource> src = fitScattered(set, opt);
        r.fitMs = msSince(t0);
        FieldInput in;
        in.source = src;
        in.defaultIsovalue = src->defaultIsovalue();
        in.description = src->description();
        const auto t1 = Clock::now();
        const BuiltGrid b = buildGrid(in, BuildOptions{grid, 4});
        r.buildMs = msSince(t1);
        r.description = src->description();
        r.domain = b.grid->grid().box;
        const Camera cam = Camera::orthoFront(r.domain);
        const RenderImage img = renderReference(*b.grid, b.pyramid.get(), cam, size, size, in.defaultIsovalue);
        r.hit.assign(std::size_t(size) * std::size_t(size), 0);
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i) {
                const std::size_t k = std::size_t(j) * std::size_t(size) + std::size_t(i);
                const float d = img.depth[k];
                if (!std::isfinite(d))
                    continue;
                r.hit[k] = 1;
                r.points.push_back(cam.rayForPixel(i, j, size, size).at(double(d)));
            }
    } catch (const std::exception& e) {
        r.error = e.what();
    }
    return r;
}

// ---- Rows --------------------------------------------------------------------------------------

struct FidelityRow {
    std::string set, shape, method, error, description;
    double noise = 0.0;
    std::size_t points = 0;
    std::int64_t hits = 0;
    double iou = 0.0, p99 = 0.0, far = 0.0, fitMs = 0.0, buildMs = 0.0;
};

struct ScanRow {
    std::string file, method, error, description;
    std::size_t points = 0;
    double h = 0.0;
    std::int64_t hits = 0;
    double beyond4 = 0.0, beyond10 = 0.0, fitMs = 0.0, buildMs = 0.0;
};

struct TrueSurface {
    std::vector<glm::dvec3> dense;
    std::unique_ptr<PointIndex> index;
    double diag = 0.0;
};

void measureFidelity(const Rendered& r, const TrueSurface& ts, FidelityRow& row)
{
    const int W = r.size, H = r.size;
    std::vector<char> truth(std::size_t(W) * std::size_t(H), 0);
    const glm::dvec3 lo = r.domain.lo, hi = r.domain.hi;
    for (const auto& p : ts.dense) {
        const auto ix = std::int64_t(std::floor((p.x - lo.x) / (hi.x - lo.x) * W));
        const auto iy = std::int64_t(std::floor((hi.y - p.y) / (hi.y - lo.y) * H));
        if (ix >= 0 && ix < W && iy >= 0 && iy < H)
            truth[std::size_t(iy) * std::size_t(W) + std::size_t(ix)] = 1;
    }
    std::int64_t inter = 0, uni = 0;
    for (std::size_t k = 0; k < truth.size(); ++k) {
        inter += truth[k] && r.hit[k];
        uni += truth[k] || r.hit[k];
    }
    row.iou = double(inter) / double(std::max<std::int64_t>(uni, 1));
    row.hits = std::int64_t(r.points.size());
    std::vector<double> d = r.points.empty() ? std::vector<double>{1.0} : nearestDistances(*ts.index, r.points);
    std::size_t far = 0;
    for (double& x : d) {
        x /= ts.diag;
        far += x > 0.02 ? 1 : 0;
    }
    row.far = double(far) / double(d.size());
    row.p99 = percentile(d, 99.0);
}

// ---- Output ------------------------------------------------------------------------------------

std::string jsonString(const std::string& s)
{
    std::string o = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\')
            o += '\\', o += c;
        else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            o += buf;
        } else
            o += c;
    }
    return o + "\"";
}

std::string num(double v, const char* fmt = "%.6g")
{
    if (!std::isfinite(v))
        return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

std::string fmt(double v, const char* f)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string loadAverage()
{
    std::ifstream f("/proc/loadavg");
    double a = 0, b = 0, c = 0;
    if (!(f >> a >> b >> c))
        return "unknown";
    return fmt(a, "%.1f") + " / " + fmt(b, "%.1f") + " / " + fmt(c, "%.1f");
}

std::string utcNow()
{
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

std::string cpuName()
{
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("model name", 0) == 0) {
            const auto c = line.find(':');
            return c == std::string::npos ? line : line.substr(c + 2);
        }
    return "unknown CPU";
}

struct Settings {
    std::size_t points = 20000;
    double noise = 0.0025;
    int grid = 64;
    int size = 384;
    int scanSize = 512;
    std::size_t dense = 1500000;
    double band = 0.0; // ScatteredOptions::band: 0 = the library's default, < 0 = off
    int detail = 1;
    std::string set = "judge";
    std::vector<std::string> onlyShapes;
    std::vector<ScatteredMethod> methods;
    /// Methods run a second time with the data band off ("poisson (no band)": CGAL's own
    /// surface, the peer as CGAL makes it).
    std::vector<ScatteredMethod> unbanded{ScatteredMethod::Poisson};
    std::string scansDir = POLYISO_POINTS_DIR;
    std::vector<std::string> scans{"kitten.xyz", "cube.pwn", "oni.pwn", "sphere_20k_normal.xyz", "fin90_with_PCA_normals.xyz"};
    std::string outDir = "docs/bench";
    std::string writeDir;
    bool quick = false;
};

void writeJson(const std::string& path, const Settings& s, const std::vector<FidelityRow>& rows, const std::vector<ScanRow>& scans,
               const std::string& loadStart, const std::string& loadEnd, double wallS, const std::string& date)
{
    std::ofstream o(path);
    o << "{\n  \"tool\": \"polyiso-bench-scattered --fidelity\",\n  \"date\": " << jsonString(date)
      << ",\n  \"machine\": {\"cpu\": " << jsonString(cpuName()) << ", \"hardware_threads\": " << std::thread::hardware_concurrency()
      << ", \"worker_threads\": " << workerCount() << ", \"load_start\": " << jsonString(loadStart)
      << ", \"load_end\": " << jsonString(loadEnd) << ", \"wall_s\": " << num(wallS, "%.1f") << "},\n";
    o << "  \"settings\": {\"points\": " << s.points << ", \"noise_of_diagonal\": " << num(s.noise) << ", \"grid\": " << s.grid
      << ", \"image\": " << s.size << ", \"scan_image\": " << s.scanSize << ", \"dense_points\": " << s.dense
      << ", \"band\": " << num(s.band) << ", \"quick\": " << (s.quick ? "true" : "false") << "},\n  \"rows\": [\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const FidelityRow& r = rows[i];
        o << "    {\"set\": " << jsonString(r.set) << ", \"shape\": " << jsonString(r.shape) << ", \"noise\": " << num(r.noise)
          << ", \"points\": " << r.points << ", \"method\": " << jsonString(r.method);
        if (!r.error.empty())
            o << ", \"error\": " << jsonString(r.error);
        else
            o << ", \"iou\": " << num(r.iou, "%.4f") << ", \"dist_p99\": " << num(r.p99) << ", \"far_share\": " << num(r.far)
              << ", \"hit_pixels\": " << r.hits << ", \"fit_ms\": " << num(r.fitMs, "%.1f") << ", \"build_ms\": "
              << num(r.buildMs, "%.1f") << ", \"description\": " << jsonString(r.description);
        o << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    o << "  ],\n  \"scans\": [\n";
    for (std::size_t i = 0; i < scans.size(); ++i) {
        const ScanRow& r = scans[i];
        o << "    {\"file\": " << jsonString(r.file) << ", \"points\": " << r.points << ", \"spacing_h\": " << num(r.h)
          << ", \"method\": " << jsonString(r.method);
        if (!r.error.empty())
            o << ", \"error\": " << jsonString(r.error);
        else
            o << ", \"beyond_4h\": " << num(r.beyond4) << ", \"beyond_10h\": " << num(r.beyond10) << ", \"hit_pixels\": " << r.hits
              << ", \"fit_ms\": " << num(r.fitMs, "%.1f") << ", \"build_ms\": " << num(r.buildMs, "%.1f")
              << ", \"description\": " << jsonString(r.description);
        o << "}" << (i + 1 < scans.size() ? "," : "") << "\n";
    }
    o << "  ]\n}\n";
}

std::string shortError(const std::string& e)
{
    const auto c = e.find(": ");
    std::string s = c != std::string::npos && c < 60 ? e.substr(c + 2) : e;
    return s.size() > 90 ? s.substr(0, 87) + "..." : s;
}

void writeMarkdown(const std::string& path, const Settings& s, const std::vector<FidelityRow>& rows,
                   const std::vector<ScanRow>& scans, const std::string& loadStart, const std::string& loadEnd, double wallS,
                   const std::string& date)
{
    std::ofstream o(path);
    o << "# Scattered data: is the surface the right one?\n\n"
      << "Written by `polyiso-bench-scattered --fidelity" << (s.quick ? " --quick" : "") << "` (" << date << "). "
      << cpuName() << ", " << std::thread::hardware_concurrency() << " hardware threads (" << workerCount()
      << " workers); load average (1/5/15 min) " << loadStart << " at start, " << loadEnd << " at end; " << fmt(wallS, "%.0f")
      << " s of wall time. Times are wall-clock on a shared machine: compare methods within this run.\n\n"
      << s.points << " oriented points sampled from closed meshes made by the tool (area-weighted, face normals), clean and "
      << "with Gaussian noise of " << fmt(100.0 * s.noise, "%.2g") << "% of the mesh diagonal on every coordinate; "
      << "each method fitted by `fitScattered` with its defaults, the N = " << s.grid << " grid built, the `--ortho` view "
      << "traced at " << s.size << "x" << s.size << " by the CPU reference tracer and measured as "
      << "`surface_fidelity.py` does against a dense sample of " << s.dense << " points of the true surface: IoU of the hit "
      << "mask with the true silhouette, p99 of the hits' distance to the true surface and the share farther than 2%, both "
      << "in % of the diagonal. fit ms is `fitScattered`; fit+build adds the grid build (sampling, prefilter, bounds). "
      << "`poisson` is CGAL 5.5's Poisson reconstruction, the peer, through the same data band as every oriented method; "
      << "`poisson (no band)` is CGAL's own surface. The *tune* shapes are the ones methods may be tuned on; "
      << "the *judge* shapes (other shapes and parameters) are the ones they are judged by.\n\n"
      << "Targets: IoU >= 0.97, p99 <= 0.5%, far <= 0.1%; 20k-point fit + N = 64 build <= 1.0 s on 2 cores.\n\n";

    std::vector<std::string> methodOrder;
    for (const auto& r : rows)
        if (std::find(methodOrder.begin(), methodOrder.end(), r.method) == methodOrder.end())
            methodOrder.push_back(r.method);
    for (const char* set : {"judge", "tune"}) {
        bool any = false;
        for (const auto& r : rows)
            any = any || r.set == set;
        if (!any)
            continue;
        o << "## " << (std::string(set) == "judge" ? "Judged shapes" : "Tuning shapes") << ": per method\n\n"
          << "Worst case over the set's shapes, clean and noisy (median for times).\n\n"
          << "| method | rows | IoU min | p99 max % | far max % | fit ms (median) | fit+build ms (median) |\n"
          << "|---|---:|---:|---:|---:|---:|---:|\n";
        for (const auto& m : methodOrder) {
            double iouMin = 1.0, p99Max = 0.0, farMax = 0.0;
            std::vector<double> fit, total;
            int n = 0, failed = 0;
            std::string err;
            for (const auto& r : rows) {
                if (r.set != set || r.method != m)
                    continue;
                if (!r.error.empty()) {
                    ++failed;
                    err = r.error;
                    continue;
                }
                ++n;
                iouMin = std::min(iouMin, r.iou);
                p99Max = std::max(p99Max, r.p99);
                farMax = std::max(farMax, r.far);
                fit.push_back(r.fitMs);
                total.push_back(r.fitMs + r.buildMs);
            }
            if (n == 0 && failed == 0)
                continue;
            if (n == 0) {
                o << "| " << m << " | 0 | — | — | — | — | " << shortError(err) << " |\n";
                continue;
            }
            o << "| " << m << " | " << n << " | " << fmt(iouMin, "%.3f") << " | " << fmt(100.0 * p99Max, "%.2f") << " | "
              << fmt(100.0 * farMax, "%.2f") << " | " << fmt(median(fit), "%.0f") << " | " << fmt(median(total), "%.0f") << " |\n";
        }
        o << "\n### Every row\n\n| shape | noise | method | IoU | p99 % | far % | hit pixels | fit ms | fit+build ms |\n"
          << "|---|---:|---|---:|---:|---:|---:|---:|---:|\n";
        for (const auto& r : rows) {
            if (r.set != set)
                continue;
            o << "| " << r.shape << " | " << (r.noise > 0 ? fmt(100.0 * r.noise, "%.2g") + "%" : std::string("0")) << " | "
              << r.method << " | ";
            if (!r.error.empty())
                o << "— | — | — | — | — | " << shortError(r.error) << " |\n";
            else
                o << fmt(r.iou, "%.3f") << " | " << fmt(100.0 * r.p99, "%.2f") << " | " << fmt(100.0 * r.far, "%.2f") << " | "
                  << r.hits << " | " << fmt(r.fitMs, "%.0f") << " | " << fmt(r.fitMs + r.buildMs, "%.0f") << " |\n";
        }
        o << "\n";
    }
    if (!scans.empty()) {
        o << "## Shared scans: surface far from every point\n\n"
          << "Share of the hit points of the `--ortho` view at " << s.scanSize << "x" << s.scanSize
          << " farther than 4 (and 10) point spacings h from every input point, h the median nearest-neighbour distance "
          << "(`spurious.py`). A closed scan reconstructed right scores 0%; the fin is an open scan.\n\n"
          << "| scan | points | method | beyond 4h % | beyond 10h % | hit pixels | fit ms | fit+build ms |\n"
          << "|---|---:|---|---:|---:|---:|---:|---:|\n";
        for (const auto& r : scans) {
            o << "| " << r.file << " | " << r.points << " | " << r.method << " | ";
            if (!r.error.empty())
                o << "— | — | — | — | " << shortError(r.error) << " |\n";
            else
                o << fmt(100.0 * r.beyond4, "%.2f") << " | " << fmt(100.0 * r.beyond10, "%.2f") << " | " << r.hits << " | "
                  << fmt(r.fitMs, "%.0f") << " | " << fmt(r.fitMs + r.buildMs, "%.0f") << " |\n";
        }
        o << "\n";
    }
    o << "Raw rows with each fit's description: [scattered-fidelity.json](scattered-fidelity.json).\n";
}

// .npy (version 1.0) of n x 3 little-endian doubles, for surface_fidelity.py.
void writeNpy(const std::string& path, const std::vector<glm::dvec3>& p)
{
    std::ofstream o(path, std::ios::binary);
    std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(p.size()) + ", 3), }";
    while ((10 + header.size() + 1) % 64 != 0)
        header += ' ';
    header += '\n';
    o.write("\x93NUMPY\x01\x00", 8);
    const auto len = std::uint16_t(header.size());
    const char l[2] = {char(len & 0xff), char(len >> 8)};
    o.write(l, 2);
    o.write(header.data(), std::streamsize(header.size()));
    o.write(reinterpret_cast<const char*>(p.data()), std::streamsize(p.size() * sizeof(glm::dvec3)));
}

void writeOff(const std::string& path, const Mesh& m)
{
    std::ofstream o(path);
    o << "OFF\n" << m.v.size() << ' ' << m.t.size() << " 0\n";
    char buf[96];
    for (const auto& v : m.v) {
        std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g\n", v.x, v.y, v.z);
        o << buf;
    }
    for (const auto& f : m.t)
        o << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
}

void writeXyz(const std::string& path, const PointSet& s)
{
    std::ofstream o(path);
    char buf[160];
    for (std::size_t i = 0; i < s.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g\n", s.positions[i].x, s.positions[i].y, s.positions[i].z,
                      s.normals[i].x, s.normals[i].y, s.normals[i].z);
        o << buf;
    }
}

int usage(const char* msg)
{
    if (msg)
        std::fprintf(stderr, "polyiso-bench-scattered --fidelity: %s\n", msg);
    std::fprintf(stderr,
                 "usage: polyiso-bench-scattered --fidelity [--quick] [--out DIR] [--points N] [--noise F] [--grid N]\n"
                 "         [--size S] [--dense N] [--set tune|judge|all] [--shapes a,b] [--methods auto,pu,...]\n"
                 "         [--band K] [--unbanded m1,m2|none] [--scans DIR] [--scan-files a.xyz,b.pwn | --no-scans] [--write-inputs DIR]\n");
    return 2;
}

std::vector<std::string> splitList(const std::string& s)
{
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty())
            out.push_back(item);
    return out;
}

} // namespace

int runScatteredFidelity(int argc, char** argv)
{
    Settings s;
    bool methodsGiven = false;
    bool sizesGiven[4] = {false, false, false, false}; // points, grid, size, dense
    try {
        for (int i = 2; i < argc; ++i) {
            const std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc)
                    throw InputError(a + " needs a value");
                return argv[++i];
            };
            auto integer = [&](long lo, long hi) { return tool::parseInteger(value(), a, lo, hi); };
            if (a == "--quick")
                s.quick = true;
            else if (a == "--out")
                s.outDir = value();
            else if (a == "--points")
                s.points = std::size_t(integer(10, 2000000)), sizesGiven[0] = true;
            else if (a == "--grid")
                s.grid = int(integer(4, 256)), sizesGiven[1] = true;
            else if (a == "--size")
                s.size = s.scanSize = int(integer(16, 2048)), sizesGiven[2] = true;
            else if (a == "--dense")
                s.dense = std::size_t(integer(1000, 20000000)), sizesGiven[3] = true;
            else if (a == "--noise") {
                const std::string v = value();
                char* end = nullptr;
                s.noise = std::strtod(v.c_str(), &end);
                if (v.empty() || *end != '\0' || !(s.noise > 0.0 && s.noise < 0.1))
                    throw InputError("--noise must be a fraction of the diagonal in (0, 0.1), got '" + v + "'");
            } else if (a == "--set") {
                s.set = value();
                if (s.set != "tune" && s.set != "judge" && s.set != "all")
                    throw InputError("--set must be tune, judge or all, got '" + s.set + "'");
            } else if (a == "--shapes") {
                s.onlyShapes = splitList(value());
                for (const auto& n : s.onlyShapes) {
                    bool known = false;
                    for (const auto& sh : shapes())
                        known = known || n == sh.name;
                    if (!known)
                        throw InputError("unknown shape '" + n + "' (known: torus, rounded-box, peanut, trefoil, sharp-box, bumpy-lobes)");
                }
            } else if (a == "--methods") {
                s.methods.clear();
                for (const auto& m : splitList(value()))
                    s.methods.push_back(parseScatteredMethod(m));
                methodsGiven = true;
            } else if (a == "--unbanded") {
                s.unbanded.clear();
                const std::string v = value();
                if (v != "none")
                    for (const auto& m : splitList(v))
                        s.unbanded.push_back(parseScatteredMethod(m));
            } else if (a == "--scans")
                s.scansDir = value();
            else if (a == "--scan-files")
                s.scans = splitList(value());
            else if (a == "--no-scans")
                s.scans.clear();
            else if (a == "--band") {
                const std::string v = value();
                char* end = nullptr;
                s.band = std::strtod(v.c_str(), &end);
                if (v.empty() || *end != '\0' || !std::isfinite(s.band))
                    throw InputError("--band must be a number of point spacings (0 = default, negative = off), got '" + v + "'");
            } else if (a == "--write-inputs")
                s.writeDir = value();
            else if (a == "--help" || a == "-h")
                return usage(nullptr);
            else
                throw InputError("unknown argument '" + a + "'");
        }
    } catch (const InputError& e) {
        return usage(e.what());
    } catch (const tool::UsageError& e) {
        return usage(e.what());
    }
    if (!methodsGiven)
        s.methods = {ScatteredMethod::Auto, ScatteredMethod::PartitionOfUnity, ScatteredMethod::Mls, ScatteredMethod::RbfWendland,
                     ScatteredMethod::RbfThinPlate, ScatteredMethod::Poisson};
    if (s.quick) { // the smoke test's size: seconds, not minutes
        if (!sizesGiven[0])
            s.points = 3000;
        if (!sizesGiven[1])
            s.grid = 32;
        if (!sizesGiven[2])
            s.size = s.scanSize = 128;
        if (!sizesGiven[3])
            s.dense = 200000;
        s.detail = 2;
    }
    struct MethodRun {
        ScatteredMethod method;
        double band;
        std::string label;
    };
    std::vector<MethodRun> runs;
    for (const ScatteredMethod m : s.methods)
        runs.push_back({m, s.band, methodName(m)});
    for (const ScatteredMethod m : s.unbanded)
        if (s.band >= 0.0)
            runs.push_back({m, -1.0, std::string(methodName(m)) + " (no band)"});
    const std::string loadStart = loadAverage();
    const std::string date = utcNow();
    const auto tRun = Clock::now();

    std::vector<FidelityRow> rows;
    for (const Shape& shape : shapes()) {
        if (s.onlyShapes.empty() && s.set != "all" && s.set != shape.set) // named shapes run whatever their set
            continue;
        if (!s.onlyShapes.empty() && std::find(s.onlyShapes.begin(), s.onlyShapes.end(), shape.name) == s.onlyShapes.end())
            continue;
        const Mesh mesh = shape.make(s.detail);
        TrueSurface ts;
        sampleMesh(mesh, s.dense, 2, ts.dense, nullptr);
        ts.index = std::make_unique<PointIndex>(ts.dense);
        const Box3 db = boundsOf(ts.dense);
        ts.diag = db.diagonal();
        const double meshDiag = boundsOf(mesh.v).diagonal();
        for (const double noise : {0.0, s.noise}) {
            PointSet set;
            set.kind = PointSet::Kind::Oriented;
            set.source = std::string(shape.name) + (noise > 0 ? " (noisy)" : "");
            sampleMesh(mesh, s.points, 1, set.positions, &set.normals);
            if (noise > 0) {
                std::mt19937_64 rng(11);
                std::normal_distribution<double> g(0.0, noise * meshDiag);
                for (auto& p : set.positions)
                    p += glm::dvec3(g(rng), g(rng), g(rng));
            }
            if (!s.writeDir.empty()) {
                const std::string base = s.writeDir + "/" + shape.name + (noise > 0 ? "-noisy" : "");
                writeXyz(base + ".xyz", set);
                if (noise == 0.0) {
                    writeOff(s.writeDir + "/" + shape.name + ".off", mesh);
                    writeNpy(s.writeDir + "/" + shape.name + "-dense.npy", ts.dense);
                }
            }
            for (const MethodRun& run : runs) {
                FidelityRow row;
                row.set = shape.set;
                row.shape = shape.name;
                row.noise = noise;
                row.points = set.size();
                row.method = run.label;
                const Rendered r = fitAndRender(set, run.method, run.band, s.grid, s.size);
                row.error = r.error;
                row.description = r.description;
                row.fitMs = r.fitMs;
                row.buildMs = r.buildMs;
                if (r.error.empty())
                    measureFidelity(r, ts, row);
                if (row.error.empty())
                    std::printf("%-6s %-12s noise %.4f %-18s IoU %.4f  p99 %.3f%%  far %.3f%%  fit %6.0f ms  fit+build %6.0f ms\n",
                                row.set.c_str(), row.shape.c_str(), noise, row.method.c_str(), row.iou, 100.0 * row.p99,
                                100.0 * row.far, row.fitMs, row.fitMs + row.buildMs);
                else
                    std::printf("%-6s %-12s noise %.4f %-18s %s\n", row.set.c_str(), row.shape.c_str(), noise, row.method.c_str(),
                                row.error.c_str());
                std::fflush(stdout);
                rows.push_back(std::move(row));
            }
        }
    }

    std::vector<ScanRow> scanRows;
    for (const std::string& file : s.scans) {
        const std::string path = s.scansDir + "/" + file;
        PointSet raw;
        try {
            raw = readPointSet(path);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "polyiso-bench-scattered --fidelity: %s\n", e.what());
            return 1;
        }
        // h over the file's points as they are (duplicates included), as spurious.py does.
        PointIndex index(raw.positions);
        std::vector<double> nn(raw.size());
        parallelFor(std::int64_t(raw.size()), [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i) {
                std::uint32_t idx[2];
                double d2[2];
                const std::size_t k = index.knn(raw.positions[std::size_t(i)], 2, idx, d2);
                nn[std::size_t(i)] = k == 2 ? std::sqrt(d2[1]) : 0.0;
            }
        }, nullptr, "", 1024);
        const double h = median(nn);
        for (const MethodRun& run : runs) {
            ScanRow row;
            row.file = file;
            row.points = raw.size();
            row.h = h;
            row.method = run.label;
            const Rendered r = fitAndRender(raw, run.method, run.band, s.grid, s.scanSize);
            row.error = r.error;
            row.description = r.description;
            row.fitMs = r.fitMs;
            row.buildMs = r.buildMs;
            if (r.error.empty()) {
                row.hits = std::int64_t(r.points.size());
                const std::vector<double> d = nearestDistances(index, r.points);
                std::size_t b4 = 0, b10 = 0;
                for (double x : d) {
                    b4 += x > 4.0 * h ? 1 : 0;
                    b10 += x > 10.0 * h ? 1 : 0;
                }
                row.beyond4 = d.empty() ? 1.0 : double(b4) / double(d.size());
                row.beyond10 = d.empty() ? 1.0 : double(b10) / double(d.size());
                std::printf("scan   %-26s %-18s beyond 4h %6.2f%%  10h %6.2f%%  hits %7lld  fit %6.0f ms  fit+build %6.0f ms\n",
                            file.c_str(), row.method.c_str(), 100.0 * row.beyond4, 100.0 * row.beyond10, (long long)row.hits,
                            row.fitMs, row.fitMs + row.buildMs);
            } else {
                std::printf("scan   %-26s %-18s %s\n", file.c_str(), row.method.c_str(), row.error.c_str());
            }
            std::fflush(stdout);
            scanRows.push_back(std::move(row));
        }
    }

    const double wallS = msSince(tRun) / 1000.0;
    const std::string loadEnd = loadAverage();
    const std::string md = s.outDir + "/scattered-fidelity.md", js = s.outDir + "/scattered-fidelity.json";
    writeJson(js, s, rows, scanRows, loadStart, loadEnd, wallS, date);
    writeMarkdown(md, s, rows, scanRows, loadStart, loadEnd, wallS, date);
    if (!std::ifstream(md) || !std::ifstream(js)) {
        std::fprintf(stderr, "polyiso-bench-scattered --fidelity: cannot write %s and %s\n", md.c_str(), js.c_str());
        return 1;
    }
    std::printf("wrote %s and %s (%.0f s)\n", md.c_str(), js.c_str(), wallS);
    return 0;
}

} // namespace polyiso
