// Render-scale control from measured frame times: while the user interacts, frames are rendered
// at the scale whose predicted time fits a budget (the idea of ParaView's LOD and VTK's desired
// update rate); when the interaction stops, a short ladder of larger scales ends in the full
// resolution. Qt-free and GL-free, so the policy is tested without a window.
#pragma once

#include <cstddef>
#include <vector>

namespace polyiso {

class FrameBudget {
public:
    /// Frame time in milliseconds that interactive frames aim for (clamped to [0.001, 10000]).
    void setTargetMs(double ms);
    double targetMs() const { return m_targetMs; }
    /// Smallest scale an interactive frame may use, in (0, 1] (the widget's interactiveScale).
    void setMinScale(double scale);
    double minScale() const { return m_minScale; }

    /// Records a rendered frame: `pixels` shaded in `ms` milliseconds. Frames of every scale
    /// count, so the model sees the fixed cost (at small scales) and the cost per pixel.
    void record(double pixels, double ms);
    /// Forgets the measurements (a new grid or a new kind of scene: costs change).
    void reset();
    std::size_t samples() const { return m_samples.size(); }

    /// Predicted time of a frame of `pixels` pixels (a + b * pixels, fitted to the recent frames);
    /// negative when nothing has been measured yet.
    double predictMs(double pixels) const;
    /// Scale (of each side) for the next interactive frame of a view of `fullPixels` pixels: the
    /// largest that fits the budget, within [minScale, 1], quantised to 1/64 and changed at most
    /// by a factor of 1.5 upwards per frame (the cost per pixel moves with the view; no
    /// oscillation). `previous` is the scale of the last interactive frame (0: none yet).
    double interactiveScale(double fullPixels, double previous = 0.0) const;
    /// Scales to render after the interaction stops, from the last interactive scale: each
    /// intermediate step doubles the scale and is kept only while its predicted time is under a
    /// quarter of the full frame's (so the steps add little to the time until the full frame);
    /// always ends with 1.
    std::vector<double> refinementScales(double fromScale, double fullPixels) const;

private:
    struct Sample {
        double pixels, ms;
    };
    void fit(double& fixedMs, double& perPixelMs) const;

    static constexpr std::size_t kWindow = 12;
    std::vector<Sample> m_samples; ///< ring of the last kWindow frames
    std::size_t m_next = 0;
    double m_targetMs = 50.0;
    double m_minScale = 0.1;
};

} // namespace polyiso
