#include "testwriters.h"

#include <bzlib.h>
#include <nifti1.h>
#include <nifti2.h>
#include <zlib.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace polyiso::testio {

double knownValue(ValueType t, int i, int j, int k)
{
    const double base = i + 7 * j + 31 * k;
    switch (t) {
    case ValueType::Int8: return base - 40;
    case ValueType::UInt8: return base + 100;
    case ValueType::Int16: return base * 3 - 2000;
    case ValueType::UInt16: return base * 3 + 60000;
    case ValueType::Int32: return base * 1000 - 5000000;
    case ValueType::UInt32: return base * 1024 + 3000000000.0;
    case ValueType::Int64: return base * 262144 - 1099511627776.0;
    case ValueType::UInt64: return base * 262144 + 2199023255552.0;
    case ValueType::Float32: return base * 0.25 - 3.5;
    case ValueType::Float64: return base * 0.125 + 1e-3;
    }
    return base;
}

std::vector<double> knownValues(ValueType t, const glm::ivec3& d)
{
    std::vector<double> v;
    v.reserve(std::size_t(d.x) * d.y * d.z);
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i)
                v.push_back(knownValue(t, i, j, k));
    return v;
}

namespace {

template <class T>
void put(std::vector<unsigned char>& out, T v, bool big)
{
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    const std::uint16_t one = 1;
    const bool hostBig = *reinterpret_cast<const unsigned char*>(&one) == 0;
    if (big != hostBig)
        for (std::size_t i = 0; i < sizeof(T) / 2; ++i)
            std::swap(b[i], b[sizeof(T) - 1 - i]);
    out.insert(out.end(), b, b + sizeof(T));
}

template <class T>
void putAt(std::vector<unsigned char>& buf, std::size_t off, T v, bool big)
{
    std::vector<unsigned char> tmp;
    put(tmp, v, big);
    std::memcpy(buf.data() + off, tmp.data(), tmp.size());
}

const char* nrrdTypeName(ValueType t)
{
    switch (t) {
    case ValueType::Int8: return "signed char";
    case ValueType::UInt8: return "uchar";
    case ValueType::Int16: return "short";
    case ValueType::UInt16: return "ushort";
    case ValueType::Int32: return "int";
    case ValueType::UInt32: return "uint";
    case ValueType::Int64: return "longlong";
    case ValueType::UInt64: return "ulonglong";
    case ValueType::Float32: return "float";
    case ValueType::Float64: return "double";
    }
    return "?";
}

std::string baseNameOf(const std::string& path)
{
    const std::size_t s = path.rfind('/');
    return s == std::string::npos ? path : path.substr(s + 1);
}

std::string fmt(double x)
{
    std::ostringstream os;
    os << std::setprecision(17) << x;
    return os.str();
}

} // namespace

std::vector<unsigned char> encode(ValueType t, const std::vector<double>& values, bool big)
{
    std::vector<unsigned char> out;
    for (double v : values) {
        switch (t) {
        case ValueType::Int8: put(out, std::int8_t(v), big); break;
        case ValueType::UInt8: put(out, std::uint8_t(v), big); break;
        case ValueType::Int16: put(out, std::int16_t(v), big); break;
        case ValueType::UInt16: put(out, std::uint16_t(v), big); break;
        case ValueType::Int32: put(out, std::int32_t(v), big); break;
        case ValueType::UInt32: put(out, std::uint32_t(v), big); break;
        case ValueType::Int64: put(out, std::int64_t(v), big); break;
        case ValueType::UInt64: put(out, std::uint64_t(v), big); break;
        case ValueType::Float32: put(out, float(v), big); break;
        case ValueType::Float64: put(out, double(v), big); break;
        }
    }
    return out;
}

