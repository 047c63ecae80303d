// libFuzzer target for one of the point-set parsers (POLYISO_FUZZ_POINTS selects it at compile
// time: points = parsePointText, csv = parsePointCsv, ply = parsePly). The parsers take the
// bytes directly. InputError is the expected outcome for bad input; a set that parses must
// validate or give an InputError, and one that validates must hold finite coordinates, one
// value or one unit normal per point; anything else (a crash, a sanitizer report, another
// exception) aborts, which libFuzzer reports.
#include "scattered/ply.h"
#include "scattered/pointset.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#ifndef POLYISO_FUZZ_POINTS
#error "define POLYISO_FUZZ_POINTS (points, csv or ply)"
#endif

namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check(polyiso::PointSet& set)
{
    set.validate();
    if (set.size() == 0)
        std::abort(); // the parsers refuse files without points
    if (set.kind == polyiso::PointSet::Kind::Values ? set.values.size() != set.size() : set.normals.size() != set.size())
        std::abort();
    for (std::size_t i = 0; i < set.size(); ++i) {
        if (!finite(set.positions[i]))
            std::abort();
        if (set.kind == polyiso::PointSet::Kind::Values && !std::isfinite(set.values[i]))
            std::abort();
        if (set.kind == polyiso::PointSet::Kind::Oriented && std::abs(glm::length(set.normals[i]) - 1.0) > 1e-9)
            std::abort();
    }
    const polyiso::Box3 b = set.bounds();
    if (!finite(b.lo) || !finite(b.hi))
        std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string parser = POLYISO_FUZZ_POINTS;
    std::string bytes(reinterpret_cast<const char*>(data), size);
    try {
        polyiso::PointSet set;
        if (parser == "points") {
            set = polyiso::parsePointText(bytes, "fuzz.xyz");
        } else if (parser == "csv") {
            // The first line of the input may name the value column (as --value-column does).
            std::string column;
            if (size > 0 && data[0] == '@') {
                const std::size_t nl = bytes.find('\n');
                column = bytes.substr(1, nl == std::string::npos ? std::string::npos : nl - 1);
                bytes.erase(0, nl == std::string::npos ? bytes.size() : nl + 1);
            }
            set = polyiso::parsePointCsv(bytes, "fuzz.csv", column);
        } else {
            set = polyiso::parsePly(bytes, "fuzz.ply");
        }
        check(set);
    } catch (const polyiso::InputError&) {
        // expected for bad input
    } catch (const std::exception& e) {
        std::fprintf(stderr, "foreign exception: %s\n", e.what());
        std::abort();
    }
    return 0;
}
