// Small helpers the main window's panels share: a spin box set up the same way everywhere, the
// style of a colour button, and a byte count for people.
#pragma once

#include <QColor>
#include <QString>

class QDoubleSpinBox;

/// A double spin box over [lo, hi] that reports a value only when editing is done.
QDoubleSpinBox* makeSpin(double lo, double hi, double value, int decimals, double step, const QString& tip);
/// The style sheet of a push button that shows colour `c`.
QString colorButtonStyle(const QColor& c);
/// "1.50 GiB", "12.0 MiB", "3.0 KiB".
QString formatBytes(qint64 bytes);
