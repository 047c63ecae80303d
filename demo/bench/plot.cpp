// plot.png of polyiso-bench: frame time against image error, one line per mode through its N,
// drawn with QPainter (no extra dependency). Each point aggregates every dataset and view of
// that mode and N: frame time is the geometric mean of the rows' median frame times; the left
// panel's error is the share of reference hit pixels that are missed or extra, the right
// panel's the mean hit-depth error in cell widths (log scale).
#include "bench.h"

#include <QFont>
#include <QJsonArray>
#include <QImage>
#include <QMap>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace polyiso::bench {

namespace {

struct Point {
    int n = 0;
    double frameMs = 0.0, wrongPct = 0.0, depthCells = 0.0;
};

struct Axis {
    double lo = 0.0, hi = 1.0;
    bool log = false;
    double map(double v, double a, double b) const
    {
        const double f = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
        return a + f * (b - a);
    }
    std::vector<double> ticks() const
    {
        std::vector<double> t;
        if (log) {
            const bool wide = std::log10(hi) - std::log10(lo) > 3.5; // 1-2-5 ticks would collide
            for (int e = int(std::floor(std::log10(lo))); e <= int(std::ceil(std::log10(hi))); ++e)
                for (double m : {1.0, 2.0, 5.0}) {
                    if (wide && m != 1.0)
                        continue;
                    const double v = m * std::pow(10.0, e);
                    if (v >= lo * 0.999 && v <= hi * 1.001)
                        t.push_back(v);
                }
        } else {
            const double span = hi - lo, raw = span / 5.0, p = std::pow(10.0, std::floor(std::log10(raw)));
            const double step = raw / p < 2 ? 2 * p : raw / p < 5 ? 5 * p : 10 * p;
            for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step)
                t.push_back(v);
        }
        return t;
    }
};

Axis logAxis(double lo, double hi)
{
    Axis a;
    a.log = true;
    a.lo = std::pow(10.0, std::floor(std::log10(lo)));
    a.hi = std::pow(10.0, std::ceil(std::log10(hi)));
    if (a.hi <= a.lo)
        a.hi = a.lo * 10.0;
    return a;
}

QString tickLabel(double v)
{
    if (v == 0.0)
        return QStringLiteral("0");
    if (std::abs(v) >= 1e4 || std::abs(v) < 1e-2)
        return QString::number(v, 'g', 2);
    return QString::number(v, 'g', 3);
}

void drawPanel(QPainter& p, const QRectF& area, const QString& title, const QString& xLabel, const Axis& ax, const Axis& ay,
               const QMap<QString, std::vector<Point>>& series, const QMap<QString, QColor>& colors, bool depthPanel)
{
    const QRectF plot = area.adjusted(70, 40, -20, -55);
    p.setPen(QPen(QColor(60, 60, 60), 1));
    p.setBrush(Qt::NoBrush);
    p.drawRect(plot);
    QFont f = p.font();
    f.setPointSizeF(9);
    p.setFont(f);
    for (double v : ax.ticks()) {
        const double x = ax.map(v, plot.left(), plot.right());
        p.setPen(QPen(QColor(225, 225, 225), 1));
        p.drawLine(QPointF(x, plot.top()), QPointF(x, plot.bottom()));
        p.setPen(QColor(60, 60, 60));
        p.drawText(QRectF(x - 30, plot.bottom() + 4, 60, 16), Qt::AlignHCenter | Qt::AlignTop, tickLabel(v));
    }
    for (double v : ay.ticks()) {
        const double y = ay.map(v, plot.bottom(), plot.top());
        p.setPen(QPen(QColor(225, 225, 225), 1));
        p.drawLine(QPointF(plot.left(), y), QPointF(plot.right(), y));
        p.setPen(QColor(60, 60, 60));
        p.drawText(QRectF(plot.left() - 66, y - 8, 60, 16), Qt::AlignRight | Qt::AlignVCenter, tickLabel(v));
    }
    p.setPen(QColor(60, 60, 60));
    p.drawText(QRectF(plot.left(), plot.bottom() + 24, plot.width(), 18), Qt::AlignHCenter, xLabel);
    p.save();
    p.translate(area.left() + 14, plot.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-plot.height() / 2, -10, plot.height(), 18), Qt::AlignHCenter, QStringLiteral("median frame ms (log)"));
    p.restore();
    f.setPointSizeF(11);
    f.setBold(true);
    p.setFont(f);
    p.drawText(QRectF(plot.left(), area.top() + 8, plot.width(), 22), Qt::AlignHCenter, title);
    f.setBold(false);
    f.setPointSizeF(8);
    p.setFont(f);
    p.setClipRect(plot.adjusted(-6, -6, 6, 6));
    for (auto it = series.begin(); it != series.end(); ++it) {
        const QColor c = colors.value(it.key());
        QPainterPath path;
        bool first = true;
        std::vector<QPointF> pts;
        for (const Point& q : it.value()) {
            const double xv = depthPanel ? std::max(q.depthCells, ax.lo) : q.wrongPct;
            const QPointF pt(ax.map(xv, plot.left(), plot.right()), ay.map(q.frameMs, plot.bottom(), plot.top()));
            pts.push_back(pt);
            if (first)
                path.moveTo(pt);
            else
                path.lineTo(pt);
            first = false;
        }
        p.setPen(QPen(c, 2));
        p.setBrush(Qt::NoBrush);
        p.drawPath(path);
        for (std::size_t i = 0; i < pts.size(); ++i) {
            p.setPen(QPen(c.darker(130), 1));
            p.setBrush(c);
            p.drawEllipse(pts[i], 4, 4);
            p.setPen(QColor(30, 30, 30));
            p.drawText(pts[i] + QPointF(6, -5), QStringLiteral("N=%1").arg(it.value()[i].n));
        }
    }
    p.setClipping(false);
}

} // namespace

