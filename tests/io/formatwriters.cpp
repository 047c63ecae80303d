#include "formatwriters.h"
#include "testwriters.h"
#include "io/readers.h"

#include <tiffio.h>

#include <gdcmAttribute.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmMediaStorage.h>
#include <gdcmReader.h>
#include <gdcmTrace.h>
#include <gdcmWriter.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace polyiso::testio {

namespace {

template <std::uint16_t G, std::uint16_t E, class V>
void put(gdcm::DataSet& ds, const V& v)
{
    gdcm::Attribute<G, E> a;
    a.SetValue(v);
    ds.Replace(a.GetAsDataElement());
}

void putUid(gdcm::DataSet& ds, const gdcm::Tag& tag, const std::string& uid)
{
    gdcm::DataElement de(tag);
    std::string v = uid;
    if (v.size() % 2)
        v.push_back('\0');
    de.SetByteValue(v.data(), std::uint32_t(v.size()));
    de.SetVR(gdcm::VR::UI);
    ds.Replace(de);
}

gdcm::TransferSyntax::TSType tsOf(const std::string& name)
{
    using TS = gdcm::TransferSyntax;
    static const std::pair<const char*, TS::TSType> kSyntaxes[] = {
        {"explicit", TS::ExplicitVRLittleEndian}, {"implicit", TS::ImplicitVRLittleEndian}, {"bigendian", TS::ExplicitVRBigEndian},
        {"jpegls", TS::JPEGLSLossless},           {"rle", TS::RLELossless},                 {"j2k", TS::JPEG2000Lossless},
        {"jpeg", TS::JPEGLosslessProcess14_1},    {"jpegbaseline", TS::JPEGBaselineProcess1}, {"deflate", TS::DeflatedExplicitVRLittleEndian}};
    for (const auto& [n, ts] : kSyntaxes)
        if (name == n)
            return ts;
    throw std::runtime_error("unknown transfer syntax " + name);
}

} // namespace

double dicomStored(const DicomSeriesSpec& s, int i, int j, int k)
{
    return s.value ? s.value(i, j, k) : 3.0 * i + 7.0 * j + 11.0 * k;
}

