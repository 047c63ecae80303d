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
#include "io/vdbscan.h"

#include "core/parallel.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <cmath>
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
    const VdbScan scan = scanVdb(path, size);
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
        const std::int64_t tree = scan.treeBytesOf(v.vdbGrid);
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
