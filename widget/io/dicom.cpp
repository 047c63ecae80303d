// DICOM series through GDCM: every DICOM Part 10 file ("DICM" at byte 128) of a folder is read up
// to its pixel data, the files are grouped by Series Instance UID, the chosen series' slices are
// sorted by their position along the slice normal (never by name or instance number), the slice
// step is taken from the positions (not Slice Thickness), and each slice's pixels are decoded by
// GDCM (uncompressed, RLE, JPEG, JPEG-LS, JPEG 2000 as GDCM's codecs allow) and rescaled with its
// own Rescale Slope/Intercept. World coordinates are DICOM patient coordinates (LPS, mm); an
// oblique Image Orientation goes through mapAxes like NIfTI/NRRD direction matrices.
// GDCM keeps global state (its trace switches, dictionaries), so all GDCM calls are serialised.
#include "io/dicomcheck.h"
#include "io/readers.h"

#include <gdcmDataSet.h>
#include <gdcmImage.h>
#include <gdcmFile.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>

namespace polyiso::io {

namespace {

std::mutex& gdcmMutex()
{
    static std::mutex m;
    return m;
}

const gdcm::Tag kPixelData(0x7fe0, 0x0010);

/// What a slice's header says (read up to the pixel data).
struct SliceHeader {
    std::string file;
    std::string seriesUid, modality, sopClass, description;
    int rows = 0, cols = 0, samples = 1, frames = 1, bitsAllocated = 0;
    bool hasPosition = false, hasOrientation = false, hasPixelSpacing = false;
    glm::dvec3 position{0.0};
    glm::dvec3 rowDir{1, 0, 0}, colDir{0, 1, 0};
    double rowSpacing = 1, colSpacing = 1; ///< PixelSpacing: between rows, between columns
    double slope = 1, intercept = 0, thickness = 0;
    double along = 0; ///< position along the series normal (set when sorting)
};

std::string trimmed(std::string s)
{
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
        s.pop_back();
    std::size_t b = 0;
    while (b < s.size() && s[b] == ' ')
        ++b;
    return s.substr(b);
}

/// The text value of a tag ("" if absent or empty), at most 1024 bytes.
std::string text(const gdcm::DataSet& ds, const gdcm::Tag& tag)
{
    if (!ds.FindDataElement(tag))
        return {};
    const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
    if (!bv || !bv->GetPointer())
        return {};
    return trimmed(std::string(bv->GetPointer(), std::min<std::size_t>(bv->GetLength(), 1024)));
}

/// A tag's text at the top level or, for enhanced (functional-group) files, in the first item of
/// the per-frame or shared functional groups' plane position, plane orientation, pixel measures
/// or pixel value transformation sequence.
std::string lookup(const gdcm::DataSet& ds, const gdcm::Tag& tag)
{
    std::string v = text(ds, tag);
    if (!v.empty())
        return v;
    auto firstItem = [](const gdcm::DataSet& d, const gdcm::Tag& t) -> const gdcm::DataSet* {
        if (!d.FindDataElement(t))
            return nullptr;
        const gdcm::SmartPointer<gdcm::SequenceOfItems> sq = d.GetDataElement(t).GetValueAsSQ();
        if (!sq || sq->GetNumberOfItems() < 1)
            return nullptr;
        return &sq->GetItem(1).GetNestedDataSet();
    };
    static const gdcm::Tag groups[] = {gdcm::Tag(0x5200, 0x9230), gdcm::Tag(0x5200, 0x9229)};
    static const gdcm::Tag macros[] = {gdcm::Tag(0x0020, 0x9113), gdcm::Tag(0x0020, 0x9116), gdcm::Tag(0x0028, 0x9110),
                                       gdcm::Tag(0x0028, 0x9145)};
    for (const gdcm::Tag& g : groups)
        if (const gdcm::DataSet* item = firstItem(ds, g))
            for (const gdcm::Tag& m : macros)
                if (const gdcm::DataSet* inner = firstItem(*item, m)) {
                    v = text(*inner, tag);
                    if (!v.empty())
                        return v;
                }
    return {};
}

/// A backslash-separated list of decimal strings (DS/IS) of exactly `n` finite numbers.
bool numbers(const std::string& s, int n, double* out)
{
    std::size_t pos = 0;
    for (int i = 0; i < n; ++i) {
        if (pos > s.size())
            return false;
        const std::size_t end = std::min(s.find('\\', pos), s.size());
        const std::string item = trimmed(s.substr(pos, end - pos));
        char* stop = nullptr;
        out[i] = std::strtod(item.c_str(), &stop);
        if (item.empty() || stop != item.c_str() + item.size() || !std::isfinite(out[i]))
            return false;
        pos = end + 1;
    }
    return pos > s.size(); // no further values
}

/// An unsigned short (US) element: `absent` if it is absent or empty, -1 if it is malformed.
int ushortValue(const gdcm::DataSet& ds, const gdcm::Tag& tag, int absent = -1)
{
    if (!ds.FindDataElement(tag) || ds.GetDataElement(tag).IsEmpty())
        return absent;
    const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
    if (!bv || bv->GetLength() != 2 || !bv->GetPointer())
        return -1;
    std::uint16_t v = 0;
    std::memcpy(&v, bv->GetPointer(), 2); // GDCM holds values in host order
    return int(v);
}

/// Reads the header of one DICOM file; false if GDCM cannot parse it.
bool readHeader(const std::string& file, SliceHeader& h, std::string& why)
{
    std::int64_t size = 0;
    try {
        size = fileSize(file);
    } catch (const InputError& e) {
        why = e.what();
        return false;
    }
    if (size > (std::int64_t(1) << 32)) {
        why = "it is larger than 4 GiB";
        return false;
    }
    why = dicomStructureProblem(readFileRange(file, 0, size));
    if (!why.empty())
        return false;
    gdcm::Reader r;
    r.SetFileName(file.c_str());
    if (!r.ReadUpToTag(kPixelData)) {
        why = "GDCM cannot parse it";
        return false;
    }
    const gdcm::DataSet& ds = r.GetFile().GetDataSet();
    h.file = file;
    h.seriesUid = text(ds, gdcm::Tag(0x0020, 0x000e));
    h.modality = text(ds, gdcm::Tag(0x0008, 0x0060));
    h.sopClass = text(ds, gdcm::Tag(0x0008, 0x0016));
    h.description = text(ds, gdcm::Tag(0x0008, 0x103e));
    h.rows = ushortValue(ds, gdcm::Tag(0x0028, 0x0010));
    h.cols = ushortValue(ds, gdcm::Tag(0x0028, 0x0011));
    h.samples = ushortValue(ds, gdcm::Tag(0x0028, 0x0002), 1);
    h.bitsAllocated = ushortValue(ds, gdcm::Tag(0x0028, 0x0100));
    const std::string frames = text(ds, gdcm::Tag(0x0028, 0x0008));
    double f = 1;
    h.frames = frames.empty() ? 1 : numbers(frames, 1, &f) && f >= 0 && f < 1e9 ? int(f) : -1;
    double v[6];
    h.hasPosition = numbers(lookup(ds, gdcm::Tag(0x0020, 0x0032)), 3, v);
    if (h.hasPosition)
        h.position = glm::dvec3(v[0], v[1], v[2]);
    h.hasOrientation = numbers(lookup(ds, gdcm::Tag(0x0020, 0x0037)), 6, v);
    if (h.hasOrientation) {
        h.rowDir = glm::dvec3(v[0], v[1], v[2]);
        h.colDir = glm::dvec3(v[3], v[4], v[5]);
    }
    h.hasPixelSpacing = numbers(lookup(ds, gdcm::Tag(0x0028, 0x0030)), 2, v) && v[0] > 0 && v[1] > 0;
    if (h.hasPixelSpacing) {
        h.rowSpacing = v[0];
        h.colSpacing = v[1];
    }
    if (numbers(lookup(ds, gdcm::Tag(0x0028, 0x1053)), 1, v))
        h.slope = v[0];
    if (numbers(lookup(ds, gdcm::Tag(0x0028, 0x1052)), 1, v))
        h.intercept = v[0];
    if (numbers(lookup(ds, gdcm::Tag(0x0018, 0x0050)), 1, v))
        h.thickness = v[0];
    return true;
}

std::optional<ValueType> fromGdcm(const gdcm::PixelFormat& pf)
{
    switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::INT8: return ValueType::Int8;
    case gdcm::PixelFormat::UINT8: return ValueType::UInt8;
    case gdcm::PixelFormat::INT16: return ValueType::Int16;
    case gdcm::PixelFormat::UINT16: return ValueType::UInt16;
    case gdcm::PixelFormat::INT32: return ValueType::Int32;
    case gdcm::PixelFormat::UINT32: return ValueType::UInt32;
    case gdcm::PixelFormat::INT64: return ValueType::Int64;
    case gdcm::PixelFormat::UINT64: return ValueType::UInt64;
    case gdcm::PixelFormat::FLOAT32: return ValueType::Float32;
    case gdcm::PixelFormat::FLOAT64: return ValueType::Float64;
    default: return std::nullopt;
    }
}

/// The slice's image for GDCM's codecs, built here from the pixel module's values instead of by
/// gdcm::ImageReader: its PixmapReader reads those values through gdcm::Attribute, which asserts
/// (aborts, in Debian's build) on a value of another VR or length, on an unknown Recognition Code
/// and more. Each value is checked here and the image gets only values that passed. Returns ""
/// or what is wrong.
std::string imageOf(const gdcm::File& file, gdcm::Image& im)
{
    const gdcm::DataSet& ds = file.GetDataSet();
    const int rows = ushortValue(ds, gdcm::Tag(0x0028, 0x0010)), cols = ushortValue(ds, gdcm::Tag(0x0028, 0x0011));
    // Absent optional values take the defaults GDCM and old ACR-NEMA files assume.
    const int samples = ushortValue(ds, gdcm::Tag(0x0028, 0x0002), 1);
    const int allocated = ushortValue(ds, gdcm::Tag(0x0028, 0x0100));
    const int stored = ushortValue(ds, gdcm::Tag(0x0028, 0x0101), allocated);
    const int highBit = ushortValue(ds, gdcm::Tag(0x0028, 0x0102), stored - 1);
    const int representation = ushortValue(ds, gdcm::Tag(0x0028, 0x0103), 0);
    if (rows <= 0 || cols <= 0)
        return "Rows/Columns (0028,0010/0011) are missing, zero or not an unsigned short";
    if (samples != 1)
        return "Samples per Pixel (0028,0002) is missing or not 1 (only single-channel images are scalar fields)";
    if (allocated != 8 && allocated != 16 && allocated != 32)
        return "Bits Allocated (0028,0100) is " + (allocated < 0 ? std::string("missing or malformed") : std::to_string(allocated)) +
               " (8, 16 or 32 are read)";
    // GDCM's codecs assert on 8 or 32 bits allocated with fewer stored, and shift by undefined
    // amounts when High Bit is not Bits Stored - 1.
    if (stored < 1 || stored > allocated || highBit != stored - 1 || (allocated != 16 && stored != allocated))
        return "Bits Stored/High Bit (0028,0101/0102) are " + std::to_string(stored) + "/" + std::to_string(highBit) + " for " +
               std::to_string(allocated) + " bits allocated (High Bit must be Bits Stored - 1, and only 16 bits may store fewer)";
    if (representation != 0 && representation != 1)
        return "Pixel Representation (0028,0103) is missing or not 0 or 1";
    const std::string photometric = text(ds, gdcm::Tag(0x0028, 0x0004));
    gdcm::PhotometricInterpretation::PIType pi = gdcm::PhotometricInterpretation::MONOCHROME2;
    if (photometric == "MONOCHROME1")
        pi = gdcm::PhotometricInterpretation::MONOCHROME1;
    else if (!photometric.empty() && photometric != "MONOCHROME2")
        return "Photometric Interpretation (0028,0004) is '" + photometric.substr(0, 32) + "' (MONOCHROME1 or MONOCHROME2 are read)";

    const std::size_t bytes = std::size_t(rows) * std::size_t(cols) * std::size_t(allocated / 8);
    if (bytes > (std::size_t(1) << 31)) // GDCM sizes buffers in 32-bit unsigned arithmetic
        return "its image of " + std::to_string(cols) + "x" + std::to_string(rows) + " pixels is larger than 2 GiB";
    const gdcm::TransferSyntax ts = file.GetHeader().GetDataSetTransferSyntax();
    if (!ts.IsValid() || ts == gdcm::TransferSyntax::TS_END || ts == gdcm::TransferSyntax::ImplicitVRBigEndianPrivateGE)
        return "its transfer syntax is unknown or not supported";
    if (!ds.FindDataElement(kPixelData))
        return "it has no Pixel Data (7FE0,0010)";
    const gdcm::DataElement& pixels = ds.GetDataElement(kPixelData);
    if (ts.IsEncapsulated()) {
        const gdcm::SequenceOfFragments* f = pixels.GetSequenceOfFragments();
        if (!f)
            return "its transfer syntax is compressed (" + std::string(gdcm::TransferSyntax::GetTSString(ts)) +
                   ") but its pixel data is not encapsulated";
        DicomPixels px;
        px.transferSyntax = gdcm::TransferSyntax::GetTSString(ts);
        px.rows = rows;
        px.cols = cols;
        px.bitsAllocated = allocated;
        px.bitsStored = stored;
        for (unsigned i = 0; i < f->GetNumberOfFragments(); ++i) {
            const gdcm::ByteValue* bv = f->GetFragment(i).GetByteValue();
            px.fragments.emplace_back(bv && bv->GetPointer() ? reinterpret_cast<const unsigned char*>(bv->GetPointer()) : nullptr,
                                      bv && bv->GetPointer() ? std::size_t(bv->GetLength()) : 0);
        }
        const std::string why = dicomCodecProblem(px);
        if (!why.empty())
            return why;
    } else {
        const gdcm::ByteValue* bv = pixels.GetByteValue();
        if (!bv || !bv->GetPointer() || bv->GetLength() < bytes)
            return "the pixel data holds " + std::to_string(bv && bv->GetPointer() ? std::size_t(bv->GetLength()) : 0) +
                   " bytes where " + std::to_string(bytes) + " are expected";
        // Big endian: GDCM swaps OW words as it reads and leaves OB bytes alone.
        if (ts == gdcm::TransferSyntax::ExplicitVRBigEndian &&
            !(allocated == 16 && pixels.GetVR() == gdcm::VR::OW) && !(allocated == 8 && pixels.GetVR() == gdcm::VR::OB))
            return "its big-endian pixel data of " + std::to_string(allocated) + " bits is stored as " +
                   gdcm::VR::GetVRString(pixels.GetVR()) + " (16 bits as OW or 8 bits as OB are read)";
    }
    im.SetNumberOfDimensions(2);
    im.SetDimension(0, unsigned(cols));
    im.SetDimension(1, unsigned(rows));
    im.SetPixelFormat(gdcm::PixelFormat(1, std::uint16_t(allocated), std::uint16_t(stored), std::uint16_t(highBit),
                                        std::uint16_t(representation)));
    im.SetPhotometricInterpretation(pi);
    im.SetTransferSyntax(ts);
    im.SetDataElement(pixels);
    return {};
}

std::string fmt(double v)
{
    std::ostringstream os;
    os << std::setprecision(6) << v;
    return os.str();
}

std::string baseName(const std::string& p)
{
    const std::size_t s = p.rfind('/');
    return displayPath(s == std::string::npos ? p : p.substr(s + 1));
}

std::string folderOf(const std::string& p)
{
    const std::size_t s = p.rfind('/');
    return s == std::string::npos ? std::string(".") : s == 0 ? std::string("/") : p.substr(0, s);
}

} // namespace