std::vector<std::string> writeDicomSeries(const std::string& dir, const DicomSeriesSpec& s,
                                          const std::function<std::string(int)>& name)
{
    gdcm::Trace::SetWarning(false);
    const glm::dvec3 normal = glm::normalize(glm::cross(s.rowDir, s.colDir));
    const std::size_t plane = std::size_t(s.dims.x) * std::size_t(s.dims.y);
    const int bytes = s.type == ValueType::UInt8 ? 1 : 2;
    std::vector<std::string> paths;
    for (int k = 0; k < s.dims.z; ++k) {
        if (std::find(s.skip.begin(), s.skip.end(), k) != s.skip.end())
            continue;
        std::vector<char> px(plane * std::size_t(bytes));
        for (int j = 0; j < s.dims.y; ++j)
            for (int i = 0; i < s.dims.x; ++i) {
                const double v = std::round(dicomStored(s, i, j, k));
                const std::size_t at = std::size_t(j) * std::size_t(s.dims.x) + std::size_t(i);
                if (s.type == ValueType::UInt8) {
                    px[at] = char(std::uint8_t(std::clamp(v, 0.0, 255.0)));
                } else if (s.type == ValueType::UInt16) {
                    const std::uint16_t u = std::uint16_t(std::clamp(v, 0.0, 65535.0));
                    std::memcpy(&px[at * 2], &u, 2);
                } else {
                    const std::int16_t u = std::int16_t(std::clamp(v, -32768.0, 32767.0));
                    std::memcpy(&px[at * 2], &u, 2);
                }
            }
        gdcm::SmartPointer<gdcm::Image> im = new gdcm::Image;
        im->SetNumberOfDimensions(2);
        im->SetDimension(0, unsigned(s.dims.x));
        im->SetDimension(1, unsigned(s.dims.y));
        im->SetPixelFormat(s.type == ValueType::UInt8    ? gdcm::PixelFormat::UINT8
                           : s.type == ValueType::UInt16 ? gdcm::PixelFormat::UINT16
                                                          : gdcm::PixelFormat::INT16);
        im->SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
        im->SetSpacing(0, s.colSpacing);
        im->SetSpacing(1, s.rowSpacing);
        const glm::dvec3 pos = s.origin + double(k) * s.sliceStep * normal;
        for (int a = 0; a < 3; ++a)
            im->SetOrigin(unsigned(a), pos[a]);
        const double dc[6] = {s.rowDir.x, s.rowDir.y, s.rowDir.z, s.colDir.x, s.colDir.y, s.colDir.z};
        im->SetDirectionCosines(dc);
        im->SetIntercept(s.intercept);
        im->SetSlope(s.slope);
        gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
        pd.SetByteValue(px.data(), std::uint32_t(px.size()));
        im->SetDataElement(pd);
        im->SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);

        gdcm::ImageWriter w;
        const gdcm::TransferSyntax::TSType ts = tsOf(s.transferSyntax);
        gdcm::ImageChangeTransferSyntax change;
        if (ts != gdcm::TransferSyntax::ExplicitVRLittleEndian && ts != gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) {
            change.SetTransferSyntax(ts);
            change.SetInput(*im);
            if (!change.Change())
                throw std::runtime_error("GDCM cannot encode " + s.transferSyntax);
            w.SetImage(change.GetOutput());
        } else {
            w.SetImage(*im);
        }
        gdcm::DataSet& ds = w.GetFile().GetDataSet();
        const gdcm::MediaStorage ms(s.modality == "CT" ? gdcm::MediaStorage::CTImageStorage : gdcm::MediaStorage::MRImageStorage);
        putUid(ds, gdcm::Tag(0x0008, 0x0016), ms.GetString());
        putUid(ds, gdcm::Tag(0x0008, 0x0018), s.seriesUid + "." + std::to_string(k + 1));
        putUid(ds, gdcm::Tag(0x0020, 0x000d), "1.2.826.0.1.3680043.9.7433.9");
        putUid(ds, gdcm::Tag(0x0020, 0x000e), s.seriesUid);
        put<0x0008, 0x0020>(ds, "20260101"); // a fixed study date and time: GDCM would write today's,
        put<0x0008, 0x0030>(ds, "120000");   // and the fuzzers' seeds must be the same on every run
        put<0x0008, 0x0060>(ds, s.modality.c_str());
        put<0x0008, 0x103e>(ds, s.description.c_str());
        put<0x0018, 0x0050>(ds, s.thickness);
        put<0x0020, 0x0013>(ds, (k * 7) % 5 + 1); // instance numbers that say nothing about the order
        const std::string path = dir + "/" + name(k);
        w.SetFileName(path.c_str());
        if (!w.Write())
            throw std::runtime_error("GDCM cannot write " + path);
        if (ts == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) { // the data set is deflated as a whole
            gdcm::Reader r;
            r.SetFileName(path.c_str());
            if (!r.Read())
                throw std::runtime_error("GDCM cannot read back " + path);
            r.GetFile().GetHeader().SetDataSetTransferSyntax(ts);
            r.GetFile().GetHeader().Remove(gdcm::Tag(0x0002, 0x0000)); // GDCM recomputes the group length
            gdcm::Writer dw;
            dw.SetFile(r.GetFile());
            dw.SetFileName(path.c_str());
            if (!dw.Write())
                throw std::runtime_error("GDCM cannot write " + path + " deflated");
        }
        paths.push_back(path);
    }
    return paths;
}

void writeDicomNonImage(const std::string& path)
{
    gdcm::Writer w;
    gdcm::DataSet& ds = w.GetFile().GetDataSet();
    putUid(ds, gdcm::Tag(0x0008, 0x0016), gdcm::MediaStorage(gdcm::MediaStorage::BasicTextSR).GetString());
    putUid(ds, gdcm::Tag(0x0008, 0x0018), "1.2.826.0.1.3680043.9.7433.77.1");
    putUid(ds, gdcm::Tag(0x0020, 0x000d), "1.2.826.0.1.3680043.9.7433.9");
    putUid(ds, gdcm::Tag(0x0020, 0x000e), "1.2.826.0.1.3680043.9.7433.77");
    put<0x0008, 0x0060>(ds, "SR");
    w.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    w.SetFileName(path.c_str());
    if (!w.Write())
        throw std::runtime_error("GDCM cannot write " + path);
}

