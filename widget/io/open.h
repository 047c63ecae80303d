// Field sources for PolyIso: volume files (NRRD, NIfTI-1/2, MetaImage, raw, OpenVDB, MRC/CCP4,
// Gaussian cube, DICOM series, TIFF stacks, VTK image data), the core's named analytic fields and
// user expressions (muparser).
//
// Every reader follows the same rules:
//  - the header is checked against the file size before anything is allocated, dimension
//    products are checked for overflow, against the core's grid limits and against
//    OpenOptions::memoryLimitBytes;
//  - every failure throws polyiso::InputError whose message starts with the file name (bytes
//    that are not UTF-8 are shown as \xNN) and names the problem; nothing is half-returned;
//  - voxel values become float (after NIfTI scl_slope/scl_inter); NaN/Inf voxels are replaced by
//    the nearest finite value along x, then y, then z (core's replaceNonFinite), the count is
//    reported in VolumeInfo::nonFiniteReplaced and as a warning;
//  - orientation: the result is in world axes with positive steps. Each file axis is matched to
//    the world axis its direction vector points along most; axes that point the negative way are
//    flipped (the data is mirrored so that the box stays lo < hi and every voxel keeps its world
//    position), a file whose axes are a permutation of the world axes (a coronal NIfTI, an MRC
//    file with MAPC/MAPR/MAPS != 1,2,3) is transposed to x,y,z, and a residual rotation (oblique
//    direction matrix) is ignored with a warning. Memory order is x fastest, as core expects;
//  - samples sit at voxel centres: the GridSpec box is
//    [origin - spacing/2, origin + (dims - 1/2) spacing], so a SampledField's cell centres are
//    exactly the voxels.
// World units are those of the file (mm for NIfTI/NRRD/MetaImage as the file says, Angstrom
// for MRC, Bohr for cube, the VDB transform's units). No LPS/RAS conversion is applied: the
// world frame is the one the file states.
#pragma once

#include "core/field.h"
#include "core/types.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace polyiso {

/// Voxel value types the readers accept (all become float).
enum class ValueType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

/// "int8", "uint8", ..., "float", "double".
const char* valueTypeName(ValueType t);
/// Bytes per voxel of `t`.
int valueTypeSize(ValueType t);

/// Layout of a headerless raw volume, given by the caller.
struct RawLayout {
    glm::ivec3 dims{0};            ///< voxels per axis, x fastest in the file
    ValueType type = ValueType::UInt8;
    bool bigEndian = false;        ///< byte order of multi-byte values in the file
    glm::dvec3 spacing{1.0};       ///< voxel spacing (world units), each > 0
    glm::dvec3 origin{0.0};        ///< world position of the centre of voxel (0,0,0)
    std::int64_t byteOffset = 0;   ///< bytes to skip before the data (>= 0)
};

/// Parses a raw layout written as
///   NXxNYxNZ:TYPE[:le|:be][:spacing=SX,SY,SZ][:origin=OX,OY,OZ][:offset=BYTES]
/// e.g. "256x256x128:uint16:be:spacing=0.5,0.5,1". TYPE is one of valueTypeName()'s names
/// (also "char"/"uchar"/"short"/"ushort"/"int"/"uint"/"float32"/"float64"). Throws InputError.
RawLayout parseRawLayout(const std::string& text);

/// Options for openInput / inspectInput.
struct OpenOptions {
    std::string vdbGrid;                     ///< OpenVDB grid name ("" = first float/double grid)
    std::string dicomSeries;                 ///< DICOM Series Instance UID ("" = the file's series, or a folder's largest)
    std::string vtkArray;                    ///< VTK point-data array name ("" = the active scalars, else the first array)
    std::optional<RawLayout> raw;            ///< set: the file is read as raw with this layout
    int cubeOrbital = 0;                     ///< .cube: 0-based position among the values stored per point
    Box3 exprBox{{-1, -1, -1}, {1, 1, 1}};   ///< domain for expr: fields without a box in the spec
    /// Readers refuse volumes whose float copy plus file data exceed it; for OpenVDB, whose tree
    /// stays sparse, what the block volume holds (the tree and a coarse table of 4 bytes per 8^3
    /// voxels of the active box).
    std::int64_t memoryLimitBytes = 4LL << 30;
};

/// One grid of an OpenVDB file.
struct VdbGridEntry {
    std::string name;
    std::string type;      ///< OpenVDB type name, e.g. "Tree_float_5_4_3"
    std::string gridClass; ///< "level set", "fog volume", "staggered", "unknown"
    bool readable = false; ///< float or double: can be opened
};

