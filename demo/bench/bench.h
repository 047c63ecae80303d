// polyiso-bench: speed against error. Shared types of the benchmark's measuring, reporting and
// plotting parts (demo/bench/*.cpp). The JSON schema of the rows is documented in
// docs/bench/schema.md; keep the two in step (tests/bench checks the output against it).
#pragma once

#include "core/bspline.h"
#include "core/camera.h"
#include "core/field.h"
#include "core/fielderror.h"
#include "core/tracer.h"

#include <QJsonObject>
#include <QString>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace polyiso::bench {

/// A GL mode of one row: Exact, or PaperMarch with its Mmax.
struct ModeSpec {
    bool paper = false;
    int maxSteps = 0; ///< PaperMarch only
    std::string label() const { return paper ? "PaperMarch(" + std::to_string(maxSteps) + ")" : "Exact"; }
    std::string key() const { return paper ? "paper" + std::to_string(maxSteps) : "exact"; }
};

/// A fixed camera view, relative to the dataset's box (Camera::orbit).
struct ViewSpec {
    std::string name;
    double azimuthDeg = 30.0, elevationDeg = 20.0, distanceDiagonals = 1.6, fovYDeg = 30.0;
};

/// The image of a GL frame against the CPU reference tracer's image of the same spline, camera
/// and isovalue. Depths are world distances along the unit ray.
struct ImageError {
    std::int64_t pixels = 0, refHits = 0, glHits = 0;
    std::int64_t missed = 0;             ///< reference hits, GL none
    std::int64_t extra = 0;              ///< GL hits, reference none
    std::int64_t missedOutsideBand = 0;  ///< missed pixels with no reference silhouette in their 3x3 neighbourhood
    std::int64_t commonHits = 0;
    double depthMean = 0.0, depthMax = 0.0;   ///< |t_gl - t_ref| over common hits (world units)
    double normalMeanDeg = 0.0, normalMaxDeg = 0.0; ///< angle between grad g at the two hit points
    double colorMean = 0.0;                   ///< mean over common hits of the largest channel difference (0..1)
};

/// Compares a GL frame with the reference (same size). Normals are the spline's gradient
/// evaluated in double precision at each image's hit point (the GL readback carries no normals).
ImageError compareImages(const RenderImage& gl, const RenderImage& ref, const CoefficientGrid& grid, const Camera& cam);

/// Median of a non-empty list.
double median(std::vector<double> v);

/// Everything the report and the plot need from one run.
struct Results {
    QJsonObject machine;     ///< cpu, cores, gl_renderer, load averages, date
    QJsonObject settings;    ///< the options the run used
    std::vector<QJsonObject> rows;      ///< one per dataset x N x view x mode (schema.md "rows")
    std::vector<QJsonObject> isoSweep;  ///< one per dataset x mode (schema.md "iso_sweep")
    std::vector<QJsonObject> skipped;   ///< dataset x N combinations not measured, with the reason
    double wallSeconds = 0.0;
    double cpuSeconds = 0.0; ///< user + system time of all the process's threads (llvmpipe's included)
};

/// results.json: {schema, machine, settings, rows, iso_sweep, skipped, wall_s, cpu_s}.
QJsonObject toJson(const Results& r);
/// results.md: tables in the paper's layout plus the ratios the README quotes. `linkPrefix` is
/// put before plot.png / results.md in links; `summary` leaves out the per-dataset tables and
/// uses level-3 headings (summary.md, the text scripts/bench.sh puts into README.md).
QString toMarkdown(const Results& r, const QString& linkPrefix, bool summary);
/// The plot: frame time against image error per mode and N. False + *error on failure.
bool writePlot(const Results& r, const QString& path, QString* error);

} // namespace polyiso::bench