void editDicomElement(const std::string& path, std::uint16_t group, std::uint16_t element, const std::string& vr,
                      const std::string& value)
{
    gdcm::Reader r;
    r.SetFileName(path.c_str());
    if (!r.Read())
        throw std::runtime_error("GDCM cannot read " + path);
    gdcm::DataSet& ds = r.GetFile().GetDataSet();
    const gdcm::Tag tag(group, element);
    if (vr.empty()) {
        ds.Remove(tag);
    } else {
        gdcm::DataElement de(tag);
        de.SetVR(gdcm::VR::GetVRType(vr.c_str()));
        de.SetByteValue(value.data(), std::uint32_t(value.size()));
        ds.Replace(de);
    }
    gdcm::Writer w;
    w.SetFile(r.GetFile());
    w.SetFileName(path.c_str());
    if (!w.Write())
        throw std::runtime_error("GDCM cannot write " + path);
}

double tiffValue(const TiffSpec& s, int i, int j, int k) { return s.value ? s.value(i, j, k) : knownValue(s.type, i, j, k); }

void writeTiff(const std::string& path, const TiffSpec& s, int first, int last)
{
    if (last < 0)
        last = s.dims.z;
    TIFF* t = TIFFOpen(path.c_str(), "w");
    if (!t)
        throw std::runtime_error("libtiff cannot create " + path);
    const int bpv = valueTypeSize(s.type);
    const bool fl = s.type == ValueType::Float32 || s.type == ValueType::Float64;
    const bool sign = s.type == ValueType::Int8 || s.type == ValueType::Int16 || s.type == ValueType::Int32;
    for (int k = first; k < last; ++k) {
        TIFFSetField(t, TIFFTAG_IMAGEWIDTH, std::uint32_t(s.dims.x));
        TIFFSetField(t, TIFFTAG_IMAGELENGTH, std::uint32_t(s.dims.y));
        TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, std::uint16_t(8 * bpv));
        TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, std::uint16_t(1));
        TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, std::uint16_t(fl ? SAMPLEFORMAT_IEEEFP : sign ? SAMPLEFORMAT_INT : SAMPLEFORMAT_UINT));
        TIFFSetField(t, TIFFTAG_PHOTOMETRIC, std::uint16_t(PHOTOMETRIC_MINISBLACK));
        TIFFSetField(t, TIFFTAG_PLANARCONFIG, std::uint16_t(PLANARCONFIG_CONTIG));
        if (s.reducedPages)
            TIFFSetField(t, TIFFTAG_SUBFILETYPE, std::uint32_t(FILETYPE_REDUCEDIMAGE));
        const std::uint16_t comp = s.compression == "lzw"        ? COMPRESSION_LZW
                                   : s.compression == "deflate"  ? COMPRESSION_ADOBE_DEFLATE
                                   : s.compression == "packbits" ? COMPRESSION_PACKBITS
                                                                 : COMPRESSION_NONE;
        TIFFSetField(t, TIFFTAG_COMPRESSION, comp);
        if (k == first) {
            std::ostringstream d;
            if (s.metadata == "imagej") {
                d << "ImageJ=1.54f\nimages=" << s.dims.z * s.channels << "\n";
                if (s.channels > 1)
                    d << "channels=" << s.channels << "\nhyperstack=true\n";
                d << "slices=" << s.dims.z << "\nunit=micron\nspacing=" << s.spacing.z << "\nloop=false\n";
                TIFFSetField(t, TIFFTAG_XRESOLUTION, float(1.0 / s.spacing.x));
                TIFFSetField(t, TIFFTAG_YRESOLUTION, float(1.0 / s.spacing.y));
                TIFFSetField(t, TIFFTAG_RESOLUTIONUNIT, std::uint16_t(RESUNIT_NONE));
            } else if (s.metadata == "ome") {
                d << "<?xml version=\"1.0\" encoding=\"UTF-8\"?><OME xmlns=\"http://www.openmicroscopy.org/Schemas/OME/2016-06\">"
                  << "<Image ID=\"Image:0\"><Pixels ID=\"Pixels:0\" DimensionOrder=\"XYZCT\" Type=\"uint16\" SizeX=\"" << s.dims.x
                  << "\" SizeY=\"" << s.dims.y << "\" SizeZ=\"" << s.dims.z << "\" SizeC=\"" << s.channels << "\" SizeT=\"1\" PhysicalSizeX=\""
                  << s.spacing.x << "\" PhysicalSizeY=\"" << s.spacing.y << "\" PhysicalSizeZ=\"" << s.spacing.z
                  << "\" PhysicalSizeXUnit=\"\xC2\xB5m\"/></Image></OME>";
            } else if (s.metadata == "cm") {
                TIFFSetField(t, TIFFTAG_XRESOLUTION, float(10.0 / s.spacing.x)); // spacing in mm
                TIFFSetField(t, TIFFTAG_YRESOLUTION, float(10.0 / s.spacing.y));
                TIFFSetField(t, TIFFTAG_RESOLUTIONUNIT, std::uint16_t(RESUNIT_CENTIMETER));
            }
            if (!d.str().empty())
                TIFFSetField(t, TIFFTAG_IMAGEDESCRIPTION, d.str().c_str());
        }
        std::vector<double> vals(std::size_t(s.dims.x) * std::size_t(s.dims.y));
        for (int j = 0; j < s.dims.y; ++j)
            for (int i = 0; i < s.dims.x; ++i)
                vals[std::size_t(j) * std::size_t(s.dims.x) + std::size_t(i)] = tiffValue(s, i, j, k);
        const std::vector<unsigned char> bytes = encode(s.type, vals, polyiso::io::hostIsBigEndian());
        if (s.tiled) {
            const int tw = 16;
            TIFFSetField(t, TIFFTAG_TILEWIDTH, std::uint32_t(tw));
            TIFFSetField(t, TIFFTAG_TILELENGTH, std::uint32_t(tw));
            std::vector<unsigned char> tile(std::size_t(tw * tw * bpv));
            for (int y0 = 0; y0 < s.dims.y; y0 += tw)
                for (int x0 = 0; x0 < s.dims.x; x0 += tw) {
                    std::fill(tile.begin(), tile.end(), 0);
                    for (int y = y0; y < std::min(y0 + tw, s.dims.y); ++y)
                        std::memcpy(&tile[std::size_t(((y - y0) * tw) * bpv)], &bytes[std::size_t((y * s.dims.x + x0) * bpv)],
                                    std::size_t(std::min(tw, s.dims.x - x0) * bpv));
                    if (TIFFWriteTile(t, tile.data(), std::uint32_t(x0), std::uint32_t(y0), 0, 0) < 0)
                        throw std::runtime_error("libtiff cannot write a tile of " + path);
                }
        } else {
            TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, std::uint32_t(2));
            for (int j = 0; j < s.dims.y; ++j)
                if (TIFFWriteScanline(t, const_cast<unsigned char*>(&bytes[std::size_t(j * s.dims.x * bpv)]), std::uint32_t(j), 0) < 0)
                    throw std::runtime_error("libtiff cannot write a row of " + path);
        }
        TIFFWriteDirectory(t);
    }
    TIFFClose(t);
}

