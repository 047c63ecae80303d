// The pre-scan of an OpenVDB file: every length OpenVDB would trust, checked against the file
// (vdbscan.h says why). It reads the bytes itself and includes no OpenVDB header.
#include "io/vdbscan.h"

#include "io/readers.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace polyiso::io {

namespace {

class VdbScanner {
public:
    VdbScanner(const std::string& path, std::int64_t size) : m_path(path), m_size(size), m_limit(size), m_in(path, std::ios::binary) {}

    /// Bytes in memory that reading each float or double grid builds (by name).
    const std::map<std::string, std::int64_t>& treeBytes() const { return m_treeBytes; }

    void check()
    {
        if (!m_in)
            fail(m_path, "cannot open the file");
        skip(8); // magic, checked by the caller
        const std::uint32_t version = u32();
        if (version < 222 || version > 1000)
            fail(m_path, "has OpenVDB file format version " + std::to_string(version) +
                             "; versions 222 and later (OpenVDB 2.0 and later) are supported");
        skip(8); // library major, minor
        const int hasOffsets = u8();
        skip(36); // UUID
        metaMap("file");
        if (!hasOffsets)
            fail(m_path, "is a streamed OpenVDB file without grid offsets, which is not supported (re-save it with "
                         "openvdb::io::File)");
        const std::int32_t grids = i32();
        if (grids < 0 || grids > 100000)
            bad("a grid count of " + std::to_string(grids));
        std::map<std::string, std::string> instances; // grid name -> parent name
        for (std::int32_t g = 0; g < grids; ++g) {
            std::string name = string("grid name", 4096);
            name = name.substr(0, name.find('\x1e')); // a duplicate name's unique suffix
            std::string type = string("grid type", 4096);
            const std::string parent = string("grid parent name", 4096);
            const std::int64_t gridPos = i64(), blockPos = i64(), endPos = i64();
            for (std::int64_t pos : {gridPos, blockPos, endPos})
                if (pos < 0 || pos > m_size)
                    bad("a grid offset of " + std::to_string(pos) + " outside the file");
            seek(gridPos);
            const std::uint32_t compression = u32();
            metaMap("grid");
            const std::string half = "_HalfFloat";
            const bool fromHalf = type.size() > half.size() && type.compare(type.size() - half.size(), half.size(), half) == 0;
            if (fromHalf)
                type.resize(type.size() - half.size());
            const int valueSize = type == "Tree_float_5_4_3" ? 4 : type == "Tree_double_5_4_3" ? 8 : 0;
            if (!parent.empty())
                instances[name] = parent;
            else if (valueSize > 0) {
                if (!(gridPos <= blockPos && blockPos <= endPos))
                    bad("grid offsets out of order");
                const std::int64_t bytes = walkTree(compression, fromHalf, valueSize, blockPos, endPos);
                std::int64_t& held = m_treeBytes[name];
                held = std::max(held, bytes);
            }
            m_limit = m_size;
            seek(endPos); // the next grid's descriptor follows this grid's data
        }
        for (const auto& [name, parent] : instances) // an instance reads its parent's tree
            if (m_treeBytes.count(parent))
                m_treeBytes[name] = std::max(m_treeBytes[name], m_treeBytes[parent]);
    }

private:
    [[noreturn]] void bad(const std::string& what) { fail(m_path, "is a corrupt OpenVDB file (" + what + ")"); }
    std::int64_t remaining() const { return m_limit - m_pos; }

    /// The transform: a registered map type and its fixed-size data (a frustum adds a second map).
    void transform()
    {
        const std::string type = string("transform map type", 256);
        if (type == "NonlinearFrustumMap") {
            skip(48 + 16); // box (2 Vec3d), taper, depth
            const std::string second = string("transform map type", 256);
            skip(mapBytes(second));
        } else {
            skip(mapBytes(type));
        }
    }
    std::int64_t mapBytes(const std::string& type)
    {
        if (type == "AffineMap" || type == "UnitaryMap")
            return 128; // Mat4d
        if (type == "ScaleMap" || type == "UniformScaleMap")
            return 5 * 24; // five Vec3d
        if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap")
            return 6 * 24;
        if (type == "TranslationMap")
            return 24;
        bad("an unknown transform map type \"" + type.substr(0, 64) + "\"");
    }

