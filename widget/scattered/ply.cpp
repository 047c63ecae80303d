#include "scattered/ply.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace polyiso {

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;
constexpr std::int64_t kMaxElementCount = std::int64_t(1) << 40;

bool hostLittleEndian()
{
    const std::uint16_t one = 1;
    unsigned char b;
    std::memcpy(&b, &one, 1);
    return b == 1;
}

bool parseType(const std::string& s, PlyHeader::Type& t)
{
    using T = PlyHeader::Type;
    static const std::pair<const char*, T> names[] = {
        {"char", T::Int8},     {"int8", T::Int8},      {"uchar", T::UInt8},    {"uint8", T::UInt8},
        {"short", T::Int16},   {"int16", T::Int16},    {"ushort", T::UInt16},  {"uint16", T::UInt16},
        {"int", T::Int32},     {"int32", T::Int32},    {"uint", T::UInt32},    {"uint32", T::UInt32},
        {"float", T::Float32}, {"float32", T::Float32}, {"double", T::Float64}, {"float64", T::Float64}};
    for (const auto& n : names)
        if (s == n.first) {
            t = n.second;
            return true;
        }
    return false;
}

std::size_t typeSize(PlyHeader::Type t)
{
    using T = PlyHeader::Type;
    switch (t) {
    case T::Int8:
    case T::UInt8: return 1;
    case T::Int16:
    case T::UInt16: return 2;
    case T::Int32:
    case T::UInt32:
    case T::Float32: return 4;
    case T::Float64: return 8;
    }
    return 0;
}

bool isIntegerType(PlyHeader::Type t) { return t != PlyHeader::Type::Float32 && t != PlyHeader::Type::Float64; }

std::vector<std::string> words(const std::string& line)
{
    std::vector<std::string> w;
    std::istringstream ss(line);
    std::string s;
    while (ss >> s)
        w.push_back(s);
    return w;
}

bool parseCount(const std::string& s, std::int64_t& out)
{
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Cursor over binary data with bounds checks.
class BinaryCursor {
public:
    BinaryCursor(const std::string& bytes, std::size_t pos, bool swap, const std::string& source)
        : m_bytes(bytes), m_pos(pos), m_swap(swap), m_source(source)
    {
    }
    std::size_t remaining() const { return m_bytes.size() - m_pos; }
    double read(PlyHeader::Type t, const char* what)
    {
        const std::size_t n = typeSize(t);
        if (remaining() < n)
            throw InputError(m_source + ": the file ends in the middle of the " + std::string(what) + " data (truncated at byte "
                             + std::to_string(m_bytes.size()) + ")");
        unsigned char b[8];
        std::memcpy(b, m_bytes.data() + m_pos, n);
        m_pos += n;
        if (m_swap)
            std::reverse(b, b + n);
        using T = PlyHeader::Type;
        switch (t) {
        case T::Int8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
        case T::UInt8: { std::uint8_t v; std::memcpy(&v, b, 1); return v; }
        case T::Int16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
        case T::UInt16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
        case T::Int32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
        case T::UInt32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
        case T::Float32: { float v; std::memcpy(&v, b, 4); return double(v); }
        case T::Float64: { double v; std::memcpy(&v, b, 8); return v; }
        }
        return 0.0;
    }
    void skip(std::size_t n, const char* what)
    {
        if (remaining() < n)
            throw InputError(m_source + ": the file ends in the middle of the " + std::string(what) + " data (truncated)");
        m_pos += n;
    }

private:
    const std::string& m_bytes;
    std::size_t m_pos;
    bool m_swap;
    const std::string& m_source;
};

bool isColour(const std::string& n)
{
    return n == "red" || n == "green" || n == "blue" || n == "alpha" || n == "r" || n == "g" || n == "b" || n == "a"
        || n == "diffuse_red" || n == "diffuse_green" || n == "diffuse_blue";
}

} // namespace

