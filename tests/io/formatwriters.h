// Writers of DICOM series, TIFF stacks and VTK image data for the io tests and the fuzzers' seed
// generator. DICOM goes through GDCM's writer and codecs and TIFF through libtiff (the libraries
// that own those formats); VTK files are written byte by byte from VTK's file-format
// specification (Debian 12 has no small VTK writer), independently of the readers.
#pragma once

#include "io/open.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace polyiso::testio {

/// A stored voxel value of file voxel (i, j, k).
using VoxelFn = std::function<double(int i, int j, int k)>;

struct DicomSeriesSpec {
    glm::ivec3 dims{6, 5, 4};            ///< columns, rows, slices
    glm::dvec3 rowDir{1, 0, 0};          ///< Image Orientation: direction along a row (column index grows)
    glm::dvec3 colDir{0, 1, 0};          ///< direction down a column (row index grows)
    double colSpacing = 0.7;             ///< Pixel Spacing[1]: between columns
    double rowSpacing = 0.8;             ///< Pixel Spacing[0]: between rows
    double sliceStep = 2.5;              ///< between slice positions along the normal (row x col)
    double thickness = 2.5;              ///< Slice Thickness (may differ from sliceStep)
    glm::dvec3 origin{-10, 20, 5};       ///< Image Position of slice 0
    ValueType type = ValueType::Int16;   ///< Int16, UInt16, UInt8
    double slope = 1, intercept = 0;     ///< Rescale Slope / Intercept
    std::string seriesUid = "1.2.826.0.1.3680043.9.7433.1.1";
    std::string modality = "MR";
    std::string description = "test series";
    /// "explicit", "implicit", "bigendian", "jpegls", "rle", "j2k", "jpeg" (lossless, process 14),
    /// "jpegbaseline" (lossy, 8 bits), "deflate" (the data set deflated)
    std::string transferSyntax = "explicit";
    VoxelFn value;                       ///< stored value; empty = 3i + 7j + 11k
    std::vector<int> skip;               ///< slice numbers not written (missing slices)
};

/// The stored value of (i, j, k) under `s`.
double dicomStored(const DicomSeriesSpec& s, int i, int j, int k);

/// Writes slice k of `s` to dir + "/" + name(k) for every k not in s.skip; returns the paths.
/// Throws std::runtime_error if GDCM cannot write or encode.
std::vector<std::string> writeDicomSeries(const std::string& dir, const DicomSeriesSpec& s,
                                          const std::function<std::string(int)>& name);

/// A DICOM Part 10 file without pixel data (a Basic Text SR).
void writeDicomNonImage(const std::string& path);

/// Rewrites the DICOM file at `path` with element (group,element) replaced by `value` under VR
/// `vr` (two letters, written as given even where the dictionary says otherwise), or removed
/// when `vr` is empty: the lying headers that GDCM's own readers assert on.
void editDicomElement(const std::string& path, std::uint16_t group, std::uint16_t element, const std::string& vr,
                      const std::string& value);

struct TiffSpec {
    glm::ivec3 dims{6, 5, 4};           ///< width, height, pages
    ValueType type = ValueType::UInt16; ///< UInt8, Int8, UInt16, Int16, UInt32, Int32, Float32, Float64
    std::string compression = "none";   ///< none, lzw, deflate, packbits
    bool tiled = false;                 ///< 16x16 tiles instead of strips
    /// "imagej": ImageJ description (spacing=, unit=micron) and X/YResolution = 1/pixel size;
    /// "ome": an OME-XML description; "cm": X/YResolution in pixels per centimetre; "none".
    std::string metadata = "imagej";
    glm::dvec3 spacing{0.5, 0.25, 2.0};
    int channels = 1;                   ///< ImageJ/OME channels (> 1 makes a hyperstack)
    VoxelFn value;                      ///< empty = knownValue(type, i, j, k)
    bool reducedPages = false;          ///< every page marked a reduced-resolution copy (NewSubfileType 1)
};
double tiffValue(const TiffSpec& s, int i, int j, int k);
/// Pages first..last-1 of `s` into one TIFF file (metadata on the first page).
void writeTiff(const std::string& path, const TiffSpec& s, int first = 0, int last = -1);

struct VtiSpec {
    glm::ivec3 dims{5, 4, 3};
    ValueType type = ValueType::Float32;
    std::string format = "appended"; ///< ascii, binary (base64), appended (raw), appended-base64
    bool zlib = false;
    bool bigEndian = false;
    bool header64 = false;            ///< header_type UInt64
    std::size_t blockSize = 32768;    ///< zlib block size (bytes of uncompressed data per block)
    glm::ivec3 extentStart{0};        ///< WholeExtent lower corner
    glm::dvec3 origin{1, -2, 3};
    glm::dvec3 spacing{0.5, 0.75, 1.25};
    bool direction = false;           ///< write a Direction attribute
    glm::dmat3 directionMatrix{1.0};  ///< column a = direction of axis a
    std::vector<std::string> arrays{"density"}; ///< point-data arrays; array a holds value + 1000 a
    std::string activeScalars;        ///< PointData Scalars= ("" = none)
    VoxelFn value;                    ///< empty = knownValue(type, i, j, k)
};
double vtiValue(const VtiSpec& s, int i, int j, int k);
void writeVti(const std::string& path, const VtiSpec& s);

struct VtkLegacySpec {
    glm::ivec3 dims{5, 4, 3};
    ValueType type = ValueType::Int16;
    bool binary = false;
    glm::dvec3 origin{1, 2, 3};
    glm::dvec3 spacing{0.5, 1, 2};
    std::string name = "scalars";
    bool aspectRatio = false;         ///< ASPECT_RATIO instead of SPACING (version 1/2 files)
    VoxelFn value;
};
double vtkLegacyValue(const VtkLegacySpec& s, int i, int j, int k);
void writeVtkLegacy(const std::string& path, const VtkLegacySpec& s);

} // namespace polyiso::testio
