// Shared reader helpers: messages, size checks, byte conversion, raw volumes.
#include "io/readers.h"

#include "core/parallel.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <sys/stat.h>

namespace polyiso {

const char* valueTypeName(ValueType t)
{
    switch (t) {
    case ValueType::Int8: return "int8";
    case ValueType::UInt8: return "uint8";
    case ValueType::Int16: return "int16";
    case ValueType::UInt16: return "uint16";
    case ValueType::Int32: return "int32";
    case ValueType::UInt32: return "uint32";
    case ValueType::Int64: return "int64";
    case ValueType::UInt64: return "uint64";
    case ValueType::Float32: return "float";
    case ValueType::Float64: return "double";
    }
    return "unknown";
}

int valueTypeSize(ValueType t)
{
    switch (t) {
    case ValueType::Int8:
    case ValueType::UInt8: return 1;
    case ValueType::Int16:
    case ValueType::UInt16: return 2;
    case ValueType::Int32:
    case ValueType::UInt32:
    case ValueType::Float32: return 4;
    case ValueType::Int64:
    case ValueType::UInt64:
    case ValueType::Float64: return 8;
    }
    return 1;
}

namespace {

std::vector<std::string> split(const std::string& s, char sep)
{
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

bool parseDouble(const std::string& s, double& v)
{
    if (s.empty())
        return false;
    char* end = nullptr;
    errno = 0;
    v = std::strtod(s.c_str(), &end);
    return errno == 0 && end == s.c_str() + s.size() && std::isfinite(v);
}

bool parseInt64(const std::string& s, std::int64_t& v)
{
    if (s.empty())
        return false;
    char* end = nullptr;
    errno = 0;
    const long long x = std::strtoll(s.c_str(), &end, 10);
    v = x;
    return errno == 0 && end == s.c_str() + s.size();
}

bool parseTriple(const std::string& s, glm::dvec3& v)
{
    const auto parts = split(s, ',');
    if (parts.size() != 3)
        return false;
    for (int a = 0; a < 3; ++a)
        if (!parseDouble(parts[std::size_t(a)], v[a]))
            return false;
    return true;
}

} // namespace

RawLayout parseRawLayout(const std::string& text)
{
    const auto fields = split(text, ':');
    auto bad = [&](const std::string& why) -> InputError {
        return InputError("raw layout \"" + text + "\": " + why +
                          " (expected NXxNYxNZ:TYPE[:le|:be][:spacing=SX,SY,SZ][:origin=OX,OY,OZ][:offset=BYTES])");
    };
    if (fields.size() < 2)
        throw bad("needs at least dimensions and a value type");
    RawLayout l;
    const auto dims = split(toLowerAscii(fields[0]), 'x');
    if (dims.size() != 3)
        throw bad("dimensions must be three numbers separated by 'x'");
    for (int a = 0; a < 3; ++a) {
        std::int64_t d = 0;
        if (!parseInt64(dims[std::size_t(a)], d) || d < 1 || d > kMaxCellsPerAxis)
            throw bad("dimension \"" + dims[std::size_t(a)] + "\" is not an integer in [1, " +
                      std::to_string(kMaxCellsPerAxis) + "]");
        l.dims[a] = int(d);
    }
    const auto t = io::valueTypeFromName(fields[1]);
    if (!t)
        throw bad("unknown value type \"" + fields[1] + "\"");
    l.type = *t;
    for (std::size_t f = 2; f < fields.size(); ++f) {
        const std::string item = toLowerAscii(fields[f]);
        if (item == "le" || item == "little") {
            l.bigEndian = false;
        } else if (item == "be" || item == "big") {
            l.bigEndian = true;
        } else if (item.rfind("spacing=", 0) == 0) {
            if (!parseTriple(item.substr(8), l.spacing) || !(l.spacing.x > 0 && l.spacing.y > 0 && l.spacing.z > 0))
                throw bad("spacing must be three positive numbers");
        } else if (item.rfind("origin=", 0) == 0) {
            if (!parseTriple(item.substr(7), l.origin))
                throw bad("origin must be three numbers");
        } else if (item.rfind("offset=", 0) == 0) {
            if (!parseInt64(item.substr(7), l.byteOffset) || l.byteOffset < 0)
                throw bad("offset must be a non-negative integer");
        } else {
            throw bad("unknown field \"" + fields[f] + "\"");
        }
    }
    return l;
}

namespace io {

std::string displayPath(const std::string& path)
{
    std::string out;
    const auto* s = reinterpret_cast<const unsigned char*>(path.data());
    const std::size_t n = path.size();
    std::size_t i = 0;
    auto hex = [&](unsigned char c) {
        static const char* digits = "0123456789ABCDEF";
        out += "\\x";
        out += digits[c >> 4];
        out += digits[c & 15];
    };
    while (i < n) {
        const unsigned char c = s[i];
        int len = 0;
        if (c < 0x80)
            len = 1;
        else if (c >= 0xC2 && c <= 0xDF)
            len = 2;
        else if (c >= 0xE0 && c <= 0xEF)
            len = 3;
        else if (c >= 0xF0 && c <= 0xF4)
            len = 4;
        bool ok = len > 0 && i + std::size_t(len) <= n;
        for (int k = 1; ok && k < len; ++k)
            ok = (s[i + std::size_t(k)] & 0xC0) == 0x80;
        if (ok && len == 3) {
            const unsigned cp = ((c & 0x0Fu) << 12) | ((s[i + 1] & 0x3Fu) << 6);
            ok = cp >= 0x800 && !(cp >= 0xD800 && cp <= 0xDFFF);
        }
        if (ok && len == 4) {
            const unsigned cp = ((c & 0x07u) << 18) | ((s[i + 1] & 0x3Fu) << 12);
            ok = cp >= 0x10000 && cp <= 0x10FFFF;
        }
        if (ok && len == 1 && c < 0x20) {
            hex(c); // control characters are escaped too
            ++i;
            continue;
        }
        if (ok) {
            out.append(path, i, std::size_t(len));
            i += std::size_t(len);
        } else {
            hex(c);
            ++i;
        }
    }
    return out;
}

void fail(const std::string& path, const std::string& problem)
{
    throw InputError(displayPath(path) + ": " + problem);
}

std::int64_t checkVolumeAxes(const std::string& path, const std::int64_t dims[3], const char* claimant)
{
    std::ostringstream claim;
    claim << dims[0] << "x" << dims[1] << "x" << dims[2];
    for (int a = 0; a < 3; ++a) {
        if (dims[a] < 1)
            fail(path, std::string(claimant) + " claims " + claim.str() + " voxels; every dimension must be at least 1");
        if (dims[a] > kMaxCellsPerAxis)
            fail(path, std::string(claimant) + " claims " + claim.str() + " voxels; PolyIso accepts at most " +
                           std::to_string(kMaxCellsPerAxis) + " voxels per axis");
    }
    return dims[0] * dims[1] * dims[2]; // <= 4096^3: no overflow
}

std::int64_t checkVolumeSize(const std::string& path, const std::int64_t dims[3], int bytesPerVoxel,
                             const OpenOptions& opt, const char* claimant)
{
    std::ostringstream claim;
    claim << dims[0] << "x" << dims[1] << "x" << dims[2];
    const std::int64_t count = checkVolumeAxes(path, dims, claimant);
    if (count > kMaxTotalCells)
        fail(path, std::string(claimant) + " claims " + claim.str() + " = " + std::to_string(count) +
                       " voxels, more than PolyIso's limit of " + std::to_string(kMaxTotalCells));
    const std::int64_t bytes = count * (4 + std::int64_t(std::max(bytesPerVoxel, 0)));
    if (bytes > opt.memoryLimitBytes) {
        std::ostringstream os;
        os << "the volume (" << claim.str() << " voxels) needs " << bytes / (1024 * 1024) << " MiB to load, more than the memory limit of "
           << opt.memoryLimitBytes / (1024 * 1024) << " MiB";
        fail(path, os.str());
    }
    return count;
}

std::int64_t fileSize(const std::string& path)
{
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        fail(path, std::string("cannot open the file: ") + std::strerror(errno));
    if (S_ISDIR(st.st_mode))
        fail(path, "is a directory, not a file");
    if (!S_ISREG(st.st_mode))
        fail(path, "is not a regular file");
    return std::int64_t(st.st_size);
}

std::vector<unsigned char> readFileRange(const std::string& path, std::int64_t offset, std::int64_t count)
{
    const std::int64_t size = fileSize(path);
    if (offset < 0 || count < 0 || offset > size || count > size - offset) {
        std::ostringstream os;
        os << "the file is too short: " << count << " bytes of data are expected at offset " << offset << " but the file has "
           << size << " bytes";
        fail(path, os.str());
    }
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(path, std::string("cannot open the file: ") + std::strerror(errno));
    std::vector<unsigned char> buf(static_cast<std::size_t>(count));
    in.seekg(offset);
    in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(count));
    if (std::int64_t(in.gcount()) != count)
        fail(path, "read error: got " + std::to_string(in.gcount()) + " of " + std::to_string(count) + " bytes");
    return buf;
}

std::vector<unsigned char> readWholeFile(const std::string& path, std::int64_t maxBytes)
{
    const std::int64_t size = fileSize(path);
    if (size > maxBytes)
        fail(path, "the file has " + std::to_string(size) + " bytes, more than the memory limit of " + std::to_string(maxBytes));
    return readFileRange(path, 0, size);
}

std::vector<unsigned char> inflateExactly(const std::string& path, const unsigned char* data, std::size_t size,
                                          std::int64_t expected)
{
    std::vector<unsigned char> out(static_cast<std::size_t>(expected));
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK) // 15+32: zlib or gzip header, detected automatically
        fail(path, "cannot initialise zlib");
    std::size_t inPos = 0, outPos = 0;
    int rc = Z_OK;
    while (outPos < out.size()) {
        const std::size_t inChunk = std::min<std::size_t>(size - inPos, 1u << 30);
        const std::size_t outChunk = std::min<std::size_t>(out.size() - outPos, 1u << 30);
        zs.next_in = const_cast<unsigned char*>(data + inPos);
        zs.avail_in = uInt(inChunk);
        zs.next_out = out.data() + outPos;
        zs.avail_out = uInt(outChunk);
        rc = inflate(&zs, Z_NO_FLUSH);
        inPos += inChunk - zs.avail_in;
        outPos += outChunk - zs.avail_out;
        if (rc == Z_STREAM_END)
            break;
        if (rc != Z_OK) {
            const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
            inflateEnd(&zs);
            fail(path, "the compressed data is corrupt (zlib: " + msg + ")");
        }
        if (zs.avail_in == 0 && inPos >= size && zs.avail_out != 0)
            break; // input exhausted
    }
    inflateEnd(&zs);
    if (std::int64_t(outPos) != expected)
        fail(path, "the compressed data ends early: " + std::to_string(outPos) + " of " + std::to_string(expected) +
                       " bytes decompressed");
    return out;
}

bool hostIsBigEndian()
{
    const std::uint16_t one = 1;
    unsigned char b[2];
    std::memcpy(b, &one, 2);
    return b[0] == 0;
}

namespace {

template <class T>
void convertTyped(const unsigned char* src, std::int64_t count, bool swap, float* dst)
{
    parallelFor(
        count,
        [&](std::int64_t b, std::int64_t e) {
            unsigned char tmp[sizeof(T)];
            for (std::int64_t i = b; i < e; ++i) {
                const unsigned char* p = src + std::size_t(i) * sizeof(T);
                if (swap) {
                    for (std::size_t k = 0; k < sizeof(T); ++k)
                        tmp[k] = p[sizeof(T) - 1 - k];
                    p = tmp;
                }
                T v;
                std::memcpy(&v, p, sizeof(T));
                dst[i] = static_cast<float>(v);
            }
        },
        nullptr, "", 1 << 16);
}

} // namespace

void convertToFloat(const unsigned char* src, std::int64_t count, ValueType t, bool swap, float* dst)
{
    switch (t) {
    case ValueType::Int8: convertTyped<std::int8_t>(src, count, false, dst); break;
    case ValueType::UInt8: convertTyped<std::uint8_t>(src, count, false, dst); break;
    case ValueType::Int16: convertTyped<std::int16_t>(src, count, swap, dst); break;
    case ValueType::UInt16: convertTyped<std::uint16_t>(src, count, swap, dst); break;
    case ValueType::Int32: convertTyped<std::int32_t>(src, count, swap, dst); break;
    case ValueType::UInt32: convertTyped<std::uint32_t>(src, count, swap, dst); break;
    case ValueType::Int64: convertTyped<std::int64_t>(src, count, swap, dst); break;
    case ValueType::UInt64: convertTyped<std::uint64_t>(src, count, swap, dst); break;
    case ValueType::Float32: convertTyped<float>(src, count, swap, dst); break;
    case ValueType::Float64: convertTyped<double>(src, count, swap, dst); break;
    }
}

std::optional<ValueType> valueTypeFromName(const std::string& name)
{
    const std::string n = toLowerAscii(name);
    struct Alias {
        const char* name;
        ValueType type;
    };
    static const Alias aliases[] = {
        {"int8", ValueType::Int8},       {"char", ValueType::Int8},        {"schar", ValueType::Int8},
        {"uint8", ValueType::UInt8},     {"uchar", ValueType::UInt8},      {"byte", ValueType::UInt8},
        {"int16", ValueType::Int16},     {"short", ValueType::Int16},      {"uint16", ValueType::UInt16},
        {"ushort", ValueType::UInt16},   {"int32", ValueType::Int32},      {"int", ValueType::Int32},
        {"uint32", ValueType::UInt32},   {"uint", ValueType::UInt32},      {"int64", ValueType::Int64},
        {"uint64", ValueType::UInt64},   {"float", ValueType::Float32},    {"float32", ValueType::Float32},
        {"double", ValueType::Float64},  {"float64", ValueType::Float64},
    };
    for (const Alias& a : aliases)
        if (n == a.name)
            return a.type;
    return std::nullopt;
}

FileVolume readRaw(const std::string& path, const RawLayout& l, const OpenOptions& opt)
{
    const std::int64_t dims[3] = {l.dims.x, l.dims.y, l.dims.z};
    const int bpv = valueTypeSize(l.type);
    const std::int64_t count = checkVolumeSize(path, dims, bpv, opt);
    if (l.byteOffset < 0)
        fail(path, "the raw byte offset is negative");
    for (int a = 0; a < 3; ++a)
        if (!(l.spacing[a] > 0) || !std::isfinite(l.spacing[a]) || !std::isfinite(l.origin[a]))
            fail(path, "the raw layout needs positive finite spacing and a finite origin");
    const std::int64_t size = fileSize(path);
    const std::int64_t need = count * bpv;
    if (l.byteOffset > size || need > size - l.byteOffset) {
        std::ostringstream os;
        os << "the file has " << size << " bytes, but the raw layout " << l.dims.x << "x" << l.dims.y << "x" << l.dims.z << " "
           << valueTypeName(l.type) << " at offset " << l.byteOffset << " needs " << l.byteOffset + need;
        fail(path, os.str());
    }
    FileVolume v;
    v.format = "raw";
    v.type = l.type;
    v.dims = l.dims;
    v.axes = glm::dmat3(glm::dvec3(l.spacing.x, 0, 0), glm::dvec3(0, l.spacing.y, 0), glm::dvec3(0, 0, l.spacing.z));
    v.origin = l.origin;
    const auto bytes = readFileRange(path, l.byteOffset, need);
    v.values.resize(std::size_t(count));
    convertToFloat(bytes.data(), count, l.type, l.bigEndian != hostIsBigEndian(), v.values.data());
    if (size > l.byteOffset + need)
        v.warnings.push_back(std::to_string(size - l.byteOffset - need) + " bytes after the raw data were ignored.");
    return v;
}

} // namespace io
} // namespace polyiso