PlyHeader parsePlyHeader(const std::string& bytes, const std::string& source)
{
    PlyHeader h;
    if (bytes.size() < 4 || bytes.compare(0, 3, "ply") != 0 || (bytes[3] != '\n' && bytes[3] != '\r'))
        throw InputError(source + ": not a PLY file (it must start with the line 'ply')");
    std::size_t pos = 0;
    int lineNo = 0;
    bool sawFormat = false, sawEnd = false;
    while (pos < bytes.size()) {
        if (pos > kMaxHeaderBytes)
            throw InputError(source + ": PLY header longer than 1 MiB without 'end_header'");
        std::size_t e = bytes.find('\n', pos);
        if (e == std::string::npos)
            throw InputError(source + ": PLY header has no 'end_header' line (file truncated?)");
        std::string line = bytes.substr(pos, e - pos);
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        pos = e + 1;
        ++lineNo;
        const std::string where = source + ": PLY header line " + std::to_string(lineNo) + ": ";
        if (lineNo == 1)
            continue; // "ply"
        const std::vector<std::string> w = words(line);
        if (w.empty())
            continue;
        if (w[0] == "comment" || w[0] == "obj_info")
            continue;
        if (w[0] == "format") {
            if (sawFormat)
                throw InputError(where + "second 'format' line");
            if (w.size() != 3 || w[2] != "1.0")
                throw InputError(where + "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
            if (w[1] == "ascii")
                h.format = PlyHeader::Format::Ascii;
            else if (w[1] == "binary_little_endian")
                h.format = PlyHeader::Format::BinaryLittleEndian;
            else if (w[1] == "binary_big_endian")
                h.format = PlyHeader::Format::BinaryBigEndian;
            else
                throw InputError(where + "unknown format '" + w[1] + "'");
            sawFormat = true;
        } else if (w[0] == "element") {
            std::int64_t count = 0;
            if (w.size() != 3 || !parseCount(w[2], count))
                throw InputError(where + "expected 'element <name> <count>'");
            if (count < 0 || count > kMaxElementCount)
                throw InputError(where + "element count " + w[2] + " is out of range");
            for (const auto& el : h.elements)
                if (el.name == w[1])
                    throw InputError(where + "element '" + w[1] + "' declared twice");
            h.elements.push_back({w[1], count, {}});
        } else if (w[0] == "property") {
            if (h.elements.empty())
                throw InputError(where + "'property' before any 'element'");
            PlyHeader::Property p;
            if (w.size() == 5 && w[1] == "list") {
                p.isList = true;
                if (!parseType(w[2], p.countType) || !isIntegerType(p.countType))
                    throw InputError(where + "list count type '" + w[2] + "' is not an integer type");
                if (!parseType(w[3], p.type))
                    throw InputError(where + "unknown property type '" + w[3] + "'");
                p.name = w[4];
            } else if (w.size() == 3) {
                if (!parseType(w[1], p.type))
                    throw InputError(where + "unknown property type '" + w[1] + "'");
                p.name = w[2];
            } else {
                throw InputError(where + "expected 'property <type> <name>' or 'property list <type> <type> <name>'");
            }
            for (const auto& q : h.elements.back().properties)
                if (q.name == p.name)
                    throw InputError(where + "property '" + p.name + "' declared twice");
            h.elements.back().properties.push_back(p);
        } else if (w[0] == "end_header") {
            sawEnd = true;
            break;
        } else {
            throw InputError(where + "unknown keyword '" + w[0].substr(0, 40) + "'");
        }
    }
    if (!sawEnd)
        throw InputError(source + ": PLY header has no 'end_header' line (file truncated?)");
    if (!sawFormat)
        throw InputError(source + ": PLY header has no 'format' line");
    for (const auto& el : h.elements)
        if (el.properties.empty() && el.count > 0)
            throw InputError(source + ": PLY element '" + el.name + "' has no properties");
    h.dataOffset = pos;
    return h;
}

PointSet parsePly(const std::string& bytes, const std::string& source, const std::string& valueName)
{
    const PlyHeader h = parsePlyHeader(bytes, source);
    int vertexElement = -1;
    for (std::size_t i = 0; i < h.elements.size(); ++i)
        if (h.elements[i].name == "vertex")
            vertexElement = int(i);
    if (vertexElement < 0)
        throw InputError(source + ": PLY file has no 'vertex' element");
    const PlyHeader::Element& vtx = h.elements[std::size_t(vertexElement)];
    auto propIndex = [&](const std::string& n) -> int {
        for (std::size_t i = 0; i < vtx.properties.size(); ++i)
            if (vtx.properties[i].name == n)
                return int(i);
        return -1;
    };
    const int ix = propIndex("x"), iy = propIndex("y"), iz = propIndex("z");
    if (ix < 0 || iy < 0 || iz < 0)
        throw InputError(source + ": PLY vertex element needs properties x, y and z");
    for (int i : {ix, iy, iz})
        if (vtx.properties[std::size_t(i)].isList)
            throw InputError(source + ": PLY vertex property '" + vtx.properties[std::size_t(i)].name + "' is a list, not a number");
    int inx = propIndex("nx"), iny = propIndex("ny"), inz = propIndex("nz");
    const bool hasNormals = inx >= 0 && iny >= 0 && inz >= 0 && !vtx.properties[std::size_t(inx)].isList
        && !vtx.properties[std::size_t(iny)].isList && !vtx.properties[std::size_t(inz)].isList;
    int iv = -1;
    if (!valueName.empty()) {
        iv = propIndex(valueName);
        if (iv < 0 || vtx.properties[std::size_t(iv)].isList)
            throw InputError(source + ": PLY vertex element has no scalar property '" + valueName + "'");
    } else if (!hasNormals) {
        for (const char* n : {"value", "scalar", "f", "v", "density", "intensity", "quality"})
            if (iv < 0)
                iv = propIndex(n);
        if (iv >= 0 && vtx.properties[std::size_t(iv)].isList)
            iv = -1;
        if (iv < 0) {
            std::vector<int> others;
            for (int i = 0; i < int(vtx.properties.size()); ++i) {
                const auto& p = vtx.properties[std::size_t(i)];
                if (i != ix && i != iy && i != iz && !p.isList && !isColour(p.name) && p.name != "nx" && p.name != "ny"
                    && p.name != "nz")
                    others.push_back(i);
            }
            if (others.size() != 1)
                throw InputError(source + ": PLY vertices have neither normals (nx, ny, nz) nor one scalar property to use as "
                                 "values (name it 'value')");
            iv = others[0];
        }
    }
    const bool oriented = valueName.empty() && hasNormals;

    PointSet set;
    set.source = source;
    set.kind = oriented ? PointSet::Kind::Oriented : PointSet::Kind::Values;

    // Before allocating, check that the data can hold what the header promises.
    const std::size_t avail = bytes.size() - h.dataOffset;
    for (const auto& el : h.elements) {
        std::size_t minRow = 0;
        for (const auto& p : el.properties)
            minRow += h.format == PlyHeader::Format::Ascii ? 2 : (p.isList ? typeSize(p.countType) : typeSize(p.type));
        if (minRow > 0 && std::uint64_t(el.count) > std::uint64_t(avail) / minRow)
            throw InputError(source + ": PLY header declares " + std::to_string(el.count) + " '" + el.name
                             + "' elements but the file holds data for at most " + std::to_string(avail / minRow)
                             + " (truncated file or wrong header)");
    }
    set.positions.reserve(std::size_t(vtx.count));
    if (oriented)
        set.normals.reserve(std::size_t(vtx.count));
    else
        set.values.reserve(std::size_t(vtx.count));

    std::vector<double> row;
    if (h.format == PlyHeader::Format::Ascii) {
        std::size_t pos = h.dataOffset;
        std::size_t lineNo = 0; // data line number after the header
        std::vector<std::pair<const char*, const char*>> tok;
        auto nextLine = [&]() -> bool {
            while (pos < bytes.size()) {
                std::size_t e = bytes.find('\n', pos);
                if (e == std::string::npos)
                    e = bytes.size();
                const char* b = bytes.data() + pos;
                const char* le = bytes.data() + e;
                pos = e + 1;
                ++lineNo;
                tok.clear();
                const char* p = b;
                while (p < le) {
                    while (p < le && std::isspace(static_cast<unsigned char>(*p)))
                        ++p;
                    if (p >= le)
                        break;
                    const char* s = p;
                    while (p < le && !std::isspace(static_cast<unsigned char>(*p)))
                        ++p;
                    tok.emplace_back(s, p);
                }
                if (!tok.empty())
                    return true;
            }
            return false;
        };
        for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
            const auto& el = h.elements[ei];
            for (std::int64_t r = 0; r < el.count; ++r) {
                if (!nextLine())
                    throw InputError(source + ": PLY data ends after " + std::to_string(r) + " of "
                                     + std::to_string(el.count) + " '" + el.name + "' elements (truncated file?)");
                const std::string where = source + ": PLY data line " + std::to_string(lineNo) + " ('" + el.name + "' "
                    + std::to_string(r + 1) + "): ";
                std::size_t t = 0;
                row.assign(el.properties.size(), 0.0);
                for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
                    const auto& p = el.properties[pi];
                    auto num = [&](const char* what) {
                        if (t >= tok.size())
                            throw InputError(where + "too few numbers (missing " + std::string(what) + ")");
                        double v = 0;
                        const char* b = tok[t].first;
                        if (*b == '+')
                            ++b;
                        const auto res = std::from_chars(b, tok[t].second, v);
                        if (res.ec != std::errc() || res.ptr != tok[t].second)
                            throw InputError(where + "'" + std::string(tok[t].first, tok[t].second).substr(0, 40)
                                             + "' is not a number");
                        ++t;
                        return v;
                    };
                    if (p.isList) {
                        const double c = num("a list count");
                        if (!(c >= 0) || c != std::floor(c) || c > 1e6)
                            throw InputError(where + "list count of '" + p.name + "' is not a non-negative integer");
                        for (std::int64_t q = 0; q < std::int64_t(c); ++q)
                            num("list items");
                    } else {
                        row[pi] = num(p.name.c_str());
                    }
                }
                if (t != tok.size())
                    throw InputError(where + "more numbers than the header's properties");
                if (int(ei) == vertexElement) {
                    set.positions.emplace_back(row[std::size_t(ix)], row[std::size_t(iy)], row[std::size_t(iz)]);
                    if (oriented)
                        set.normals.emplace_back(row[std::size_t(inx)], row[std::size_t(iny)], row[std::size_t(inz)]);
                    else
                        set.values.push_back(row[std::size_t(iv)]);
                }
            }
        }
        if (nextLine())
            throw InputError(source + ": PLY data line " + std::to_string(lineNo)
                             + ": more data than the header declares");
    } else {
        const bool fileLittle = h.format == PlyHeader::Format::BinaryLittleEndian;
        BinaryCursor cur(bytes, h.dataOffset, fileLittle != hostLittleEndian(), source);
        for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
            const auto& el = h.elements[ei];
            const bool isVertex = int(ei) == vertexElement;
            bool fixed = true;
            std::size_t rowBytes = 0;
            for (const auto& p : el.properties) {
                fixed = fixed && !p.isList;
                rowBytes += typeSize(p.type);
            }
            if (!isVertex && fixed) {
                cur.skip(rowBytes * std::size_t(el.count), el.name.c_str());
                continue;
            }
            row.assign(el.properties.size(), 0.0);
            for (std::int64_t r = 0; r < el.count; ++r) {
                for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
                    const auto& p = el.properties[pi];
                    if (p.isList) {
                        const double c = cur.read(p.countType, el.name.c_str());
                        if (c < 0)
                            throw InputError(source + ": PLY '" + el.name + "' " + std::to_string(r + 1)
                                             + " has a negative list count");
                        cur.skip(std::size_t(c) * typeSize(p.type), el.name.c_str());
                    } else {
                        row[pi] = cur.read(p.type, el.name.c_str());
                    }
                }
                if (isVertex) {
                    set.positions.emplace_back(row[std::size_t(ix)], row[std::size_t(iy)], row[std::size_t(iz)]);
                    if (oriented)
                        set.normals.emplace_back(row[std::size_t(inx)], row[std::size_t(iny)], row[std::size_t(inz)]);
                    else
                        set.values.push_back(row[std::size_t(iv)]);
                }
            }
        }
    }
    if (set.positions.empty())
        throw InputError(source + ": PLY file has no vertices");
    return set;
}