namespace {
std::vector<unsigned char> deflateWith(const std::vector<unsigned char>& raw, int windowBits)
{
    z_stream zs{};
    if (deflateInit2(&zs, 6, Z_DEFLATED, windowBits, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        throw std::runtime_error("deflateInit2 failed");
    std::vector<unsigned char> out(deflateBound(&zs, uLong(raw.size())) + 64);
    zs.next_in = const_cast<unsigned char*>(raw.data());
    zs.avail_in = uInt(raw.size());
    zs.next_out = out.data();
    zs.avail_out = uInt(out.size());
    if (deflate(&zs, Z_FINISH) != Z_STREAM_END)
        throw std::runtime_error("deflate failed");
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}
} // namespace

std::vector<unsigned char> gzipBytes(const std::vector<unsigned char>& raw) { return deflateWith(raw, 15 + 16); }
std::vector<unsigned char> zlibBytes(const std::vector<unsigned char>& raw) { return deflateWith(raw, 15); }

std::vector<unsigned char> bzip2Bytes(const std::vector<unsigned char>& raw)
{
    unsigned int len = unsigned(raw.size() + raw.size() / 100 + 1024);
    std::vector<unsigned char> out(len);
    if (BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &len,
                                 const_cast<char*>(reinterpret_cast<const char*>(raw.data())), unsigned(raw.size()), 9, 0, 0) != BZ_OK)
        throw std::runtime_error("bzip2 compression failed");
    out.resize(len);
    return out;
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& bytes)
{
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out)
        throw std::runtime_error("cannot write " + path);
}

void writeText(const std::string& path, const std::string& text)
{
    writeBytes(path, std::vector<unsigned char>(text.begin(), text.end()));
}

std::vector<unsigned char> readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeNrrd(const std::string& path, const NrrdSpec& s)
{
    const std::vector<double> values = s.values.empty() ? knownValues(s.type, s.dims) : s.values;
    std::ostringstream h;
    h << "NRRD0004\n# written by PolyIso's tests\n";
    h << "type: " << nrrdTypeName(s.type) << "\n";
    h << "dimension: 3\n";
    h << "sizes: " << s.dims.x << " " << s.dims.y << " " << s.dims.z << "\n";
    if (s.spaceDirections) {
        h << "space dimension: 3\nspace directions:";
        for (int a = 0; a < 3; ++a)
            h << " (" << fmt(s.directions[a].x) << "," << fmt(s.directions[a].y) << "," << fmt(s.directions[a].z) << ")";
        h << "\nspace origin: (" << fmt(s.origin.x) << "," << fmt(s.origin.y) << "," << fmt(s.origin.z) << ")\n";
    } else {
        h << "spacings: " << fmt(s.spacing.x) << " " << fmt(s.spacing.y) << " " << fmt(s.spacing.z) << "\n";
    }
    h << "encoding: " << s.encoding << "\n";
    if (s.encoding != "ascii")
        h << "endian: " << (s.bigEndian ? "big" : "little") << "\n";
    if (s.byteSkip > 0)
        h << "byte skip: " << s.byteSkip << "\n";

    std::vector<unsigned char> data;
    if (s.encoding == "ascii") {
        std::ostringstream t;
        for (std::size_t i = 0; i < values.size(); ++i)
            t << fmt(values[i]) << ((i + 1) % 5 == 0 ? "\n" : " ");
        t << "\n";
        const std::string str = t.str();
        data.assign(str.begin(), str.end());
    } else {
        data = encode(s.type, values, s.bigEndian);
        if (s.encoding == "gzip")
            data = gzipBytes(data);
        else if (s.encoding == "bzip2")
            data = bzip2Bytes(data);
    }
    std::vector<unsigned char> junk(std::size_t(s.byteSkip), 0xEE);
    junk.insert(junk.end(), data.begin(), data.end());
    if (s.detached) {
        const std::string dataName = baseNameOf(path) + ".data";
        h << "data file: " << dataName << "\n";
        writeText(path, h.str());
        const std::size_t slash = path.rfind('/');
        writeBytes((slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) + dataName, junk);
    } else {
        h << "\n";
        const std::string head = h.str();
        std::vector<unsigned char> all(head.begin(), head.end());
        all.insert(all.end(), junk.begin(), junk.end());
        writeBytes(path, all);
    }
}

