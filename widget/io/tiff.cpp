// TIFF stacks through libtiff: the pages of a multi-page file, or of every TIFF file in a folder
// (natural sort of the names), become the slices; 8/16/32/64-bit integer and 32/64-bit float,
// one sample per pixel, stripped or tiled, any compression libtiff decodes. Spacing from ImageJ
// metadata (ImageDescription "ImageJ=...": spacing=, unit=, with X/YResolution as pixels per
// unit), OME-TIFF (PhysicalSizeX/Y/Z in the OME-XML description, parsed with tinyxml2), or a
// ResolutionUnit of centimetres (converted to mm); otherwise 1 per pixel. Row 0 of a page is
// file axis j = 0 and page 0 is k = 0, as ImageJ and Fiji show them.
// libtiff's errors are captured per handle (TIFFOpenExt with an error handler, libtiff >= 4.5).
#include "io/readers.h"

#include <tiffio.h>
#include <tinyxml2.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>

namespace polyiso::io {

namespace {

int captureError(TIFF*, void* user, const char* module, const char* fmt, va_list ap)
{
    auto* msg = static_cast<std::string*>(user);
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    if (msg->empty())
        *msg = std::string(module && *module ? std::string(module) + ": " : std::string()) + buf;
    return 1;
}

int ignoreWarning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

/// An open TIFF whose libtiff errors land in `error`.
struct TiffHandle {
    std::string error;
    TIFF* tif = nullptr;
    TiffHandle(const std::string& path, const OpenOptions& opt)
    {
        TIFFOpenOptions* o = TIFFOpenOptionsAlloc();
        TIFFOpenOptionsSetErrorHandlerExtR(o, captureError, &error);
        TIFFOpenOptionsSetWarningHandlerExtR(o, ignoreWarning, nullptr);
        TIFFOpenOptionsSetMaxSingleMemAlloc(o, tmsize_t(std::min<std::int64_t>(opt.memoryLimitBytes, std::int64_t(1) << 40)));
        tif = TIFFOpenExt(path.c_str(), "r", o);
        TIFFOpenOptionsFree(o);
    }
    ~TiffHandle()
    {
        if (tif)
            TIFFClose(tif);
    }
    std::string why() const { return error.empty() ? std::string("libtiff cannot read it") : "libtiff: " + error; }
};

struct Page {
    std::string file;
    tdir_t dir = 0;
    std::uint32_t width = 0, height = 0;
    ValueType type = ValueType::UInt8;
};

std::optional<ValueType> pageType(int bits, int format)
{
    if (format == SAMPLEFORMAT_IEEEFP)
        return bits == 32 ? std::optional(ValueType::Float32) : bits == 64 ? std::optional(ValueType::Float64) : std::nullopt;
    const bool sign = format == SAMPLEFORMAT_INT;
    if (format != SAMPLEFORMAT_UINT && !sign)
        return std::nullopt;
    switch (bits) {
    case 8: return sign ? ValueType::Int8 : ValueType::UInt8;
    case 16: return sign ? ValueType::Int16 : ValueType::UInt16;
    case 32: return sign ? ValueType::Int32 : ValueType::UInt32;
    case 64: return sign ? ValueType::Int64 : ValueType::UInt64;
    default: return std::nullopt;
    }
}

std::string baseName(const std::string& p)
{
    const std::size_t s = p.rfind('/');
    return displayPath(s == std::string::npos ? p : p.substr(s + 1));
}

/// Spacing and unit from the first page's metadata.
struct Calibration {
    glm::dvec3 spacing{1.0};
    bool xy = false, z = false;
    std::string unit;
    std::string source; // "ImageJ", "OME-TIFF", "resolution"
};

std::string unitName(std::string u)
{
    if (u == "micron" || u == "um" || u == "\\u00B5m" || u == "\xC2\xB5m" || u == "\xCE\xBCm")
        return "\xC2\xB5m";
    return u;
}

void readImageJ(const std::string& path, const std::string& desc, Calibration& c, bool resolutionKnown)
{
    std::istringstream in(desc);
    std::string line;
    while (std::getline(in, line)) {
        const std::size_t eq = line.find('=');
        if (eq == std::string::npos)
            continue;
        const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (key == "spacing" && end != value.c_str() && std::isfinite(v) && v > 0) {
            c.spacing.z = v;
            c.z = true;
        } else if (key == "unit") {
            c.unit = unitName(value);
        } else if ((key == "channels" || key == "frames") && end != value.c_str() && v > 1) {
            fail(path, "is an ImageJ hyperstack with " + value + " " + key + "; only single-channel z stacks can be opened");
        }
    }
    c.source = "ImageJ";
    if (!resolutionKnown)
        c.xy = false;
}

void readOme(const std::string& path, const std::string& desc, Calibration& c)
{
    tinyxml2::XMLDocument doc;
    if (doc.Parse(desc.c_str(), desc.size()) != tinyxml2::XML_SUCCESS)
        return; // not valid OME-XML: no calibration
    const tinyxml2::XMLElement* root = doc.RootElement();
    const tinyxml2::XMLElement* image = root ? root->FirstChildElement("Image") : nullptr;
    const tinyxml2::XMLElement* pixels = image ? image->FirstChildElement("Pixels") : nullptr;
    if (!pixels)
        return;
    const int sizeC = pixels->IntAttribute("SizeC", 1), sizeT = pixels->IntAttribute("SizeT", 1);
    if (sizeC > 1 || sizeT > 1)
        fail(path, "is an OME-TIFF with " + std::to_string(sizeC) + " channels and " + std::to_string(sizeT) +
                       " time points; only single-channel z stacks can be opened");
    const char* names[3] = {"PhysicalSizeX", "PhysicalSizeY", "PhysicalSizeZ"};
    for (int a = 0; a < 3; ++a) {
        const double v = pixels->DoubleAttribute(names[a], 0.0);
        if (v > 0 && std::isfinite(v)) {
            c.spacing[a] = v;
            if (a < 2)
                c.xy = true;
            else
                c.z = true;
        }
    }
    const char* unit = pixels->Attribute("PhysicalSizeXUnit");
    c.unit = unitName(unit ? unit : "\xC2\xB5m");
    c.source = "OME-TIFF";
}

Calibration calibrate(const std::string& path, TIFF* tif)
{
    Calibration c;
    float xr = 0, yr = 0;
    std::uint16_t ru = RESUNIT_NONE;
    const bool hasRes = TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xr) == 1 && TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yr) == 1 &&
                        xr > 0 && yr > 0 && std::isfinite(xr) && std::isfinite(yr);
    TIFFGetFieldDefaulted(tif, TIFFTAG_RESOLUTIONUNIT, &ru);
    if (hasRes) {
        c.spacing.x = 1.0 / double(xr);
        c.spacing.y = 1.0 / double(yr);
    }
    char* desc = nullptr;
    const std::string d = TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &desc) == 1 && desc ? std::string(desc) : std::string();
    if (d.rfind("ImageJ=", 0) == 0) {
        c.xy = hasRes;
        readImageJ(path, d, c, hasRes);
    } else if (d.find("<OME") != std::string::npos) {
        readOme(path, d, c);
    } else if (hasRes && ru == RESUNIT_CENTIMETER) {
        c.spacing.x *= 10.0;
        c.spacing.y *= 10.0;
        c.xy = true;
        c.unit = "mm";
        c.source = "resolution";
    }
    if (!c.xy)
        c.spacing.x = c.spacing.y = 1.0;
    return c;
}

