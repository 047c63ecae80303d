// Waiting for the widget's background build, for the widget tests.
#pragma once

#include <polyiso/polyisowidget.h>

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QTest>

/// Processes events every `pollMs` until `w` has no build running or `timeoutMs` have passed,
/// then once more (to deliver the finished build's queued signals); true if no build runs.
inline bool waitForBuild(PolyIsoWidget& w, int pollMs = 10, int timeoutMs = 120000)
{
    QElapsedTimer t;
    t.start();
    while (w.isBuilding() && t.elapsed() < timeoutMs)
        QTest::qWait(pollMs);
    QCoreApplication::processEvents();
    return !w.isBuilding();
}
