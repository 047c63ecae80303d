// The options style of the demo's Qt command-line tools (polyiso-render, polyiso-bench,
// polyiso-bench-sparse, polyiso-bench-reconstruct): each tool has one options struct filled by a
// parse function that declares its QCommandLineOptions (the usage text), reads them and
// validates them, throwing tool::UsageError; main() is `return runTool(name, [&] { return
// run(parseOptions(app)); })`. This file holds the parts they share.
#pragma once

#include "tool.h"

#include <QCommandLineParser>
#include <QString>
#include <QStringList>

namespace polyiso::tool {

/// Parses `args` with `p`; on --help prints the usage and exits with 0; an unknown option or a
/// missing value throws UsageError (QCommandLineParser::process would exit with 1).
void parseCommandLine(QCommandLineParser& p, const QStringList& args);

inline std::int64_t parseInteger(const QString& text, const char* what, std::int64_t lo, std::int64_t hi)
{
    return parseInteger(text.toStdString(), std::string(what), lo, hi);
}
inline double parseNumber(const QString& text, const char* what) { return parseNumber(text.toStdString(), std::string(what)); }
inline FrameSize parseSize(const QString& text, const char* what, int lo, int hi)
{
    return parseSize(text.toStdString(), std::string(what), lo, hi);
}

} // namespace polyiso::tool