/// The pages of one file (reduced-resolution pages skipped), appended to `pages`.
void scanPages(const std::string& file, const std::string& path, const OpenOptions& opt, std::vector<Page>& pages,
               Calibration* cal)
{
    TiffHandle h(file, opt);
    if (!h.tif)
        fail(path, (file == path ? std::string() : baseName(file) + ": ") + "is not a readable TIFF file (" + h.why() + ")");
    const std::size_t before = pages.size();
    tdir_t dir = 0;
    do {
        std::uint32_t subfile = 0;
        TIFFGetFieldDefaulted(h.tif, TIFFTAG_SUBFILETYPE, &subfile);
        if (subfile & FILETYPE_REDUCEDIMAGE)
            continue;
        Page p;
        p.file = file;
        p.dir = dir;
        std::uint16_t bits = 1, format = SAMPLEFORMAT_UINT, samples = 1;
        if (TIFFGetField(h.tif, TIFFTAG_IMAGEWIDTH, &p.width) != 1 || TIFFGetField(h.tif, TIFFTAG_IMAGELENGTH, &p.height) != 1)
            fail(path, baseName(file) + " page " + std::to_string(dir + 1) + " has no image width or length");
        TIFFGetFieldDefaulted(h.tif, TIFFTAG_BITSPERSAMPLE, &bits);
        TIFFGetFieldDefaulted(h.tif, TIFFTAG_SAMPLEFORMAT, &format);
        TIFFGetFieldDefaulted(h.tif, TIFFTAG_SAMPLESPERPIXEL, &samples);
        if (samples != 1)
            fail(path, baseName(file) + " page " + std::to_string(dir + 1) + " has " + std::to_string(samples) +
                           " samples per pixel (colour); only one sample per pixel can be opened");
        const auto t = pageType(bits, format);
        if (!t)
            fail(path, baseName(file) + " page " + std::to_string(dir + 1) + " has " + std::to_string(bits) + "-bit samples of format " +
                           std::to_string(format) + "; 8/16/32/64-bit integers and 32/64-bit floats can be opened");
        p.type = *t;
        if (cal && pages.empty())
            *cal = calibrate(path, h.tif);
        pages.push_back(p);
        if (pages.size() > std::size_t(kMaxCellsPerAxis))
            fail(path, "holds more than " + std::to_string(kMaxCellsPerAxis) + " pages, PolyIso's limit per axis");
    } while (++dir, TIFFReadDirectory(h.tif) == 1);
    if (!h.error.empty()) // a damaged directory chain (e.g. a truncated file) is not the end of the stack
        fail(path, (file == path ? std::string() : baseName(file) + ": ") + "the TIFF directory chain is damaged (" + h.why() + ")");
    if (pages.size() == before) // every page a reduced-resolution copy (a thumbnail): nothing to open
        fail(path, (file == path ? std::string() : baseName(file) + ": ") +
                       "has only reduced-resolution pages (NewSubfileType 1: thumbnails), no full-resolution image");
}