namespace {
int niftiCode(ValueType t)
{
    switch (t) {
    case ValueType::Int8: return DT_INT8;
    case ValueType::UInt8: return DT_UINT8;
    case ValueType::Int16: return DT_INT16;
    case ValueType::UInt16: return DT_UINT16;
    case ValueType::Int32: return DT_INT32;
    case ValueType::UInt32: return DT_UINT32;
    case ValueType::Int64: return DT_INT64;
    case ValueType::UInt64: return DT_UINT64;
    case ValueType::Float32: return DT_FLOAT32;
    case ValueType::Float64: return DT_FLOAT64;
    }
    return 0;
}
} // namespace

void writeNifti(const std::string& path, const NiftiSpec& s)
{
    const bool big = s.bigEndian;
    std::vector<double> values;
    if (!s.values.empty()) {
        values = s.values;
    } else {
        const auto one = knownValues(s.type, s.dims);
        for (int v = 0; v < s.volumes; ++v)
            for (double x : one)
                values.push_back(x + 1000.0 * v * (s.type == ValueType::Int8 || s.type == ValueType::UInt8 ? 0 : 1));
    }
    const int ndim = s.volumes > 1 ? 4 : 3;
    std::vector<unsigned char> h;
    const int bpv = valueTypeSize(s.type);
    if (s.version == 1) {
        h.assign(352, 0);
        putAt<std::int32_t>(h, 0, 348, big);
        const std::int16_t dim[8] = {std::int16_t(ndim), std::int16_t(s.dims.x), std::int16_t(s.dims.y), std::int16_t(s.dims.z),
                                     std::int16_t(s.volumes), 1, 1, 1};
        for (int i = 0; i < 8; ++i)
            putAt<std::int16_t>(h, offsetof(nifti_1_header, dim) + 2 * std::size_t(i), dim[i], big);
        putAt<std::int16_t>(h, offsetof(nifti_1_header, datatype), std::int16_t(niftiCode(s.type)), big);
        putAt<std::int16_t>(h, offsetof(nifti_1_header, bitpix), std::int16_t(8 * bpv), big);
        const float pix[8] = {float(s.qfac), float(s.pixdim.x), float(s.pixdim.y), float(s.pixdim.z), 1, 1, 1, 1};
        for (int i = 0; i < 8; ++i)
            putAt<float>(h, offsetof(nifti_1_header, pixdim) + 4 * std::size_t(i), pix[i], big);
        putAt<float>(h, offsetof(nifti_1_header, vox_offset), 352.0f, big);
        putAt<float>(h, offsetof(nifti_1_header, scl_slope), float(s.slope), big);
        putAt<float>(h, offsetof(nifti_1_header, scl_inter), float(s.inter), big);
        putAt<std::int16_t>(h, offsetof(nifti_1_header, qform_code), std::int16_t(s.qformCode), big);
        putAt<std::int16_t>(h, offsetof(nifti_1_header, sform_code), std::int16_t(s.sformCode), big);
        for (int i = 0; i < 3; ++i) {
            putAt<float>(h, offsetof(nifti_1_header, quatern_b) + 4 * std::size_t(i), float(s.quatern[i]), big);
            putAt<float>(h, offsetof(nifti_1_header, qoffset_x) + 4 * std::size_t(i), float(s.qoffset[i]), big);
        }
        const std::size_t rows[3] = {offsetof(nifti_1_header, srow_x), offsetof(nifti_1_header, srow_y), offsetof(nifti_1_header, srow_z)};
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                putAt<float>(h, rows[r] + 4 * std::size_t(c), float(s.sformAxes[c][r]), big);
            putAt<float>(h, rows[r] + 12, float(s.sformOrigin[r]), big);
        }
        std::memcpy(h.data() + offsetof(nifti_1_header, magic), "n+1\0", 4);
    } else {
        h.assign(544, 0);
        putAt<std::int32_t>(h, 0, 540, big);
        std::memcpy(h.data() + offsetof(nifti_2_header, magic), "n+2\0\r\n\032\n", 8);
        putAt<std::int16_t>(h, offsetof(nifti_2_header, datatype), std::int16_t(niftiCode(s.type)), big);
        putAt<std::int16_t>(h, offsetof(nifti_2_header, bitpix), std::int16_t(8 * bpv), big);
        const std::int64_t dim[8] = {ndim, s.dims.x, s.dims.y, s.dims.z, s.volumes, 1, 1, 1};
        for (int i = 0; i < 8; ++i)
            putAt<std::int64_t>(h, offsetof(nifti_2_header, dim) + 8 * std::size_t(i), dim[i], big);
        const double pix[8] = {s.qfac, s.pixdim.x, s.pixdim.y, s.pixdim.z, 1, 1, 1, 1};
        for (int i = 0; i < 8; ++i)
            putAt<double>(h, offsetof(nifti_2_header, pixdim) + 8 * std::size_t(i), pix[i], big);
        putAt<std::int64_t>(h, offsetof(nifti_2_header, vox_offset), 544, big);
        putAt<double>(h, offsetof(nifti_2_header, scl_slope), s.slope, big);
        putAt<double>(h, offsetof(nifti_2_header, scl_inter), s.inter, big);
        putAt<std::int32_t>(h, offsetof(nifti_2_header, qform_code), s.qformCode, big);
        putAt<std::int32_t>(h, offsetof(nifti_2_header, sform_code), s.sformCode, big);
        for (int i = 0; i < 3; ++i) {
            putAt<double>(h, offsetof(nifti_2_header, quatern_b) + 8 * std::size_t(i), s.quatern[i], big);
            putAt<double>(h, offsetof(nifti_2_header, qoffset_x) + 8 * std::size_t(i), s.qoffset[i], big);
        }
        const std::size_t rows[3] = {offsetof(nifti_2_header, srow_x), offsetof(nifti_2_header, srow_y), offsetof(nifti_2_header, srow_z)};
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                putAt<double>(h, rows[r] + 8 * std::size_t(c), s.sformAxes[c][r], big);
            putAt<double>(h, rows[r] + 24, s.sformOrigin[r], big);
        }
    }
    const auto data = encode(s.type, values, big);
    h.insert(h.end(), data.begin(), data.end());
    writeBytes(path, s.gzip ? gzipBytes(h) : h);
}