std::string readWholeFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path + ": cannot open the file");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad())
        throw InputError(path + ": read error");
    return ss.str();
}

PointSet readPly(const std::string& path, const std::string& valueName) { return parsePly(readWholeFile(path), path, valueName); }

std::string writePly(const PointSet& set, PlyHeader::Format format)
{
    const bool oriented = set.kind == PointSet::Kind::Oriented;
    std::ostringstream out;
    out << "ply\nformat "
        << (format == PlyHeader::Format::Ascii ? "ascii"
                : format == PlyHeader::Format::BinaryLittleEndian ? "binary_little_endian"
                                                                  : "binary_big_endian")
        << " 1.0\ncomment written by PolyIso\nelement vertex " << set.size()
        << "\nproperty double x\nproperty double y\nproperty double z\n";
    if (oriented)
        out << "property double nx\nproperty double ny\nproperty double nz\n";
    else
        out << "property double value\n";
    out << "end_header\n";
    const bool swap = (format == PlyHeader::Format::BinaryLittleEndian) != hostLittleEndian();
    auto put = [&](double v) {
        if (format == PlyHeader::Format::Ascii) {
            char buf[32];
            const auto r = std::to_chars(buf, buf + sizeof buf, v);
            out.write(buf, r.ptr - buf);
            return;
        }
        unsigned char b[8];
        std::memcpy(b, &v, 8);
        if (swap)
            std::reverse(b, b + 8);
        out.write(reinterpret_cast<const char*>(b), 8);
    };
    for (std::size_t i = 0; i < set.size(); ++i) {
        const double v[6] = {set.positions[i].x, set.positions[i].y, set.positions[i].z,
                             oriented ? set.normals[i].x : set.values[i], oriented ? set.normals[i].y : 0.0,
                             oriented ? set.normals[i].z : 0.0};
        const int n = oriented ? 6 : 4;
        for (int c = 0; c < n; ++c) {
            put(v[c]);
            if (format == PlyHeader::Format::Ascii)
                out << (c + 1 < n ? ' ' : '\n');
        }
    }
    return out.str();
}

} // namespace polyiso
