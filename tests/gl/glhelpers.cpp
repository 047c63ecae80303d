#include "glhelpers.h"

#include <QDir>
#include <QImage>
#include <QTest>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace polyiso::test {

bool allowNoGl()
{
    const char* v = std::getenv("POLYISO_ALLOW_NO_GL");
    return v && std::string(v) == "1";
}

bool makeContext(gl::OffscreenContext& ctx, std::string& why)
{
    if (!ctx.create(16, 16, 4, 5)) {
        why = ctx.errorString();
        return false;
    }
    return true;
}

bool renderFrame(gl::Renderer& renderer, const gl::FrameParams& p, RenderImage& out)
{
    if (!renderer.draw(p)) {
        qWarning("draw failed: %s", renderer.errorString().c_str());
        return false;
    }
    return renderer.readback(out);
}

gl::FrameParams orbitFrame(const BuiltGrid& g, int size, double iso)
{
    gl::FrameParams p;
    p.width = p.height = size;
    p.camera = Camera::orbit(g.grid->grid().box, 30.0, 20.0, 1.6);
    p.isovalue = iso;
    p.outputHitDepth = true;
    return p;
}

void RendererTest::initTestCase()
{
    POLYISO_REQUIRE_GL_CONTEXT(m_ctx);
    if (!m_renderer.initialize(m_ctx.resolver()))
        QFAIL(m_renderer.errorString().c_str());
    qInfo("GL: %s", m_renderer.rendererString().c_str());
    m_ok = true;
}

void RendererTest::cleanupTestCase()
{
    if (m_ok)
        releaseRenderer(m_ctx, m_renderer);
}

BuiltGrid analyticGrid(const std::string& name, int cells)
{
    FieldInput in;
    std::shared_ptr<const FieldSource> src = makeAnalytic(name);
    in.defaultIsovalue = src->defaultIsovalue();
    in.description = src->description();
    in.source = src;
    BuildOptions opt;
    opt.cellsLongest = cells;
    return buildGrid(in, opt);
}

FrameDiff compareFrames(const RenderImage& g, const RenderImage& r)
{
    FrameDiff d;
    const int W = r.width, H = r.height;
    d.pixels = std::int64_t(W) * H;
    if (g.width != W || g.height != H) {
        d.outsideBand = d.pixels;
        return d;
    }
    auto hitR = [&](int x, int y) { return std::isfinite(r.depth[std::size_t(y) * W + std::size_t(x)]); };
    double depthSum = 0.0, colorSum = 0.0;
    std::int64_t common = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t i = std::size_t(y) * W + std::size_t(x);
            const bool hr = std::isfinite(r.depth[i]), hg = std::isfinite(g.depth[i]);
            d.refHits += hr;
            d.glHits += hg;
            if (hr != hg) {
                (hr ? d.missed : d.extra) += 1;
                bool band = false;
                for (int dy = -1; dy <= 1 && !band; ++dy)
                    for (int dx = -1; dx <= 1 && !band; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if (xx >= 0 && yy >= 0 && xx < W && yy < H && hitR(xx, yy) != hr)
                            band = true;
                    }
                d.outsideBand += !band;
                continue;
            }
            if (!hr)
                continue;
            ++common;
            const double dd = std::abs(double(g.depth[i]) - double(r.depth[i]));
            d.depthMax = std::max(d.depthMax, dd);
            depthSum += dd;
            double cd = 0.0;
            for (int c = 0; c < 3; ++c)
                cd = std::max(cd, std::abs(double(g.rgba[i * 4 + c]) - double(r.rgba[i * 4 + c])) / 255.0);
            d.colorMax = std::max(d.colorMax, cd);
            colorSum += cd;
        }
    if (common > 0) {
        d.depthMean = depthSum / double(common);
        d.colorMean = colorSum / double(common);
    }
    return d;
}

QString writeFailureImages(const QString& tag, const RenderImage& g, const RenderImage& r)
{
    const QString dir = QStringLiteral(POLYISO_TEST_OUT);
    QDir().mkpath(dir);
    toImage(g).save(dir + QLatin1Char('/') + tag + QStringLiteral("-actual.png"));
    toImage(r).save(dir + QLatin1Char('/') + tag + QStringLiteral("-expected.png"));
    if (g.width == r.width && g.height == r.height) {
        QImage diff(r.width, r.height, QImage::Format_RGBA8888);
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) {
                const std::size_t i = std::size_t(y) * r.width + std::size_t(x);
                const bool hr = std::isfinite(r.depth[i]), hg = std::isfinite(g.depth[i]);
                int v = 0;
                for (int c = 0; c < 3; ++c)
                    v = std::max(v, std::abs(int(g.rgba[i * 4 + c]) - int(r.rgba[i * 4 + c])));
                // red: missed hit, blue: extra hit, grey: colour difference x8
                QColor col = hr && !hg ? QColor(255, 0, 0) : (!hr && hg ? QColor(0, 0, 255) : QColor::fromRgb(std::min(255, 8 * v), std::min(255, 8 * v), std::min(255, 8 * v)));
                diff.setPixelColor(x, y, col);
            }
        diff.save(dir + QLatin1Char('/') + tag + QStringLiteral("-diff.png"));
    }
    return dir;
}

QString describe(const FrameDiff& d)
{
    return QStringLiteral("pixels %1, ref hits %2, gl hits %3, missed %4, extra %5, outside band %6, depth max %7 mean %8, colour max %9 mean %10")
        .arg(d.pixels)
        .arg(d.refHits)
        .arg(d.glHits)
        .arg(d.missed)
        .arg(d.extra)
        .arg(d.outsideBand)
        .arg(d.depthMax, 0, 'g', 3)
        .arg(d.depthMean, 0, 'g', 3)
        .arg(d.colorMax, 0, 'g', 3)
        .arg(d.colorMean, 0, 'g', 3);
}

} // namespace polyiso::test
