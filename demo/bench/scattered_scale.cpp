// polyiso-bench-scattered: build time, evaluation time and peak memory of every scattered-data
// interpolant for 10^3 .. 10^6 points, with the field error each one buys.
//
// Data: points uniformly random in the hydrogen-like 3d_z2 orbital's box [-24,24]^3 (fixed
// seed), values from the exact field (core/analytic.h). Each (method, n) runs in a forked child
// process so that its peak resident memory (getrusage of the child) is its own. Columns:
//   fit ms      fitting the interpolant (kd-tree, solve or octree)
//   sample ms   evaluating it on a G^3 grid with the core's parallel sampleSource
//   peak MiB    peak resident memory of the child (points, fit and samples included)
//   held MiB    memory the interpolant reports holding
//   max/rms err error against the exact field at 4000 random points in the inner 80% of the
//               box, relative to the field's maximum (1)
// Usage: polyiso-bench-scattered [--max N] [--grid G] [--methods wendland,thin-plate,mls,pu]
//        polyiso-bench-scattered --fidelity [...]   surface fidelity per method (scattered_fidelity.cpp)
#include "scattered_fidelity.h"

#include "common/tool.h"

#include "core/analytic.h"
#include "core/field.h"
#include "scattered/scattered.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace polyiso;

namespace {

struct Result {
    double fitMs = 0, sampleMs = 0, heldMiB = 0, maxErr = 0, rmsErr = 0;
    char detail[480] = {};
};

Result runOne(ScatteredMethod method, std::size_t n, int grid)
{
    const auto field = makeAnalytic("hydrogen");
    const Box3 box = field->domain();
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> ux(box.lo.x, box.hi.x), uy(box.lo.y, box.hi.y), uz(box.lo.z, box.hi.z);
    PointSet set;
    set.kind = PointSet::Kind::Values;
    set.source = "random hydrogen samples";
    set.positions.resize(n);
    set.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        set.positions[i] = {ux(rng), uy(rng), uz(rng)};
        set.values[i] = field->value(set.positions[i]);
    }
    ScatteredOptions opt;
    opt.method = method;
    Result r;
    const auto t0 = std::chrono::steady_clock::now();
    const auto src = fitScattered(set, opt);
    const auto t1 = std::chrono::steady_clock::now();
    const GridSpec spec = GridSpec::fromLongestAxis(src->domain(), grid);
    const SampledField samples = sampleSource(*src, spec);
    const auto t2 = std::chrono::steady_clock::now();
    r.fitMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
    r.sampleMs = std::chrono::duration<double, std::milli>(t2 - t1).count();
    r.heldMiB = double(src->stats().bytes) / (1024.0 * 1024.0);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    double se = 0;
    for (int i = 0; i < 4000; ++i) {
        const glm::dvec3 p = box.center() + 0.5 * box.extent() * glm::dvec3(u(rng), u(rng), u(rng));
        const double e = std::abs(src->value(p) - field->value(p));
        r.maxErr = std::max(r.maxErr, e);
        se += e * e;
    }
    r.rmsErr = std::sqrt(se / 4000.0);
    std::snprintf(r.detail, sizeof r.detail, "%s", src->stats().detail.c_str());
    (void)samples;
    return r;
}

} // namespace

int main(int argc, char** argv)
{
    if (argc > 1 && std::strcmp(argv[1], "--fidelity") == 0)
        return runScatteredFidelity(argc, argv);
    std::size_t maxN = 1000000;
    int grid = 64;
    std::vector<ScatteredMethod> methods = {ScatteredMethod::RbfThinPlate, ScatteredMethod::RbfWendland,
                                            ScatteredMethod::Mls, ScatteredMethod::PartitionOfUnity};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--max" && i + 1 < argc) {
            try {
                // A count, written as 1e6 or 1000000.
                const double v = tool::parseNumber(argv[++i], "--max");
                if (!(v >= 1.0 && v <= 1e9))
                    throw tool::UsageError("bad --max '" + std::string(argv[i]) + "' (expected a point count in [1, 1e9])");
                maxN = std::size_t(v);
            } catch (const tool::UsageError& e) {
                std::fprintf(stderr, "polyiso-bench-scattered: %s\n", e.what());
                return tool::kExitUsage;
            }
        } else if (a == "--grid" && i + 1 < argc) {
            try {
                grid = int(tool::parseInteger(argv[++i], "--grid", 2, 512));
            } catch (const tool::UsageError& e) {
                std::fprintf(stderr, "polyiso-bench-scattered: %s\n", e.what());
                return tool::kExitUsage;
            }
        }
        else if (a == "--methods" && i + 1 < argc) {
            methods.clear();
            std::stringstream ss(argv[++i]);
            std::string m;
            try {
                while (std::getline(ss, m, ','))
                    methods.push_back(parseScatteredMethod(m));
            } catch (const InputError& e) {
                std::fprintf(stderr, "polyiso-bench-scattered: %s\n", e.what());
                return 2;
            }
        } else {
            std::fprintf(stderr, "usage: polyiso-bench-scattered [--max N] [--grid G] [--methods wendland,thin-plate,mls,pu]\n");
            return 2;
        }
    }
    std::printf("scattered-data interpolants: hydrogen 3d_z2 values at uniform random points in [-24,24]^3, "
                "sampled on %d^3\n", grid);
    std::printf("%9s  %-10s %10s %10s %9s %9s %9s %9s  %s\n", "points", "method", "fit ms", "sample ms", "peak MiB",
                "held MiB", "max err", "rms err", "detail");
    for (std::size_t n = 1000; n <= maxN; n *= 10) {
        for (ScatteredMethod m : methods) {
            if (m == ScatteredMethod::RbfThinPlate && n > ThinPlateRbf::kMaxPoints) {
                std::printf("%9zu  %-10s %10s  (dense O(n^3) solve: limited to %zu points)\n", n, methodName(m), "-",
                            ThinPlateRbf::kMaxPoints);
                continue;
            }
            std::fflush(stdout);
            int fds[2];
            if (pipe(fds) != 0) {
                std::perror("pipe");
                return 1;
            }
            const pid_t pid = fork();
            if (pid < 0) {
                std::perror("fork");
                return 1;
            }
            if (pid == 0) {
                close(fds[0]);
                Result r;
                int code = 0;
                try {
                    r = runOne(m, n, grid);
                } catch (const std::exception& e) {
                    std::snprintf(r.detail, sizeof r.detail, "failed: %s", e.what());
                    code = 3;
                }
                const ssize_t w = write(fds[1], &r, sizeof r);
                close(fds[1]);
                _exit(w == ssize_t(sizeof r) ? code : 4);
            }
            close(fds[1]);
            Result r;
            const ssize_t got = read(fds[0], &r, sizeof r);
            close(fds[0]);
            int status = 0;
            struct rusage ru;
            std::memset(&ru, 0, sizeof ru);
            wait4(pid, &status, 0, &ru);
            if (got != ssize_t(sizeof r) || !WIFEXITED(status) || WEXITSTATUS(status) == 4) {
                std::printf("%9zu  %-10s  child process failed (status %d)\n", n, methodName(m), status);
                continue;
            }
            if (WEXITSTATUS(status) == 3) {
                std::printf("%9zu  %-10s  %s\n", n, methodName(m), r.detail);
                continue;
            }
            std::printf("%9zu  %-10s %10.0f %10.0f %9.1f %9.1f %9.2e %9.2e  %s\n", n, methodName(m), r.fitMs, r.sampleMs,
                        double(ru.ru_maxrss) / 1024.0, r.heldMiB, r.maxErr, r.rmsErr, r.detail);
        }
    }
    return 0;
}