    struct Tree {
        std::uint32_t compression = 0;
        bool fromHalf = false;
        int valueSize = 4;
        std::int64_t internal5 = 0, internal4 = 0, leaves = 0, tiles = 0;
    };
    /// A node mask of `bytes` bytes; returns its number of bits set (and the positions, when asked).
    std::int64_t mask(std::size_t bytes, std::vector<unsigned char>* bits = nullptr)
    {
        std::vector<unsigned char> m(bytes);
        read(m.data(), bytes);
        std::int64_t on = 0;
        for (unsigned char b : m)
            on += std::bitset<8>(b).count();
        if (bits)
            *bits = std::move(m);
        return on;
    }
    /// io::readCompressedValues for `count` values of a node whose value mask has `active` bits
    /// set and whose masks have `maskBytes` bytes (the reading, not the seeking, branch).
    void compressedValues(const Tree& t, std::int64_t count, std::int64_t active, std::size_t maskBytes)
    {
        const auto metadata = std::int8_t(u8());
        if (metadata == 2 || metadata == 4 || metadata == 5) // one inactive value, at full size
            skip(t.valueSize);
        if (metadata == 5) // a second one
            skip(t.valueSize);
        if (metadata == 3 || metadata == 4 || metadata == 5) // the selection mask
            skip(std::int64_t(maskBytes));
        const bool maskCompressed = t.compression & 0x2; // COMPRESS_ACTIVE_MASK
        const std::int64_t n = (maskCompressed && metadata != 6) ? active : count;
        data(t, n * (t.fromHalf ? 2 : t.valueSize));
    }
    /// io::readData: blosc (0x4) or zip (0x1) chunks start with their compressed size (<= 0:
    /// stored, and OpenVDB copies that many bytes into the node's buffer, so it must be the size).
    void data(const Tree& t, std::int64_t bytes)
    {
        if (t.compression & 0x5) {
            const std::int64_t n = i64();
            if (n <= 0) {
                if (n != -bytes)
                    bad("a stored chunk of " + std::to_string(-n) + " bytes where " + std::to_string(bytes) + " are expected");
                skip(bytes);
            } else {
                skip(n);
            }
        } else {
            skip(bytes);
        }
    }
    /// Walks the tree of one float or double grid (after its metadata) and its leaf buffers
    /// (blockPos..endPos); returns the bytes OpenVDB will allocate for it.
    std::int64_t walkTree(std::uint32_t compression, bool fromHalf, int valueSize, std::int64_t blockPos, std::int64_t endPos)
    {
        Tree t;
        t.compression = compression;
        t.fromHalf = fromHalf;
        t.valueSize = valueSize;
        m_limit = blockPos; // the transform and the topology come before the buffers
        transform();
        skip(4);         // buffer count
        skip(valueSize); // background
        const std::uint32_t numTiles = u32(), numChildren = u32();
        if (std::int64_t(numTiles) * (12 + valueSize + 1) > remaining())
            bad(std::to_string(numTiles) + " root tiles beyond the end of the grid");
        skip(std::int64_t(numTiles) * (12 + valueSize + 1));
        t.tiles = numTiles;
        if (std::int64_t(numChildren) * (12 + 2 * 4096 + 1) > remaining())
            bad(std::to_string(numChildren) + " root children beyond the end of the grid");
        // Root children by origin (a std::map: sorted, a repeated origin replaces the earlier
        // node), each with the active-voxel counts of its leaves in reading order.
        std::map<std::array<std::int32_t, 3>, std::vector<std::int16_t>> children;
        std::vector<unsigned char> childMask5, childMask4;
        for (std::uint32_t c = 0; c < numChildren; ++c) {
            std::array<std::int32_t, 3> origin{};
            read(origin.data(), sizeof origin);
            std::vector<std::int16_t> leaves;
            ++t.internal5;
            mask(4096, &childMask5);
            compressedValues(t, 32768, mask(4096), 4096);
            for (int i = 0; i < 32768; ++i) {
                if (!(childMask5[std::size_t(i) >> 3] & (1u << (i & 7))))
                    continue;
                ++t.internal4;
                mask(512, &childMask4);
                compressedValues(t, 4096, mask(512), 512);
                for (int j = 0; j < 4096; ++j)
                    if (childMask4[std::size_t(j) >> 3] & (1u << (j & 7)))
                        leaves.push_back(std::int16_t(mask(64)));
            }
            t.leaves += std::int64_t(leaves.size());
            children[origin] = std::move(leaves);
        }
        // The leaf buffers: each leaf's value mask again (it must match the topology's, which
        // OpenVDB uses when it seeks over this copy) and its 512 values.
        m_limit = endPos;
        seek(blockPos);
        for (const auto& [origin, leaves] : children)
            for (const std::int16_t active : leaves) {
                if (mask(64) != active)
                    bad("a leaf value mask that differs from the topology's");
                compressedValues(t, 512, active, 64);
            }
        // What the tree holds: InternalNode<.., 5> and <.., 4> (a table of 8-byte unions and two
        // masks), leaves (512 values and a mask), root table entries; plus the largest temporary
        // array (an internal node's values while its topology is read).
        return t.internal5 * (32768 * 8 + 2 * 4096 + 64) + t.internal4 * (4096 * 8 + 2 * 512 + 64) +
               t.leaves * (512 * std::int64_t(valueSize) + 64 + 64) + (t.tiles + std::int64_t(children.size())) * 96 +
               (t.internal5 > 0 ? 32768 * std::int64_t(valueSize) : 0);
    }

