// A small strict reader for PLY point clouds (ascii, binary_little_endian, binary_big_endian).
// Debian 12 ships no maintained C/C++ PLY library, so this one is ours; it is fuzzed by the
// tests. It reads the "vertex" element and skips every other element (faces, lists included).
// Header and data are checked against each other before anything is allocated: a header that
// promises more than the file holds is an error, not a crash or a huge allocation.
#pragma once

#include "scattered/pointset.h"

#include <cstdint>
#include <string>
#include <vector>

namespace polyiso {

struct PlyHeader {
    enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };
    enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
    struct Property {
        std::string name;
        Type type = Type::Float32;
        bool isList = false;
        Type countType = Type::UInt8; ///< lists only
    };
    struct Element {
        std::string name;
        std::int64_t count = 0;
        std::vector<Property> properties;
    };
    Format format = Format::Ascii;
    std::vector<Element> elements;
    std::size_t dataOffset = 0; ///< byte offset of the first byte after "end_header\n"
};

/// Parses and checks the header. Throws InputError naming `source` and the header line.
PlyHeader parsePlyHeader(const std::string& bytes, const std::string& source);

/// Reads the vertex element: x, y, z (required); nx, ny, nz give an oriented point set;
/// otherwise a scalar property gives values: `valueName` if given, else one named
/// value/scalar/f/v/density/intensity/quality, else the only property that is not x/y/z or a
/// colour. With both normals and a scalar, normals win unless `valueName` is given.
PointSet parsePly(const std::string& bytes, const std::string& source, const std::string& valueName = {});
PointSet readPly(const std::string& path, const std::string& valueName = {});

/// Writes a point set as PLY (for tests and tools): positions plus normals or a "value" float.
std::string writePly(const PointSet& set, PlyHeader::Format format);

/// Reads a whole file into memory; throws InputError naming the file if it cannot be read.
std::string readWholeFile(const std::string& path);

} // namespace polyiso
