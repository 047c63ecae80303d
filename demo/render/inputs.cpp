#include "render/inputs.h"

#include <cmath>

namespace polyiso::tool {

namespace {
const QString kRaw = QStringLiteral("raw"), kVdb = QStringLiteral("vdb-grid"), kOrbital = QStringLiteral("orbital"),
              kBox = QStringLiteral("expr-box"), kMethod = QStringLiteral("method"), kRadius = QStringLiteral("support-radius"),
              kK = QStringLiteral("neighbours"), kTol = QStringLiteral("tolerance"), kBand = QStringLiteral("band");

double positive(const QString& text, const char* what, bool allowZero)
{
    bool ok = false;
    const double v = text.toDouble(&ok);
    if (!ok || !std::isfinite(v) || v < 0.0 || (!allowZero && v == 0.0))
        throw InputError(std::string("bad --") + what + " '" + text.toStdString() + "'");
    return v;
}
} // namespace

QList<QCommandLineOption> sourceOptionList()
{
    return {
        {kRaw, QStringLiteral("read INPUT as a raw volume: NXxNYxNZ:TYPE[:le|:be][:spacing=SX,SY,SZ][:origin=OX,OY,OZ][:offset=BYTES]"), QStringLiteral("LAYOUT")},
        {kVdb, QStringLiteral("OpenVDB: the grid to read (default: the first float/double grid; --info lists them)"), QStringLiteral("NAME")},
        {kOrbital, QStringLiteral("Gaussian cube: which of the values stored per point (default 0)"), QStringLiteral("K")},
        {kBox, QStringLiteral("domain of expr: inputs (default -1,-1,-1,1,1,1)"), QStringLiteral("xmin,ymin,zmin,xmax,ymax,zmax")},
        {kMethod, QStringLiteral("point sets: auto, wendland, thin-plate, mls, pu or poisson (CGAL; oriented points) (default auto)"), QStringLiteral("METHOD")},
        {kRadius, QStringLiteral("point sets: Wendland support radius in world units (default: from the point spacing)"), QStringLiteral("R")},
        {kK, QStringLiteral("point sets: neighbours per MLS fit / PU cell / Wendland support (default: per method)"), QStringLiteral("K")},
        {kTol, QStringLiteral("point sets: fit tolerance (PU subdivision, Wendland solver; default: per method)"), QStringLiteral("T")},
        {kBand, QStringLiteral("oriented point sets: clamp the field to outside beyond K point spacings from the data (default: 3, or 1.25% of the domain diagonal where wider; 0 = off)"), QStringLiteral("K")},
    };
}

SourceOptions parseSourceOptions(const QCommandLineParser& p)
{
    SourceOptions o;
    if (p.isSet(kRaw))
        o.open.raw = parseRawLayout(p.value(kRaw).toStdString());
    if (p.isSet(kVdb))
        o.open.vdbGrid = p.value(kVdb).toStdString();
    if (p.isSet(kOrbital)) {
        bool ok = false;
        o.open.cubeOrbital = p.value(kOrbital).toInt(&ok);
        if (!ok || o.open.cubeOrbital < 0)
            throw InputError("bad --orbital '" + p.value(kOrbital).toStdString() + "'");
    }
    if (p.isSet(kBox)) {
        const QStringList v = p.value(kBox).split(QLatin1Char(','));
        bool ok = v.size() == 6;
        double b[6] = {0, 0, 0, 0, 0, 0};
        for (int i = 0; ok && i < 6; ++i)
            b[i] = v[i].toDouble(&ok);
        const Box3 box{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
        if (!ok || !box.valid())
            throw InputError("bad --expr-box '" + p.value(kBox).toStdString() + "' (expected 6 numbers, min < max)");
        o.open.exprBox = box;
    }
    if (p.isSet(kMethod))
        o.scattered.method = parseScatteredMethod(p.value(kMethod).toStdString());
    if (p.isSet(kRadius))
        o.scattered.supportRadius = positive(p.value(kRadius), "support-radius", false);
    if (p.isSet(kK)) {
        bool ok = false;
        o.scattered.k = p.value(kK).toInt(&ok);
        if (!ok || o.scattered.k < 1 || o.scattered.k > 10000)
            throw InputError("bad --neighbours '" + p.value(kK).toStdString() + "' (expected 1..10000)");
    }
    if (p.isSet(kTol))
        o.scattered.tolerance = positive(p.value(kTol), "tolerance", false);
    if (p.isSet(kBand)) {
        const double band = positive(p.value(kBand), "band", true);
        if (band > 1000.0)
            throw InputError("bad --band '" + p.value(kBand).toStdString() + "' (expected 0..1000 point spacings)");
        o.scattered.band = band == 0.0 ? -1.0 : band;
    }
    return o;
}

FieldInput openRenderInput(const std::string& spec, const SourceOptions& opt) { return openSource(spec, opt); }

} // namespace polyiso::tool
