// OpenVDB (.vdb): any float or double grid, chosen by name (default: the first one). The active
// voxel bounding box becomes the domain; every voxel inside it that is not active takes the
// tree's value there (the background, or the signed outside/inside value of a level set). The
// grid's linear transform gives the world step of each index axis. This is the only
// translation unit of PolyIso's io library that includes OpenVDB (slow to compile).
//
// The grid stays sparse: openInput returns a BlockVolume over the tree as read (float or
// double), which reads voxels through an accessor and knows, from a coarse table of 8^3 blocks
// of index space built at open, where no leaf node is (there one tile value covers the block).
// Only a tree with a non-finite value inside the box is densified, so that the NaN policy of
// every reader (replaceNonFinite) applies to it unchanged.
#include "io/readers.h"

#include "core/parallel.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

namespace polyiso::io {

namespace {

std::string className(openvdb::GridClass c)
{
    switch (c) {
    case openvdb::GRID_LEVEL_SET: return "level set";
    case openvdb::GRID_FOG_VOLUME: return "fog volume";
    case openvdb::GRID_STAGGERED: return "staggered";
    default: return "unknown";
    }
}

bool readableType(const openvdb::GridBase& g)
{
    return g.isType<openvdb::FloatGrid>() || g.isType<openvdb::DoubleGrid>();
}

template <class GridT>
void densify(const GridT& grid, const openvdb::CoordBBox& bbox, FileVolume& v)
{
    const openvdb::Coord lo = bbox.min();
    const glm::ivec3 d = v.dims;
    parallelFor(
        std::int64_t(d.z) * d.y,
        [&](std::int64_t b, std::int64_t e) {
            auto acc = grid.getConstAccessor();
            for (std::int64_t row = b; row < e; ++row) {
                const int j = int(row % d.y), k = int(row / d.y);
                float* out = v.values.data() + std::size_t(row) * std::size_t(d.x);
                for (int i = 0; i < d.x; ++i)
                    out[i] = float(acc.getValue(openvdb::Coord(lo.x() + i, lo.y() + j, lo.z() + k)));
            }
        },
        nullptr, "", 16);
}

/// Floor of c / 8 (leaf blocks of index space), also for negative coordinates.
inline int blockOf(int c) { return c >= 0 ? c / 8 : -((-c + 7) / 8); }

/// The tree of the chosen grid as read, with what the block volume precomputes at open over the
/// active box: the coarse table, the leaves that touch the box, the tile values (and the
/// background) with their voxel counts inside the box, and the exact value range.
template <class GridT>
struct VdbData {
    using TreeT = typename GridT::TreeType;
    using LeafT = typename TreeT::LeafNodeType;
    static_assert(LeafT::DIM == 8, "the coarse table assumes 8^3 leaf nodes");

    typename GridT::ConstPtr grid;
    openvdb::CoordBBox box;             ///< active voxel box (the domain)
    openvdb::Coord blockLo;             ///< first 8^3 block of the table (index space / 8)
    glm::ivec3 blockDims{0};            ///< table size in blocks
    std::vector<float> table;           ///< per block: its one value, or NaN where a leaf is
    std::vector<const LeafT*> leaves;   ///< leaves touching the box
    std::vector<std::pair<float, std::int64_t>> constants; ///< tile values and background: voxels in the box
    glm::dvec2 range{0.0};
    bool finite = true;                 ///< every voxel of the box is finite as a float

    std::size_t tableIndex(const openvdb::Coord& block) const
    {
        return std::size_t(block.x() - blockLo.x()) +
               std::size_t(blockDims.x) * (std::size_t(block.y() - blockLo.y()) + std::size_t(blockDims.y) * std::size_t(block.z() - blockLo.z()));
    }

    static std::int64_t tableBlocks(const openvdb::CoordBBox& b)
    {
        std::int64_t n = 1;
        for (int a = 0; a < 3; ++a)
            n *= std::int64_t(blockOf(b.max()[a])) - blockOf(b.min()[a]) + 1;
        return n;
    }

