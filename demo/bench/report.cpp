// results.json and results.md of polyiso-bench.
#include "bench.h"

#include <QJsonArray>
#include <QMap>
#include <QSet>
#include <QTextStream>

#include <algorithm>
#include <cmath>

namespace polyiso::bench {

namespace {

QString num(double v, int prec = 1) { return QString::number(v, 'f', prec); }
QString sci(double v) { return v == 0.0 ? QStringLiteral("0") : QString::number(v, 'e', 1); }
QString mib(double bytes) { return QString::number(bytes / (1024.0 * 1024.0), 'f', bytes < 10 * 1048576.0 ? 2 : 1); }
QString str(const QJsonObject& o, const char* k) { return o.value(QLatin1String(k)).toString(); }
double dbl(const QJsonObject& o, const char* k) { return o.value(QLatin1String(k)).toDouble(); }
int integer(const QJsonObject& o, const char* k) { return o.value(QLatin1String(k)).toInt(); }

/// Distinct values of a string key, in first-seen order.
QStringList distinct(const std::vector<QJsonObject>& rows, const char* key)
{
    QStringList out;
    for (const QJsonObject& r : rows)
        if (!out.contains(str(r, key)))
            out.append(str(r, key));
    return out;
}

QList<int> distinctN(const std::vector<QJsonObject>& rows)
{
    QList<int> out;
    for (const QJsonObject& r : rows)
        if (!out.contains(integer(r, "n")))
            out.append(integer(r, "n"));
    std::sort(out.begin(), out.end());
    return out;
}

const QJsonObject* findRow(const std::vector<QJsonObject>& rows, const QString& dataset, int n, const QString& view, const QString& mode)
{
    for (const QJsonObject& r : rows)
        if (str(r, "dataset") == dataset && integer(r, "n") == n && str(r, "view") == view && str(r, "mode") == mode)
            return &r;
    return nullptr;
}

} // namespace

QJsonObject toJson(const Results& r)
{
    QJsonObject j;
    j[QStringLiteral("schema")] = QStringLiteral("polyiso-bench/1");
    j[QStringLiteral("machine")] = r.machine;
    j[QStringLiteral("settings")] = r.settings;
    QJsonArray rows, sweep, skipped;
    for (const QJsonObject& o : r.rows)
        rows.append(o);
    for (const QJsonObject& o : r.isoSweep)
        sweep.append(o);
    for (const QJsonObject& o : r.skipped)
        skipped.append(o);
    j[QStringLiteral("rows")] = rows;
    j[QStringLiteral("iso_sweep")] = sweep;
    j[QStringLiteral("skipped")] = skipped;
    j[QStringLiteral("wall_s")] = r.wallSeconds;
    j[QStringLiteral("cpu_s")] = r.cpuSeconds;
    return j;
}

QString toMarkdown(const Results& r, const QString& linkPrefix, bool summary)
{
    QString s;
    QTextStream t(&s);
    const QString h2 = summary ? QStringLiteral("### ") : QStringLiteral("## ");
    const QJsonObject& m = r.machine;
    const QJsonArray size = r.settings.value(QLatin1String("size")).toArray();
    const QStringList datasets = distinct(r.rows, "dataset"), views = distinct(r.rows, "view"), modes = distinct(r.rows, "mode");
    const QList<int> ns = distinctN(r.rows);
    auto loads = [](const QJsonValue& v) {
        QStringList l;
        for (const QJsonValue& x : v.toArray())
            l << QString::number(x.toDouble(), 'f', 1);
        return l.join(QStringLiteral(" / "));
    };

    if (!summary)
        t << "# polyiso-bench: speed against error (" << r.settings.value(QLatin1String("preset")).toString() << " preset)\n\n";
    t << "- Machine: " << str(m, "cpu") << ", " << m.value(QLatin1String("hardware_threads")).toInt() << " hardware threads; GL: "
      << str(m, "gl_renderer") << "\n";
    t << "- Load average (1/5/15 min) at start " << loads(m.value(QLatin1String("load_average_start"))) << ", at end "
      << loads(m.value(QLatin1String("load_average_end"))) << "; the run took " << num(r.wallSeconds, 0) << " s of wall time and "
      << num(r.cpuSeconds, 0) << " s of CPU time (all threads; on " << m.value(QLatin1String("hardware_threads")).toInt()
      << " idle hardware threads that is about " << num(r.cpuSeconds / std::max(1, m.value(QLatin1String("hardware_threads")).toInt()), 0)
      << " s of wall time) (" << str(m, "date") << ")\n";
    t << "- Frames " << size.at(0).toInt() << "x" << size.at(1).toInt() << ", median of "
      << r.settings.value(QLatin1String("frames")).toInt() << " timed frames per mode after one warm-up; the modes of a row are "
      << "interleaved frame by frame. Views: " << views.join(QStringLiteral(", ")) << ".\n";
    t << "- On a CPU-only machine (llvmpipe) absolute times mean little and the machine is shared: compare the modes by "
         "their ratios within this run.\n";
    t << "- Image error is against the double-precision CPU reference tracer on the same spline, camera and isovalue; "
         "depth error is in cell widths; normal error is the angle between the spline's gradients at the GL and the "
         "reference hit points.\n\n";
    t << "![frame time against image error per mode and N](" << linkPrefix << "plot.png)\n\n";
    if (summary)
        t << "Per-dataset tables (build and field error per N, every row): [" << linkPrefix << "results.md](" << linkPrefix
          << "results.md); raw rows: [" << linkPrefix << "results.json](" << linkPrefix << "results.json).\n\n";

    // The main table: every dataset and view of a mode and N together.
    t << h2 << "Main table (all datasets and views together)\n\n"
         "Frame ms is the geometric mean of the rows' medians, × Exact the geometric mean of the per-row ratios; pixel "
         "counts are sums; depth and normal errors are means of the rows' means (max: the largest row max).\n\n"
         "| N | mode | frame ms | × Exact | missed | extra | reference hits | depth err mean / max (cells) | normal err mean / max (°) | GPU B/cell |\n"
         "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (int n : ns)
        for (const QString& md : modes) {
            double logMs = 0, logRatio = 0, miss = 0, extra = 0, ref = 0, dMean = 0, dMax = 0, nMean = 0, nMax = 0, bpc = 0;
            int k = 0, kr = 0;
            for (const QJsonObject& row : r.rows) {
                if (integer(row, "n") != n || str(row, "mode") != md)
                    continue;
                ++k;
                logMs += std::log(std::max(1e-3, dbl(row, "frame_ms_median")));
                const QJsonValue ratio = row.value(QLatin1String("frame_ratio_to_exact"));
                if (!ratio.isNull()) {
                    logRatio += std::log(std::max(1e-6, ratio.toDouble()));
                    ++kr;
                }
                miss += dbl(row, "missed_pixels");
                extra += dbl(row, "extra_pixels");
                ref += dbl(row, "reference_hits");
                dMean += dbl(row, "depth_error_mean_cells");
                dMax = std::max(dMax, dbl(row, "depth_error_max_cells"));
                nMean += dbl(row, "normal_error_mean_deg");
                nMax = std::max(nMax, dbl(row, "normal_error_max_deg"));
                bpc += dbl(row, "gpu_bytes_per_cell");
            }
            if (k == 0)
                continue;
            t << "| " << n << " | " << md << " | " << num(std::exp(logMs / k)) << " | "
              << (kr ? num(std::exp(logRatio / kr), 2) : QStringLiteral("–")) << " | " << num(miss, 0) << " | " << num(extra, 0) << " | "
              << num(ref, 0) << " | " << sci(dMean / k) << " / " << sci(dMax) << " | " << num(nMean / k, 3) << " / " << num(nMax, 1)
              << " | " << num(bpc / k, 1) << " |\n";
        }
    t << "\n";

    // Frame time growth with N.
    if (!ns.isEmpty()) {
        const int nmax = ns.back();
        const int nlo = ns.contains(32) ? 32 : ns.front();
        t << h2 << "Frame time growth: t(N=" << nmax << ") / t(N=" << nlo << ")\n\n| dataset | view |";
        for (const QString& md : modes)
            t << " " << md << " |";
        t << "\n|---|---|";
        for (int i = 0; i < modes.size(); ++i)
            t << "---:|";
        t << "\n";
        for (const QString& d : datasets)
            for (const QString& v : views) {
                t << "| " << d << " | " << v << " |";
                for (const QString& md : modes) {
                    // A mode without a row at N = nmax (PaperMarch over the GL limits) uses its
                    // largest measured N, named next to the ratio.
                    int nTop = 0;
                    for (int n : ns)
                        if (n > nlo && findRow(r.rows, d, n, v, md))
                            nTop = n;
                    const QJsonObject* hi = nTop ? findRow(r.rows, d, nTop, v, md) : nullptr;
                    const QJsonObject* lo = findRow(r.rows, d, nlo, v, md);
                    if (hi && lo && dbl(*lo, "frame_ms_median") > 0.0)
                        t << " " << num(dbl(*hi, "frame_ms_median") / dbl(*lo, "frame_ms_median"), 2)
                          << (nTop != nmax ? QStringLiteral(" (N=%1)").arg(nTop) : QString()) << " |";
                    else
                        t << " – |";
                }
                t << "\n";
            }
        t << "\n";
    }

    // Missed pixels over everything.
    t << h2 << "Hit pixels missed and invented (all datasets, N and views)\n\n"
         "| mode | reference hits | missed | missed away from a silhouette | extra | rows with misses |\n|---|---:|---:|---:|---:|---:|\n";
    for (const QString& md : modes) {
        double ref = 0, miss = 0, out = 0, extra = 0;
        int rowsMiss = 0, rowsAll = 0;
        for (const QJsonObject& row : r.rows)
            if (str(row, "mode") == md) {
                ref += dbl(row, "reference_hits");
                miss += dbl(row, "missed_pixels");
                out += dbl(row, "missed_outside_band");
                extra += dbl(row, "extra_pixels");
                rowsMiss += dbl(row, "missed_pixels") > 0;
                ++rowsAll;
            }
        t << "| " << md << " | " << num(ref, 0) << " | " << num(miss, 0) << " | " << num(out, 0) << " | " << num(extra, 0) << " | "
          << rowsMiss << " of " << rowsAll << " |\n";
    }
    t << "\n";

    // Memory.
    t << h2 << "GPU memory per cell\n\nExact holds the (N+2)³ float coefficients, the per-cell Bernstein range (2 floats) and "
         "the min/max pyramid; PaperMarch holds the paper's 27 floats (108 bytes) per cell.\n\n"
         "| dataset | N | cells | Exact MiB | Exact B/cell | PaperMarch MiB | PaperMarch B/cell |\n|---|---:|---:|---:|---:|---:|---:|\n";
    for (const QString& d : datasets)
        for (int n : ns) {
            const QJsonObject* e = findRow(r.rows, d, n, views.value(0), QStringLiteral("Exact"));
            const QJsonObject* p = nullptr;
            for (const QString& md : modes)
                if (md.startsWith(QLatin1String("PaperMarch")) && !p)
                    p = findRow(r.rows, d, n, views.value(0), md);
            const QJsonObject* any = e ? e : p;
            if (!any)
                continue;
            t << "| " << d << " | " << n << " | " << num(dbl(*any, "cells"), 0) << " | " << (e ? mib(dbl(*e, "gpu_bytes")) : QStringLiteral("–"))
              << " | " << (e ? num(dbl(*e, "gpu_bytes_per_cell"), 1) : QStringLiteral("–")) << " | "
              << (p ? mib(dbl(*p, "gpu_bytes")) : QStringLiteral("–")) << " | " << (p ? num(dbl(*p, "gpu_bytes_per_cell"), 1) : QStringLiteral("–"))
              << " |\n";
        }
    t << "\n";

    // Exact slower than PaperMarch.
    t << h2 << "Where Exact is slower than PaperMarch\n\n";
    int slower = 0;
    QString list;
    QTextStream lt(&list);
    for (const QJsonObject& row : r.rows) {
        if (!str(row, "mode").startsWith(QLatin1String("PaperMarch")))
            continue;
        const QJsonObject* e = findRow(r.rows, str(row, "dataset"), integer(row, "n"), str(row, "view"), QStringLiteral("Exact"));
        if (!e || dbl(*e, "frame_ms_median") <= dbl(row, "frame_ms_median"))
            continue;
        ++slower;
        lt << "| " << str(row, "dataset") << " | " << integer(row, "n") << " | " << str(row, "view") << " | " << str(row, "mode") << " | "
           << num(dbl(*e, "frame_ms_median")) << " | " << num(dbl(row, "frame_ms_median")) << " | "
           << num(dbl(*e, "frame_ms_median") / dbl(row, "frame_ms_median"), 2) << " | " << num(dbl(row, "missed_pixels"), 0) << " | "
           << sci(dbl(row, "depth_error_mean_cells")) << " |\n";
    }
    if (slower == 0)
        t << "Nowhere in this run.\n\n";
    else
        t << "| dataset | N | view | against | Exact ms | PaperMarch ms | Exact / PaperMarch | PaperMarch missed | PaperMarch depth err (cells) |\n"
             "|---|---:|---|---|---:|---:|---:|---:|---:|\n"
          << list << "\n";

    // Per dataset, the paper's Table 1 layout: build and field error per N, then frames per mode.
    for (const QString& d : summary ? QStringList() : datasets) {
        t << "## " << d << "\n\n| N | grid | sample ms | prefilter ms | bounds ms | upload ms | field err max | field err mean |\n"
             "|---:|---|---:|---:|---:|---:|---:|---:|\n";
        for (int n : ns) {
            const QJsonObject* a = nullptr;
            for (const QJsonObject& row : r.rows)
                if (str(row, "dataset") == d && integer(row, "n") == n) {
                    a = &row;
                    break;
                }
            if (!a)
                continue;
            const QJsonArray g = a->value(QLatin1String("grid")).toArray();
            const QJsonValue fm = a->value(QLatin1String("field_error_max")), fa = a->value(QLatin1String("field_error_mean"));
            t << "| " << n << " | " << g.at(0).toInt() << "×" << g.at(1).toInt() << "×" << g.at(2).toInt() << " | " << num(dbl(*a, "sample_ms"))
              << " | " << num(dbl(*a, "prefilter_ms")) << " | " << num(dbl(*a, "bounds_ms")) << " | " << num(dbl(*a, "upload_ms")) << " | "
              << (fm.isNull() ? QStringLiteral("– (no exact field)") : sci(fm.toDouble())) << " | "
              << (fa.isNull() ? QStringLiteral("–") : sci(fa.toDouble())) << " |\n";
        }
        t << "\n| N | view | mode | frame ms | × Exact | missed | extra | depth err mean / max (cells) | normal err mean / max (°) |\n"
             "|---:|---|---|---:|---:|---:|---:|---:|---:|\n";
        for (int n : ns)
            for (const QString& v : views)
                for (const QString& md : modes) {
                    const QJsonObject* row = findRow(r.rows, d, n, v, md);
                    if (!row)
                        continue;
                    const QJsonValue ratio = row->value(QLatin1String("frame_ratio_to_exact"));
                    t << "| " << n << " | " << v << " | " << md << " | " << num(dbl(*row, "frame_ms_median")) << " | "
                      << (ratio.isNull() ? QStringLiteral("–") : num(ratio.toDouble(), 2)) << " | " << num(dbl(*row, "missed_pixels"), 0)
                      << " | " << num(dbl(*row, "extra_pixels"), 0) << " | " << sci(dbl(*row, "depth_error_mean_cells")) << " / "
                      << sci(dbl(*row, "depth_error_max_cells")) << " | " << num(dbl(*row, "normal_error_mean_deg"), 3) << " / "
                      << num(dbl(*row, "normal_error_max_deg"), 1) << " |\n";
                }
        t << "\n";
    }

    if (!r.isoSweep.empty()) {
        t << h2 << "Isovalue change (new isovalue to finished frame, no rebuild)\n\n"
             "| dataset | N | mode | isovalues | median ms | max ms | steady frame ms | rebuild avoided ms |\n"
             "|---|---:|---|---:|---:|---:|---:|---:|\n";
        for (const QJsonObject& w : r.isoSweep) {
            const QJsonObject* row = findRow(r.rows, str(w, "dataset"), integer(w, "n"), str(w, "view"), str(w, "mode"));
            t << "| " << str(w, "dataset") << " | " << integer(w, "n") << " | " << str(w, "mode") << " | " << integer(w, "isovalues")
              << " | " << num(dbl(w, "iso_change_ms_median")) << " | " << num(dbl(w, "iso_change_ms_max")) << " | "
              << (row ? num(dbl(*row, "frame_ms_median")) : QStringLiteral("–")) << " | " << num(dbl(w, "rebuild_ms_avoided"), 0) << " |\n";
        }
        t << "\n";
    }

    if (!r.skipped.empty()) {
        t << h2 << "Not measured\n\n| dataset | N | mode | why |\n|---|---:|---|---|\n";
        for (const QJsonObject& k : r.skipped)
            t << "| " << str(k, "dataset") << " | " << integer(k, "n") << " | " << str(k, "mode") << " | " << str(k, "reason") << " |\n";
        t << "\n";
    }
    return s;
}

} // namespace polyiso::bench
