// openInput / inspectInput: spec parsing, format dispatch, reorientation to positive world axes,
// the NaN/Inf policy, value statistics and the --info text.
#include "io/open.h"

#include "core/analytic.h"
#include "core/parallel.h"
#include "io/readers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <new>
#include <sstream>

namespace polyiso {

namespace {

using io::displayPath;
using io::fail;
using io::FileVolume;

bool startsWith(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

bool endsWithCI(const std::string& s, const char* suffix)
{
    const std::size_t n = std::strlen(suffix);
    if (s.size() < n)
        return false;
    for (std::size_t i = 0; i < n; ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i])
            return false;
    return true;
}

std::string baseName(const std::string& path)
{
    const std::size_t slash = path.rfind('/');
    return displayPath(slash == std::string::npos ? path : path.substr(slash + 1));
}

enum class Format { Nrrd, Nifti, MetaImage, Raw, Vdb, Mrc, Cube, Dicom, Tiff, Vti, VtkLegacy };

Format sniff(const std::string& path)
{
    const std::int64_t size = io::fileSize(path);
    const auto h = io::readFileRange(path, 0, std::min<std::int64_t>(size, 1024));
    auto at = [&](std::size_t off, const char* magic) {
        const std::size_t n = std::strlen(magic);
        return h.size() >= off + n && std::memcmp(h.data() + off, magic, n) == 0;
    };
    if (at(0, "NRRD000"))
        return Format::Nrrd;
    if (at(128, "DICM"))
        return Format::Dicom;
    if (io::isTiffFile(path))
        return Format::Tiff;
    if (at(0, "# vtk DataFile"))
        return Format::VtkLegacy;
    if (h.size() >= 4) {
        std::int32_t le = 0, be = 0;
        for (int i = 0; i < 4; ++i) {
            le |= std::int32_t(h[std::size_t(i)]) << (8 * i);
            be |= std::int32_t(h[std::size_t(i)]) << (8 * (3 - i));
        }
        if (le == 0x56444220)
            return Format::Vdb;
        if (le == 348 || be == 348 || le == 540 || be == 540 || (h[0] == 0x1f && h[1] == 0x8b))
            return Format::Nifti;
    }
    if (at(208, "MAP"))
        return Format::Mrc;
    const std::string text(h.begin(), h.end());
    if (text.find("ObjectType") != std::string::npos || text.find("NDims") != std::string::npos)
        return Format::MetaImage;
    if (text.find("<VTKFile") != std::string::npos)
        return Format::Vti;
    fail(path, "unknown file format: use a known extension (.nrrd .nhdr .nii .nii.gz .hdr .mhd .mha .vdb .mrc .map .ccp4 .cube "
               ".tif .tiff .vti .vtk), give a DICOM file or folder, or give a raw layout");
}

Format formatOf(const std::string& path, const OpenOptions& opt)
{
    if (opt.raw)
        return Format::Raw;
    if (io::isDirectory(path)) {
        // A folder is one volume: its DICOM series, else its TIFF images as a stack.
        bool tiff = false;
        for (const std::string& f : io::listFolder(path)) {
            if (io::isDicomFile(f))
                return Format::Dicom;
            tiff = tiff || io::isTiffFile(f);
        }
        if (tiff)
            return Format::Tiff;
        fail(path, "is a directory without DICOM files or TIFF images");
    }
    if (io::isDicomFile(path) || endsWithCI(path, ".dcm") || endsWithCI(path, ".dicom"))
        return Format::Dicom; // by content, whatever the name (.dcm without "DICM" is refused there)
    if (endsWithCI(path, ".tif") || endsWithCI(path, ".tiff"))
        return Format::Tiff;
    if (endsWithCI(path, ".vti"))
        return Format::Vti;
    if (endsWithCI(path, ".vtk"))
        return Format::VtkLegacy;
    if (endsWithCI(path, ".nrrd") || endsWithCI(path, ".nhdr"))
        return Format::Nrrd;
    if (endsWithCI(path, ".nii") || endsWithCI(path, ".nii.gz") || endsWithCI(path, ".hdr") || endsWithCI(path, ".img") ||
        endsWithCI(path, ".img.gz") || endsWithCI(path, ".hdr.gz"))
        return Format::Nifti;
    if (endsWithCI(path, ".mhd") || endsWithCI(path, ".mha"))
        return Format::MetaImage;
    if (endsWithCI(path, ".vdb"))
        return Format::Vdb;
    if (endsWithCI(path, ".mrc") || endsWithCI(path, ".map") || endsWithCI(path, ".ccp4") || endsWithCI(path, ".mrcs"))
        return Format::Mrc;
    if (endsWithCI(path, ".cube") || endsWithCI(path, ".cub"))
        return Format::Cube;
    if (endsWithCI(path, ".raw")) {
        io::fileSize(path);
        fail(path, "is a raw volume: its dimensions, value type and byte order must be given (a raw layout such as "
                   "\"256x256x128:uint16:le\")");
    }
    return sniff(path);
}

FileVolume readFile(const std::string& path, const OpenOptions& opt)
{
    switch (formatOf(path, opt)) {
    case Format::Nrrd: return io::readNrrd(path, opt);
    case Format::Nifti: return io::readNifti(path, opt);
    case Format::MetaImage: return io::readMetaImage(path, opt);
    case Format::Raw: return io::readRaw(path, *opt.raw, opt);
    case Format::Vdb: return io::readVdb(path, opt);
    case Format::Mrc: return io::readMrc(path, opt);
    case Format::Cube: return io::readCube(path, opt);
    case Format::Dicom: return io::readDicom(path, opt);
    case Format::Tiff: return io::readTiff(path, opt);
    case Format::Vti: return io::readVti(path, opt);
    case Format::VtkLegacy: return io::readVtkLegacy(path, opt);
    }
    fail(path, "unknown file format");
}

/// Otsu's threshold of a histogram over `range`: a reasonable default isovalue for scans.
double otsu(const std::vector<std::int64_t>& h, glm::dvec2 range)
{
    const std::size_t n = h.size();
    double total = 0, sumAll = 0;
    for (std::size_t i = 0; i < n; ++i) {
        total += double(h[i]);
        sumAll += double(i) * double(h[i]);
    }
    if (total <= 0 || range.y <= range.x)
        return range.x;
    double w0 = 0, sum0 = 0, best = -1;
    std::size_t bestT = n / 2;
    for (std::size_t t = 1; t < n; ++t) {
        w0 += double(h[t - 1]);
        sum0 += double(t - 1) * double(h[t - 1]);
        const double w1 = total - w0;
        if (w0 <= 0 || w1 <= 0)
            continue;
        const double m0 = sum0 / w0, m1 = (sumAll - sum0) / w1;
        const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if (between > best) {
            best = between;
            bestT = t;
        }
    }
    return range.x + (range.y - range.x) * double(bestT) / double(n);
}

/// Fills the geometry part of `info` from the axis map (orientation, dims, spacing, box, warnings).
void describeGeometry(const io::AxisMap& m, const GridSpec& grid, VolumeInfo& info)
{
    info.orientation = m.orientation;
    for (const auto& w : m.warnings)
        info.warnings.push_back(w);
    info.dims = m.dims;
    info.fileDims = m.fileDims;
    info.spacing = m.spacing;
    info.origin = m.origin;
    info.box = grid.box;
}

/// Reorients `fv` to positive world axes (see open.h) and fills `out` and the geometry in `info`.
void reorient(const std::string& path, FileVolume& fv, SampledField& out, VolumeInfo& info)
{
    const io::AxisMap m = io::mapAxes(fv.dims, fv.axes, fv.origin);
    const glm::ivec3 dims = m.dims;
    if (m.identity()) {
        out.values = std::move(fv.values);
    } else {
        const std::int64_t fileStride[3] = {1, fv.dims.x, std::int64_t(fv.dims.x) * fv.dims.y};
        std::int64_t base = 0, step[3];
        for (int r = 0; r < 3; ++r) {
            const int a = m.fileAxisOf[r];
            step[r] = m.flip[r] ? -fileStride[a] : fileStride[a];
            if (m.flip[r])
                base += std::int64_t(fv.dims[a] - 1) * fileStride[a];
        }
        out.values.resize(fv.values.size());
        const std::vector<float>& src = fv.values;
        parallelFor(
            std::int64_t(dims.y) * dims.z,
            [&](std::int64_t b, std::int64_t e) {
                for (std::int64_t row = b; row < e; ++row) {
                    const std::int64_t j = row % dims.y, k = row / dims.y;
                    std::int64_t s = base + j * step[1] + k * step[2];
                    float* dst = out.values.data() + std::size_t(row) * std::size_t(dims.x);
                    for (int i = 0; i < dims.x; ++i, s += step[0])
                        dst[i] = src[std::size_t(s)];
                }
            },
            nullptr, "", 16);
        fv.values = {};
    }
    out.grid = m.grid();
    describeGeometry(m, out.grid, info);
    try {
        out.grid.validate();
    } catch (const InputError& e) {
        fail(path, e.what());
    }
}

/// The volume stays in the file's sparse form: a BlockVolume over it, statistics from its own
/// exact valueRange()/histogram(). The box may exceed kMaxTotalCells (a dense build of it then
/// fails in readAllBlocks); the reader has checked the per-axis limit and the memory it holds.
FieldInput openBlocks(const std::string& path, FileVolume& fv, VolumeInfo& info)
{
    const io::AxisMap m = io::mapAxes(fv.dims, fv.axes, fv.origin);
    const GridSpec grid = m.grid();
    describeGeometry(m, grid, info);
    if (!grid.box.valid())
        fail(path, "domain box is empty or not finite");
    std::shared_ptr<const BlockVolume> blocks = fv.blocks(m, info.description);
    fv.blocks = nullptr;
    info.valueRange = blocks->valueRange();
    info.histogram = blocks->histogram(kInfoHistogramBins);
    info.defaultIsovalue = fv.isoHint ? *fv.isoHint : otsu(info.histogram, info.valueRange);
    FieldInput in;
    in.blocks = std::move(blocks);
    in.defaultIsovalue = info.defaultIsovalue;
    in.description = info.description;
    return in;
}

FieldInput openFile(const std::string& path, const OpenOptions& opt, VolumeInfo& info)
{
    if (path.empty())
        throw InputError("no input given (empty file name)");
    FileVolume fv = readFile(path, opt);
    if (!fv.blocks && fv.values.size() != std::size_t(std::int64_t(fv.dims.x) * fv.dims.y * fv.dims.z))
        fail(path, "internal error: the reader returned " + std::to_string(fv.values.size()) + " values");
    info.format = fv.format;
    info.valueType = valueTypeName(fv.type);
    info.vdbGrids = fv.vdbGrids;
    info.vdbGrid = fv.vdbGrid;
    info.spatialUnit = fv.spatialUnit;
    info.modality = fv.modality;
    info.seriesUid = fv.seriesUid;
    info.sliceCount = fv.sliceCount;
    info.description = baseName(path) + (fv.vdbGrid.empty() ? "" : " [" + fv.vdbGrid + "]");
    for (auto& w : fv.warnings)
        info.warnings.push_back(std::move(w));

    if (fv.blocks)
        return openBlocks(path, fv, info);
    auto field = std::make_shared<SampledField>();
    reorient(path, fv, *field, info);
    info.nonFiniteReplaced = replaceNonFinite(*field);
    if (info.nonFiniteReplaced > 0)
        info.warnings.push_back(std::to_string(info.nonFiniteReplaced) +
                                " NaN/Inf voxels were replaced by the nearest finite value along x (then y, then z).");
    info.valueRange = field->valueRange();
    if (!std::isfinite(info.valueRange.x) || !std::isfinite(info.valueRange.y))
        info.valueRange = glm::dvec2(0.0);
    info.histogram = histogram(field->values, info.valueRange, kInfoHistogramBins);
    info.defaultIsovalue = fv.isoHint ? *fv.isoHint : otsu(info.histogram, info.valueRange);
    field->description = info.description;
    try {
        field->validate();
    } catch (const InputError& e) {
        fail(path, e.what());
    }

    FieldInput in;
    in.volume = field;
    in.defaultIsovalue = info.defaultIsovalue;
    in.description = info.description;
    return in;
}

/// Statistics of a source over a 32^3 probe grid (for the isovalue slider of analytic fields).
void probeSource(const FieldSource& src, VolumeInfo& info)
{
    const int n = 32;
    GridSpec g;
    g.dims = glm::ivec3(n);
    g.box = src.domain();
    std::vector<float> values(std::size_t(n) * n * n);
    parallelFor(
        std::int64_t(n) * n,
        [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t row = b; row < e; ++row)
                for (int i = 0; i < n; ++i)
                    values[std::size_t(row) * n + std::size_t(i)] =
                        float(src.value(g.cellCenterWS(i, int(row % n), int(row / n))));
        },
        nullptr, "", 4);
    std::int64_t bad = 0;
    for (float v : values)
        if (!std::isfinite(v))
            ++bad;
    if (bad)
        info.warnings.push_back("The field is not finite at " + std::to_string(bad) + " of " + std::to_string(values.size()) +
                                " probe points.");
    SampledField tmp;
    tmp.grid = g;
    tmp.values = std::move(values);
    info.valueRange = tmp.valueRange();
    if (!std::isfinite(info.valueRange.x) || !std::isfinite(info.valueRange.y))
        info.valueRange = glm::dvec2(0.0);
    info.histogram = histogram(tmp.values, info.valueRange, kInfoHistogramBins);
    info.dims = g.dims;
    info.fileDims = g.dims;
    info.box = g.box;
    info.spacing = g.cellSizeWS();
    info.origin = g.cellCenterWS(0, 0, 0);
    info.valueType = "double";
}

} // namespace

