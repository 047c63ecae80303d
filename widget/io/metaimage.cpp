// MetaImage (.mhd header + data file, or .mha with the data after the header): ITK's MetaIO
// "Key = Value" text header. Debian has no stand-alone MetaIO library (it lives inside ITK and
// VTK), so the small header is parsed here; compressed data (zlib) is inflated with zlib.
// Supported keys: ObjectType, NDims, DimSize, ElementType, ElementSpacing (or ElementSize),
// Offset/Origin/Position, TransformMatrix/Rotation/Orientation (rows = axis directions, as ITK
// reads them), BinaryData, BinaryDataByteOrderMSB/ElementByteOrderMSB, CompressedData,
// CompressedDataSize, HeaderSize, ElementNumberOfChannels, ElementDataFile (LOCAL or one file
// name, which must be the last key).
#include "io/readers.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

namespace polyiso::io {

namespace {

std::string trim(const std::string& s)
{
    std::size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b])))
        ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])))
        --e;
    return s.substr(b, e - b);
}

std::vector<double> numbers(const std::string& path, const std::string& key, const std::string& value)
{
    std::vector<double> out;
    const char* p = value.c_str();
    while (*p) {
        while (*p && std::isspace(static_cast<unsigned char>(*p)))
            ++p;
        if (!*p)
            break;
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(p, &end);
        if (end == p || errno == ERANGE || !std::isfinite(x))
            fail(path, "MetaImage key " + key + " = \"" + value + "\" is not a list of finite numbers");
        out.push_back(x);
        p = end;
        if (out.size() > 64)
            fail(path, "MetaImage key " + key + " has too many values");
    }
    return out;
}

bool isTrue(const std::string& v)
{
    const std::string s = toLowerAscii(v);
    return s == "true" || s == "1" || s == "yes";
}

std::optional<ValueType> fromMetType(const std::string& t)
{
    static const std::map<std::string, ValueType> types = {
        {"MET_CHAR", ValueType::Int8},       {"MET_UCHAR", ValueType::UInt8},       {"MET_SHORT", ValueType::Int16},
        {"MET_USHORT", ValueType::UInt16},   {"MET_INT", ValueType::Int32},         {"MET_UINT", ValueType::UInt32},
        {"MET_LONG", ValueType::Int32},      {"MET_ULONG", ValueType::UInt32},      {"MET_LONG_LONG", ValueType::Int64},
        {"MET_ULONG_LONG", ValueType::UInt64}, {"MET_FLOAT", ValueType::Float32},   {"MET_DOUBLE", ValueType::Float64},
    };
    const auto it = types.find(t);
    if (it == types.end())
        return std::nullopt;
    return it->second;
}

