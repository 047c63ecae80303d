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

/// Reads the first bytes through zlib (plain or gzip) and checks the header size field;
/// returns 1 (348-byte NIfTI-1/Analyze header) or 2 (540-byte NIfTI-2 header).
int checkNiftiMagic(const std::string& path)
{
    fileSize(path); // clear message for missing files and directories
    GzHandle g;
    g.f = gzopen(path.c_str(), "rb");
    if (!g.f)
        fail(path, "cannot open the file");
    unsigned char head[4] = {0, 0, 0, 0};
    const int got = gzread(g.f, head, 4);
    if (got != 4)
        fail(path, "is not a NIfTI file: it is shorter than a header");
    std::int32_t le = 0, be = 0;
    for (int i = 0; i < 4; ++i) {
        le |= std::int32_t(head[i]) << (8 * i);
        be |= std::int32_t(head[i]) << (8 * (3 - i));
    }
    if (le != 348 && be != 348 && le != 540 && be != 540)
        fail(path, "is not a NIfTI file: its header size field is " + std::to_string(le) + " (expected 348 or 540)");
    return le == 540 || be == 540 ? 2 : 1;
}

} // namespace

FileVolume readNifti(const std::string& path, const OpenOptions& opt)
{
    const bool named = endsWith(path, ".nii") || endsWith(path, ".nii.gz") || endsWith(path, ".hdr") || endsWith(path, ".hdr.gz") ||
                       endsWith(path, ".img") || endsWith(path, ".img.gz");
    int version = 0;
    if (!endsWith(path, ".img") && !endsWith(path, ".img.gz"))
        version = checkNiftiMagic(path);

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
    const std::int64_t ndim = nim->dim[0];
    if (ndim < 1 || ndim > 7)
        fail(path, "has dim[0] = " + std::to_string(ndim) + "; it must be in [1, 7]");
    std::int64_t dims[3] = {1, 1, 1};
    for (int a = 0; a < 3; ++a)
        if (a + 1 <= ndim)
            dims[a] = nim->dim[a + 1];
    std::int64_t volumes = 1;
    for (int a = 4; a <= ndim; ++a) {
        if (nim->dim[a] < 1)
            fail(path, "has dim[" + std::to_string(a) + "] = " + std::to_string(nim->dim[a]) + "; every dimension must be at least 1");
        volumes = nim->dim[a] > (std::int64_t(1) << 40) / volumes ? (std::int64_t(1) << 40) : volumes * nim->dim[a];
    }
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
               : (version == 2 || nim->nifti_type >= NIFTI_FTYPE_NIFTI2_1) ? "NIfTI-2"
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
