#include "framecompare.h"

#include <QDir>
#include <QStringList>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace polyiso::test {

namespace {
int maxChannelDiff(const QColor& a, const QColor& b)
{
    return std::max({std::abs(a.red() - b.red()), std::abs(a.green() - b.green()), std::abs(a.blue() - b.blue())});
}

// The one diff loop: hit masks from `hitA` / `hitB`, colours from `a` / `b`.
template <typename HitA, typename HitB>
ImageDiff diffImages(const QImage& a, const QImage& b, HitA hitA, HitB hitB)
{
    ImageDiff d;
    d.pixels = std::int64_t(a.width()) * a.height();
    if (a.size() != b.size()) {
        d.maskMismatch = d.pixels;
        d.maxAbs = 255;
        d.meanAbs = 255.0;
        return d;
    }
    d.diff = QImage(a.size(), QImage::Format_RGBA8888);
    double sum = 0.0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const QColor ca = a.pixelColor(x, y), cb = b.pixelColor(x, y);
            const bool ha = hitA(x, y, ca), hb = hitB(x, y, cb);
            d.hitsA += ha;
            d.hitsB += hb;
            const int m = maxChannelDiff(ca, cb);
            if (ha != hb) {
                ++d.maskMismatch;
            } else if (hb) {
                ++d.bothHit;
                sum += m;
                d.maxAbs = std::max(d.maxAbs, m);
            }
            d.diff.setPixelColor(x, y, QColor(std::min(255, m * 4), ha != hb ? 255 : 0, 0));
        }
    d.meanAbs = d.bothHit ? sum / double(d.bothHit) : 0.0;
    return d;
}
} // namespace

bool isHit(const QColor& c, const QColor& bg)
{
    return std::abs(c.red() - bg.red()) + std::abs(c.green() - bg.green()) + std::abs(c.blue() - bg.blue()) > kHitThreshold;
}

int maxChannelDiff(const RenderImage& a, const RenderImage& b, std::size_t i)
{
    int m = 0;
    for (std::size_t c = 0; c < 3; ++c)
        m = std::max(m, std::abs(int(a.rgba[4 * i + c]) - int(b.rgba[4 * i + c])));
    return m;
}

QImage toImage(const RenderImage& im)
{
    QImage img(im.width, im.height, QImage::Format_RGBA8888);
    for (int y = 0; y < im.height; ++y)
        std::copy_n(im.rgba.data() + std::size_t(y) * std::size_t(im.width) * 4, std::size_t(im.width) * 4, img.scanLine(y));
    return img;
}

ImageDiff compareWithReference(const QImage& frameIn, const RenderImage& ref, const QColor& bg)
{
    const QImage frame = frameIn.convertToFormat(QImage::Format_RGBA8888);
    const auto frameHit = [&bg](int, int, const QColor& c) { return isHit(c, bg); };
    const auto refHit = [&ref](int x, int y, const QColor&) { return std::isfinite(ref.depth[std::size_t(y) * std::size_t(ref.width) + std::size_t(x)]); };
    return diffImages(frame, toImage(ref), frameHit, refHit);
}

ImageDiff compareImages(const QImage& aIn, const QImage& bIn, const QColor& bg)
{
    const auto hit = [&bg](int, int, const QColor& c) { return isHit(c, bg); };
    return diffImages(aIn.convertToFormat(QImage::Format_RGBA8888), bIn.convertToFormat(QImage::Format_RGBA8888), hit, hit);
}

void saveFailureImages(const QString& tag, const QImage& actual, const QImage& expected, const ImageDiff& d)
{
    const QString dir = QStringLiteral(POLYISO_TEST_OUT);
    QDir().mkpath(dir);
    actual.save(dir + QLatin1Char('/') + tag + QStringLiteral("-actual.png"));
    expected.save(dir + QLatin1Char('/') + tag + QStringLiteral("-expected.png"));
    if (!d.diff.isNull())
        d.diff.save(dir + QLatin1Char('/') + tag + QStringLiteral("-diff.png"));
}

QString describe(const ImageDiff& d)
{
    return QStringLiteral("mask mismatch %1, colour mean %2 max %3, hits %4")
        .arg(d.mismatchFraction(), 0, 'f', 4)
        .arg(d.meanAbs, 0, 'f', 2)
        .arg(d.maxAbs)
        .arg(d.hitFraction(), 0, 'f', 3);
}

QString exceeds(const ImageDiff& d, const FrameTolerance& tol)
{
    QStringList why;
    if (d.hitFraction() <= tol.minHitFraction)
        why << QStringLiteral("hits %1 <= %2").arg(d.hitFraction()).arg(tol.minHitFraction);
    if (d.mismatchFraction() > tol.maskMismatch)
        why << QStringLiteral("hit masks differ on %1 > %2 of the pixels").arg(d.mismatchFraction()).arg(tol.maskMismatch);
    if (d.meanAbs > tol.meanAbs)
        why << QStringLiteral("mean colour difference %1 > %2").arg(d.meanAbs).arg(tol.meanAbs);
    if (d.maxAbs > tol.maxAbs)
        why << QStringLiteral("max colour difference %1 > %2").arg(d.maxAbs).arg(tol.maxAbs);
    if (why.isEmpty())
        return {};
    return why.join(QStringLiteral("; ")) + QStringLiteral(" (tolerances for %1)").arg(QLatin1String(tol.driver));
}

} // namespace polyiso::test