namespace {
const char* metType(ValueType t)
{
    switch (t) {
    case ValueType::Int8: return "MET_CHAR";
    case ValueType::UInt8: return "MET_UCHAR";
    case ValueType::Int16: return "MET_SHORT";
    case ValueType::UInt16: return "MET_USHORT";
    case ValueType::Int32: return "MET_INT";
    case ValueType::UInt32: return "MET_UINT";
    case ValueType::Int64: return "MET_LONG_LONG";
    case ValueType::UInt64: return "MET_ULONG_LONG";
    case ValueType::Float32: return "MET_FLOAT";
    case ValueType::Float64: return "MET_DOUBLE";
    }
    return "?";
}
} // namespace

void writeMetaImage(const std::string& path, const MetaSpec& s)
{
    auto data = encode(s.type, knownValues(s.type, s.dims), s.msb);
    if (s.compressed)
        data = zlibBytes(data);
    std::ostringstream h;
    h << "ObjectType = Image\nNDims = 3\n";
    h << "BinaryData = True\nBinaryDataByteOrderMSB = " << (s.msb ? "True" : "False") << "\n";
    h << "CompressedData = " << (s.compressed ? "True" : "False") << "\n";
    if (s.compressed)
        h << "CompressedDataSize = " << data.size() << "\n";
    if (s.writeTransform) {
        h << "TransformMatrix =";
        for (int a = 0; a < 3; ++a)
            for (int c = 0; c < 3; ++c)
                h << " " << fmt(s.directions[a][c]);
        h << "\n";
    }
    h << "Offset = " << fmt(s.offset.x) << " " << fmt(s.offset.y) << " " << fmt(s.offset.z) << "\n";
    h << "ElementSpacing = " << fmt(s.spacing.x) << " " << fmt(s.spacing.y) << " " << fmt(s.spacing.z) << "\n";
    h << "DimSize = " << s.dims.x << " " << s.dims.y << " " << s.dims.z << "\n";
    h << "ElementType = " << metType(s.type) << "\n";
    if (s.local) {
        h << "ElementDataFile = LOCAL\n";
        const std::string head = h.str();
        std::vector<unsigned char> all(head.begin(), head.end());
        all.insert(all.end(), data.begin(), data.end());
        writeBytes(path, all);
    } else {
        const std::string dataName = baseNameOf(path) + ".raw";
        h << "ElementDataFile = " << dataName << "\n";
        writeText(path, h.str());
        const std::size_t slash = path.rfind('/');
        writeBytes((slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) + dataName, data);
    }
}

