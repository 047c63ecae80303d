#include "formatwriters.h"

#include <gdcmAttribute.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmMediaStorage.h>
#include <gdcmTrace.h>
#include <gdcmWriter.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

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
    if (name == "explicit")
        return gdcm::TransferSyntax::ExplicitVRLittleEndian;
    if (name == "implicit")
        return gdcm::TransferSyntax::ImplicitVRLittleEndian;
    if (name == "bigendian")
        return gdcm::TransferSyntax::ExplicitVRBigEndian;
    if (name == "jpegls")
        return gdcm::TransferSyntax::JPEGLSLossless;
    if (name == "rle")
        return gdcm::TransferSyntax::RLELossless;
    if (name == "j2k")
        return gdcm::TransferSyntax::JPEG2000Lossless;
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
        if (ts != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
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
        put<0x0008, 0x0060>(ds, s.modality.c_str());
        put<0x0008, 0x103e>(ds, s.description.c_str());
        put<0x0018, 0x0050>(ds, s.thickness);
        put<0x0020, 0x0013>(ds, (k * 7) % 5 + 1); // instance numbers that say nothing about the order
        const std::string path = dir + "/" + name(k);
        w.SetFileName(path.c_str());
        if (!w.Write())
            throw std::runtime_error("GDCM cannot write " + path);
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

} // namespace polyiso::testio
