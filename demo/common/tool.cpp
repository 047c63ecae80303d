#include "tool.h"

#include "core/types.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <new>

namespace polyiso::tool {

int runTool(const char* tool, const std::function<int()>& body)
{
    try {
        return body();
    } catch (const UsageError& e) {
        std::fprintf(stderr, "%s: %s\n", tool, e.what());
        return kExitUsage;
    } catch (const InputError& e) {
        std::fprintf(stderr, "%s: %s\n", tool, e.what());
        return kExitUsage;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "%s: out of memory\n", tool);
        return kExitFailure;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", tool, e.what());
        return kExitFailure;
    }
}

namespace {

/// `s` without surrounding blanks and without a leading '+' (from_chars reads neither).
std::string trimmed(const std::string& s)
{
    const auto b = s.find_first_not_of(" \t\n\r");
    if (b == std::string::npos)
        return {};
    std::string t = s.substr(b, s.find_last_not_of(" \t\n\r") - b + 1);
    if (t.size() > 1 && t[0] == '+' && t[1] != '-')
        t.erase(0, 1);
    return t;
}

} // namespace

std::int64_t parseInteger(const std::string& text, const std::string& what, std::int64_t lo, std::int64_t hi)
{
    // from_chars: the same in every locale (Qt's applications set the C library's locale).
    const std::string t = trimmed(text);
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size() || v < lo || v > hi)
        throw UsageError("bad " + what + " '" + text + "' (expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
    return v;
}

double parseNumber(const std::string& text, const std::string& what)
{
    const std::string t = trimmed(text);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
        throw UsageError("bad " + what + " '" + text + "'");
    return v;
}

FrameSize parseSize(const std::string& text, const std::string& what, int lo, int hi)
{
    const auto x = text.find('x');
    if (x == std::string::npos || text.find('x', x + 1) != std::string::npos)
        throw UsageError("bad " + what + " '" + text + "' (expected WxH)");
    return {int(parseInteger(text.substr(0, x), what + " width", lo, hi)), int(parseInteger(text.substr(x + 1), what + " height", lo, hi))};
}

} // namespace polyiso::tool