namespace {

std::string vtkXmlTypeName(ValueType t)
{
    switch (t) {
    case ValueType::Int8: return "Int8";
    case ValueType::UInt8: return "UInt8";
    case ValueType::Int16: return "Int16";
    case ValueType::UInt16: return "UInt16";
    case ValueType::Int32: return "Int32";
    case ValueType::UInt32: return "UInt32";
    case ValueType::Int64: return "Int64";
    case ValueType::UInt64: return "UInt64";
    case ValueType::Float32: return "Float32";
    case ValueType::Float64: return "Float64";
    }
    return "";
}

std::string b64(const std::vector<unsigned char>& in)
{
    static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < in.size(); i += 3) {
        const unsigned n = unsigned(in[i]) << 16 | (i + 1 < in.size() ? unsigned(in[i + 1]) << 8 : 0u) |
                           (i + 2 < in.size() ? unsigned(in[i + 2]) : 0u);
        out += tbl[n >> 18 & 63];
        out += tbl[n >> 12 & 63];
        out += i + 1 < in.size() ? tbl[n >> 6 & 63] : '=';
        out += i + 2 < in.size() ? tbl[n & 63] : '=';
    }
    return out;
}

void appendWord(std::vector<unsigned char>& out, std::uint64_t v, int bytes, bool big)
{
    for (int b = 0; b < bytes; ++b)
        out.push_back(static_cast<unsigned char>(v >> (8 * (big ? bytes - 1 - b : b))));
}

} // namespace

