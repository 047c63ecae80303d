#include "controls.h"

#include <QDoubleSpinBox>
#include <QObject>

QDoubleSpinBox* makeSpin(double lo, double hi, double value, int decimals, double step, const QString& tip)
{
    auto* s = new QDoubleSpinBox;
    s->setRange(lo, hi);
    s->setDecimals(decimals);
    s->setSingleStep(step);
    s->setValue(value);
    s->setToolTip(tip);
    s->setKeyboardTracking(false);
    return s;
}

QString colorButtonStyle(const QColor& c)
{
    return QStringLiteral("background-color: %1; min-width: 3em;").arg(c.name());
}

QString formatBytes(qint64 b)
{
    if (b >= (qint64(1) << 30))
        return QObject::tr("%1 GiB").arg(double(b) / double(qint64(1) << 30), 0, 'f', 2);
    if (b >= (qint64(1) << 20))
        return QObject::tr("%1 MiB").arg(double(b) / double(1 << 20), 0, 'f', 1);
    return QObject::tr("%1 KiB").arg(double(b) / 1024.0, 0, 'f', 1);
}
