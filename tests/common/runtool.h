// Runs a command-line tool of ours for a test: exit code, stdout and stderr, with a timeout.
#pragma once

#include <QByteArray>
#include <QProcess>
#include <QString>
#include <QStringList>

namespace polyiso::test {

struct ToolResult {
    int code = -1; ///< exit code; -2 if the tool crashed, -1 on timeout
    QByteArray out, err;
};

inline ToolResult runTool(const QString& exe, const QStringList& args, int timeoutMs = 120000)
{
    QProcess p;
    p.start(exe, args);
    ToolResult r;
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        p.waitForFinished();
        r.err = "timeout";
        return r;
    }
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2;
    r.out = p.readAllStandardOutput();
    r.err = p.readAllStandardError();
    return r;
}

} // namespace polyiso::test
