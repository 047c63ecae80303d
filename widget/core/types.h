// Basic types shared by every PolyIso layer: boxes, the interrupter (progress + cancel), errors.
// Plain C++17 + GLM; no Qt, no GL.
#pragma once

#include <glm/glm.hpp>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace polyiso {

/// Axis-aligned box in world space (WS).
struct Box3 {
    glm::dvec3 lo{0.0};
    glm::dvec3 hi{1.0};

    glm::dvec3 extent() const { return hi - lo; }
    glm::dvec3 center() const { return 0.5 * (lo + hi); }
    double diagonal() const { return glm::length(hi - lo); }
    bool valid() const
    {
        return lo.x < hi.x && lo.y < hi.y && lo.z < hi.z && std::isfinite(lo.x) && std::isfinite(lo.y)
            && std::isfinite(lo.z) && std::isfinite(hi.x) && std::isfinite(hi.y) && std::isfinite(hi.z);
    }
    bool contains(const glm::dvec3& p) const
    {
        return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
    }
};

/// Progress and cancellation for long builds, without any GUI dependency (in the spirit of
/// OpenVDB's util::NullInterrupter). Implementations must be thread-safe: workers call
/// `progress()` and `cancelled()` from several threads at once.
class Interrupter {
public:
    virtual ~Interrupter() = default;
    /// fraction in [0,1] of the current build stage; `stage` is a short English label.
    virtual void progress(const char* stage, double fraction) { (void)stage, (void)fraction; }
    /// true when the caller wants the build to stop as soon as possible.
    virtual bool cancelled() const { return false; }
};

/// An interrupter that can be cancelled from another thread and remembers the last progress.
class CancelFlag : public Interrupter {
public:
    void cancel() { m_cancel.store(true); }
    bool cancelled() const override { return m_cancel.load(); }

private:
    std::atomic<bool> m_cancel{false};
};

/// Thrown by builds when their interrupter reports cancellation.
class BuildCancelled : public std::runtime_error {
public:
    BuildCancelled() : std::runtime_error("build cancelled") {}
};

/// Thrown for invalid input (bad dimensions, non-finite data, unknown names ...). The message
/// is a complete English sentence fragment suitable for showing to the user.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// `s` with ASCII letters in lower case (names, extensions, options; locale-independent).
inline std::string toLowerAscii(std::string s)
{
    for (char& c : s)
        if (c >= 'A' && c <= 'Z')
            c = char(c - 'A' + 'a');
    return s;
}

/// Largest number of cells (or samples) along one axis that the core accepts. Beyond this the
/// (N+2)^3 double-precision working set alone exceeds any machine we target.
inline constexpr int kMaxCellsPerAxis = 4096;
/// Largest total number of cells the core accepts in one dense grid (about 2 GiB of floats).
inline constexpr std::int64_t kMaxTotalCells = std::int64_t(1) << 29;
/// Largest total number of cells of a sparse grid (2048^3): only the kept bricks hold
/// coefficients, but the per-brick tables still grow with the box (about 30 bytes per 8^3 brick).
inline constexpr std::int64_t kMaxSparseCells = std::int64_t(1) << 33;

} // namespace polyiso