double vtiValue(const VtiSpec& s, int i, int j, int k) { return s.value ? s.value(i, j, k) : knownValue(s.type, i, j, k); }

void writeVti(const std::string& path, const VtiSpec& s)
{
    const int hb = s.header64 ? 8 : 4;
    std::ostringstream x;
    x.precision(17);
    const glm::ivec3 e0 = s.extentStart, e1 = s.extentStart + s.dims - 1;
    std::ostringstream ext;
    ext << e0.x << " " << e1.x << " " << e0.y << " " << e1.y << " " << e0.z << " " << e1.z;
    x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\""
      << (s.bigEndian ? "BigEndian" : "LittleEndian") << "\" header_type=\"" << (s.header64 ? "UInt64" : "UInt32") << "\""
      << (s.zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n";
    x << "  <ImageData WholeExtent=\"" << ext.str() << "\" Origin=\"" << s.origin.x << " " << s.origin.y << " " << s.origin.z
      << "\" Spacing=\"" << s.spacing.x << " " << s.spacing.y << " " << s.spacing.z << "\"";
    if (s.direction) {
        x << " Direction=\"";
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                x << s.directionMatrix[c][r] << (r == 2 && c == 2 ? "" : " ");
        x << "\"";
    }
    x << ">\n    <Piece Extent=\"" << ext.str() << "\">\n      <PointData"
      << (s.activeScalars.empty() ? "" : " Scalars=\"" + s.activeScalars + "\"") << ">\n";
    std::vector<unsigned char> appended;
    std::string appendedText;
    for (std::size_t a = 0; a < s.arrays.size(); ++a) {
        std::vector<double> vals;
        for (int k = 0; k < s.dims.z; ++k)
            for (int j = 0; j < s.dims.y; ++j)
                for (int i = 0; i < s.dims.x; ++i)
                    vals.push_back(vtiValue(s, i, j, k) + (a == 0 ? 0.0 : 1000.0 * double(a)));
        const std::string fmt = s.format == "appended-base64" ? "appended" : s.format;
        x << "        <DataArray type=\"" << vtkXmlTypeName(s.type) << "\" Name=\"" << s.arrays[a] << "\" format=\"" << fmt << "\"";
        if (s.format == "ascii") {
            x << ">\n";
            for (double v : vals)
                x << v << " ";
            x << "\n        </DataArray>\n";
            continue;
        }
        const std::vector<unsigned char> data = encode(s.type, vals, s.bigEndian);
        std::vector<unsigned char> header, body;
        if (s.zlib) {
            const std::size_t nb = std::max<std::size_t>(1, (data.size() + s.blockSize - 1) / s.blockSize);
            std::vector<std::vector<unsigned char>> blocks;
            for (std::size_t b = 0; b < nb; ++b) {
                const std::size_t from = b * s.blockSize, to = std::min(data.size(), from + s.blockSize);
                blocks.push_back(zlibBytes(std::vector<unsigned char>(data.begin() + std::ptrdiff_t(from), data.begin() + std::ptrdiff_t(to))));
            }
            appendWord(header, nb, hb, s.bigEndian);
            appendWord(header, s.blockSize, hb, s.bigEndian);
            appendWord(header, data.size() % s.blockSize, hb, s.bigEndian);
            for (const auto& b : blocks) {
                appendWord(header, b.size(), hb, s.bigEndian);
                body.insert(body.end(), b.begin(), b.end());
            }
        } else {
            appendWord(header, data.size(), hb, s.bigEndian);
            body = data;
        }
        if (s.format == "binary") {
            // VTK: compressed arrays encode the header and the blocks as two base64 streams.
            std::vector<unsigned char> both = header;
            both.insert(both.end(), body.begin(), body.end());
            x << ">\n          " << (s.zlib ? b64(header) + b64(body) : b64(both)) << "\n        </DataArray>\n";
        } else if (s.format == "appended") {
            x << " offset=\"" << appended.size() << "\"/>\n";
            appended.insert(appended.end(), header.begin(), header.end());
            appended.insert(appended.end(), body.begin(), body.end());
        } else {
            x << " offset=\"" << appendedText.size() << "\"/>\n";
            appendedText += s.zlib ? b64(header) + b64(body) : [&] {
                std::vector<unsigned char> both = header;
                both.insert(both.end(), body.begin(), body.end());
                return b64(both);
            }();
        }
    }
    x << "      </PointData>\n      <CellData/>\n    </Piece>\n  </ImageData>\n";
    std::string text = x.str();
    std::vector<unsigned char> out(text.begin(), text.end());
    if (s.format == "appended" || s.format == "appended-base64") {
        const std::string open = std::string("  <AppendedData encoding=\"") + (s.format == "appended" ? "raw" : "base64") + "\">\n   _";
        out.insert(out.end(), open.begin(), open.end());
        if (s.format == "appended")
            out.insert(out.end(), appended.begin(), appended.end());
        else
            out.insert(out.end(), appendedText.begin(), appendedText.end());
        const std::string close = "\n  </AppendedData>\n";
        out.insert(out.end(), close.begin(), close.end());
    }
    const std::string end = "</VTKFile>"; // no newline: cutting the last byte damages the file
    out.insert(out.end(), end.begin(), end.end());
    writeBytes(path, out);
}

double vtkLegacyValue(const VtkLegacySpec& s, int i, int j, int k) { return s.value ? s.value(i, j, k) : knownValue(s.type, i, j, k); }

void writeVtkLegacy(const std::string& path, const VtkLegacySpec& s)
{
    static const std::pair<ValueType, const char*> names[] = {
        {ValueType::UInt8, "unsigned_char"}, {ValueType::Int8, "char"},     {ValueType::UInt16, "unsigned_short"},
        {ValueType::Int16, "short"},         {ValueType::UInt32, "unsigned_int"}, {ValueType::Int32, "int"},
        {ValueType::Int64, "vtktypeint64"},  {ValueType::UInt64, "vtktypeuint64"}, {ValueType::Float32, "float"},
        {ValueType::Float64, "double"}};
    std::string tn;
    for (const auto& [t, n] : names)
        if (t == s.type)
            tn = n;
    std::ostringstream h;
    h.precision(17);
    h << "# vtk DataFile Version 3.0\nwritten by the PolyIso tests\n" << (s.binary ? "BINARY" : "ASCII")
      << "\nDATASET STRUCTURED_POINTS\nDIMENSIONS " << s.dims.x << " " << s.dims.y << " " << s.dims.z << "\n"
      << (s.aspectRatio ? "ASPECT_RATIO " : "SPACING ") << s.spacing.x << " " << s.spacing.y << " " << s.spacing.z << "\nORIGIN "
      << s.origin.x << " " << s.origin.y << " " << s.origin.z << "\nPOINT_DATA " << s.dims.x * s.dims.y * s.dims.z << "\nSCALARS "
      << s.name << " " << tn << " 1\nLOOKUP_TABLE default\n";
    std::vector<double> vals;
    for (int k = 0; k < s.dims.z; ++k)
        for (int j = 0; j < s.dims.y; ++j)
            for (int i = 0; i < s.dims.x; ++i)
                vals.push_back(vtkLegacyValue(s, i, j, k));
    std::string text = h.str();
    std::vector<unsigned char> out(text.begin(), text.end());
    if (s.binary) {
        const auto data = encode(s.type, vals, true);
        out.insert(out.end(), data.begin(), data.end());
    } else {
        std::ostringstream d;
        d.precision(17);
        for (std::size_t n = 0; n < vals.size(); ++n)
            d << vals[n] << ((n + 1) % 9 == 0 ? "\n" : " ");
        d << "\n";
        const std::string t = d.str();
        out.insert(out.end(), t.begin(), t.end());
    }
    writeBytes(path, out);
}

} // namespace polyiso::testio
