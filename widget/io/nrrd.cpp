// NRRD (.nrrd, detached .nhdr) through Teem: raw, gzip, bzip2 and ascii encodings, either
// endianness, byte/line skip, space directions / space origin or per-axis spacings.
// Teem keeps its error messages in a global (biff), so all Teem calls are serialised.
#include "io/readers.h"

#include <teem/nrrd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>

namespace polyiso::io {

namespace {

std::mutex& teemMutex()
{
    static std::mutex m;
    return m;
}

struct NrrdHandle {
    Nrrd* nrrd = nrrdNew();
    NrrdIoState* nio = nrrdIoStateNew();
    ~NrrdHandle()
    {
        nrrdNuke(nrrd);
        nrrdIoStateNix(nio);
    }
};

std::string teemError()
{
    char* err = biffGetDone(NRRD);
    std::string s = err ? err : "unknown Teem error";
    std::free(err);
    // Teem's message is a chain "[nrrd] func: text" from the outermost call to the innermost;
    // the innermost names the actual problem.
    const std::size_t last = s.rfind("[nrrd] ");
    if (last != std::string::npos)
        s = s.substr(last + 7);
    const std::size_t colon = s.find(": ");
    if (colon != std::string::npos && s.find(' ') > colon)
        s = s.substr(colon + 2);
    for (char& c : s)
        if (c == '\n')
            c = ' ';
    while (!s.empty() && (s.back() == ' ' || s.back() == '\n'))
        s.pop_back();
    return s.empty() ? "unknown Teem error" : s;
}

std::optional<ValueType> fromTeemType(int t)
{
    switch (t) {
    case nrrdTypeChar: return ValueType::Int8;
    case nrrdTypeUChar: return ValueType::UInt8;
    case nrrdTypeShort: return ValueType::Int16;
    case nrrdTypeUShort: return ValueType::UInt16;
    case nrrdTypeInt: return ValueType::Int32;
    case nrrdTypeUInt: return ValueType::UInt32;
    case nrrdTypeLLong: return ValueType::Int64;
    case nrrdTypeULLong: return ValueType::UInt64;
    case nrrdTypeFloat: return ValueType::Float32;
    case nrrdTypeDouble: return ValueType::Float64;
    default: return std::nullopt;
    }
}

std::string dataFilePath(const NrrdIoState* nio, const char* name)
{
    if (name[0] == '/' || !nio->path || !nio->path[0])
        return name;
    return std::string(nio->path) + "/" + name;
}

/// The spatial axes of the nrrd: at most three axes, after dropping size-1 axes that are not
/// spatial. Fails for vector/tensor/time data.
std::vector<unsigned> spatialAxes(const std::string& path, const Nrrd* n)
{
    std::vector<unsigned> axes;
    std::ostringstream sizes;
    for (unsigned a = 0; a < n->dim; ++a) {
        sizes << (a ? " " : "") << n->axis[a].size;
        const bool spatial = n->spaceDim > 0 ? !std::isnan(n->axis[a].spaceDirection[0]) : true;
        if (spatial || n->axis[a].size != 1)
            axes.push_back(a);
    }
    if (axes.size() > 3) {
        // Without space information, drop trailing size-1 axes first.
        std::vector<unsigned> big;
        for (unsigned a : axes)
            if (n->axis[a].size != 1)
                big.push_back(a);
        if (big.size() <= 3)
            axes = big;
    }
    if (axes.size() > 3)
        fail(path, "is a " + std::to_string(n->dim) + "-dimensional NRRD (sizes " + sizes.str() +
                       "); only scalar volumes of up to 3 axes can be opened");
    for (unsigned a : axes)
        if (n->spaceDim > 0 && std::isnan(n->axis[a].spaceDirection[0]) && n->axis[a].size != 1)
            fail(path, "axis " + std::to_string(a) + " (size " + std::to_string(n->axis[a].size) +
                           ") is not a spatial axis (its space direction is \"none\"); only scalar volumes can be opened");
    return axes;
}

} // namespace

FileVolume readNrrd(const std::string& path, const OpenOptions& opt)
{
    // Check the magic ourselves: nrrdLoad also reads PNG, PNM, VTK and plain text tables.
    {
        const std::int64_t size = fileSize(path);
        const auto head = readFileRange(path, 0, std::min<std::int64_t>(size, 8));
        if (head.size() < 7 || std::memcmp(head.data(), "NRRD000", 7) != 0)
            fail(path, "is not a NRRD file (it does not start with \"NRRD000\")");
    }

    std::lock_guard<std::mutex> lock(teemMutex());
    nrrdStateVerboseIO = 0;

    // Pass 1: header only (no allocation), so that the claims can be checked first.
    NrrdHandle h;
    nrrdIoStateSet(h.nio, nrrdIoStateSkipData, AIR_TRUE);
    if (nrrdLoad(h.nrrd, path.c_str(), h.nio))
        fail(path, "is not a readable NRRD file (Teem: " + teemError() + ")");
    const Nrrd* n = h.nrrd;
    const auto type = fromTeemType(n->type);
    if (!type)
        fail(path, std::string("has NRRD value type \"") + airEnumStr(nrrdType, n->type) +
                       "\"; supported are int8/uint8/int16/uint16/int32/uint32/int64/uint64/float/double");
    if (n->spaceDim > 3)
        fail(path, "has a " + std::to_string(n->spaceDim) + "-dimensional space; at most 3 are supported");
    const std::vector<unsigned> axes = spatialAxes(path, n);
    std::int64_t dims[3] = {1, 1, 1};
    for (std::size_t a = 0; a < axes.size(); ++a) {
        const size_t s = n->axis[axes[a]].size;
        dims[a] = s > size_t(1) << 40 ? std::int64_t(1) << 40 : std::int64_t(s);
    }
    // Sizes of the non-spatial axes (all 1 here) do not change the voxel count.
    const int bpv = valueTypeSize(*type);
    const std::int64_t count = checkVolumeSize(path, dims, bpv, opt);

    if (h.nio->encoding == nrrdEncodingRaw && !h.nio->dataFNFormat) {
        // Header against file size, before the data is allocated.
        const std::int64_t need = count * bpv;
        std::int64_t have = 0;
        std::string where;
        const unsigned nfiles = h.nio->dataFNArr ? h.nio->dataFNArr->len : 0;
        if (nfiles == 0) {
            have = fileSize(path);
            where = "the file has";
        } else {
            for (unsigned f = 0; f < nfiles; ++f)
                have += fileSize(dataFilePath(h.nio, h.nio->dataFN[f]));
            where = nfiles == 1 ? "its data file " + displayPath(h.nio->dataFN[0]) + " has" : "its data files have";
        }
        const std::int64_t skip = h.nio->byteSkip > 0 ? std::int64_t(h.nio->byteSkip) : 0;
        if (have < need + skip) {
            std::ostringstream os;
            os << "the header claims " << dims[0] << "x" << dims[1] << "x" << dims[2] << " " << valueTypeName(*type) << " voxels ("
               << need << " bytes";
            if (skip)
                os << " after a byte skip of " << skip;
            os << "), but " << where << " only " << have << " bytes";
            fail(path, os.str());
        }
    }

    // Pass 2: the data. Teem converts the endianness to the host's.
    NrrdHandle d;
    if (nrrdLoad(d.nrrd, path.c_str(), d.nio))
        fail(path, "cannot read the NRRD data (Teem: " + teemError() + ")");
    if (!d.nrrd->data || nrrdElementNumber(d.nrrd) != size_t(count) || d.nrrd->type != n->type)
        fail(path, "the NRRD data read does not match its header");

    FileVolume v;
    std::string encoding = d.nio->encoding->name;
    for (char& c : encoding)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    v.format = "NRRD (" + encoding + ")";
    v.type = *type;
    v.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));
    v.values.resize(std::size_t(count));
    convertToFloat(static_cast<const unsigned char*>(d.nrrd->data), count, *type, false, v.values.data());

    // Geometry: space directions + space origin, else spacings (+ axis mins), else unit spacing.
    v.axes = glm::dmat3(1.0);
    v.origin = glm::dvec3(0.0);
    if (n->spaceDim > 0) {
        for (std::size_t a = 0; a < axes.size(); ++a) {
            glm::dvec3 dir(0.0);
            for (unsigned c = 0; c < n->spaceDim; ++c)
                dir[int(c)] = n->axis[axes[a]].spaceDirection[c];
            v.axes[int(a)] = dir;
        }
        // Axes beyond the space's dimension (a 2-D image in a 2-D space): unit step on the next world axis.
        for (std::size_t a = axes.size(); a < 3; ++a) {
            glm::dvec3 dir(0.0);
            dir[int(a)] = 1.0;
            v.axes[int(a)] = dir;
        }
        for (unsigned c = 0; c < n->spaceDim; ++c)
            if (std::isfinite(n->spaceOrigin[c]))
                v.origin[int(c)] = n->spaceOrigin[c];
        if (n->space != nrrdSpaceUnknown)
            v.warnings.push_back(std::string("World coordinates are in the file's space \"") + airEnumStr(nrrdSpace, n->space) +
                                 "\" (no conversion applied).");
    } else {
        for (std::size_t a = 0; a < axes.size(); ++a) {
            const NrrdAxisInfo& ax = n->axis[axes[a]];
            double s = ax.spacing;
            if (!std::isfinite(s) || s == 0.0) {
                if (std::isfinite(ax.min) && std::isfinite(ax.max) && ax.size > 1 && ax.max != ax.min)
                    s = (ax.max - ax.min) / double(ax.center == nrrdCenterCell ? ax.size : ax.size - 1);
                else
                    s = 1.0;
            }
            glm::dvec3 dir(0.0);
            dir[int(a)] = s;
            v.axes[int(a)] = dir;
            if (std::isfinite(ax.min))
                v.origin[int(a)] = ax.min + (ax.center == nrrdCenterCell ? 0.5 * s : 0.0);
        }
    }
    return v;
}

} // namespace polyiso::io