    /// Calls f(offset) for the voxels of `leaf` inside `clip` (a part of the leaf's box).
    template <class F>
    static void forVoxels(const openvdb::CoordBBox& clip, F&& f)
    {
        for (int x = clip.min().x(); x <= clip.max().x(); ++x)
            for (int y = clip.min().y(); y <= clip.max().y(); ++y)
                for (int z = clip.min().z(); z <= clip.max().z(); ++z)
                    f(LeafT::coordToOffset(openvdb::Coord(x, y, z)));
    }

    /// Builds the table and the statistics (one pass over the tiles, one over the leaves).
    void precompute()
    {
        const TreeT& tree = grid->tree();
        blockLo = openvdb::Coord(blockOf(box.min().x()), blockOf(box.min().y()), blockOf(box.min().z()));
        for (int a = 0; a < 3; ++a)
            blockDims[a] = blockOf(box.max()[a]) - blockLo[a] + 1;
        const float background = float(tree.background());
        table.assign(std::size_t(tableBlocks(box)), background);
        std::int64_t covered = 0;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        auto note = [&](float v) {
            if (!std::isfinite(v))
                finite = false;
            lo = std::min(lo, double(v));
            hi = std::max(hi, double(v));
        };
        // Tiles of the internal nodes and the root (inactive ones too): whole 8^3-aligned blocks.
        auto it = tree.cbeginValueAll();
        it.setMaxDepth(it.getLeafDepth() - 1);
        for (; it; ++it) {
            openvdb::CoordBBox clip = it.getBoundingBox();
            clip.intersect(box);
            if (clip.empty())
                continue;
            const float v = float(*it);
            const std::int64_t n = std::int64_t(clip.volume());
            constants.emplace_back(v, n);
            covered += n;
            note(v);
            for (int z = blockOf(clip.min().z()); z <= blockOf(clip.max().z()); ++z)
                for (int y = blockOf(clip.min().y()); y <= blockOf(clip.max().y()); ++y) {
                    float* row = table.data() + tableIndex(openvdb::Coord(blockOf(clip.min().x()), y, z));
                    std::fill(row, row + (blockOf(clip.max().x()) - blockOf(clip.min().x()) + 1), v);
                }
        }
        for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
            openvdb::CoordBBox clip = leaf->getNodeBoundingBox();
            clip.intersect(box);
            if (clip.empty())
                continue;
            const LeafT* l = leaf.getLeaf();
            leaves.push_back(l);
            table[tableIndex(openvdb::Coord(blockOf(l->origin().x()), blockOf(l->origin().y()), blockOf(l->origin().z())))] =
                std::numeric_limits<float>::quiet_NaN();
            covered += std::int64_t(clip.volume());
            forVoxels(clip, [&](openvdb::Index o) { note(float(l->getValue(o))); });
        }
        const std::int64_t rest = std::int64_t(box.volume()) - covered;
        if (rest > 0) {
            constants.emplace_back(background, rest);
            note(background);
        }
        range = lo <= hi ? glm::dvec2(lo, hi) : glm::dvec2(0.0);
    }
};

/// A BlockVolume over a VDB tree: world cell c is the voxel box.min() + map.fileVoxel(c).
template <class GridT>
class VdbBlockVolume final : public BlockVolume {
public:
    using Data = VdbData<GridT>;
    using LeafT = typename Data::LeafT;

    VdbBlockVolume(std::shared_ptr<const Data> data, const AxisMap& map, std::string description)
        : m_data(std::move(data)), m_map(map), m_grid(map.grid()), m_description(std::move(description))
    {
    }

    GridSpec grid() const override { return m_grid; }
    std::string description() const override { return m_description; }

