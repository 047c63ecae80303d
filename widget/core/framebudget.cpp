#include "core/framebudget.h"

#include <algorithm>
#include <cmath>

namespace polyiso {

void FrameBudget::setTargetMs(double ms)
{
    m_targetMs = std::isfinite(ms) ? std::clamp(ms, 1e-3, 10000.0) : 50.0;
}

void FrameBudget::setMinScale(double scale)
{
    m_minScale = std::isfinite(scale) ? std::clamp(scale, 1.0 / 64.0, 1.0) : 0.1;
}

void FrameBudget::record(double pixels, double ms)
{
    if (!(pixels >= 1.0) || !(ms >= 0.0) || !std::isfinite(pixels) || !std::isfinite(ms))
        return;
    if (m_samples.size() < kWindow) {
        m_samples.push_back({pixels, ms});
    } else {
        m_samples[m_next] = {pixels, ms};
    }
    m_next = (m_next + 1) % kWindow;
}

void FrameBudget::reset()
{
    m_samples.clear();
    m_next = 0;
}

void FrameBudget::fit(double& fixedMs, double& perPixelMs) const
{
    // Least squares of ms = a + b * pixels over the window. Only when the frames span a real
    // range of sizes can the fixed cost be told from the per-pixel cost; otherwise all of the
    // time is charged to the pixels (a = 0), which predicts small frames too cheap: the next
    // frame then measures a different size and the fit separates the two.
    double lo = m_samples[0].pixels, hi = lo, sp = 0, st = 0, minMs = m_samples[0].ms;
    for (const Sample& s : m_samples) {
        lo = std::min(lo, s.pixels);
        hi = std::max(hi, s.pixels);
        sp += s.pixels;
        st += s.ms;
        minMs = std::min(minMs, s.ms);
    }
    const double n = double(m_samples.size());
    const double mp = sp / n, mt = st / n;
    double a = 0.0;
    if (hi > 1.5 * lo) {
        double sxy = 0, sxx = 0;
        for (const Sample& s : m_samples) {
            sxy += (s.pixels - mp) * (s.ms - mt);
            sxx += (s.pixels - mp) * (s.pixels - mp);
        }
        const double b = sxx > 0 ? sxy / sxx : 0.0;
        if (b > 0)
            a = std::clamp(mt - b * mp, 0.0, minMs);
    }
    fixedMs = a;
    perPixelMs = std::max(mt - a, 1e-9) / mp;
}

double FrameBudget::predictMs(double pixels) const
{
    if (m_samples.empty())
        return -1.0;
    double a = 0, b = 0;
    fit(a, b);
    return a + b * std::max(0.0, pixels);
}

double FrameBudget::interactiveScale(double fullPixels, double previous) const
{
    const double lo = m_minScale;
    if (m_samples.empty() || !(fullPixels >= 1.0))
        return std::max(lo, previous > 0 ? std::min(previous, 1.0) : 0.25);
    double a = 0, b = 0;
    fit(a, b);
    const double room = m_targetMs - a;
    double s = room > 0 ? std::sqrt(room / (b * fullPixels)) : 0.0;
    if (previous > 0)
        s = std::min(s, 1.5 * previous);
    s = std::floor(std::min(s, 1.0) * 64.0) / 64.0;
    return std::clamp(s, lo, 1.0);
}

std::vector<double> FrameBudget::refinementScales(double fromScale, double fullPixels) const
{
    std::vector<double> out;
    if (fromScale >= 1.0)
        return out;
    const double full = predictMs(fullPixels);
    if (full > 0)
        for (double s = 2.0 * fromScale; s < 1.0; s *= 2.0)
            if (predictMs(s * s * fullPixels) < 0.25 * full)
                out.push_back(s);
    out.push_back(1.0);
    return out;
}

} // namespace polyiso
