// One way to compare frames in the tests: the hit rule for 8-bit frames, the diff of a frame
// against the CPU reference or against another frame, the failure images, and tolerances that
// live in the data rows (with a note on the driver that needs them), as Magnum's FlatGLTest does.
#pragma once

#include "core/tracer.h"

#include <QColor>
#include <QImage>
#include <QMetaType>
#include <QString>

#include <cstdint>
#include <vector>

namespace polyiso::test {

/// A frame pixel is a hit (shows a surface, slice or clip face) when its colour differs from the
/// background by more than this, summed over R, G and B (0..765). The background is written
/// exactly, so 6 leaves room for rounding only; a shaded surface or a colour-mapped slice always
/// differs by more (ambient term >= 0.1 of the surface colour).
inline constexpr int kHitThreshold = 6;
bool isHit(const QColor& pixel, const QColor& background);

/// Two 8-bit frames (or a frame and the reference), pixel by pixel.
struct ImageDiff {
    std::int64_t pixels = 0;
    std::int64_t hitsA = 0, hitsB = 0; ///< hits of the frame / of the reference (or second frame)
    std::int64_t maskMismatch = 0;     ///< pixels that are a hit in one image only
    std::int64_t bothHit = 0;
    int maxAbs = 0;      ///< max-channel |difference| (0..255) over pixels where both hit
    double meanAbs = 0;  ///< its mean over those pixels
    QImage diff;         ///< red: |difference| x4, green: mask mismatch

    double mismatchFraction() const { return pixels ? double(maskMismatch) / double(pixels) : 1.0; }
    /// Hits of the reference (or of the second frame) as a fraction of the pixels.
    double hitFraction() const { return pixels ? double(hitsB) / double(pixels) : 0.0; }
};

/// `frame` against the CPU reference: a reference pixel is a hit where its depth is finite, a
/// frame pixel by isHit(). Sizes must agree (otherwise every pixel counts as a mismatch).
ImageDiff compareWithReference(const QImage& frame, const RenderImage& ref, const QColor& background);
/// Two frames, both hit masks by isHit().
ImageDiff compareImages(const QImage& a, const QImage& b, const QColor& background);

/// Max-channel |difference| (0..255) of pixel i of two RGBA8 frames of the same size.
int maxChannelDiff(const RenderImage& a, const RenderImage& b, std::size_t i);

/// The RGBA8 image of a reference frame.
QImage toImage(const RenderImage& im);

/// Writes POLYISO_TEST_OUT/<tag>-{actual,expected,diff}.png (the folder of the test build).
void saveFailureImages(const QString& tag, const QImage& actual, const QImage& expected, const ImageDiff& d);

/// Tolerances of one data row: what a frame may differ by. `driver` says which driver needs
/// them (llvmpipe: float filtering and fused multiply-add differ from the double reference
/// near silhouettes, so a thin band of mask pixels and a few levels of colour are allowed).
struct FrameTolerance {
    double maskMismatch = 0.0; ///< fraction of pixels
    double meanAbs = 0.0;      ///< 0..255
    int maxAbs = 255;          ///< 0..255
    double minHitFraction = 0.05; ///< the picture must show something
    const char* driver = "llvmpipe";
};

/// Empty when `d` is within `tol`, else what is exceeded, with the numbers (for QVERIFY2).
QString exceeds(const ImageDiff& d, const FrameTolerance& tol);
/// One line with the numbers of a diff (for qInfo).
QString describe(const ImageDiff& d);

} // namespace polyiso::test

Q_DECLARE_METATYPE(polyiso::test::FrameTolerance)