    void readBlock(const glm::ivec3& lo, const glm::ivec3& hi, float* out) const override
    {
        auto acc = m_data->grid->getConstUnsafeAccessor(); // one per call: accessors cache, they are not thread-safe
        const int a0 = m_map.fileAxisOf[0];
        const int dir = m_map.flip[0] ? -1 : 1;
        const openvdb::Index stride = openvdb::Index(1) << (3 * (2 - a0)); // leaf offset step along index axis a0
        const int nx = hi.x - lo.x;
        for (int k = lo.z; k < hi.z; ++k)
            for (int j = lo.y; j < hi.y; ++j) {
                openvdb::Coord c = indexCoord(glm::ivec3(lo.x, j, k));
                for (int i = 0; i < nx;) {
                    // Voxels left in this 8^3 block along the run: one leaf, or one tile value.
                    const int pos = c[a0] & 7;
                    const int n = std::min(dir > 0 ? 8 - pos : pos + 1, nx - i);
                    if (const LeafT* leaf = acc.probeConstLeaf(c)) {
                        openvdb::Index o = LeafT::coordToOffset(c);
                        for (int t = 0; t < n; ++t, o = dir > 0 ? o + stride : o - stride)
                            out[i + t] = float(leaf->getValue(o));
                    } else {
                        std::fill(out + i, out + i + n, float(acc.getValue(c)));
                    }
                    i += n;
                    c[a0] += dir * n;
                }
                out += nx;
            }
    }

    std::optional<float> uniformValue(const glm::ivec3& lo, const glm::ivec3& hi) const override
    {
        const openvdb::Coord c0 = indexCoord(lo), c1 = indexCoord(hi - 1);
        openvdb::Coord b0, b1;
        for (int a = 0; a < 3; ++a) {
            b0[a] = blockOf(std::min(c0[a], c1[a]));
            b1[a] = blockOf(std::max(c0[a], c1[a]));
        }
        const Data& d = *m_data;
        const float v = d.table[d.tableIndex(b0)];
        if (std::isnan(v))
            return std::nullopt;
        for (int z = b0.z(); z <= b1.z(); ++z)
            for (int y = b0.y(); y <= b1.y(); ++y) {
                const float* row = d.table.data() + d.tableIndex(openvdb::Coord(b0.x(), y, z));
                for (int x = 0; x <= b1.x() - b0.x(); ++x)
                    if (!(row[x] == v)) // NaN (a leaf) compares unequal
                        return std::nullopt;
            }
        return v;
    }

    glm::dvec2 valueRange() const override { return m_data->range; }

    glm::ivec3 blockPhase() const override
    {
        // Along world axis r a leaf starts where the index coordinate is a multiple of 8, or,
        // for a flipped axis (index decreasing with the cell), one below a multiple of 8.
        glm::ivec3 phase(0);
        for (int r = 0; r < 3; ++r) {
            const int a = m_map.fileAxisOf[r];
            for (int c = 0; c < 8; ++c) {
                glm::ivec3 cell(0);
                cell[r] = c;
                if ((indexCoord(cell)[a] & 7) == (m_map.flip[r] ? 7 : 0)) {
                    phase[r] = c;
                    break;
                }
            }
        }
        return phase;
    }

    std::vector<std::int64_t> histogram(int bins) const override
    {
        // The same binning as core's histogram() over the float samples.
        std::vector<std::int64_t> h(std::size_t(std::max(bins, 1)), 0);
        const glm::dvec2 r = m_data->range;
        const double w = r.y - r.x;
        const int last = int(h.size()) - 1;
        auto bin = [&](float v) { return std::clamp(w > 0 ? int((double(v) - r.x) / w * double(h.size())) : 0, 0, last); };
        for (const auto& [v, n] : m_data->constants)
            h[std::size_t(bin(v))] += n;
        for (const LeafT* l : m_data->leaves) {
            openvdb::CoordBBox clip = l->getNodeBoundingBox();
            clip.intersect(m_data->box);
            Data::forVoxels(clip, [&](openvdb::Index o) { ++h[std::size_t(bin(float(l->getValue(o))))]; });
        }
        return h;
    }

private:
    /// Index-space coordinate of world cell c.
    openvdb::Coord indexCoord(const glm::ivec3& c) const
    {
        const glm::ivec3 f = m_map.fileVoxel(c);
        return m_data->box.min() + openvdb::Coord(f.x, f.y, f.z);
    }

