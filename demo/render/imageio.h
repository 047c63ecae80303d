// Small image writers for polyiso-render: PNG (through QImage) and 1-channel PFM depth maps.
#pragma once

#include <QString>

#include <cstdint>
#include <vector>

namespace polyiso::tool {

/// Writes RGBA8 pixels (row 0 = top) as PNG. Returns false and sets *error on failure.
bool writePng(const QString& path, int width, int height, const std::vector<std::uint8_t>& rgba, QString* error);
/// Writes a 1-channel little-endian PFM ("Pf"); `depth` has row 0 = top (PFM stores bottom-up).
bool writePfm(const QString& path, int width, int height, const std::vector<float>& depth, QString* error);
/// Reads a 1-channel PFM written by writePfm (either endianness); row 0 = top.
bool readPfm(const QString& path, int& width, int& height, std::vector<float>& depth, QString* error);

} // namespace polyiso::tool
