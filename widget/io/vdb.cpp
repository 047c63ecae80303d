// OpenVDB (.vdb): any float or double grid, chosen by name (default: the first one). The active
// voxel bounding box becomes the domain; every voxel inside it that is not active takes the
// tree's value there (the background, or the signed outside/inside value of a level set). The
// grid's linear transform gives the world step of each index axis. This is the only
// translation unit of PolyIso's io library that includes OpenVDB (slow to compile).
#include "io/readers.h"

#include "core/parallel.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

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