namespace io {

GridSpec AxisMap::grid() const
{
    GridSpec g;
    g.dims = dims;
    g.box.lo = origin - 0.5 * spacing;
    g.box.hi = origin + (glm::dvec3(dims) - 0.5) * spacing;
    return g;
}

AxisMap mapAxes(const glm::ivec3& fileDims, const glm::dmat3& axes, const glm::dvec3& fileOrigin)
{
    AxisMap m;
    m.fileDims = fileDims;
    int world[3] = {0, 1, 2};
    bool flip[3] = {false, false, false};
    double len[3] = {1, 1, 1};
    glm::dmat3 cols = axes;
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 c = cols[a];
        const double l = glm::length(c);
        if (!(l > 0) || !std::isfinite(l)) {
            m.warnings.push_back(std::string("File axis ") + "ijk"[a] + " has no usable voxel step; spacing 1 along world " +
                                 "xyz"[a] + " assumed.");
            c = glm::dvec3(0.0);
            c[a] = 1.0;
            cols[a] = c;
        }
        len[a] = glm::length(cols[a]);
        int r = 0;
        for (int q = 1; q < 3; ++q)
            if (std::fabs(cols[a][q]) > std::fabs(cols[a][r]))
                r = q;
        world[a] = r;
        flip[a] = cols[a][r] < 0;
    }
    if (world[0] == world[1] || world[0] == world[2] || world[1] == world[2]) {
        m.warnings.push_back("The direction matrix does not map the file axes to distinct world axes; file axes i, j, k are used "
                             "as x, y, z with their step lengths.");
        for (int a = 0; a < 3; ++a) {
            world[a] = a;
            flip[a] = false;
        }
    } else {
        double worst = 0;
        for (int a = 0; a < 3; ++a)
            worst = std::max(worst, std::acos(std::min(1.0, std::fabs(cols[a][world[a]]) / len[a])) * 180.0 / M_PI);
        if (worst > 0.01) {
            std::ostringstream os;
            os << std::setprecision(3) << "The direction matrix is oblique (axes up to " << worst
               << " degrees off the world axes); the rotation is ignored, only axis order, flips and spacing are kept.";
            m.warnings.push_back(os.str());
        }
    }
    glm::dvec3 corner = fileOrigin; // world position of the voxel that becomes (0,0,0)
    for (int a = 0; a < 3; ++a)
        if (flip[a])
            corner += double(fileDims[a] - 1) * cols[a];
    for (int a = 0; a < 3; ++a) {
        m.dims[world[a]] = fileDims[a];
        m.spacing[world[a]] = len[a];
        m.origin[world[a]] = corner[world[a]];
        m.fileAxisOf[world[a]] = a;
        m.flip[world[a]] = flip[a];
    }
    std::ostringstream orient;
    for (int r = 0; r < 3; ++r)
        orient << (r ? " " : "") << "xyz"[r] << "=" << (m.flip[r] ? "-" : "+") << "ijk"[m.fileAxisOf[r]];
    m.orientation = orient.str();
    return m;
}

} // namespace io

