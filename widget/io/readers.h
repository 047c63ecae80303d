// Internal interface between openInput and the format readers (not installed, not for users).
// Every reader returns a volume in the file's own axis order together with the world step of
// each file axis; open.cpp reorients it to positive world axes (see open.h).
#pragma once

#include "io/open.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace polyiso::io {

/// The path with every byte that is not part of valid UTF-8 written as \xNN (for messages).
std::string displayPath(const std::string& path);

/// Throws InputError("<path>: <problem>").
[[noreturn]] void fail(const std::string& path, const std::string& problem);

/// How the axes of a file map to positive world axes (open.h's orientation rule), shared by the
/// dense reorientation and the block volumes that read a file in place. World cell c maps to file
/// voxel f with f[fileAxisOf[r]] = flip[r] ? fileDims[fileAxisOf[r]] - 1 - c[r] : c[r].
struct AxisMap {
    int fileAxisOf[3] = {0, 1, 2};     ///< per world axis r: the file axis that becomes it
    bool flip[3] = {false, false, false}; ///< per world axis r: the file axis runs the negative way
    glm::ivec3 fileDims{1};            ///< voxels along the file axes
    glm::ivec3 dims{1};                ///< voxels along the world axes
    glm::dvec3 spacing{1.0};           ///< world step per world axis
    glm::dvec3 origin{0.0};            ///< world position of the centre of world voxel (0,0,0)
    std::string orientation;           ///< e.g. "x=-i y=+k z=+j"
    std::vector<std::string> warnings; ///< unusable steps, non-distinct axes, oblique matrix

    bool identity() const
    {
        return fileAxisOf[0] == 0 && fileAxisOf[1] == 1 && fileAxisOf[2] == 2 && !flip[0] && !flip[1] && !flip[2];
    }
    /// The sample grid: box [origin - spacing/2, origin + (dims - 1/2) spacing].
    GridSpec grid() const;
    /// File voxel of world cell c.
    glm::ivec3 fileVoxel(const glm::ivec3& c) const
    {
        glm::ivec3 f;
        for (int r = 0; r < 3; ++r) {
            const int a = fileAxisOf[r];
            f[a] = flip[r] ? fileDims[a] - 1 - c[r] : c[r];
        }
        return f;
    }
};

/// Matches each file axis (column a of `axes`, the world step along it) to a world axis, see
/// open.h. `origin` is the world position of file voxel (0,0,0).
AxisMap mapAxes(const glm::ivec3& fileDims, const glm::dmat3& axes, const glm::dvec3& origin);

/// A volume as stored in a file.
struct FileVolume {
    glm::ivec3 dims{1};           ///< voxels along file axes i, j, k (i fastest in `values`)
    glm::dmat3 axes{1.0};         ///< column a = world step between neighbours along file axis a
    glm::dvec3 origin{0.0};       ///< world position of the centre of voxel (0,0,0)
    std::vector<float> values;    ///< dims.x*dims.y*dims.z values, i fastest
    std::string format;           ///< format name for VolumeInfo
    ValueType type = ValueType::Float32;
    std::vector<std::string> warnings;
    std::vector<VdbGridEntry> vdbGrids;
    std::string vdbGrid;
    std::optional<double> isoHint; ///< e.g. 0 for a level set
    std::string spatialUnit;       ///< see VolumeInfo
    std::string modality;          ///< DICOM
    std::string seriesUid;         ///< DICOM
    int sliceCount = 0;            ///< DICOM slices / TIFF pages
    /// Set by readers that keep the file's sparse form (OpenVDB): `values` is then empty and
    /// this makes the BlockVolume once the orientation is known (grid = map.grid()).
    /// The reader has checked what it holds against OpenOptions::memoryLimitBytes.
    std::function<std::shared_ptr<const BlockVolume>(const AxisMap& map, const std::string& description)> blocks;
};

