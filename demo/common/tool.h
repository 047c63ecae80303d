// What every command-line tool of the demo shares, without Qt: the usage error, the one
// exit-code rule and the catch ladder that applies it, and the integer and size parsers.
//
// Exit codes: 0 ok; 2 the arguments or the input are wrong (UsageError, InputError: one line on
// stderr, "<tool>: <what>"); 1 the run failed (no GL, out of memory, a file that cannot be
// written, any other exception).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace polyiso::tool {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

/// Wrong arguments: reported as one line, exit status 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// `body`'s return value, or the exit status of what it throws (see above), after one line
/// "<tool>: <what>" on stderr.
int runTool(const char* tool, const std::function<int()>& body);

/// An integer in [lo, hi] (surrounding blanks allowed); UsageError naming `what` otherwise.
std::int64_t parseInteger(const std::string& text, const std::string& what, std::int64_t lo, std::int64_t hi);
/// A finite number; UsageError naming `what` otherwise.
double parseNumber(const std::string& text, const std::string& what);

/// A frame size "WxH", each side in [lo, hi].
struct FrameSize {
    int width = 0, height = 0;
};
FrameSize parseSize(const std::string& text, const std::string& what, int lo, int hi);

} // namespace polyiso::tool
