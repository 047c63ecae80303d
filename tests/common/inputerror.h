// The message of the InputError a call throws, for the tests of error messages.
#pragma once

#include "core/types.h"

#include <optional>
#include <string>

namespace polyiso::test {

/// The message of the InputError that f() throws, or nothing if it returns (other exceptions
/// pass through).
template <typename F>
std::optional<std::string> inputErrorOf(F&& f)
{
    try {
        f();
    } catch (const InputError& e) {
        return std::string(e.what());
    }
    return std::nullopt;
}

} // namespace polyiso::test