    void read(void* p, std::size_t n)
    {
        m_in.read(static_cast<char*>(p), std::streamsize(n));
        if (std::size_t(m_in.gcount()) != n)
            bad("it ends early");
        m_pos += std::int64_t(n);
    }
    template <class T>
    T value()
    {
        T v;
        read(&v, sizeof v);
        return v;
    }
    std::uint8_t u8() { return value<std::uint8_t>(); }
    std::uint32_t u32() { return value<std::uint32_t>(); }
    std::int32_t i32() { return value<std::int32_t>(); }
    std::int64_t i64() { return value<std::int64_t>(); }
    void skip(std::int64_t n)
    {
        if (n < 0 || n > remaining())
            bad("a length of " + std::to_string(n) + " bytes beyond the end of the file");
        // Short skips through the stream's buffer: a seek drops the buffer, and a tree has a
        // few short fields per leaf.
        if (n <= (1 << 16)) {
            m_in.ignore(std::streamsize(n));
            if (m_in.gcount() != n)
                bad("it ends early");
            m_pos += n;
        } else {
            seek(m_pos + n);
        }
    }
    void seek(std::int64_t pos)
    {
        m_in.clear();
        m_in.seekg(pos);
        m_pos = pos;
    }
    /// A length-prefixed string; kept when shorter than `keep` bytes (else skipped, returned empty).
    std::string string(const char* what, std::uint32_t keep = 64)
    {
        const std::uint32_t n = u32();
        if (std::int64_t(n) > remaining())
            bad(std::string("a ") + what + " of " + std::to_string(n) + " bytes beyond the end of the file");
        std::string s(n < keep ? n : 0, '\0');
        if (n < keep)
            read(s.data(), n);
        else
            skip(n);
        return s;
    }
    /// Typed metadata reads its own size whatever the file declares; a mismatch would make
    /// OpenVDB read the following lengths from the wrong place.
    static int fixedSize(const std::string& type)
    {
        static const std::pair<const char*, int> sizes[] = {
            {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8}, {"vec2i", 8},  {"vec2s", 8},
            {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24}, {"vec4i", 16}, {"vec4s", 16}, {"vec4d", 32},
            {"mat4s", 64}, {"mat4d", 128}};
        for (const auto& p : sizes)
            if (type == p.first)
                return p.second;
        return -1;
    }
    void metaMap(const char* whose)
    {
        const std::int32_t count = i32();
        if (count < 0 || count > 100000)
            bad(std::string("a ") + whose + " metadata count of " + std::to_string(count));
        for (std::int32_t m = 0; m < count; ++m) {
            if (string("metadata name").empty())
                bad("an empty metadata name");
            const std::string type = string("metadata type");
            const std::uint32_t n = u32();
            if (std::int64_t(n) > remaining())
                bad("a metadata value of " + std::to_string(n) + " bytes beyond the end of the file");
            const int fixed = fixedSize(type);
            if (fixed >= 0 && std::int64_t(n) != fixed)
                bad("metadata of type " + type + " with " + std::to_string(n) + " bytes instead of " + std::to_string(fixed));
            if (type == "__delayedload")
                delayedLoad(n);
            else
                skip(n);
        }
    }
    /// io::DelayedLoadMetadata (the per-leaf masks and compressed sizes that io::File writes
    /// into every grid) reads its own counts from its value, whatever length the file declares:
    /// a leaf count, then a mask array of one byte per leaf and an array of 8-byte sizes, each
    /// raw or as a Blosc buffer (a zero length means raw; the sizes' length may be 2^32 - 1 for
    /// none; a Blosc buffer of under 128 bytes was padded to 128). OpenVDB allocates count entries before it reads them, so the count must be
    /// bounded and both arrays must lie inside the declared length.
    static constexpr std::int64_t kBloscPadBytes = 128; ///< compression::BLOSC_PAD_BYTES
    void delayedLoad(std::uint32_t n)
    {
        if (n == 0)
            return;
        const std::int64_t end = m_pos + n;
        const auto within = [&](std::int64_t bytes, const char* what) {
            if (bytes < 0 || m_pos + bytes > end)
                bad(std::string("delayed-load metadata whose ") + what + " runs past its " + std::to_string(n) + " bytes");
        };
        within(8, "header");
        const std::uint32_t count = u32();
        if (std::int64_t(count) > m_size)
            bad("delayed-load metadata for " + std::to_string(count) + " leaves, more than the file can hold");
        const auto array = [&](std::uint32_t bytes, int entrySize, const char* what) {
            if (bytes == 0) { // raw
                within(std::int64_t(count) * entrySize, what);
                skip(std::int64_t(count) * entrySize);
                return;
            }
            within(bytes, what);
            if (bytes < 16)
                bad(std::string("a Blosc ") + what + " of " + std::to_string(bytes) + " bytes, shorter than its header");
            unsigned char header[16];
            read(header, sizeof header);
            const auto word = [&](int at) {
                return std::uint32_t(header[at]) | std::uint32_t(header[at + 1]) << 8 | std::uint32_t(header[at + 2]) << 16 |
                       std::uint32_t(header[at + 3]) << 24;
            };
            // OpenVDB's bloscCompress pads an input of under 128 bytes with zeros to 128.
            const std::uint32_t uncompressed = word(4), compressed = word(12);
            const std::int64_t want = std::int64_t(count) * entrySize;
            if (!(uncompressed == want || (want < kBloscPadBytes && uncompressed == kBloscPadBytes)) || compressed > bytes)
                bad(std::string("a Blosc ") + what + " of " + std::to_string(uncompressed) + " bytes for " +
                    std::to_string(count) + " leaves");
            skip(bytes - 16);
        };
        array(u32(), 1, "mask array");
        within(4, "size array");
        const std::uint32_t sizes = u32();
        if (sizes != std::numeric_limits<std::uint32_t>::max())
            array(sizes, 8, "size array");
        skip(end - m_pos); // what a later OpenVDB may add; this one skips it
    }

    const std::string& m_path;
    std::int64_t m_size;
    std::int64_t m_limit; ///< reads end here (the file, or the part of one grid being walked)
    std::int64_t m_pos = 0; ///< the stream's position (tellg() costs a system call)
    std::ifstream m_in;
    std::map<std::string, std::int64_t> m_treeBytes;
};


} // namespace

VdbScan scanVdb(const std::string& path, std::int64_t size)
{
    VdbScanner scanner(path, size);
    scanner.check();
    return VdbScan{scanner.treeBytes()};
}

} // namespace polyiso::io
