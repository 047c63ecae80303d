// OpenVDB (.vdb): any float or double grid, chosen by name (default: the first one). The active
// voxel bounding box becomes the domain; every voxel inside it that is not active takes the
// tree's value there (the background, or the signed outside/inside value of a level set). The
// grid's linear transform gives the world step of each index axis. This is the only
// translation unit of PolyIso's io library that includes OpenVDB (slow to compile).
#include "io/readers.h"

#include "core/parallel.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <fstream>
#include <mutex>
#include <sstream>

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

/// OpenVDB trusts the length fields of a file: a corrupt string or metadata length makes it
/// allocate and clear gigabytes before it notices (found by fuzz_vdb). This walks the header,
/// the file metadata, the grid descriptors and each grid's metadata of a current-format file
/// and checks every length against the file size first. Only the current layout (version >= 222,
/// grid offsets present, as openvdb::io::File writes it) is accepted.
class VdbScanner {
public:
    VdbScanner(const std::string& path, std::int64_t size) : m_path(path), m_size(size), m_in(path, std::ios::binary) {}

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
        for (std::int32_t g = 0; g < grids; ++g) {
            string("grid name");
            string("grid type");
            string("grid parent name");
            const std::int64_t gridPos = i64(), blockPos = i64(), endPos = i64();
            for (std::int64_t pos : {gridPos, blockPos, endPos})
                if (pos < 0 || pos > m_size)
                    bad("a grid offset of " + std::to_string(pos) + " outside the file");
            seek(gridPos);
            skip(4); // compression flags
            metaMap("grid");
            seek(endPos);
        }
    }

private:
    [[noreturn]] void bad(const std::string& what) { fail(m_path, "is a corrupt OpenVDB file (" + what + ")"); }
    std::int64_t remaining() { return m_size - std::int64_t(m_in.tellg()); }
    void read(void* p, std::size_t n)
    {
        m_in.read(static_cast<char*>(p), std::streamsize(n));
        if (std::size_t(m_in.gcount()) != n)
            bad("it ends early");
    }
    std::uint8_t u8()
    {
        std::uint8_t v;
        read(&v, 1);
        return v;
    }
    std::uint32_t u32()
    {
        std::uint32_t v;
        read(&v, 4);
        return v;
    }
    std::int32_t i32()
    {
        std::int32_t v;
        read(&v, 4);
        return v;
    }
    std::int64_t i64()
    {
        std::int64_t v;
        read(&v, 8);
        return v;
    }
    void skip(std::int64_t n)
    {
        if (n < 0 || n > remaining())
            bad("a length of " + std::to_string(n) + " bytes beyond the end of the file");
        m_in.seekg(n, std::ios::cur);
    }
    void seek(std::int64_t pos)
    {
        m_in.clear();
        m_in.seekg(pos);
    }
    std::string string(const char* what)
    {
        const std::uint32_t n = u32();
        if (std::int64_t(n) > remaining())
            bad(std::string("a ") + what + " of " + std::to_string(n) + " bytes beyond the end of the file");
        std::string s(n < 64 ? n : 0, '\0');
        if (n < 64)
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
            skip(n);
        }
    }

    const std::string& m_path;
    std::int64_t m_size;
    std::ifstream m_in;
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
    VdbScanner(path, size).check();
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

        // Check the stored statistics before the tree is read.
        const auto bmin = chosen->getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MIN);
        const auto bmax = chosen->getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MAX);
        if (bmin && bmax) {
            std::int64_t dims[3];
            bool empty = false;
            for (int a = 0; a < 3; ++a) {
                dims[a] = std::int64_t(bmax->value()[a]) - std::int64_t(bmin->value()[a]) + 1;
                empty = empty || dims[a] < 1; // an empty grid stores an inverted box
            }
            if (!empty)
                checkVolumeSize(path, dims, 0, opt, ("the metadata of grid \"" + v.vdbGrid + "\"").c_str());
        }
        if (const auto mem = chosen->getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_MEM_BYTES))
            if (mem->value() > opt.memoryLimitBytes)
                fail(path, "grid \"" + v.vdbGrid + "\" needs " + std::to_string(mem->value() / (1024 * 1024)) +
                               " MiB in memory, more than the memory limit");

        const openvdb::GridBase::Ptr base = file.readGrid(v.vdbGrid);
        file.close();
        const openvdb::CoordBBox bbox = base->evalActiveVoxelBoundingBox();
        if (bbox.empty())
            fail(path, "grid \"" + v.vdbGrid + "\" has no active voxels");
        const openvdb::Coord dim = bbox.dim();
        const std::int64_t dims[3] = {dim.x(), dim.y(), dim.z()};
        const std::int64_t count = checkVolumeSize(path, dims, 0, opt, ("the active box of grid \"" + v.vdbGrid + "\"").c_str());
        v.dims = glm::ivec3(dim.x(), dim.y(), dim.z());
        v.values.resize(std::size_t(count));
        if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(base))
            densify(*fg, bbox, v);
        else if (auto dg = openvdb::gridPtrCast<openvdb::DoubleGrid>(base))
            densify(*dg, bbox, v);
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