std::string directoryOf(const std::string& path)
{
    const std::size_t slash = path.rfind('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

} // namespace

FileVolume readMetaImage(const std::string& path, const OpenOptions& opt)
{
    const std::int64_t size = fileSize(path);
    // The header is text; 64 KiB is far more than any real one.
    const std::int64_t headMax = std::min<std::int64_t>(size, 1 << 16);
    const auto head = readFileRange(path, 0, headMax);

    std::map<std::string, std::string> keys; // lower-case key -> value
    std::int64_t dataStart = -1;
    std::size_t pos = 0;
    bool sawDataFile = false;
    while (pos < head.size()) {
        std::size_t eol = pos;
        while (eol < head.size() && head[eol] != '\n')
            ++eol;
        if (eol == head.size() && std::int64_t(eol) == headMax && headMax < size)
            fail(path, "the MetaImage header is longer than 64 KiB or not text");
        const std::string line(reinterpret_cast<const char*>(head.data()) + pos, eol - pos);
        pos = eol + 1;
        const std::string t = trim(line);
        if (t.empty())
            continue;
        const std::size_t eq = t.find('=');
        bool binary = false;
        for (char c : t)
            binary = binary || (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r');
        if (eq == std::string::npos && binary)
            fail(path, "the MetaImage header ends (binary data follows) without an ElementDataFile key");
        if (eq == std::string::npos)
            fail(path, "is not a MetaImage header: line \"" + displayPath(t.substr(0, 60)) + "\" has no '='");
        const std::string key = toLowerAscii(trim(t.substr(0, eq)));
        const std::string value = trim(t.substr(eq + 1));
        if (key.empty())
            fail(path, "is not a MetaImage header: a line has no key");
        keys[key] = value;
        if (key == "elementdatafile") {
            sawDataFile = true;
            dataStart = std::int64_t(std::min(pos, head.size()));
            break;
        }
    }
    if (!keys.count("ndims") && !keys.count("objecttype"))
        fail(path, "is not a MetaImage header (no ObjectType or NDims key)");
    if (!sawDataFile)
        fail(path, "the MetaImage header has no ElementDataFile key");
    if (keys.count("objecttype") && toLowerAscii(keys["objecttype"]) != "image")
        fail(path, "has MetaImage ObjectType \"" + keys["objecttype"] + "\"; only Image can be opened");
    if (!keys.count("ndims"))
        fail(path, "the MetaImage header has no NDims key");
    const auto nd = numbers(path, "NDims", keys["ndims"]);
    if (nd.size() != 1 || nd[0] < 1 || nd[0] > 3 || nd[0] != std::floor(nd[0]))
        fail(path, "has MetaImage NDims = " + keys["ndims"] + "; 1, 2 or 3 are supported");
    const int ndims = int(nd[0]);
    if (!keys.count("dimsize"))
        fail(path, "the MetaImage header has no DimSize key");
    const auto ds = numbers(path, "DimSize", keys["dimsize"]);
    if (int(ds.size()) != ndims)
        fail(path, "MetaImage DimSize has " + std::to_string(ds.size()) + " values for NDims = " + std::to_string(ndims));
    std::int64_t dims[3] = {1, 1, 1};
    for (int a = 0; a < ndims; ++a) {
        if (ds[std::size_t(a)] != std::floor(ds[std::size_t(a)]))
            fail(path, "MetaImage DimSize must hold integers");
        dims[a] = ds[std::size_t(a)] > 1e15 ? std::int64_t(1e15) : ds[std::size_t(a)] < -1e15 ? -1 : std::int64_t(ds[std::size_t(a)]);
    }
    if (keys.count("elementnumberofchannels") && trim(keys["elementnumberofchannels"]) != "1")
        fail(path, "has " + keys["elementnumberofchannels"] + " channels per voxel; only scalar images can be opened");
    if (!keys.count("elementtype"))
        fail(path, "the MetaImage header has no ElementType key");
    const auto type = fromMetType(keys["elementtype"]);
    if (!type)
        fail(path, "has MetaImage ElementType \"" + keys["elementtype"] + "\"; supported are MET_CHAR, MET_UCHAR, MET_SHORT, MET_USHORT, "
                   "MET_INT, MET_UINT, MET_LONG, MET_ULONG, MET_LONG_LONG, MET_ULONG_LONG, MET_FLOAT, MET_DOUBLE");
    if (keys.count("binarydata") && !isTrue(keys["binarydata"]))
        fail(path, "has BinaryData = False (ASCII MetaImage data is not supported)");
    const int bpv = valueTypeSize(*type);
    const std::int64_t count = checkVolumeSize(path, dims, bpv, opt);
    const std::int64_t need = count * bpv;

    bool msb = false;
    for (const char* k : {"binarydatabyteordermsb", "elementbyteordermsb"})
        if (keys.count(k))
            msb = isTrue(keys[k]);
    const bool compressed = keys.count("compresseddata") && isTrue(keys["compresseddata"]);

    FileVolume v;
    v.format = compressed ? "MetaImage (compressed)" : "MetaImage";
    v.type = *type;
    v.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));

    // Geometry.
    glm::dvec3 spacing(1.0);
    for (const char* k : {"elementsize", "elementspacing"}) { // ElementSpacing wins when both are given
        if (!keys.count(k))
            continue;
        const auto s = numbers(path, k, keys[k]);
        if (int(s.size()) != ndims)
            fail(path, std::string("MetaImage ") + k + " has " + std::to_string(s.size()) + " values for NDims = " + std::to_string(ndims));
        for (int a = 0; a < ndims; ++a)
            spacing[a] = s[std::size_t(a)];
    }
    for (int a = 0; a < 3; ++a) {
        if (!(spacing[a] > 0)) {
            v.warnings.push_back("MetaImage spacing on axis " + std::to_string(a) + " is not positive; 1 assumed.");
            spacing[a] = 1.0;
        }
    }
    glm::dmat3 dir(1.0);
    for (const char* k : {"orientation", "rotation", "transformmatrix"}) {
        if (!keys.count(k))
            continue;
        const auto m = numbers(path, k, keys[k]);
        if (int(m.size()) != ndims * ndims)
            fail(path, std::string("MetaImage ") + k + " needs " + std::to_string(ndims * ndims) + " values");
        dir = glm::dmat3(1.0);
        for (int a = 0; a < ndims; ++a)
            for (int c = 0; c < ndims; ++c)
                dir[a][c] = m[std::size_t(a * ndims + c)]; // row a of the file = direction of axis a
    }
    for (int a = 0; a < 3; ++a)
        v.axes[a] = dir[a] * spacing[a];
    for (const char* k : {"position", "origin", "offset"}) {
        if (!keys.count(k))
            continue;
        const auto o = numbers(path, k, keys[k]);
        if (int(o.size()) != ndims)
            fail(path, std::string("MetaImage ") + k + " has " + std::to_string(o.size()) + " values for NDims = " + std::to_string(ndims));
        v.origin = glm::dvec3(0.0);
        for (int a = 0; a < ndims; ++a)
            v.origin[a] = o[std::size_t(a)];
    }

    // Data.
    const std::string dataFile = keys["elementdatafile"];
    std::string dataPath;
    std::int64_t offset = 0;
    if (toLowerAscii(dataFile) == "local") {
        dataPath = path;
        offset = dataStart;
    } else {
        if (toLowerAscii(dataFile) == "list" || dataFile.find('%') != std::string::npos || dataFile.find(' ') != std::string::npos)
            fail(path, "uses ElementDataFile = " + dataFile + "; only LOCAL or a single data file is supported");
        if (dataFile.empty())
            fail(path, "has an empty ElementDataFile");
        dataPath = dataFile[0] == '/' ? dataFile : directoryOf(path) + dataFile;
        if (keys.count("headersize")) {
            const auto hs = numbers(path, "HeaderSize", keys["headersize"]);
            if (hs.size() != 1 || hs[0] != std::floor(hs[0]) || hs[0] < -1 || hs[0] > 1e15)
                fail(path, "MetaImage HeaderSize must be an integer >= -1");
            offset = std::int64_t(hs[0]);
        }
    }
    std::int64_t dataSize = 0;
    try {
        dataSize = fileSize(dataPath);
    } catch (const InputError& e) {
        fail(path, std::string("its data file cannot be read (") + e.what() + ")");
    }
    std::vector<unsigned char> bytes;
    if (compressed) {
        std::int64_t csize = dataSize - offset;
        if (keys.count("compresseddatasize")) {
            const auto cs = numbers(path, "CompressedDataSize", keys["compresseddatasize"]);
            if (cs.size() != 1 || cs[0] < 1 || cs[0] != std::floor(cs[0]))
                fail(path, "MetaImage CompressedDataSize must be a positive integer");
            if (cs[0] > double(dataSize - offset))
                fail(path, "MetaImage CompressedDataSize is " + keys["compresseddatasize"] + " but only " +
                               std::to_string(dataSize - offset) + " bytes of data follow");
            csize = std::int64_t(cs[0]);
        }
        if (offset < 0 || offset >= dataSize || csize <= 0)
            fail(path, "has no compressed data after its header");
        if (csize > opt.memoryLimitBytes)
            fail(path, "the compressed data is larger than the memory limit");
        const auto packed = readFileRange(dataPath, offset, csize);
        bytes = inflateExactly(path, packed.data(), packed.size(), need);
    } else {
        if (offset == -1)
            offset = dataSize - need; // HeaderSize = -1: the data is at the end of the file
        if (offset < 0 || offset > dataSize || need > dataSize - offset) {
            std::ostringstream os;
            os << "the header claims " << dims[0] << "x" << dims[1] << "x" << dims[2] << " " << valueTypeName(*type) << " voxels (" << need
               << " bytes), but " << (dataPath == path ? std::string("the file") : displayPath(dataPath)) << " has only "
               << std::max<std::int64_t>(dataSize - std::max<std::int64_t>(offset, 0), 0) << " bytes of data";
            fail(path, os.str());
        }
        bytes = readFileRange(dataPath, offset, need);
    }
    v.values.resize(std::size_t(count));
    convertToFloat(bytes.data(), count, *type, msb != hostIsBigEndian(), v.values.data());
    return v;
}

} // namespace polyiso::io
