// NIfTI-1 and NIfTI-2 (.nii, .nii.gz, .hdr/.img pairs) through nifticlib's header parser.
// nifticlib's own checks are weak, so only its header reader is used (read_data = 0); the
// dimensions, the data size and the file length are checked here, and the voxels are read here
// with zlib (which reads plain and gzip-compressed files alike) so that a short file is an
// error, not a silently zero-filled volume. scl_slope/scl_inter are applied; the sform is used
// when its code is set, else the qform, else pixdim spacing.
#include "io/readers.h"

#include <nifti2_io.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <sstream>

namespace polyiso::io {

namespace {

std::mutex& niftiMutex()
{
    static std::mutex m;
    return m;
}

struct NiftiHandle {
    nifti_image* nim = nullptr;
    ~NiftiHandle()
    {
        if (nim)
            nifti_image_free(nim);
    }
};

struct GzHandle {
    gzFile f = nullptr;
    ~GzHandle()
    {
        if (f)
            gzclose(f);
    }
};

std::optional<ValueType> fromNiftiType(int dt)
{
    switch (dt) {
    case DT_INT8: return ValueType::Int8;
    case DT_UINT8: return ValueType::UInt8;
    case DT_INT16: return ValueType::Int16;
    case DT_UINT16: return ValueType::UInt16;
    case DT_INT32: return ValueType::Int32;
    case DT_UINT32: return ValueType::UInt32;
    case DT_INT64: return ValueType::Int64;
    case DT_UINT64: return ValueType::UInt64;
    case DT_FLOAT32: return ValueType::Float32;
    case DT_FLOAT64: return ValueType::Float64;
    default: return std::nullopt;
    }
}

bool endsWith(const std::string& s, const char* suffix)
{
    const std::size_t n = std::strlen(suffix);
    if (s.size() < n)
        return false;
    for (std::size_t i = 0; i < n; ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i])
            return false;
    return true;
}

/// The fields of a NIfTI header that are validated here before nifticlib sees the header
/// (nifticlib's header conversion crashes on some corrupt headers).
struct RawHeader {
    int version = 1;
    std::int64_t dim[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

template <class T>
T field(const unsigned char* h, std::size_t off, bool swap)
{
    unsigned char b[sizeof(T)];
    std::memcpy(b, h + off, sizeof(T));
    if (swap)
        for (std::size_t i = 0; i < sizeof(T) / 2; ++i)
            std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

/// Reads the header through zlib (plain or gzip) and checks every field nifticlib relies on.
RawHeader checkNiftiHeader(const std::string& path)
{
    fileSize(path); // clear message for missing files and directories
    unsigned char h[540];
    int got = 0;
    {
        GzHandle g;
        g.f = gzopen(path.c_str(), "rb");
        if (!g.f)
            fail(path, "cannot open the file");
        got = gzread(g.f, h, sizeof h);
    }
    if (got < 4)
        fail(path, "is not a NIfTI file: it is shorter than a header");
    std::int32_t size = field<std::int32_t>(h, 0, false);
    bool swap = false;
    if (size != 348 && size != 540) {
        swap = true;
        size = field<std::int32_t>(h, 0, true);
    }
    if (size != 348 && size != 540)
        fail(path, "is not a NIfTI file: its header size field is " + std::to_string(field<std::int32_t>(h, 0, false)) +
                       " (expected 348 or 540)");
    if (got < size)
        fail(path, "the NIfTI header is truncated (" + std::to_string(got) + " of " + std::to_string(size) + " bytes)");
    RawHeader r;
    r.version = size == 540 ? 2 : 1;
    std::int16_t datatype, bitpix;
    double pix[8], voxOffset, slope, inter, mats[18];
    if (r.version == 1) {
        for (int i = 0; i < 8; ++i)
            r.dim[i] = field<std::int16_t>(h, 40 + 2 * std::size_t(i), swap);
        datatype = field<std::int16_t>(h, 70, swap);
        bitpix = field<std::int16_t>(h, 72, swap);
        for (int i = 0; i < 8; ++i)
            pix[i] = field<float>(h, 76 + 4 * std::size_t(i), swap);
        voxOffset = field<float>(h, 108, swap);
        slope = field<float>(h, 112, swap);
        inter = field<float>(h, 116, swap);
        for (int i = 0; i < 18; ++i) // quatern b,c,d, qoffset x,y,z, srow_x/y/z
            mats[i] = field<float>(h, 256 + 4 * std::size_t(i), swap);
    } else {
        if (std::memcmp(h + 4, "n+2", 4) != 0 && std::memcmp(h + 4, "ni2", 4) != 0)
            fail(path, "is not a NIfTI-2 file: its magic is not \"n+2\" or \"ni2\"");
        datatype = field<std::int16_t>(h, 12, swap);
        bitpix = field<std::int16_t>(h, 14, swap);
        for (int i = 0; i < 8; ++i)
            r.dim[i] = field<std::int64_t>(h, 16 + 8 * std::size_t(i), swap);
        for (int i = 0; i < 8; ++i)
            pix[i] = field<double>(h, 104 + 8 * std::size_t(i), swap);
        voxOffset = double(field<std::int64_t>(h, 168, swap));
        slope = field<double>(h, 176, swap);
        inter = field<double>(h, 184, swap);
        for (int i = 0; i < 18; ++i)
            mats[i] = field<double>(h, 352 + 8 * std::size_t(i), swap);
    }
    if (r.dim[0] < 1 || r.dim[0] > 7)
        fail(path, "has dim[0] = " + std::to_string(r.dim[0]) + "; it must be in [1, 7]");
    for (int i = 1; i <= r.dim[0]; ++i)
        if (r.dim[i] < 1)
            fail(path, "has dim[" + std::to_string(i) + "] = " + std::to_string(r.dim[i]) + "; every dimension must be at least 1");
    for (int i = int(r.dim[0]) + 1; i < 8; ++i)
        r.dim[i] = 1;
    const auto type = fromNiftiType(datatype);
    if (!type)
        fail(path, std::string("has NIfTI datatype ") + nifti_datatype_string(datatype) + " (" + std::to_string(datatype) +
                       "); supported are INT8/UINT8/INT16/UINT16/INT32/UINT32/INT64/UINT64/FLOAT32/FLOAT64");
    if (bitpix != 8 * valueTypeSize(*type))
        fail(path, "has bitpix " + std::to_string(bitpix) + " for datatype " + valueTypeName(*type));
    if (!std::isfinite(voxOffset) || voxOffset < 0 || voxOffset > 1e12)
        fail(path, "has an invalid vox_offset");
    for (int i = 0; i < 8; ++i)
        if (!std::isfinite(pix[i]))
            fail(path, "has a non-finite pixdim[" + std::to_string(i) + "]");
    const bool analyze = r.version == 1 && std::memcmp(h + 344, "n+1", 4) != 0 && std::memcmp(h + 344, "ni1", 4) != 0;
    if (!analyze) // Analyze 7.5 keeps other data in these bytes
        for (double m : mats)
            if (!std::isfinite(m))
                fail(path, "has a non-finite qform or sform entry");
    if (!std::isfinite(slope) || !std::isfinite(inter))
        fail(path, "has a non-finite scl_slope or scl_inter");
    return r;
}

} // namespace

FileVolume readNifti(const std::string& path, const OpenOptions& opt)
{
    const bool named = endsWith(path, ".nii") || endsWith(path, ".nii.gz") || endsWith(path, ".hdr") || endsWith(path, ".hdr.gz") ||
                       endsWith(path, ".img") || endsWith(path, ".img.gz");
    RawHeader raw;
    const bool imageFile = endsWith(path, ".img") || endsWith(path, ".img.gz");
    if (!imageFile)
        raw = checkNiftiHeader(path);

    if (imageFile)
        fail(path, "is the image half of an Analyze/NIfTI pair; open its .hdr file");
    if (!named)
        fail(path, "looks like NIfTI/Analyze, but such files must be named .nii, .nii.gz, .hdr or .img (nifticlib finds the "
                   "header and image by their extensions)");

    std::lock_guard<std::mutex> lock(niftiMutex());
    nifti_set_debug_level(0);
    NiftiHandle h;
    h.nim = nifti_image_read(path.c_str(), 0);
    if (!h.nim)
        fail(path, "is not a readable NIfTI/Analyze file (nifticlib rejected its header)");
    const nifti_image* nim = h.nim;

    const auto type = fromNiftiType(nim->datatype);
    if (!type)
        fail(path, std::string("has NIfTI datatype ") + nifti_datatype_string(nim->datatype) + " (" + std::to_string(nim->datatype) +
                       "); supported are INT8/UINT8/INT16/UINT16/INT32/UINT32/INT64/UINT64/FLOAT32/FLOAT64");
    // Dimensions from our own reading of the header (validated above); nifticlib must agree.
    const std::int64_t ndim = raw.dim[0];
    for (int a = 0; a <= ndim; ++a)
        if (nim->dim[a] != raw.dim[a])
            fail(path, "nifticlib read dim[" + std::to_string(a) + "] = " + std::to_string(nim->dim[a]) + " but the header says " +
                           std::to_string(raw.dim[a]));
    std::int64_t dims[3] = {raw.dim[1], raw.dim[2], raw.dim[3]};
    std::int64_t volumes = 1;
    for (int a = 4; a <= ndim; ++a)
        volumes = raw.dim[a] > (std::int64_t(1) << 40) / volumes ? (std::int64_t(1) << 40) : volumes * raw.dim[a];
    const int bpv = valueTypeSize(*type);
    const std::int64_t count = checkVolumeSize(path, dims, bpv, opt);
    if (nim->nbyper != bpv)
        fail(path, "has " + std::to_string(nim->nbyper) + " bytes per voxel for datatype " + valueTypeName(*type));

    const std::string dataPath = nim->iname ? nim->iname : path;
    const std::int64_t offset = nim->iname_offset;
    if (offset < 0)
        fail(path, "has a negative vox_offset");
    const std::int64_t need = count * bpv;
    const bool gz = endsWith(dataPath, ".gz");
    if (!gz) {
        const std::int64_t have = fileSize(dataPath);
        if (offset > have || need > have - offset) {
            std::ostringstream os;
            os << "the header claims " << dims[0] << "x" << dims[1] << "x" << dims[2] << " " << valueTypeName(*type) << " voxels (" << need
               << " bytes at offset " << offset << "), but " << (dataPath == path ? std::string("the file") : displayPath(dataPath))
               << " has only " << have << " bytes";
            fail(path, os.str());
        }
    }

    // Voxels of the first volume, read by zlib (transparent for uncompressed files).
    std::vector<unsigned char> bytes(static_cast<std::size_t>(need));
    {
        GzHandle g;
        g.f = gzopen(dataPath.c_str(), "rb");
        if (!g.f)
            fail(dataPath, "cannot open the NIfTI image data");
        gzbuffer(g.f, 1 << 17);
        if (gzseek(g.f, z_off_t(offset), SEEK_SET) != z_off_t(offset))
            fail(path, "the file ends before the voxel data (vox_offset " + std::to_string(offset) + ")");
        std::int64_t done = 0;
        while (done < need) {
            const unsigned chunk = unsigned(std::min<std::int64_t>(need - done, 1 << 30));
            const int got = gzread(g.f, bytes.data() + done, chunk);
            if (got <= 0)
                break;
            done += got;
        }
        if (done == need) {
            // Data that ends exactly at a truncated gzip stream would otherwise pass unnoticed.
            unsigned char extra;
            if (gzread(g.f, &extra, 1) <= 0) {
                int errnum = 0;
                const char* zmsg = gzerror(g.f, &errnum);
                if (errnum != Z_OK && errnum != Z_STREAM_END)
                    fail(path, std::string("the compressed data is damaged (zlib: ") + (zmsg ? zmsg : "error") + ")");
            }
        }
        if (done != need) {
            int errnum = 0;
            const char* zmsg = gzerror(g.f, &errnum);
            std::ostringstream os;
            os << "the voxel data ends early: " << done << " of " << need << " bytes";
            if (errnum != Z_OK && errnum != Z_STREAM_END && zmsg && *zmsg)
                os << " (zlib: " << zmsg << ")";
            fail(path, os.str());
        }
    }

    FileVolume v;
    v.format = nim->nifti_type == NIFTI_FTYPE_ANALYZE ? "Analyze 7.5"
               : (raw.version == 2 || nim->nifti_type >= NIFTI_FTYPE_NIFTI2_1) ? "NIfTI-2"
                                                                            : "NIfTI-1";
    v.type = *type;
    v.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));
    v.values.resize(std::size_t(count));
    const bool swap = bpv > 1 && nim->byteorder != nifti_short_order();
    convertToFloat(bytes.data(), count, *type, swap, v.values.data());
    bytes = {};
    if (volumes > 1)
        v.warnings.push_back("The file holds " + std::to_string(volumes) + " volumes; only the first was read.");

