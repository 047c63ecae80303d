// The grid of an analytic field that the core tests build again and again.
#pragma once

#include "core/analytic.h"
#include "core/build.h"

#include <memory>

namespace polyiso::test {

/// The spline grid of analytic field `name` ("sphere", "torus", "marschner-lobb", ...) with `n`
/// cells along the longest axis (BuildOptions{n}).
inline BuiltGrid buildAnalytic(const char* name, int n)
{
    FieldInput in;
    in.source = std::shared_ptr<const FieldSource>(makeAnalytic(name));
    return buildGrid(in, BuildOptions{n});
}

} // namespace polyiso::test