    std::shared_ptr<const Data> m_data;
    AxisMap m_map;
    GridSpec m_grid;
    std::string m_description;
};

/// Keeps `base` sparse (FileVolume::blocks) unless a voxel of the box is not finite as a float;
/// then densifies it (the dense path replaces non-finite voxels). Checks the memory it holds.
template <class GridT>
void keepSparse(const std::string& path, const std::string& gridName, const typename GridT::ConstPtr& grid,
                const openvdb::CoordBBox& bbox, const OpenOptions& opt, FileVolume& v)
{
    const std::int64_t treeBytes = std::int64_t(grid->tree().memUsage());
    const std::int64_t tableBytes = VdbData<GridT>::tableBlocks(bbox) * std::int64_t(sizeof(float));
    const std::int64_t listBytes = std::int64_t(grid->tree().leafCount()) * std::int64_t(sizeof(void*));
    const std::int64_t held = treeBytes + tableBytes + listBytes;
    if (held > opt.memoryLimitBytes) {
        std::ostringstream os;
        os << "grid \"" << gridName << "\" needs " << held / (1024 * 1024) << " MiB in memory (tree " << treeBytes / (1024 * 1024)
           << " MiB, coarse table of its " << bbox.dim().x() << "x" << bbox.dim().y() << "x" << bbox.dim().z() << " active box "
           << tableBytes / (1024 * 1024) << " MiB), more than the memory limit of " << opt.memoryLimitBytes / (1024 * 1024) << " MiB";
        fail(path, os.str());
    }
    auto data = std::make_shared<VdbData<GridT>>();
    data->grid = grid;
    data->box = bbox;
    data->precompute();
    if (data->finite) {
        v.blocks = [data](const AxisMap& map, const std::string& description) -> std::shared_ptr<const BlockVolume> {
            return std::make_shared<const VdbBlockVolume<GridT>>(data, map, description);
        };
        return;
    }
    data.reset();
    const openvdb::Coord dim = bbox.dim();
    const std::int64_t dims[3] = {dim.x(), dim.y(), dim.z()};
    const std::int64_t count = checkVolumeSize(path, dims, 0, opt, ("the active box of grid \"" + gridName + "\"").c_str());
    v.values.resize(std::size_t(count));
    densify(*grid, bbox, v);
}

/// OpenVDB trusts the length fields of a file: a corrupt string or metadata length makes it
/// allocate and clear gigabytes before it notices, and it does not check for the end of the
/// stream while it reads a tree, so a child mask read past the end allocates thousands of nodes
/// (found by fuzz_vdb). This walks the header, the file metadata, the grid descriptors and each
/// grid's metadata of a current-format file and checks every length against the file size
/// first. Only the current layout (version >= 222, grid offsets present, as openvdb::io::File
/// writes it) is accepted. For every float and double grid it then walks the transform, the
/// tree topology and the leaf buffers the way OpenVDB 10 reads them (RootNode, InternalNode and
/// LeafNode readTopology/readBuffers, io::readCompressedValues, readData, bloscFromStream,
/// unzipFromStream): each must lie inside its grid's block of the file, every compressed chunk
/// inside the file and every uncompressed chunk of exactly the size OpenVDB will copy, and the
/// memory the tree will take (nodes, leaf buffers) is summed up, so that readVdb refuses a grid
/// over the memory limit before OpenVDB allocates any of it.
class VdbScanner {
public:
    VdbScanner(const std::string& path, std::int64_t size) : m_path(path), m_size(size), m_limit(size), m_in(path, std::ios::binary) {}