    const double slope = nim->scl_slope, inter = nim->scl_inter;
    if (std::isfinite(slope) && slope != 0.0 && std::isfinite(inter) && !(slope == 1.0 && inter == 0.0)) {
        for (float& x : v.values)
            x = float(double(x) * slope + inter);
        std::ostringstream os;
        os << "Values scaled by scl_slope " << slope << " and scl_inter " << inter << ".";
        v.warnings.push_back(os.str());
    }

    const nifti_dmat44* m = nullptr;
    if (nim->sform_code > 0)
        m = &nim->sto_xyz;
    else if (nim->qform_code > 0)
        m = &nim->qto_xyz;
    if (m) {
        for (int a = 0; a < 3; ++a)
            v.axes[a] = glm::dvec3(m->m[0][a], m->m[1][a], m->m[2][a]);
        v.origin = glm::dvec3(m->m[0][3], m->m[1][3], m->m[2][3]);
    } else {
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 dir(0.0);
            dir[a] = a + 1 <= ndim ? std::fabs(nim->pixdim[a + 1]) : 1.0;
            v.axes[a] = dir;
        }
        v.warnings.push_back("The file has neither an sform nor a qform; voxel spacing from pixdim, origin at 0.");
    }
    return v;
}

} // namespace polyiso::io