bool writePlot(const Results& r, const QString& path, QString* error)
{
    // Aggregate per mode and N.
    struct Acc {
        double logMs = 0.0, wrong = 0.0, ref = 0.0, depth = 0.0;
        int rows = 0;
    };
    QMap<QString, QMap<int, Acc>> acc;
    QStringList modeOrder;
    for (const QJsonObject& row : r.rows) {
        const QString mode = row.value(QLatin1String("mode")).toString();
        if (!modeOrder.contains(mode))
            modeOrder.append(mode);
        Acc& a = acc[mode][row.value(QLatin1String("n")).toInt()];
        a.logMs += std::log(std::max(1e-3, row.value(QLatin1String("frame_ms_median")).toDouble()));
        a.wrong += row.value(QLatin1String("missed_pixels")).toDouble() + row.value(QLatin1String("extra_pixels")).toDouble();
        a.ref += row.value(QLatin1String("reference_hits")).toDouble();
        a.depth += row.value(QLatin1String("depth_error_mean_cells")).toDouble();
        ++a.rows;
    }
    QMap<QString, std::vector<Point>> series;
    double msLo = 1e300, msHi = 0, wrongHi = 0, dLo = 1e300, dHi = 0;
    for (auto it = acc.begin(); it != acc.end(); ++it)
        for (auto jt = it.value().begin(); jt != it.value().end(); ++jt) {
            const Acc& a = jt.value();
            Point q;
            q.n = jt.key();
            q.frameMs = std::exp(a.logMs / a.rows);
            q.wrongPct = a.ref > 0 ? 100.0 * a.wrong / a.ref : 0.0;
            q.depthCells = a.depth / a.rows;
            series[it.key()].push_back(q);
            msLo = std::min(msLo, q.frameMs);
            msHi = std::max(msHi, q.frameMs);
            wrongHi = std::max(wrongHi, q.wrongPct);
            if (q.depthCells > 0)
                dLo = std::min(dLo, q.depthCells);
            dHi = std::max(dHi, q.depthCells);
        }
    if (series.isEmpty()) {
        *error = QStringLiteral("no rows to plot");
        return false;
    }
    const Axis ay = logAxis(msLo, msHi);
    Axis axWrong;
    axWrong.lo = 0.0;
    axWrong.hi = wrongHi > 0 ? wrongHi * 1.15 : 1.0;
    const Axis axDepth = logAxis(dLo < 1e300 ? dLo : 1e-6, dHi > 0 ? dHi : 1e-5);

    const QColor palette[] = {QColor(0, 114, 178), QColor(213, 94, 0), QColor(0, 158, 115), QColor(204, 121, 167), QColor(230, 159, 0)};
    QMap<QString, QColor> colors;
    for (int i = 0; i < modeOrder.size(); ++i)
        colors[modeOrder[i]] = palette[i % 5];

    QImage img(1200, 520, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    drawPanel(p, QRectF(0, 0, 600, 480), QStringLiteral("frame time vs wrong hit pixels"),
              QStringLiteral("missed + extra pixels, % of reference hits"), axWrong, ay, series, colors, false);
    drawPanel(p, QRectF(600, 0, 600, 480), QStringLiteral("frame time vs hit-depth error"),
              QStringLiteral("mean hit-depth error, cell widths (log)"), axDepth, ay, series, colors, true);
    // Legend and caption.
    QFont f = p.font();
    f.setPointSizeF(9);
    p.setFont(f);
    double x = 80;
    for (const QString& m : modeOrder) {
        p.setPen(QPen(colors[m], 3));
        p.drawLine(QPointF(x, 498), QPointF(x + 24, 498));
        p.setPen(QColor(30, 30, 30));
        p.drawText(QPointF(x + 30, 502), m);
        x += 40 + p.fontMetrics().horizontalAdvance(m) + 20;
    }
    const QJsonArray size = r.settings.value(QLatin1String("size")).toArray();
    p.drawText(QPointF(x + 10, 502), QStringLiteral("%1x%2, all datasets and views; %3")
                                         .arg(size.at(0).toInt())
                                         .arg(size.at(1).toInt())
                                         .arg(r.machine.value(QLatin1String("gl_renderer")).toString().section(QLatin1Char('('), 0, 0).trimmed()));
    p.end();
    if (!img.save(path, "PNG")) {
        *error = QStringLiteral("QImage could not save the PNG");
        return false;
    }
    return true;
}

} // namespace polyiso::bench