FieldInput openInput(const std::string& spec, const OpenOptions& opt, VolumeInfo* infoOut)
{
    VolumeInfo info;
    info.spec = spec;
    FieldInput in;
    try {
        if (startsWith(spec, "analytic:")) {
            std::shared_ptr<const FieldSource> src = makeAnalytic(spec.substr(9));
            info.format = "analytic";
            info.description = src->description();
            info.defaultIsovalue = src->defaultIsovalue();
            if (infoOut)
                probeSource(*src, info);
            in.source = src;
            in.defaultIsovalue = info.defaultIsovalue;
            in.description = info.description;
        } else if (startsWith(spec, "expr:")) {
            std::shared_ptr<const FieldSource> src = io::makeExpressionSource(spec.substr(5), opt.exprBox);
            info.format = "expression";
            info.description = src->description();
            info.defaultIsovalue = src->defaultIsovalue();
            if (infoOut)
                probeSource(*src, info);
            in.source = src;
            in.defaultIsovalue = info.defaultIsovalue;
            in.description = info.description;
        } else if (startsWith(spec, "dicom:") || startsWith(spec, "vti:")) {
            // "dicom:UID|PATH", "vti:ARRAY|PATH": the choice, then the file.
            const std::size_t colon = spec.find(':'), bar = spec.find('|');
            if (bar == std::string::npos)
                throw InputError(displayPath(spec) + ": expected " + spec.substr(0, colon) + ":" +
                                 (spec[0] == 'd' ? "SERIES_UID" : "ARRAY") + "|PATH");
            OpenOptions o = opt;
            (spec[0] == 'd' ? o.dicomSeries : o.vtkArray) = spec.substr(colon + 1, bar - colon - 1);
            in = openFile(spec.substr(bar + 1), o, info);
        } else {
            in = openFile(spec, opt, info);
        }
    } catch (const InputError& e) {
        throw InputError(displayPath(e.what())); // messages echo user text: keep them UTF-8
    } catch (const std::bad_alloc&) {
        throw InputError(displayPath(spec) + ": out of memory while reading");
    } catch (const std::exception& e) {
        throw InputError(displayPath(spec) + ": internal error while reading: " + e.what());
    }
    if (infoOut)
        *infoOut = std::move(info);
    return in;
}

