// Writers of small test volumes in every format polyiso_io reads. They are written byte by byte
// from the format specifications (not through the libraries the readers use), so the tests
// check the readers against an independent answer. Also used by the fuzzers' seed generator.
#pragma once

#include "io/open.h"

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace polyiso::testio {

/// Known value of file voxel (i,j,k): unique per voxel for dims up to 7x4x3 (and distinct in
/// general), with several non-zero bytes for multi-byte types so byte-order errors show.
double knownValue(ValueType t, int i, int j, int k);

/// The values of a dims volume in file order (i fastest), each knownValue().
std::vector<double> knownValues(ValueType t, const glm::ivec3& dims);

/// Encodes values as `t` in the given byte order.
std::vector<unsigned char> encode(ValueType t, const std::vector<double>& values, bool bigEndian);

std::vector<unsigned char> gzipBytes(const std::vector<unsigned char>& raw);
std::vector<unsigned char> zlibBytes(const std::vector<unsigned char>& raw);
std::vector<unsigned char> bzip2Bytes(const std::vector<unsigned char>& raw);

void writeBytes(const std::string& path, const std::vector<unsigned char>& bytes);
void writeText(const std::string& path, const std::string& text);
std::vector<unsigned char> readBytes(const std::string& path);

struct NrrdSpec {
    ValueType type = ValueType::Float32;
    glm::ivec3 dims{5, 4, 3};
    std::string encoding = "raw"; ///< raw, gzip, bzip2, ascii
    bool bigEndian = false;
    bool detached = false;        ///< .nhdr + data file "<name>.data"
    int byteSkip = 0;             ///< junk bytes before the data (raw only)
    bool spaceDirections = false; ///< write space directions/origin instead of spacings
    glm::dmat3 directions{1.0};   ///< column a = step of axis a
    glm::dvec3 origin{0.0};
    glm::dvec3 spacing{1.0};
    std::vector<double> values;   ///< empty = knownValues
};
void writeNrrd(const std::string& path, const NrrdSpec& s);

struct NiftiSpec {
    ValueType type = ValueType::Int16;
    glm::ivec3 dims{5, 4, 3};
    int volumes = 1;
    int version = 1;            ///< 1 or 2
    bool bigEndian = false;
    bool gzip = false;
    int sformCode = 0;          ///< > 0: srow rows below are used
    glm::dmat3 sformAxes{1.0};  ///< column a = step of axis a
    glm::dvec3 sformOrigin{0.0};
    int qformCode = 0;
    glm::dvec3 quatern{0.0};    ///< b, c, d
    double qfac = 1.0;
    glm::dvec3 qoffset{0.0};
    glm::dvec3 pixdim{1.0};
    double slope = 0.0, inter = 0.0;
    std::vector<double> values; ///< empty = knownValues (first volume), volume v adds 1000*v
};
void writeNifti(const std::string& path, const NiftiSpec& s);

struct MetaSpec {
    ValueType type = ValueType::UInt16;
    glm::ivec3 dims{5, 4, 3};
    bool local = true;          ///< .mha (data after the header) or .mhd + "<name>.raw"
    bool compressed = false;
    bool msb = false;
    glm::dvec3 spacing{1.0};
    glm::dvec3 offset{0.0};
    glm::dmat3 directions{1.0}; ///< column a = direction of axis a (written as TransformMatrix rows)
    bool writeTransform = false;
};
void writeMetaImage(const std::string& path, const MetaSpec& s);

struct MrcSpec {
    int mode = 2;
    glm::ivec3 n{5, 4, 3};          ///< columns, rows, sections
    glm::ivec3 mapcrs{1, 2, 3};
    bool bigEndian = false;
    int nsymbt = 0;                 ///< extended header bytes (filled with junk)
    glm::dvec3 cell{10.0, 8.0, 6.0}; ///< CELLA, Angstrom (X, Y, Z)
    glm::ivec3 sampling{0};          ///< MX, MY, MZ; 0 = the counts along X, Y, Z
    glm::ivec3 start{0};             ///< NCSTART, NRSTART, NSSTART
    glm::dvec3 origin{0.0};          ///< ORIGIN X, Y, Z
};
/// Values: knownValue(type of mode, c, r, s).
void writeMrc(const std::string& path, const MrcSpec& s);
ValueType mrcModeType(int mode);

struct CubeSpec {
    glm::ivec3 n{5, 4, 3};
    glm::dvec3 origin{-1.0, -2.0, -3.0};
    glm::dmat3 axes{glm::dvec3(0.5, 0, 0), glm::dvec3(0, 0.25, 0), glm::dvec3(0, 0, 0.75)};
    bool angstrom = false;          ///< axes and origin written in Angstrom (negative counts)
    int atoms = 2;
    std::vector<int> orbitals;      ///< empty: plain density; else listed orbitals (NATOMS < 0)
};
/// Value of orbital m (position in the list) at (i,j,k): knownValue(Float64,i,j,k) + 1000*m.
void writeCube(const std::string& path, const CubeSpec& s);

} // namespace polyiso::testio
