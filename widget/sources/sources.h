// One entry point from an input string to a FieldInput, shared by polyiso-render, the widget
// and the demo: point files go to the scattered-data interpolants, everything else (volume
// files, "analytic:NAME", "expr:...") to the readers.
#pragma once

#include "core/field.h"
#include "core/types.h"
#include "io/open.h"
#include "scattered/scattered.h"

#include <string>

namespace polyiso {

struct SourceOptions {
    OpenOptions open;          ///< volume readers, expressions
    ScatteredOptions scattered; ///< point files
};

/// Opens `spec`: a file path, "analytic:NAME", "expr:EXPRESSION[@box]", or, to give the
/// reader options inside one string (the widget and the demo pass plain strings):
///   "raw:LAYOUT|PATH"  a headerless volume, LAYOUT as parseRawLayout (io/open.h) takes it,
///                      e.g. "raw:256x256x128:uint16:be:spacing=0.5,0.5,1|/data/head.raw";
///   "vdb:GRID|PATH"    the named grid of an OpenVDB file. Throws InputError (message names the file and the problem) or BuildCancelled.
FieldInput openSource(const std::string& spec, const SourceOptions& opt = {}, Interrupter* intr = nullptr);

} // namespace polyiso
