// How polyiso-render turns an INPUT string and its reader options into a FieldInput.
#pragma once

#include "sources/sources.h"

#include <QCommandLineOption>
#include <QCommandLineParser>

#include <string>

namespace polyiso::tool {

/// The reader and interpolant options polyiso-render accepts (--raw, --vdb-grid, --orbital,
/// --expr-box, --method, --support-radius, --neighbours, --tolerance, --band).
QList<QCommandLineOption> sourceOptionList();
/// Reads those options; throws InputError with a one-line message for bad values.
SourceOptions parseSourceOptions(const QCommandLineParser& p);

/// Any INPUT: a file (volume or point set), "analytic:NAME", "expr:...", "raw:LAYOUT|PATH",
/// "vdb:GRID|PATH". Throws InputError with a one-line message.
FieldInput openRenderInput(const std::string& spec, const SourceOptions& opt = {});

} // namespace polyiso::tool