FileVolume readDicom(const std::string& path, const OpenOptions& opt)
{
    std::lock_guard<std::mutex> lock(gdcmMutex());
    // GDCM reports some damage only as a warning (a truncated Pixel Data is padded): its
    // messages go to a private log that is checked after each image is read.
    static std::ostringstream gdcmLog;
    gdcm::Trace::SetWarningStream(gdcmLog);
    gdcm::Trace::SetErrorStream(gdcmLog);
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetWarning(true);
    gdcm::Trace::SetError(true);
    gdcmLog.str("");

    const bool folder = isDirectory(path);
    std::string wantedSeries = opt.dicomSeries;
    if (!folder) {
        fileSize(path); // missing file, not a regular file: clear message
        if (!isDicomFile(path))
            fail(path, "is not a DICOM file (no \"DICM\" at byte 128)");
        SliceHeader h;
        std::string why;
        if (!readHeader(path, h, why))
            fail(path, "is a damaged DICOM file: " + why);
        if (h.rows <= 0 || h.cols <= 0)
            fail(path, "is a DICOM file without image data (SOP class " + (h.sopClass.empty() ? std::string("unknown") : h.sopClass) +
                           ", modality " + (h.modality.empty() ? std::string("unknown") : h.modality) + ")");
        if (wantedSeries.empty())
            wantedSeries = h.seriesUid;
    }

    // Every image slice of the folder, grouped by series.
    const std::string dir = folder ? path : folderOf(path);
    std::map<std::string, std::vector<SliceHeader>> series;
    int dicomFiles = 0, nonImage = 0;
    for (const std::string& file : listFolder(dir)) {
        if (!isDicomFile(file))
            continue;
        ++dicomFiles;
        SliceHeader h;
        std::string why;
        gdcmLog.str("");
        if (!readHeader(file, h, why)) // a slice left out would go unnoticed at the ends of a series
            fail(path, (file == path ? std::string("is") : baseName(file) + " is") + " a damaged DICOM file: " + why);
        if (h.rows <= 0 || h.cols <= 0) {
            ++nonImage;
            continue;
        }
        series[h.seriesUid].push_back(std::move(h));
    }
    if (series.empty()) {
        if (dicomFiles == 0)
            fail(path, "is a folder without DICOM files (none has \"DICM\" at byte 128)");
        fail(path, "holds " + std::to_string(dicomFiles) + " DICOM files but no image slices (" + std::to_string(nonImage) +
                       " without image data)");
    }
    auto listSeries = [&] {
        std::string s;
        for (const auto& [uid, slices] : series)
            s += (s.empty() ? "" : ", ") + (uid.empty() ? std::string("(no UID)") : uid) + " (" + std::to_string(slices.size()) +
                 " slices" + (slices[0].description.empty() ? "" : ", \"" + slices[0].description + "\"") + ")";
        return s;
    };
    std::vector<std::string> warnings;
    std::string uid = wantedSeries;
    if (!opt.dicomSeries.empty() || !folder) {
        if (!series.count(uid))
            fail(path, "has no DICOM series with Series Instance UID \"" + uid + "\"; the folder holds: " + listSeries());
    } else {
        std::size_t most = 0;
        for (const auto& [u, slices] : series)
            if (slices.size() > most) {
                most = slices.size();
                uid = u;
            }
        if (series.size() > 1)
            warnings.push_back("The folder holds " + std::to_string(series.size()) + " DICOM series: " + listSeries() +
                               "; the one with most slices (" + uid + ") was read. Choose another with dicom:UID|PATH.");
    }
    std::vector<SliceHeader>& slices = series[uid];
    const std::string name = "series " + (uid.empty() ? std::string("(no UID)") : uid);
    const SliceHeader& first = slices.front();

    // One geometry for every slice.
    if (slices.size() == 1)
        fail(path, "holds a single 2D DICOM image (" + name + " has one slice, " + baseName(first.file) +
                       "); a volume needs a series of at least 2 slices");
    for (const SliceHeader& s : slices) {
        if (s.frames != 1)
            fail(path, baseName(s.file) + " is a multi-frame DICOM image (" + std::to_string(s.frames) +
                           " frames); only series of single-frame slices can be opened");
        if (s.samples < 0)
            fail(path, baseName(s.file) + " has a malformed Samples per Pixel (0028,0002): not one unsigned short");
        if (s.samples != 1)
            fail(path, baseName(s.file) + " has " + std::to_string(s.samples) +
                           " samples per pixel (colour); only grey-scale images can be opened");
        if (s.rows != first.rows || s.cols != first.cols)
            fail(path, "the slices of " + name + " have mixed sizes: " + baseName(first.file) + " is " + std::to_string(first.cols) +
                           "x" + std::to_string(first.rows) + ", " + baseName(s.file) + " is " + std::to_string(s.cols) + "x" +
                           std::to_string(s.rows));
        if (!s.hasPosition || !s.hasOrientation)
            fail(path, baseName(s.file) + " has no valid Image Position/Orientation (Patient): the slices cannot be placed");
        if (glm::length(s.rowDir - first.rowDir) > 1e-3 || glm::length(s.colDir - first.colDir) > 1e-3)
            fail(path, "the slices of " + name + " have different orientations (" + baseName(first.file) + " and " + baseName(s.file) +
                           "); only parallel slices make a volume");
        if (std::fabs(s.rowSpacing - first.rowSpacing) > 1e-4 * first.rowSpacing ||
            std::fabs(s.colSpacing - first.colSpacing) > 1e-4 * first.colSpacing)
            fail(path, "the slices of " + name + " have different pixel spacings");
    }
    const glm::dvec3 rowDir = glm::normalize(first.rowDir), colDir = glm::normalize(first.colDir);
    if (!(glm::length(first.rowDir) > 0.5 && glm::length(first.colDir) > 0.5) || std::fabs(glm::dot(rowDir, colDir)) > 1e-3)
        fail(path, baseName(first.file) + " has an Image Orientation (Patient) whose row and column directions are not orthogonal unit vectors");
    const glm::dvec3 normal = glm::cross(rowDir, colDir);
    for (SliceHeader& s : slices)
        s.along = glm::dot(s.position, normal);
    std::sort(slices.begin(), slices.end(), [](const SliceHeader& a, const SliceHeader& b) { return a.along < b.along; });
    const std::size_t n = slices.size();
    const double extent = slices.back().along - slices.front().along;
    const double step = extent / double(n - 1);
    for (std::size_t k = 1; k < n; ++k) {
        const double gap = slices[k].along - slices[k - 1].along;
        if (gap < 1e-4 * std::max(1.0, std::fabs(step)))
            fail(path, baseName(slices[k - 1].file) + " and " + baseName(slices[k].file) + " of " + name +
                           " are at the same position along the slice normal (several echoes, phases or time points in one series?)");
        if (std::fabs(gap - step) > 0.01 * step)
            fail(path, "uneven slice spacing in " + name + ": " + fmt(gap) + " mm between " + baseName(slices[k - 1].file) + " and " +
                           baseName(slices[k].file) + " where the mean is " + fmt(step) + " mm (slices missing?)");
    }
    const std::int64_t dims[3] = {first.cols, first.rows, std::int64_t(n)};
    const std::int64_t count = checkVolumeSize(path, dims, 0, opt, ("DICOM " + name).c_str());

    FileVolume v;
    v.format = "DICOM";
    v.dims = glm::ivec3(first.cols, first.rows, int(n));
    v.axes[0] = rowDir * first.colSpacing; // along a row: the column index grows
    v.axes[1] = colDir * first.rowSpacing;
    v.axes[2] = (slices.back().position - slices.front().position) / double(n - 1);
    v.origin = slices.front().position;
    v.spatialUnit = "mm";
    v.modality = first.modality;
    v.seriesUid = uid;
    v.sliceCount = int(n);
    if (!first.hasPixelSpacing)
        warnings.push_back("The slices have no Pixel Spacing; 1 mm assumed.");
    if (first.thickness > 0 && std::fabs(first.thickness - std::fabs(step)) > 0.01 * std::fabs(step))
        warnings.push_back("Slice Thickness (" + fmt(first.thickness) + " mm) differs from the spacing of the slice positions (" +
                           fmt(std::fabs(step)) + " mm); the positions were used.");
    if (glm::length(glm::cross(glm::normalize(v.axes[2]), normal)) > 1e-3)
        warnings.push_back("The slice positions do not advance along the slice normal (gantry tilt or shear).");

    // Pixels, slice by slice.
    v.values.resize(std::size_t(count));
    const std::size_t plane = std::size_t(first.cols) * std::size_t(first.rows);
    std::vector<char> buf;
    for (std::size_t k = 0; k < n; ++k) {
        const SliceHeader& s = slices[k];
        gdcm::Reader r;
        r.SetFileName(s.file.c_str());
        gdcmLog.str("");
        if (!r.Read())
            fail(path, baseName(s.file) + ": GDCM cannot read its image (damaged or not an image)");
        if (gdcmLog.str().find("Incomplete Pixel Data") != std::string::npos)
            fail(path, baseName(s.file) + ": the pixel data is incomplete (the file is truncated)");
        gdcm::Image im;
        const std::string why = imageOf(r.GetFile(), im);
        if (!why.empty())
            fail(path, baseName(s.file) + ": " + why);
        const unsigned int* d = im.GetDimensions();
        if (im.GetNumberOfDimensions() < 2 || int(d[0]) != s.cols || int(d[1]) != s.rows ||
            (im.GetNumberOfDimensions() > 2 && d[2] != 1))
            fail(path, baseName(s.file) + ": the image is not the " + std::to_string(s.cols) + "x" + std::to_string(s.rows) +
                           " its header states");
        const gdcm::PixelFormat pf = im.GetPixelFormat();
        const std::optional<ValueType> t = fromGdcm(pf);
        if (!t || pf.GetSamplesPerPixel() != 1)
            fail(path, baseName(s.file) + ": unsupported pixel format (" + std::to_string(pf.GetBitsAllocated()) + " bits allocated, " +
                           std::to_string(pf.GetSamplesPerPixel()) + " samples per pixel)");
        if (k == 0)
            v.type = *t;
        else if (*t != v.type)
            fail(path, "the slices of " + name + " have mixed pixel types (" + valueTypeName(v.type) + " and " + valueTypeName(*t) +
                           " in " + baseName(s.file) + ")");
        const std::size_t bytes = plane * std::size_t(valueTypeSize(*t));
        if (im.GetBufferLength() != bytes)
            fail(path, baseName(s.file) + ": the pixel data holds " + std::to_string(im.GetBufferLength()) + " bytes where " +
                           std::to_string(bytes) + " are expected");
        buf.assign(bytes, 0);
        bool decoded = false;
        try {
            decoded = im.GetBuffer(buf.data());
        } catch (const std::exception& e) { // CharLS throws on streams it cannot size
            decoded = false;
        }
        if (!decoded)
            fail(path, baseName(s.file) + ": the pixel data cannot be decoded (transfer syntax " +
                           std::string(gdcm::TransferSyntax::GetTSString(im.GetTransferSyntax())) + ")");
        float* dst = v.values.data() + k * plane;
        convertToFloat(reinterpret_cast<const unsigned char*>(buf.data()), std::int64_t(plane), *t, false, dst);
        if (s.slope != 1.0 || s.intercept != 0.0)
            for (std::size_t i = 0; i < plane; ++i)
                dst[i] = float(double(dst[i]) * s.slope + s.intercept);
    }
    v.warnings = std::move(warnings);
    return v;
}

} // namespace polyiso::io
