// MRC / CCP4 density maps (.mrc, .map, .ccp4), MRC2014 layout: a 1024-byte header, NSYMBT bytes
// of extended header (skipped), then NC x NR x NS voxels, columns fastest. Modes 0 (int8),
// 1 (int16), 2 (float32) and 6 (uint16). MAPC/MAPR/MAPS give the world axis (1=X, 2=Y, 3=Z) of
// columns, rows and sections; the volume is transposed to X,Y,Z. Voxel size along X is
// CELLA.x / MX (Angstrom), likewise Y and Z. Origin: the ORIGIN words when any is non-zero
// (MRC2014, as ChimeraX reads it), otherwise NCSTART/NRSTART/NSSTART times the voxel size.
// Byte order from MACHST (0x44 little, 0x11 big); files without a valid stamp are taken in the
// order that gives a sensible MODE and MAPC/MAPR/MAPS.
#include "io/readers.h"

#include <cmath>
#include <cstring>
#include <sstream>

namespace polyiso::io {

namespace {

struct Words {
    const unsigned char* p;
    bool swap;
    std::int32_t i(int w) const
    {
        unsigned char b[4];
        std::memcpy(b, p + 4 * w, 4);
        if (swap)
            std::swap(b[0], b[3]), std::swap(b[1], b[2]);
        std::int32_t x;
        std::memcpy(&x, b, 4);
        return x;
    }
    float f(int w) const
    {
        const std::int32_t x = i(w);
        float y;
        std::memcpy(&y, &x, 4);
        return y;
    }
};

bool plausible(const Words& w)
{
    const std::int32_t mode = w.i(3);
    const bool modeOk = mode >= 0 && mode <= 16;
    const std::int32_t c = w.i(16), r = w.i(17), s = w.i(18);
    const bool axesOk = c >= 1 && c <= 3 && r >= 1 && r <= 3 && s >= 1 && s <= 3;
    return modeOk && axesOk;
}

} // namespace

FileVolume readMrc(const std::string& path, const OpenOptions& opt)
{
    const std::int64_t size = fileSize(path);
    if (size < 1024)
        fail(path, "is not an MRC/CCP4 map: it has " + std::to_string(size) + " bytes, less than the 1024-byte header");
    const auto head = readFileRange(path, 0, 1024);
    if (std::memcmp(head.data() + 208, "MAP", 3) != 0)
        fail(path, "is not an MRC/CCP4 map: the word at byte 208 is not \"MAP \"");

    // Byte order: MACHST stamp, else whichever order makes the header plausible.
    const unsigned char st = head[212];
    bool fileBig;
    if (st == 0x44 || st == 0x41)
        fileBig = false;
    else if (st == 0x11)
        fileBig = true;
    else {
        const Words le{head.data(), hostIsBigEndian()};
        fileBig = !plausible(le);
    }
    const Words w{head.data(), fileBig != hostIsBigEndian()};

    const std::int64_t n[3] = {w.i(0), w.i(1), w.i(2)}; // columns, rows, sections
    const std::int32_t mode = w.i(3);
    ValueType type;
    switch (mode) {
    case 0: type = ValueType::Int8; break;
    case 1: type = ValueType::Int16; break;
    case 2: type = ValueType::Float32; break;
    case 6: type = ValueType::UInt16; break;
    default:
        fail(path, "has MRC mode " + std::to_string(mode) +
                       "; supported are 0 (int8), 1 (int16), 2 (float32) and 6 (uint16)");
    }
    const int bpv = valueTypeSize(type);
    const std::int64_t count = checkVolumeSize(path, n, bpv, opt);
    const std::int32_t mapAxis[3] = {w.i(16), w.i(17), w.i(18)};
    bool axesOk = true;
    for (int a = 0; a < 3; ++a)
        axesOk = axesOk && mapAxis[a] >= 1 && mapAxis[a] <= 3;
    if (!axesOk || mapAxis[0] == mapAxis[1] || mapAxis[0] == mapAxis[2] || mapAxis[1] == mapAxis[2]) {
        std::ostringstream os;
        os << "has MAPC/MAPR/MAPS = " << mapAxis[0] << "," << mapAxis[1] << "," << mapAxis[2] << "; they must be a permutation of 1,2,3";
        fail(path, os.str());
    }
    const std::int64_t nsymbt = w.i(23);
    if (nsymbt < 0)
        fail(path, "has a negative extended header size (NSYMBT " + std::to_string(nsymbt) + ")");
    const std::int64_t offset = 1024 + nsymbt;
    const std::int64_t need = count * bpv;
    if (offset > size || need > size - offset) {
        std::ostringstream os;
        os << "the header claims " << n[0] << "x" << n[1] << "x" << n[2] << " mode-" << mode << " voxels (" << need << " bytes after "
           << offset << " bytes of headers), but the file has only " << size << " bytes";
        fail(path, os.str());
    }

    FileVolume v;
    v.format = "MRC";
    v.type = type;
    v.dims = glm::ivec3(int(n[0]), int(n[1]), int(n[2]));

    // Voxel size per world axis X, Y, Z.
    const std::int64_t sampling[3] = {w.i(7), w.i(8), w.i(9)};
    const double cell[3] = {w.f(10), w.f(11), w.f(12)};
    glm::dvec3 step(1.0);
    for (int x = 0; x < 3; ++x) {
        if (sampling[x] > 0 && std::isfinite(cell[x]) && cell[x] > 0)
            step[x] = cell[x] / double(sampling[x]);
        else
            v.warnings.push_back(std::string("MRC cell size or sampling along ") + "XYZ"[x] + " is not positive; voxel size 1 assumed.");
    }
    const double angles[3] = {w.f(13), w.f(14), w.f(15)};
    for (double a : angles)
        if (std::isfinite(a) && a != 0.0 && std::fabs(a - 90.0) > 1e-3) {
            v.warnings.push_back("The MRC cell is not orthogonal (angles " + std::to_string(angles[0]) + ", " +
                                 std::to_string(angles[1]) + ", " + std::to_string(angles[2]) + "); it is shown as orthogonal.");
            break;
        }
    const std::int64_t start[3] = {w.i(4), w.i(5), w.i(6)}; // in column/row/section order
    const double orig[3] = {w.f(49), w.f(50), w.f(51)};   // X, Y, Z
    const bool haveOrigin = (orig[0] != 0.0f || orig[1] != 0.0f || orig[2] != 0.0f) && std::isfinite(orig[0]) &&
                            std::isfinite(orig[1]) && std::isfinite(orig[2]);
    v.origin = glm::dvec3(0.0);
    for (int a = 0; a < 3; ++a) {
        const int x = mapAxis[a] - 1; // world axis of file axis a
        glm::dvec3 dir(0.0);
        dir[x] = step[x];
        v.axes[a] = dir;
        v.origin[x] = haveOrigin ? orig[x] : double(start[a]) * step[x];
    }

    const auto bytes = readFileRange(path, offset, need);
    v.values.resize(std::size_t(count));
    convertToFloat(bytes.data(), count, type, fileBig != hostIsBigEndian(), v.values.data());
    return v;
}

} // namespace polyiso::io
