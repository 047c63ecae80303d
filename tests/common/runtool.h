// Runs a command-line tool of ours for a test: exit code, stdout and stderr, with a timeout.
#pragma once

#include <QByteArray>
#include <QFile>
#include <QProcess>
#include <QProcessEnvironment>
#include <QString>
#include <QStringList>

#include <cstring>
#include <vector>

namespace polyiso::test {

struct ToolResult {
    int code = -1; ///< exit code; -2 if the tool crashed, -1 on timeout
    QByteArray out, err;
};

inline ToolResult runTool(const QString& exe, const QStringList& args, int timeoutMs = 120000,
                          const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment())
{
    QProcess p;
    p.setProcessEnvironment(env);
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

/// runTool's result as text (UTF-8), for tests that match messages.
struct ToolText {
    int code = -1; ///< as ToolResult::code
    QString out, err;
};

inline ToolText runToolText(const QString& exe, const QStringList& args, int timeoutMs = 120000,
                            const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment())
{
    const ToolResult r = runTool(exe, args, timeoutMs, env);
    return {r.code, QString::fromUtf8(r.out), QString::fromUtf8(r.err)};
}

/// The environment with Qt's offscreen platform (tools that paint with QPainter, no display).
inline QProcessEnvironment offscreenEnvironment()
{
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("QT_QPA_PLATFORM"), QStringLiteral("offscreen"));
    return env;
}

/// POLYISO_TEST_OUT/<name>: scratch output in the test build's folder.
inline QString testOutput(const char* name) { return QStringLiteral(POLYISO_TEST_OUT "/") + QLatin1String(name); }

#ifdef POLYISO_RENDER_EXE
/// polyiso-render with `args`.
inline ToolResult runRender(const QStringList& args) { return runTool(QStringLiteral(POLYISO_RENDER_EXE), args); }
#endif

/// CI must have GL; POLYISO_ALLOW_NO_GL=1 marks a machine that cannot. Then, and only then, a
/// tool that found no GL 4.5 context may make its test skip.
inline bool noGlAllowed(const ToolResult& r)
{
    return qgetenv("POLYISO_ALLOW_NO_GL") == "1" && r.code != 0 && r.err.contains("no offscreen GL");
}

/// A 1-channel PFM as polyiso-render writes it (little endian, bottom row first) of w x h
/// pixels; empty if the file is missing or not that.
inline std::vector<float> readPfm(const QString& path, int w, int h)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly) || f.readLine() != "Pf\n" || f.readLine() != QByteArray::number(w) + ' ' + QByteArray::number(h) + '\n')
        return {};
    f.readLine();
    const QByteArray data = f.readAll();
    if (data.size() != qsizetype(w) * h * 4)
        return {};
    std::vector<float> v(std::size_t(w) * std::size_t(h));
    std::memcpy(v.data(), data.constData(), std::size_t(data.size()));
    return v;
}

} // namespace polyiso::test
