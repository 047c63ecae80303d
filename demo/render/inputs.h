// How polyiso-render turns an INPUT string into a FieldInput.
#pragma once

#include "core/field.h"

#include <string>

namespace polyiso::tool {

/// Accepts "analytic:NAME" (and, where the readers are built in, files and "expr:...").
/// Throws InputError with a one-line message.
FieldInput openRenderInput(const std::string& spec);

} // namespace polyiso::tool