/// Decodes one page into `dst` (width x height values of the page's type, as float).
void readPage(const std::string& path, TiffHandle& h, const Page& p, float* dst)
{
    if (!h.tif || TIFFSetDirectory(h.tif, p.dir) != 1)
        fail(path, baseName(p.file) + " page " + std::to_string(p.dir + 1) + ": " + h.why());
    const int bpv = valueTypeSize(p.type);
    const std::size_t row = std::size_t(p.width) * std::size_t(bpv);
    std::vector<unsigned char> buf;
    auto bad = [&](const std::string& what) {
        fail(path, baseName(p.file) + " page " + std::to_string(p.dir + 1) + ": " + what + " (" + h.why() + ")");
    };
    if (TIFFIsTiled(h.tif)) {
        std::uint32_t tw = 0, th = 0;
        if (TIFFGetField(h.tif, TIFFTAG_TILEWIDTH, &tw) != 1 || TIFFGetField(h.tif, TIFFTAG_TILELENGTH, &th) != 1 || tw == 0 || th == 0)
            bad("the tile size is missing");
        const tmsize_t ts = TIFFTileSize(h.tif);
        if (ts <= 0 || std::uint64_t(ts) != std::uint64_t(tw) * th * std::uint64_t(bpv))
            bad("unexpected tile size");
        buf.resize(std::size_t(ts));
        for (std::uint32_t y0 = 0; y0 < p.height; y0 += th)
            for (std::uint32_t x0 = 0; x0 < p.width; x0 += tw) {
                if (TIFFReadTile(h.tif, buf.data(), x0, y0, 0, 0) < 0)
                    bad("the tile at " + std::to_string(x0) + "," + std::to_string(y0) + " cannot be decoded");
                const std::uint32_t w = std::min(tw, p.width - x0), hh = std::min(th, p.height - y0);
                for (std::uint32_t y = 0; y < hh; ++y)
                    convertToFloat(buf.data() + std::size_t(y) * tw * std::size_t(bpv), w, p.type, false,
                                   dst + std::size_t(y0 + y) * p.width + x0);
            }
        return;
    }
    const tmsize_t ls = TIFFScanlineSize(h.tif);
    if (ls <= 0 || std::size_t(ls) != row)
        bad("unexpected scanline size");
    buf.resize(row);
    for (std::uint32_t y = 0; y < p.height; ++y) {
        if (TIFFReadScanline(h.tif, buf.data(), y, 0) < 0)
            bad("row " + std::to_string(y) + " cannot be decoded");
        convertToFloat(buf.data(), p.width, p.type, false, dst + std::size_t(y) * p.width);
    }
    if (!h.error.empty())
        bad("the image data is damaged");
}

} // namespace