/// Validates a header's dimension claim before anything is allocated: each dimension in
/// [1, kMaxCellsPerAxis], the product within kMaxTotalCells, and the float copy plus
/// `bytesPerVoxel` bytes per voxel of file data within opt.memoryLimitBytes. Works on 64-bit
/// claims without overflow. Returns the voxel count.
std::int64_t checkVolumeSize(const std::string& path, const std::int64_t dims[3], int bytesPerVoxel,
                             const OpenOptions& opt, const char* claimant = "the header");

/// The per-axis part of checkVolumeSize (each dimension in [1, kMaxCellsPerAxis]), for volumes
/// read in place whose box is never held whole. Returns the voxel count.
std::int64_t checkVolumeAxes(const std::string& path, const std::int64_t dims[3], const char* claimant = "the header");

/// Size of a regular file in bytes; fails clearly for missing files and directories.
std::int64_t fileSize(const std::string& path);

/// Reads exactly `count` bytes at `offset`; fails naming the shortfall.
std::vector<unsigned char> readFileRange(const std::string& path, std::int64_t offset, std::int64_t count);

/// Reads a whole (small or checked) file.
std::vector<unsigned char> readWholeFile(const std::string& path, std::int64_t maxBytes);

/// Decompresses a zlib or gzip stream into exactly `expected` bytes; fails if the stream is
/// corrupt or shorter.
std::vector<unsigned char> inflateExactly(const std::string& path, const unsigned char* data, std::size_t size,
                                          std::int64_t expected);

bool hostIsBigEndian();

/// Converts `count` values of type `t` (byte-swapped first if `swap`) to float, in parallel.
void convertToFloat(const unsigned char* src, std::int64_t count, ValueType t, bool swap, float* dst);

/// Case-insensitive name lookup for value types ("uint16", "ushort", "float32" ...).
std::optional<ValueType> valueTypeFromName(const std::string& name);

FileVolume readNrrd(const std::string& path, const OpenOptions& opt);
FileVolume readNifti(const std::string& path, const OpenOptions& opt);
FileVolume readMetaImage(const std::string& path, const OpenOptions& opt);
FileVolume readRaw(const std::string& path, const RawLayout& layout, const OpenOptions& opt);
FileVolume readVdb(const std::string& path, const OpenOptions& opt);
FileVolume readMrc(const std::string& path, const OpenOptions& opt);
FileVolume readCube(const std::string& path, const OpenOptions& opt);
/// A DICOM series: `path` is one of its files (the series is gathered from the file's folder) or
/// a folder. opt.dicomSeries picks a series by UID.
FileVolume readDicom(const std::string& path, const OpenOptions& opt);
/// A multi-page TIFF file, or a folder of TIFF files (natural sort, pages of every file in turn).
FileVolume readTiff(const std::string& path, const OpenOptions& opt);
/// VTK XML ImageData (.vti).
FileVolume readVti(const std::string& path, const OpenOptions& opt);
/// Legacy VTK STRUCTURED_POINTS (.vtk).
FileVolume readVtkLegacy(const std::string& path, const OpenOptions& opt);

/// True if the file has "DICM" at byte 128 (a DICOM Part 10 file). Never throws.
bool isDicomFile(const std::string& path);
/// True if the file starts with a TIFF or BigTIFF byte-order mark and magic. Never throws.
bool isTiffFile(const std::string& path);
/// True if `path` is a directory. Never throws.
bool isDirectory(const std::string& path);
/// The regular files directly in `dir` (full paths, hidden files skipped) in natural order
/// (digit runs compared as numbers: slice2 < slice10). Fails naming `dir` if it cannot be read.
std::vector<std::string> listFolder(const std::string& dir);
/// Natural-order comparison of two names (digit runs as numbers, otherwise bytewise).
bool naturalLess(const std::string& a, const std::string& b);

/// The muparser expression source ("expr:" specs). `text` is the part after "expr:".
std::shared_ptr<const FieldSource> makeExpressionSource(const std::string& text, const Box3& defaultBox);

} // namespace polyiso::io