    /// Bytes in memory that reading grid `name` builds (tree nodes and leaf buffers, and the
    /// largest temporary value array); -1 when check() did not walk such a grid.
    std::int64_t treeBytes(const std::string& name) const
    {
        const auto it = m_treeBytes.find(name);
        return it == m_treeBytes.end() ? -1 : it->second;
    }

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
    /// none). OpenVDB allocates count entries before it reads them, so the count must be
    /// bounded and both arrays must lie inside the declared length.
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
            const std::uint32_t uncompressed = word(4), compressed = word(12);
            if (std::int64_t(uncompressed) != std::int64_t(count) * entrySize || compressed > bytes)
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

FileVolume readVdb(const std::string& path, const OpenOptions& opt)
{
    const std::int64_t size = fileSize(path);
    {
        const auto head = readFileRange(path, 0, std::min<std::int64_t>(size, 8));
        std::int32_t magic = 0;
        if (head.size() == 8)
            std::memcpy(&magic, head.data(), 4);
        if (magic != openvdb::OPENVDB_MAGIC)
            fail(path, "is not an OpenVDB file (wrong magic number)");
    }
    VdbScanner scan(path, size);
    scan.check();
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });

    FileVolume v;
    v.format = "OpenVDB";
    try {
        openvdb::io::File file(path);
        file.open(false);
        const openvdb::GridPtrVecPtr all = file.readAllGridMetadata();
        openvdb::GridBase::ConstPtr chosen;
        std::ostringstream names;
        for (const auto& g : *all) {
            VdbGridEntry e;
            e.name = g->getName();
            e.type = g->type();
            e.gridClass = className(g->getGridClass());
            e.readable = readableType(*g);
            v.vdbGrids.push_back(e);
            names << (names.tellp() > 0 ? ", " : "") << "\"" << e.name << "\" (" << e.type << ")";
            if (!chosen && e.readable && (opt.vdbGrid.empty() || opt.vdbGrid == e.name))
                chosen = g;
        }
        if (!chosen) {
            if (all->empty())
                fail(path, "the OpenVDB file holds no grids");
            if (opt.vdbGrid.empty())
                fail(path, "the OpenVDB file holds no float or double grid; its grids are " + names.str());
            fail(path, "the OpenVDB file has no float or double grid named \"" + opt.vdbGrid + "\"; its grids are " + names.str());
        }
        v.vdbGrid = chosen->getName();
        v.type = chosen->isType<openvdb::FloatGrid>() ? ValueType::Float32 : ValueType::Float64;

        // Check the stored statistics before the tree is read: the box's axes, and the tree's
        // memory plus the coarse table over the box (the box itself is never held).
        const auto bmin = chosen->getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MIN);
        const auto bmax = chosen->getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MAX);
        std::int64_t tableBytes = 0;
        if (bmin && bmax) {
            std::int64_t dims[3];
            bool empty = false;
            for (int a = 0; a < 3; ++a) {
                dims[a] = std::int64_t(bmax->value()[a]) - std::int64_t(bmin->value()[a]) + 1;
                empty = empty || dims[a] < 1; // an empty grid stores an inverted box
            }
            if (!empty) {
                checkVolumeAxes(path, dims, ("the metadata of grid \"" + v.vdbGrid + "\"").c_str());
                tableBytes = 4;
                for (int a = 0; a < 3; ++a)
                    tableBytes *= std::int64_t(blockOf(bmax->value()[a])) - blockOf(bmin->value()[a]) + 1;
            }
        }
        // The tree as the scan walked it: OpenVDB allocates this much while it reads the grid.
        const std::int64_t tree = scan.treeBytes(v.vdbGrid);
        if (tree < 0)
            fail(path, "grid \"" + v.vdbGrid + "\" was not found by the file scan");
        if (tree > opt.memoryLimitBytes - tableBytes)
            fail(path, "grid \"" + v.vdbGrid + "\" needs " + std::to_string((tree + tableBytes) / (1024 * 1024)) +
                           " MiB in memory (tree and coarse table), more than the memory limit of " +
                           std::to_string(opt.memoryLimitBytes / (1024 * 1024)) + " MiB");
        if (const auto mem = chosen->getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_MEM_BYTES))
            if (mem->value() > opt.memoryLimitBytes - tableBytes)
                fail(path, "grid \"" + v.vdbGrid + "\" needs " + std::to_string((mem->value() + tableBytes) / (1024 * 1024)) +
                               " MiB in memory (tree and coarse table), more than the memory limit of " +
                               std::to_string(opt.memoryLimitBytes / (1024 * 1024)) + " MiB");

        const openvdb::GridBase::Ptr base = file.readGrid(v.vdbGrid);
        file.close();
        const openvdb::CoordBBox bbox = base->evalActiveVoxelBoundingBox();
        if (bbox.empty())
            fail(path, "grid \"" + v.vdbGrid + "\" has no active voxels");
        // Index coordinates near the 32-bit limits overflow Coord arithmetic (the box's size,
        // one past its corner); no real grid comes near them.
        constexpr std::int32_t kIndexLimit = 1 << 30;
        for (int a = 0; a < 3; ++a)
            if (bbox.min()[a] < -kIndexLimit || bbox.max()[a] > kIndexLimit)
                fail(path, "grid \"" + v.vdbGrid + "\" has active voxels at index coordinates beyond +-2^30");
        const openvdb::Coord dim = bbox.dim();
        const std::int64_t dims[3] = {dim.x(), dim.y(), dim.z()};
        checkVolumeAxes(path, dims, ("the active box of grid \"" + v.vdbGrid + "\"").c_str());
        v.dims = glm::ivec3(dim.x(), dim.y(), dim.z());
        if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(base))
            keepSparse<openvdb::FloatGrid>(path, v.vdbGrid, fg, bbox, opt, v);
        else if (auto dg = openvdb::gridPtrCast<openvdb::DoubleGrid>(base))
            keepSparse<openvdb::DoubleGrid>(path, v.vdbGrid, dg, bbox, opt, v);
        else
            fail(path, "grid \"" + v.vdbGrid + "\" is not a float or double grid");

        const openvdb::math::Transform& xf = base->transform();
        if (!xf.isLinear())
            v.warnings.push_back("Grid \"" + v.vdbGrid + "\" has a non-linear (frustum) transform; a uniform voxel size was used.");
        const openvdb::Vec3d o = xf.indexToWorld(bbox.min());
        v.origin = glm::dvec3(o.x(), o.y(), o.z());
        for (int a = 0; a < 3; ++a) {
            openvdb::Coord step = bbox.min();
            step[a] += 1;
            const openvdb::Vec3d p = xf.isLinear() ? xf.indexToWorld(step) - o : openvdb::Vec3d(0.0);
            glm::dvec3 col(p.x(), p.y(), p.z());
            if (!xf.isLinear()) {
                col = glm::dvec3(0.0);
                col[a] = xf.voxelSize()[a];
            }
            v.axes[a] = col;
        }
        if (base->getGridClass() == openvdb::GRID_LEVEL_SET)
            v.isoHint = 0.0;
    } catch (const InputError&) {
        throw;
    } catch (const openvdb::Exception& e) {
        fail(path, std::string("cannot read the OpenVDB file: ") + e.what());
    } catch (const std::bad_alloc&) {
        fail(path, "cannot read the OpenVDB file: out of memory (the file is corrupt or too large)");
    } catch (const std::exception& e) {
        fail(path, std::string("cannot read the OpenVDB file: ") + e.what());
    }
    return v;
}

} // namespace polyiso::io
