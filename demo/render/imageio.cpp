#include "render/imageio.h"

#include <QFile>
#include <QImage>

#include <cstring>

namespace polyiso::tool {

bool writePng(const QString& path, int width, int height, const std::vector<std::uint8_t>& rgba, QString* error)
{
    QImage img(rgba.data(), width, height, width * 4, QImage::Format_RGBA8888);
    if (!img.save(path, "PNG")) {
        if (error)
            *error = QStringLiteral("cannot write PNG '%1'").arg(path);
        return false;
    }
    return true;
}

bool writePfm(const QString& path, int width, int height, const std::vector<float>& depth, QString* error)
{
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) {
        if (error)
            *error = QStringLiteral("cannot write '%1': %2").arg(path, f.errorString());
        return false;
    }
    f.write(QStringLiteral("Pf\n%1 %2\n-1.0\n").arg(width).arg(height).toLatin1());
    for (int y = height - 1; y >= 0; --y)
        f.write(reinterpret_cast<const char*>(depth.data() + std::size_t(y) * std::size_t(width)), qint64(width) * 4);
    if (f.error() != QFileDevice::NoError) {
        if (error)
            *error = QStringLiteral("cannot write '%1': %2").arg(path, f.errorString());
        return false;
    }
    return true;
}

bool readPfm(const QString& path, int& width, int& height, std::vector<float>& depth, QString* error)
{
    QFile f(path);
    auto fail = [&](const QString& why) {
        if (error)
            *error = QStringLiteral("'%1': %2").arg(path, why);
        return false;
    };
    if (!f.open(QIODevice::ReadOnly))
        return fail(f.errorString());
    if (f.readLine().trimmed() != "Pf")
        return fail(QStringLiteral("not a 1-channel PFM"));
    const QList<QByteArray> wh = f.readLine().simplified().split(' ');
    bool okW = false, okH = false, okS = false;
    if (wh.size() != 2)
        return fail(QStringLiteral("bad size line"));
    width = wh[0].toInt(&okW);
    height = wh[1].toInt(&okH);
    const double scale = f.readLine().trimmed().toDouble(&okS);
    if (!okW || !okH || !okS || width < 1 || height < 1 || width > 65536 || height > 65536)
        return fail(QStringLiteral("bad header"));
    const qint64 bytes = qint64(width) * height * 4;
    const QByteArray data = f.read(bytes);
    if (data.size() != bytes)
        return fail(QStringLiteral("truncated data"));
    depth.resize(std::size_t(width) * std::size_t(height));
    const bool bigEndian = scale > 0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const char* p = data.constData() + (std::size_t(height - 1 - y) * std::size_t(width) + std::size_t(x)) * 4;
            unsigned char b[4];
            std::memcpy(b, p, 4);
            if (bigEndian) {
                std::swap(b[0], b[3]);
                std::swap(b[1], b[2]);
            }
            float v;
            std::memcpy(&v, b, 4);
            depth[std::size_t(y) * std::size_t(width) + std::size_t(x)] = v;
        }
    return true;
}

} // namespace polyiso::tool