/// What a source is, for --info and the demo's isovalue slider.
struct VolumeInfo {
    std::string spec;            ///< what was asked for
    std::string format;          ///< "NRRD", "NIfTI-1", "NIfTI-2", "MetaImage", "raw", "OpenVDB",
                                 ///< "MRC", "Gaussian cube", "analytic", "expression"
    std::string description;     ///< file name or field description
    glm::ivec3 dims{0};          ///< voxels per world axis after reorientation (sources: the probe grid)
    glm::ivec3 fileDims{0};      ///< voxels per axis in the file's own axis order
    glm::dvec3 spacing{1.0};     ///< world units per voxel
    glm::dvec3 origin{0.0};      ///< world position of the centre of the first voxel
    Box3 box;                    ///< domain: voxel centres +- spacing/2
    std::string valueType;       ///< as stored in the file ("uint8", ...), "double" for sources
    glm::dvec2 valueRange{0.0};  ///< min, max of the finite values (sources: over a 32^3 probe grid)
    std::vector<std::int64_t> histogram; ///< kInfoHistogramBins equal bins over valueRange
    double defaultIsovalue = 0.0;        ///< reader's guess (level set 0, else Otsu threshold)
    std::int64_t nonFiniteReplaced = 0;  ///< NaN/Inf voxels replaced (see policy above)
    std::vector<VdbGridEntry> vdbGrids;  ///< OpenVDB: every grid in the file
    std::string vdbGrid;                 ///< OpenVDB: the grid that was read
    std::string orientation;             ///< how file axes map to world axes, e.g. "x=-i y=+k z=+j"
    std::string spatialUnit;             ///< unit of spacing/origin when the file names one ("mm", "µm", ...)
    std::string modality;                ///< DICOM: Modality (0008,0060), e.g. "CT", "MR"
    std::string seriesUid;               ///< DICOM: Series Instance UID of the series that was read
    int sliceCount = 0;                  ///< DICOM: slices (files) in that series; TIFF: pages read
    std::vector<std::string> warnings;   ///< complete sentences (non-finite count, oblique matrix ...)
};

inline constexpr int kInfoHistogramBins = 256;

/// Opens `spec`: a file path, "analytic:NAME" (core's makeAnalytic), or "expr:EXPRESSION" with
/// an optional box "expr:EXPRESSION@X0,Y0,Z0,X1,Y1,Z1" (muparser syntax, variables x, y, z,
/// e.g. "expr:x^4-5*x^2+y^4-5*y^2+z^4-5*z^2+11.8@-3,-3,-3,3,3,3"; without a box
/// OpenOptions::exprBox is used; default isovalue 0). The format of a file is chosen by its
/// extension (.nrrd .nhdr .nii .nii.gz .hdr .mhd .mha .raw .vdb .mrc .map .ccp4 .cube .tif .tiff
/// .vti .vtk) and, for other names, by its magic bytes (NIfTI excepted: nifticlib needs
/// .nii/.nii.gz/.hdr; an Analyze/NIfTI pair is opened by its .hdr); OpenOptions::raw forces the
/// raw reader. DICOM is recognised by content ("DICM" at byte 128), whatever the name: a DICOM
/// file opens its whole series from the file's folder, a folder opens its DICOM series (the one
/// with most slices when there are several, with a warning) or else its TIFF images as a stack
/// (natural sort of the names). "dicom:UID|PATH" picks the series with Series Instance UID UID
/// (OpenOptions::dicomSeries), "vti:ARRAY|PATH" a VTK point-data array (OpenOptions::vtkArray).
/// MRC mode 0 is signed int8 (MRC2014). Muparser syntax: + - * / ^, comparisons, "c ? a : b",
/// sin cos tan asin acos atan sinh cosh tanh exp ln log log2 log10 sqrt abs sign rint min max
/// sum avg, constants pi, _pi, _e; r is the distance from the origin.
/// Returns a FieldInput with `source` set for analytic/expr, `blocks` set for OpenVDB files (the
/// tree stays sparse: a BlockVolume over the active voxel box, whose box may be larger than a
/// dense build accepts; a tree with a non-finite voxel in the box is densified instead, so that
/// the NaN policy above applies) and `volume` set for the other files.
/// If `info` is given it is filled as inspectInput would (the file is read once).
/// Throws polyiso::InputError naming the file and the problem. Thread-safe (readers whose
/// libraries keep global state are serialised internally).
FieldInput openInput(const std::string& spec, const OpenOptions& opt = {}, VolumeInfo* info = nullptr);

/// Reads `spec` as openInput does and describes it (dims, spacing, type, value range, histogram,
/// VDB grid names, warnings). Throws InputError.
VolumeInfo inspectInput(const std::string& spec, const OpenOptions& opt = {});

/// Human-readable multi-line text (for polyiso-render --info), ends with a newline.
std::string formatInfo(const VolumeInfo& info);

} // namespace polyiso