FileVolume readTiff(const std::string& path, const OpenOptions& opt)
{
    std::vector<std::string> files;
    if (isDirectory(path)) {
        for (const std::string& f : listFolder(path))
            if (isTiffFile(f))
                files.push_back(f);
        if (files.empty())
            fail(path, "is a folder without TIFF images");
    } else {
        fileSize(path);
        if (!isTiffFile(path))
            fail(path, "is not a TIFF file (no TIFF byte-order mark and magic number)");
        files.push_back(path);
    }
    std::vector<Page> pages;
    Calibration cal;
    for (const std::string& f : files)
        scanPages(f, path, opt, pages, pages.empty() ? &cal : nullptr);
    const Page& first = pages.front();
    for (const Page& p : pages) {
        if (p.width != first.width || p.height != first.height)
            fail(path, "the pages have mixed sizes: " + baseName(first.file) + " is " + std::to_string(first.width) + "x" +
                           std::to_string(first.height) + ", " + baseName(p.file) + " page " + std::to_string(p.dir + 1) + " is " +
                           std::to_string(p.width) + "x" + std::to_string(p.height));
        if (p.type != first.type)
            fail(path, "the pages have mixed sample types (" + std::string(valueTypeName(first.type)) + " and " +
                           valueTypeName(p.type) + " in " + baseName(p.file) + ")");
    }
    const std::int64_t dims[3] = {first.width, first.height, std::int64_t(pages.size())};
    const std::int64_t count = checkVolumeSize(path, dims, 0, opt, "the TIFF pages");
    FileVolume v;
    v.format = files.size() > 1 ? "TIFF stack (folder)" : "TIFF";
    v.type = first.type;
    v.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));
    v.axes = glm::dmat3(glm::dvec3(cal.spacing.x, 0, 0), glm::dvec3(0, cal.spacing.y, 0), glm::dvec3(0, 0, cal.spacing.z));
    v.spatialUnit = cal.unit;
    v.sliceCount = int(pages.size());
    if (pages.size() > 1 && !cal.z)
        v.warnings.push_back(std::string("The TIFF has no slice spacing") + (cal.source.empty() ? "" : " in its " + cal.source + " metadata") +
                             "; " + (cal.xy ? "1 " + cal.unit : std::string("1")) + " between pages assumed.");
    v.values.resize(std::size_t(count));
    const std::size_t plane = std::size_t(first.width) * first.height;
    std::unique_ptr<TiffHandle> h;
    for (std::size_t k = 0; k < pages.size(); ++k) {
        if (!h || pages[k].file != pages[k - 1].file)
            h = std::make_unique<TiffHandle>(pages[k].file, opt);
        readPage(path, *h, pages[k], v.values.data() + k * plane);
    }
    return v;
}

} // namespace polyiso::io
