// Gaussian cube files (.cube): two comment lines; "NATOMS X0 Y0 Z0 [NVAL]"; three lines
// "N_i  V_ix V_iy V_iz" (axis i has N_i points, step V_i; N_i > 0 means Bohr, N_i < 0 Angstrom);
// |NATOMS| atom lines (skipped); when NATOMS < 0 a line "NMO MO_1 ... MO_NMO" listing the
// orbitals; then the values with the LAST axis fastest and, per point, NMO (or NVAL) values.
// The volume is transposed to first-axis-fastest. World units are always Bohr (Angstrom files
// are converted). OpenOptions::cubeOrbital picks the value per point (0 = first).
#include "io/readers.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace polyiso::io {

namespace {

constexpr double kBohrPerAngstrom = 1.0 / 0.529177210903;

class Lexer {
public:
    Lexer(const std::string& path, const std::vector<unsigned char>& text) : m_path(path), m_text(text) {}

    /// Advances past the rest of the current line.
    void skipLine()
    {
        while (m_pos < m_text.size() && m_text[m_pos] != '\n')
            ++m_pos;
        if (m_pos < m_text.size())
            ++m_pos;
        ++m_line;
    }
    bool atLineEnd()
    {
        while (m_pos < m_text.size() && (m_text[m_pos] == ' ' || m_text[m_pos] == '\t' || m_text[m_pos] == '\r'))
            ++m_pos;
        return m_pos >= m_text.size() || m_text[m_pos] == '\n';
    }
    /// Next number on the current line (header parsing), or fails.
    double numberOnLine(const char* what)
    {
        if (atLineEnd())
            fail(m_path, "line " + std::to_string(m_line) + " of the cube header ends before " + what);
        return parse(what);
    }
    std::int64_t integerOnLine(const char* what)
    {
        const double x = numberOnLine(what);
        if (!(std::fabs(x) <= 1e12) || x != std::floor(x))
            fail(m_path, std::string("line ") + std::to_string(m_line) + ": " + what + " must be an integer");
        return std::int64_t(x);
    }
    /// Next number anywhere (data section), or fails.
    double number(const char* what)
    {
        while (m_pos < m_text.size() && std::isspace(m_text[m_pos])) {
            if (m_text[m_pos] == '\n')
                ++m_line;
            ++m_pos;
        }
        if (m_pos >= m_text.size())
            fail(m_path, std::string("the file ends early: ") + what);
        return parse(what);
    }
    std::int64_t integer(const char* what)
    {
        const double x = number(what);
        if (!(std::fabs(x) <= 1e12) || x != std::floor(x))
            fail(m_path, std::string("line ") + std::to_string(m_line) + ": " + what + " must be an integer");
        return std::int64_t(x);
    }

private:
    double parse(const char* what)
    {
        // Copy the token so that strtod never reads past the buffer.
        char tok[64];
        std::size_t n = 0;
        while (m_pos < m_text.size() && !std::isspace(m_text[m_pos]) && n < sizeof(tok) - 1)
            tok[n++] = char(m_text[m_pos++]);
        tok[n] = 0;
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(tok, &end);
        if (n == 0 || end != tok + n || (m_pos < m_text.size() && !std::isspace(m_text[m_pos])))
            fail(m_path, "line " + std::to_string(m_line) + ": \"" + std::string(tok) + "\" is not a number (" + what + ")");
        return x;
    }

    const std::string& m_path;
    const std::vector<unsigned char>& m_text;
    std::size_t m_pos = 0;
    int m_line = 1;
};

} // namespace