ValueType mrcModeType(int mode)
{
    switch (mode) {
    case 0: return ValueType::Int8;
    case 1: return ValueType::Int16;
    case 6: return ValueType::UInt16;
    default: return ValueType::Float32;
    }
}

void writeMrc(const std::string& path, const MrcSpec& s)
{
    const bool big = s.bigEndian;
    std::vector<unsigned char> h(1024, 0);
    auto wi = [&](int w, std::int32_t v) { putAt<std::int32_t>(h, std::size_t(4 * w), v, big); };
    auto wf = [&](int w, float v) { putAt<float>(h, std::size_t(4 * w), v, big); };
    wi(0, s.n.x);
    wi(1, s.n.y);
    wi(2, s.n.z);
    wi(3, s.mode);
    wi(4, s.start.x);
    wi(5, s.start.y);
    wi(6, s.start.z);
    // Counts along world X, Y, Z: the file axis mapped to each.
    glm::ivec3 along(1);
    for (int a = 0; a < 3; ++a)
        along[s.mapcrs[a] - 1] = s.n[a];
    for (int x = 0; x < 3; ++x)
        wi(7 + x, s.sampling[x] > 0 ? s.sampling[x] : along[x]);
    for (int x = 0; x < 3; ++x)
        wf(10 + x, float(s.cell[x]));
    for (int x = 0; x < 3; ++x)
        wf(13 + x, 90.0f);
    wi(16, s.mapcrs.x);
    wi(17, s.mapcrs.y);
    wi(18, s.mapcrs.z);
    wi(22, 1);
    wi(23, s.nsymbt);
    wi(27, 20140);
    for (int x = 0; x < 3; ++x)
        wf(49 + x, float(s.origin[x]));
    std::memcpy(h.data() + 208, "MAP ", 4);
    h[212] = big ? 0x11 : 0x44;
    h[213] = big ? 0x11 : 0x44;
    h.insert(h.end(), std::size_t(s.nsymbt), 0xAB);
    const auto data = encode(mrcModeType(s.mode), knownValues(mrcModeType(s.mode), s.n), big);
    h.insert(h.end(), data.begin(), data.end());
    writeBytes(path, h);
}

void writeCube(const std::string& path, const CubeSpec& s)
{
    const double unit = s.angstrom ? 0.529177210903 : 1.0; // Bohr -> file units
    std::ostringstream os;
    os << std::setprecision(12);
    os << " PolyIso test cube\n second comment line\n";
    const int natoms = s.orbitals.empty() ? s.atoms : -s.atoms;
    os << std::setw(5) << natoms << " " << s.origin.x * unit << " " << s.origin.y * unit << " " << s.origin.z * unit << "\n";
    for (int a = 0; a < 3; ++a)
        os << std::setw(5) << (s.angstrom ? -s.n[a] : s.n[a]) << " " << s.axes[a].x * unit << " " << s.axes[a].y * unit << " "
           << s.axes[a].z * unit << "\n";
    for (int i = 0; i < s.atoms; ++i)
        os << "    8    8.000000   " << 0.1 * i << "  0.5  -0.25\n";
    if (!s.orbitals.empty()) {
        os << "    " << s.orbitals.size();
        for (int m : s.orbitals)
            os << " " << m;
        os << "\n";
    }
    const int per = s.orbitals.empty() ? 1 : int(s.orbitals.size());
    int col = 0;
    for (int i = 0; i < s.n.x; ++i)
        for (int j = 0; j < s.n.y; ++j) {
            for (int k = 0; k < s.n.z; ++k)
                for (int m = 0; m < per; ++m) {
                    os << " " << std::scientific << std::setprecision(10) << knownValue(ValueType::Float64, i, j, k) + 1000.0 * m;
                    if (++col % 6 == 0)
                        os << "\n";
                }
            os << "\n";
            col = 0;
        }
    writeText(path, os.str());
}

} // namespace polyiso::testio