VolumeInfo inspectInput(const std::string& spec, const OpenOptions& opt)
{
    VolumeInfo info;
    openInput(spec, opt, &info);
    return info;
}

std::string formatInfo(const VolumeInfo& info)
{
    std::ostringstream os;
    os << std::setprecision(6);
    auto vec = [&](const glm::dvec3& v) {
        std::ostringstream s;
        s << std::setprecision(6) << v.x << " x " << v.y << " x " << v.z;
        return s.str();
    };
    os << "input:        " << displayPath(info.spec) << "\n";
    os << "format:       " << info.format << "\n";
    if (!info.description.empty())
        os << "description:  " << info.description << "\n";
    const bool sampled = info.format != "analytic" && info.format != "expression";
    if (sampled) {
        os << "dimensions:   " << info.dims.x << " x " << info.dims.y << " x " << info.dims.z << " voxels";
        if (info.fileDims != info.dims)
            os << " (file order " << info.fileDims.x << " x " << info.fileDims.y << " x " << info.fileDims.z << ")";
        os << "\n";
        os << "spacing:      " << vec(info.spacing) << "\n";
        os << "origin:       " << vec(info.origin) << "  (centre of the first voxel)\n";
        if (!info.orientation.empty())
            os << "orientation:  " << info.orientation << "\n";
        if (!info.spatialUnit.empty())
            os << "unit:         " << info.spatialUnit << "\n";
        if (!info.modality.empty())
            os << "modality:     " << info.modality << "\n";
        if (!info.seriesUid.empty())
            os << "series UID:   " << info.seriesUid << "\n";
        if (info.sliceCount > 0)
            os << (info.format == "DICOM" ? "slices:       " : "pages:        ") << info.sliceCount << "\n";
    } else {
        os << "probe grid:   " << info.dims.x << " x " << info.dims.y << " x " << info.dims.z << " points\n";
    }
    os << "domain:       [" << info.box.lo.x << ", " << info.box.hi.x << "] x [" << info.box.lo.y << ", " << info.box.hi.y << "] x ["
       << info.box.lo.z << ", " << info.box.hi.z << "]\n";
    os << "value type:   " << info.valueType << "\n";
    os << "value range:  " << info.valueRange.x << " .. " << info.valueRange.y << "\n";
    os << "isovalue:     " << info.defaultIsovalue << " (suggested)\n";
    if (info.nonFiniteReplaced > 0)
        os << "non-finite:   " << info.nonFiniteReplaced << " voxels replaced\n";
    if (!info.vdbGrids.empty()) {
        os << "vdb grids:   ";
        for (const auto& g : info.vdbGrids)
            os << " \"" << g.name << "\" (" << g.type << ", " << g.gridClass << (g.name == info.vdbGrid ? ", read" : "") << ")";
        os << "\n";
    }
    if (!info.histogram.empty()) {
        // A coarse 16-column sparkline of the histogram (log scale).
        static const char* levels = " .:-=+*#%@";
        const std::size_t cols = 16, per = (info.histogram.size() + cols - 1) / cols;
        std::vector<double> agg(cols, 0.0);
        for (std::size_t i = 0; i < info.histogram.size(); ++i)
            agg[std::min(cols - 1, i / per)] += double(info.histogram[i]);
        double mx = 0;
        for (double v : agg)
            mx = std::max(mx, std::log1p(v));
        os << "histogram:    |";
        for (double v : agg)
            os << levels[mx > 0 ? std::min(9, int(std::log1p(v) / mx * 9.0 + 0.5)) : 0];
        os << "|\n";
    }
    for (const auto& w : info.warnings)
        os << "warning:      " << w << "\n";
    return os.str();
}

} // namespace polyiso