FileVolume readCube(const std::string& path, const OpenOptions& opt)
{
    const auto text = readWholeFile(path, opt.memoryLimitBytes);
    Lexer lx(path, text);
    lx.skipLine();
    lx.skipLine();
    const std::int64_t natomsSigned = lx.integerOnLine("the atom count");
    glm::dvec3 origin;
    for (int a = 0; a < 3; ++a)
        origin[a] = lx.numberOnLine("the origin");
    std::int64_t nval = 1;
    if (!lx.atLineEnd())
        nval = lx.integerOnLine("the values per point");
    if (nval < 1 || nval > 100000)
        fail(path, "is not a valid cube file: " + std::to_string(nval) + " values per point");
    lx.skipLine();
    std::int64_t n[3];
    glm::dmat3 axes(0.0);
    int units = 0; // +1 Bohr, -1 Angstrom
    for (int a = 0; a < 3; ++a) {
        n[a] = lx.integerOnLine("the axis point count");
        for (int c = 0; c < 3; ++c)
            axes[a][c] = lx.numberOnLine("an axis vector");
        lx.skipLine();
        const int u = n[a] < 0 ? -1 : 1;
        if (a > 0 && u != units)
            fail(path, "is not a valid cube file: the axis point counts mix Bohr (positive) and Angstrom (negative) signs");
        units = u;
        n[a] = n[a] < 0 ? -n[a] : n[a];
    }
    const std::int64_t natoms = natomsSigned < 0 ? -natomsSigned : natomsSigned;
    if (natoms > 10000000 || std::int64_t(text.size()) < natoms * 10)
        fail(path, "is not a valid cube file: it claims " + std::to_string(natoms) + " atoms");
    for (std::int64_t i = 0; i < natoms; ++i)
        lx.skipLine();
    std::int64_t perPoint = nval;
    std::vector<std::int64_t> orbitals;
    if (natomsSigned < 0) {
        const std::int64_t nmo = lx.integer("the orbital count");
        if (nmo < 1 || nmo > 100000)
            fail(path, "is not a valid cube file: it lists " + std::to_string(nmo) + " orbitals");
        for (std::int64_t m = 0; m < nmo; ++m)
            orbitals.push_back(lx.integer("the orbital list"));
        perPoint = nmo;
        lx.skipLine();
    }
    if (opt.cubeOrbital < 0 || opt.cubeOrbital >= perPoint) {
        std::ostringstream os;
        os << "has " << perPoint << " value" << (perPoint > 1 ? "s" : "") << " per point";
        if (!orbitals.empty()) {
            os << " (orbitals";
            for (auto m : orbitals)
                os << " " << m;
            os << ")";
        }
        os << "; orbital index " << opt.cubeOrbital << " is out of range [0, " << perPoint - 1 << "]";
        fail(path, os.str());
    }
    const std::int64_t count = checkVolumeSize(path, n, 0, opt);
    // Each value needs at least two characters (digit and separator): check before allocating.
    if (double(count) * double(perPoint) * 2.0 > double(text.size()))
        fail(path, "the header claims " + std::to_string(n[0]) + "x" + std::to_string(n[1]) + "x" + std::to_string(n[2]) + " points with " +
                       std::to_string(perPoint) + " values each, more than the file's " + std::to_string(text.size()) + " bytes can hold");

    FileVolume v;
    v.format = "Gaussian cube";
    v.type = ValueType::Float64;
    v.dims = glm::ivec3(int(n[0]), int(n[1]), int(n[2]));
    v.values.resize(std::size_t(count));
    for (std::int64_t i = 0; i < n[0]; ++i)
        for (std::int64_t j = 0; j < n[1]; ++j)
            for (std::int64_t k = 0; k < n[2]; ++k)
                for (std::int64_t m = 0; m < perPoint; ++m) {
                    const double x = lx.number("voxel values are missing");
                    if (m == opt.cubeOrbital)
                        v.values[std::size_t(i + n[0] * (j + n[1] * k))] = float(x);
                }
    const double scale = units < 0 ? kBohrPerAngstrom : 1.0;
    v.axes = axes * scale;
    v.origin = origin * scale;
    if (units < 0)
        v.warnings.push_back("The cube file is in Angstrom; coordinates were converted to Bohr.");
    if (!orbitals.empty())
        v.warnings.push_back("Orbital " + std::to_string(orbitals[std::size_t(opt.cubeOrbital)]) + " (value " +
                             std::to_string(opt.cubeOrbital) + " of " + std::to_string(perPoint) + " per point) was read.");
    return v;
}

} // namespace polyiso::io
