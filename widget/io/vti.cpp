// VTK image data: XML ImageData (.vti) parsed with tinyxml2 — ascii, base64 ("binary") and
// appended (raw or base64) data arrays, UInt32 or UInt64 headers, either byte order, zlib
// compression (vtkZLibDataCompressor blocks); one Piece covering the whole extent; the active
// point-data scalars, else the first point-data array, or OpenOptions::vtkArray by name; Origin,
// Spacing and Direction (VTK 9) give the geometry (point (i,j,k) at origin + D (spacing * ijk)).
// Legacy .vtk STRUCTURED_POINTS (ASCII or big-endian BINARY) with DIMENSIONS, ORIGIN,
// SPACING/ASPECT_RATIO and POINT_DATA SCALARS.
#include "io/readers.h"

#include <tinyxml2.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace polyiso::io {

namespace {

std::optional<ValueType> vtkXmlType(const std::string& t)
{
    static const std::pair<const char*, ValueType> types[] = {
        {"Int8", ValueType::Int8},     {"UInt8", ValueType::UInt8},     {"Int16", ValueType::Int16},
        {"UInt16", ValueType::UInt16}, {"Int32", ValueType::Int32},     {"UInt32", ValueType::UInt32},
        {"Int64", ValueType::Int64},   {"UInt64", ValueType::UInt64},   {"Float32", ValueType::Float32},
        {"Float64", ValueType::Float64}, {"Char", ValueType::Int8},     {"UChar", ValueType::UInt8}};
    for (const auto& [name, type] : types)
        if (t == name)
            return type;
    return std::nullopt;
}

/// Whitespace-separated finite numbers of an attribute; fails unless there are exactly `n`.
std::vector<double> attrNumbers(const std::string& path, const tinyxml2::XMLElement* e, const char* name, std::size_t n,
                                bool required)
{
    const char* text = e->Attribute(name);
    if (!text) {
        if (required)
            fail(path, std::string("the <") + e->Name() + "> element has no " + name + " attribute");
        return {};
    }
    std::vector<double> out;
    const char* p = text;
    while (*p) {
        while (*p && std::isspace(static_cast<unsigned char>(*p)))
            ++p;
        if (!*p)
            break;
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(p, &end);
        if (end == p || errno == ERANGE || !std::isfinite(v) || out.size() >= n)
            fail(path, std::string(name) + "=\"" + displayPath(std::string(text).substr(0, 80)) + "\" is not " + std::to_string(n) +
                           " finite numbers");
        out.push_back(v);
        p = end;
    }
    if (out.size() != n)
        fail(path, std::string(name) + "=\"" + displayPath(std::string(text).substr(0, 80)) + "\" is not " + std::to_string(n) +
                       " finite numbers");
    return out;
}

/// Decodes base64 in 4-character groups; '=' padding may end any group (VTK encodes the header
/// and the data of a compressed array as separate base64 streams). Whitespace is skipped.
std::vector<unsigned char> base64(const std::string& path, const char* s, std::size_t n, std::size_t maxOut)
{
    auto val = [](unsigned char c) -> int {
        if (c >= 'A' && c <= 'Z')
            return c - 'A';
        if (c >= 'a' && c <= 'z')
            return c - 'a' + 26;
        if (c >= '0' && c <= '9')
            return c - '0' + 52;
        if (c == '+')
            return 62;
        if (c == '/')
            return 63;
        return -1;
    };
    std::vector<unsigned char> out;
    out.reserve(std::min(n / 4 * 3 + 3, maxOut));
    int quad[4], q = 0, pad = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (std::isspace(c))
            continue;
        if (c == '=') {
            if (q < 2)
                fail(path, "the base64 data is malformed");
            quad[q++] = 0;
            ++pad;
        } else {
            const int v = val(c);
            if (v < 0 || pad > 0)
                fail(path, "the base64 data holds an invalid character at position " + std::to_string(i));
            quad[q++] = v;
        }
        if (q == 4) {
            const unsigned bits = unsigned(quad[0]) << 18 | unsigned(quad[1]) << 12 | unsigned(quad[2]) << 6 | unsigned(quad[3]);
            const int bytes = 3 - pad;
            for (int b = 0; b < bytes; ++b)
                out.push_back(static_cast<unsigned char>(bits >> (16 - 8 * b)));
            q = 0;
            pad = 0;
            if (out.size() > maxOut)
                return out; // callers need only a prefix
        }
    }
    if (q != 0 && pad == 0 && q >= 2) { // unpadded tail
        const unsigned bits = unsigned(quad[0]) << 18 | unsigned(quad[1]) << 12 | (q > 2 ? unsigned(quad[2]) << 6 : 0u);
        for (int b = 0; b < q - 1; ++b)
            out.push_back(static_cast<unsigned char>(bits >> (16 - 8 * b)));
    } else if (q != 0) {
        fail(path, "the base64 data is malformed (its length is not a multiple of 4)");
    }
    return out;
}

struct Binary {
    bool bigEndian = false;
    int headerBytes = 4;
    bool zlib = false;
};

std::uint64_t headerWord(const unsigned char* p, const Binary& b)
{
    std::uint64_t v = 0;
    for (int i = 0; i < b.headerBytes; ++i)
        v |= std::uint64_t(p[b.bigEndian ? b.headerBytes - 1 - i : i]) << (8 * i);
    return v;
}

/// Decodes a binary array (header + data, possibly zlib blocks) from `bytes` into exactly
/// `need` bytes. `more(k)` makes sure at least k bytes are decoded (for base64 streams).
std::vector<unsigned char> decodeBinary(const std::string& path, const std::vector<unsigned char>& bytes, std::uint64_t need,
                                        const Binary& b)
{
    const std::size_t hb = std::size_t(b.headerBytes);
    if (!b.zlib) {
        if (bytes.size() < hb)
            fail(path, "a binary data array is shorter than its header");
        const std::uint64_t n = headerWord(bytes.data(), b);
        if (n != need)
            fail(path, "a data array header claims " + std::to_string(n) + " bytes but the extent and type need " + std::to_string(need));
        if (bytes.size() - hb < need)
            fail(path, "a data array holds " + std::to_string(bytes.size() - hb) + " bytes where " + std::to_string(need) +
                           " are needed (the file is truncated)");
        return std::vector<unsigned char>(bytes.begin() + std::ptrdiff_t(hb), bytes.begin() + std::ptrdiff_t(hb + need));
    }
    if (bytes.size() < 3 * hb)
        fail(path, "a compressed data array is shorter than its header");
    const std::uint64_t blocks = headerWord(bytes.data(), b), blockSize = headerWord(bytes.data() + hb, b),
                        lastSize = headerWord(bytes.data() + 2 * hb, b);
    if (blocks > (bytes.size() - 3 * hb) / hb)
        fail(path, "a compressed data array claims " + std::to_string(blocks) + " blocks, more than the file holds");
    const std::uint64_t total = blocks == 0 ? 0 : (blocks - 1) * blockSize + (lastSize == 0 ? blockSize : lastSize);
    if (blocks == 0 || blockSize == 0 || lastSize > blockSize || total != need || (blocks - 1) > need / blockSize)
        fail(path, "a compressed data array's header (" + std::to_string(blocks) + " blocks of " + std::to_string(blockSize) +
                       " bytes) does not match the " + std::to_string(need) + " bytes that the extent and type need");
    std::vector<unsigned char> out;
    out.reserve(std::size_t(need));
    std::size_t pos = 3 * hb + std::size_t(blocks) * hb;
    for (std::uint64_t i = 0; i < blocks; ++i) {
        const std::uint64_t csize = headerWord(bytes.data() + 3 * hb + std::size_t(i) * hb, b);
        if (csize > bytes.size() - pos)
            fail(path, "compressed block " + std::to_string(i + 1) + " of " + std::to_string(blocks) + " runs past the end of the data");
        const std::uint64_t usize = i + 1 == blocks && lastSize != 0 ? lastSize : blockSize;
        const auto part = inflateExactly(path, bytes.data() + pos, std::size_t(csize), std::int64_t(usize));
        out.insert(out.end(), part.begin(), part.end());
        pos += std::size_t(csize);
    }
    return out;
}

/// ascii values: exactly `count` numbers (with `rest`, anything after them is left alone).
std::size_t asciiValues(const std::string& path, const char* s, std::size_t n, std::int64_t count, float* dst, bool rest = false)
{
    const char* p = s;
    const char* end = s + n;
    std::int64_t got = 0;
    std::string tok;
    while (p < end) {
        while (p < end && std::isspace(static_cast<unsigned char>(*p)))
            ++p;
        if (p >= end)
            break;
        const char* q = p;
        while (q < end && !std::isspace(static_cast<unsigned char>(*q)))
            ++q;
        tok.assign(p, q);
        char* stop = nullptr;
        const double v = std::strtod(tok.c_str(), &stop);
        if (stop != tok.c_str() + tok.size())
            fail(path, "the ascii data holds \"" + displayPath(tok.substr(0, 40)) + "\", which is not a number");
        if (got >= count) {
            if (rest)
                return std::size_t(p - s);
            fail(path, "the ascii data holds more than the " + std::to_string(count) + " values of the extent");
        }
        dst[got++] = float(v);
        p = q;
    }
    if (got != count)
        fail(path, "the ascii data holds " + std::to_string(got) + " values where the extent needs " + std::to_string(count));
    return n;
}

std::string trimCopy(const std::string& s)
{
    std::size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b])))
        ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])))
        --e;
    return s.substr(b, e - b);
}

} // namespace

FileVolume readVti(const std::string& path, const OpenOptions& opt)
{
    const std::vector<unsigned char> file = readWholeFile(path, opt.memoryLimitBytes);
    const std::string all(file.begin(), file.end());
    // Appended raw data is not XML: parse the part before it, closed by </VTKFile>.
    std::size_t appendedStart = std::string::npos;
    std::string xml = all;
    const std::size_t app = all.find("<AppendedData");
    if (app != std::string::npos) {
        const std::size_t close = all.find('>', app);
        const std::size_t underscore = close == std::string::npos ? close : all.find('_', close);
        if (underscore == std::string::npos)
            fail(path, "the <AppendedData> element has no '_' before its data");
        appendedStart = underscore + 1;
        const std::size_t closeData = all.rfind("</AppendedData>"), closeFile = all.rfind("</VTKFile>");
        if (closeData == std::string::npos || closeData < appendedStart || closeFile == std::string::npos || closeFile < closeData)
            fail(path, "the file ends without </AppendedData> and </VTKFile> (truncated?)");
        xml = all.substr(0, app) + "</VTKFile>";
    }
    tinyxml2::XMLDocument doc;
    if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
        fail(path, std::string("is not valid VTK XML (tinyxml2: ") + (doc.ErrorStr() ? doc.ErrorStr() : "parse error") + ")");
    const tinyxml2::XMLElement* root = doc.RootElement();
    if (!root || std::strcmp(root->Name(), "VTKFile") != 0)
        fail(path, "is not a VTK XML file (no <VTKFile> root element)");
    const char* type = root->Attribute("type");
    if (!type || std::strcmp(type, "ImageData") != 0)
        fail(path, "is a VTK XML file of type \"" + displayPath(type ? type : "") + "\"; only ImageData (.vti) can be opened");
    Binary bin;
    const char* order = root->Attribute("byte_order");
    bin.bigEndian = order && std::strcmp(order, "BigEndian") == 0;
    const char* ht = root->Attribute("header_type");
    if (ht && std::strcmp(ht, "UInt64") == 0)
        bin.headerBytes = 8;
    else if (ht && std::strcmp(ht, "UInt32") != 0)
        fail(path, "has header_type \"" + displayPath(ht) + "\"; UInt32 and UInt64 are supported");
    const char* comp = root->Attribute("compressor");
    if (comp && *comp) {
        if (std::strcmp(comp, "vtkZLibDataCompressor") != 0)
            fail(path, "is compressed with " + displayPath(comp) + "; only vtkZLibDataCompressor is supported");
        bin.zlib = true;
    }
    const tinyxml2::XMLElement* image = root->FirstChildElement("ImageData");
    if (!image)
        fail(path, "has no <ImageData> element");
    const auto whole = attrNumbers(path, image, "WholeExtent", 6, true);
    std::int64_t dims[3];
    for (int a = 0; a < 3; ++a) {
        if (whole[std::size_t(2 * a)] != std::floor(whole[std::size_t(2 * a)]) ||
            whole[std::size_t(2 * a + 1)] != std::floor(whole[std::size_t(2 * a + 1)]) || std::fabs(whole[std::size_t(2 * a)]) > 1e12 ||
            std::fabs(whole[std::size_t(2 * a + 1)]) > 1e12)
            fail(path, "WholeExtent must hold integers");
        dims[a] = std::int64_t(whole[std::size_t(2 * a + 1)]) - std::int64_t(whole[std::size_t(2 * a)]) + 1;
    }
    const tinyxml2::XMLElement* piece = image->FirstChildElement("Piece");
    if (!piece)
        fail(path, "has no <Piece> element");
    if (piece->NextSiblingElement("Piece"))
        fail(path, "has several <Piece> elements; only single-piece image data can be opened");
    if (piece->Attribute("Extent") && attrNumbers(path, piece, "Extent", 6, true) != whole)
        fail(path, "the <Piece> Extent differs from the WholeExtent; only single-piece image data can be opened");
    const tinyxml2::XMLElement* pd = piece->FirstChildElement("PointData");
    const tinyxml2::XMLElement* array = nullptr;
    std::string available;
    const std::string active = pd && pd->Attribute("Scalars") ? pd->Attribute("Scalars") : "";
    const tinyxml2::XMLElement* first = nullptr;
    for (const tinyxml2::XMLElement* e = pd ? pd->FirstChildElement("DataArray") : nullptr; e; e = e->NextSiblingElement("DataArray")) {
        const std::string name = e->Attribute("Name") ? e->Attribute("Name") : "";
        available += (available.empty() ? "\"" : ", \"") + displayPath(name) + "\"";
        if (!first)
            first = e;
        const std::string& wanted = opt.vtkArray.empty() ? active : opt.vtkArray;
        if (!array && !wanted.empty() && name == wanted)
            array = e;
    }
    if (!array && opt.vtkArray.empty())
        array = first; // no active scalars named (or not found): the first array
    if (!array) {
        if (!opt.vtkArray.empty())
            fail(path, "has no point-data array \"" + displayPath(opt.vtkArray) + "\"" +
                           (available.empty() ? std::string() : "; it has " + available));
        fail(path, piece->FirstChildElement("CellData") && piece->FirstChildElement("CellData")->FirstChildElement("DataArray")
                       ? "has only cell data; point data is needed" : "has no point-data array");
    }
    const std::string arrayName = array->Attribute("Name") ? array->Attribute("Name") : "";
    const auto vt = vtkXmlType(array->Attribute("type") ? array->Attribute("type") : "");
    if (!vt)
        fail(path, "array \"" + displayPath(arrayName) + "\" has type \"" + displayPath(array->Attribute("type") ? array->Attribute("type") : "") +
                       "\"; integer and float types are supported");
    if (array->IntAttribute("NumberOfComponents", 1) != 1)
        fail(path, "array \"" + displayPath(arrayName) + "\" has " + std::to_string(array->IntAttribute("NumberOfComponents", 1)) +
                       " components; only scalar arrays can be opened");
    const int bpv = valueTypeSize(*vt);
    const std::int64_t count = checkVolumeSize(path, dims, bpv, opt, "the WholeExtent");

    FileVolume v;
    v.format = "VTK ImageData";
    v.type = *vt;
    v.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));
    const auto origin = attrNumbers(path, image, "Origin", 3, false);
    const auto spacing = attrNumbers(path, image, "Spacing", 3, false);
    const auto direction = attrNumbers(path, image, "Direction", 9, false);
    glm::dvec3 sp(1.0), o(0.0);
    for (int a = 0; a < 3; ++a) {
        if (!spacing.empty())
            sp[a] = spacing[std::size_t(a)];
        if (!origin.empty())
            o[a] = origin[std::size_t(a)];
    }
    glm::dmat3 dir(1.0);
    if (!direction.empty())
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                dir[c][r] = direction[std::size_t(3 * r + c)]; // row-major in the file; column c = axis c
    for (int a = 0; a < 3; ++a)
        v.axes[a] = dir[a] * sp[a];
    // Point (x0, y0, z0) of the extent is the first voxel.
    v.origin = o + v.axes * glm::dvec3(whole[0], whole[2], whole[4]);
    if (!arrayName.empty() && (!opt.vtkArray.empty() || available.find(',') != std::string::npos))
        v.warnings.push_back("Point-data array \"" + displayPath(arrayName) + "\" was read (the file has " + available +
                             "; choose another with vti:ARRAY|PATH).");

    v.values.resize(std::size_t(count));
    const std::uint64_t need = std::uint64_t(count) * std::uint64_t(bpv);
    const std::string format = array->Attribute("format") ? array->Attribute("format") : "ascii";
    std::vector<unsigned char> raw;
    if (format == "ascii") {
        const char* text = array->GetText();
        asciiValues(path, text ? text : "", text ? std::strlen(text) : 0, count, v.values.data());
        return v;
    }
    if (format == "binary") {
        const char* text = array->GetText();
        const std::string t = text ? trimCopy(text) : std::string();
        const auto bytes = base64(path, t.data(), t.size(), std::size_t(-1));
        raw = decodeBinary(path, bytes, need, bin);
    } else if (format == "appended") {
        if (appendedStart == std::string::npos)
            fail(path, "array \"" + displayPath(arrayName) + "\" is appended but the file has no <AppendedData>");
        const char* off = array->Attribute("offset");
        char* end = nullptr;
        const double offset = off ? std::strtod(off, &end) : -1;
        if (!off || end == off || offset < 0 || offset != std::floor(offset) || offset > double(all.size()))
            fail(path, "array \"" + displayPath(arrayName) + "\" has no valid offset into the appended data");
        const std::size_t at = appendedStart + std::size_t(offset);
        if (at > all.size())
            fail(path, "the appended data offset " + std::to_string(std::size_t(offset)) + " lies past the end of the file");
        // <AppendedData> was cut off before parsing: its encoding attribute is read from its tag.
        const std::string tag = all.substr(app, appendedStart - app);
        const bool b64 = tag.find("encoding=\"base64\"") != std::string::npos || tag.find("encoding='base64'") != std::string::npos;
        if (b64) {
            std::size_t stop = all.find('<', at);
            if (stop == std::string::npos)
                stop = all.size();
            raw = decodeBinary(path, base64(path, all.data() + at, stop - at, std::size_t(-1)), need, bin);
        } else {
            const std::vector<unsigned char> rest(file.begin() + std::ptrdiff_t(at), file.end());
            raw = decodeBinary(path, rest, need, bin);
        }
    } else {
        fail(path, "array \"" + displayPath(arrayName) + "\" has format \"" + displayPath(format) +
                       "\"; ascii, binary and appended are supported");
    }
    convertToFloat(raw.data(), count, *vt, bin.bigEndian != hostIsBigEndian(), v.values.data());
    return v;
}

FileVolume readVtkLegacy(const std::string& path, const OpenOptions& opt)
{
    const std::vector<unsigned char> file = readWholeFile(path, opt.memoryLimitBytes);
    std::size_t pos = 0;
    int lineNo = 0;
    auto line = [&]() -> std::string {
        if (pos >= file.size())
            fail(path, "the legacy VTK header ends after line " + std::to_string(lineNo));
        std::size_t e = pos;
        while (e < file.size() && file[e] != '\n' && e - pos < 4096)
            ++e;
        std::string l(reinterpret_cast<const char*>(file.data()) + pos, e - pos);
        pos = e + 1;
        ++lineNo;
        if (!l.empty() && l.back() == '\r')
            l.pop_back();
        return l;
    };
    auto upper = [](std::string s) {
        for (char& c : s)
            c = char(std::toupper(static_cast<unsigned char>(c)));
        return s;
    };
    if (line().rfind("# vtk DataFile Version", 0) != 0)
        fail(path, "is not a legacy VTK file (no \"# vtk DataFile Version\" line)");
    line(); // title
    const std::string enc = upper(trimCopy(line()));
    if (enc != "ASCII" && enc != "BINARY")
        fail(path, "the legacy VTK file type is \"" + displayPath(enc.substr(0, 40)) + "\"; ASCII or BINARY expected");
    const bool binary = enc == "BINARY";
    std::int64_t dims[3] = {0, 0, 0};
    bool haveDims = false;
    glm::dvec3 origin(0.0), spacing(1.0);
    std::optional<ValueType> type;
    std::string typeName, name;
    std::int64_t points = -1;
    auto nums = [&](std::istringstream& in, int n, const std::string& key, double* out) {
        for (int a = 0; a < n; ++a)
            if (!(in >> out[a]) || !std::isfinite(out[a]))
                fail(path, key + " on line " + std::to_string(lineNo) + " needs " + std::to_string(n) + " finite numbers");
    };
    while (true) {
        const std::string l = trimCopy(line());
        if (l.empty())
            continue;
        std::istringstream in(l);
        std::string key;
        in >> key;
        key = upper(key);
        if (key == "DATASET") {
            std::string ds;
            in >> ds;
            if (upper(ds) != "STRUCTURED_POINTS")
                fail(path, "is a legacy VTK " + displayPath(ds.substr(0, 40)) + " data set; only STRUCTURED_POINTS can be opened");
        } else if (key == "DIMENSIONS") {
            double d[3];
            nums(in, 3, key, d);
            for (int a = 0; a < 3; ++a)
                dims[a] = d[a] < 0 ? -1 : d[a] > 1e12 ? std::int64_t(1e12) : std::int64_t(d[a]);
            haveDims = true;
        } else if (key == "ORIGIN") {
            nums(in, 3, key, &origin.x);
        } else if (key == "SPACING" || key == "ASPECT_RATIO") {
            nums(in, 3, key, &spacing.x);
        } else if (key == "POINT_DATA") {
            double n = 0;
            nums(in, 1, key, &n);
            if (n < 0)
                fail(path, "POINT_DATA on line " + std::to_string(lineNo) + " is negative");
            points = n > 1e15 ? std::int64_t(1e15) : std::int64_t(n);
        } else if (key == "CELL_DATA") {
            fail(path, "holds cell data before any point data; point data is needed");
        } else if (key == "SCALARS") {
            std::string comps;
            in >> name >> typeName >> comps;
            if (!comps.empty() && comps != "1")
                fail(path, "SCALARS " + displayPath(name) + " has " + displayPath(comps.substr(0, 20)) + " components; only 1 can be opened");
            static const std::pair<const char*, ValueType> types[] = {
                {"unsigned_char", ValueType::UInt8}, {"char", ValueType::Int8},           {"unsigned_short", ValueType::UInt16},
                {"short", ValueType::Int16},         {"unsigned_int", ValueType::UInt32}, {"int", ValueType::Int32},
                {"unsigned_long", ValueType::UInt64}, {"long", ValueType::Int64},          {"vtktypeint64", ValueType::Int64},
                {"vtktypeuint64", ValueType::UInt64}, {"float", ValueType::Float32},       {"double", ValueType::Float64}};
            for (const auto& [n, t] : types)
                if (typeName == n)
                    type = t;
            if (!type)
                fail(path, "SCALARS has type \"" + displayPath(typeName.substr(0, 40)) + "\", which cannot be opened");
            if (!opt.vtkArray.empty() && name != opt.vtkArray)
                fail(path, "has SCALARS \"" + displayPath(name) + "\", not \"" + displayPath(opt.vtkArray) + "\"");
            // LOOKUP_TABLE follows (optional in practice).
            const std::size_t save = pos;
            const int saveLine = lineNo;
            if (pos < file.size()) {
                const std::string lt = trimCopy(line());
                if (upper(lt).rfind("LOOKUP_TABLE", 0) != 0) {
                    pos = save;
                    lineNo = saveLine;
                }
            }
            break;
        } else if (key == "FIELD" || key == "VECTORS" || key == "NORMALS" || key == "TENSORS" || key == "COLOR_SCALARS") {
            fail(path, "holds " + key + " data before any SCALARS; only SCALARS point data can be opened");
        } else {
            fail(path, "line " + std::to_string(lineNo) + " (\"" + displayPath(l.substr(0, 40)) + "\") is not a STRUCTURED_POINTS keyword");
        }
    }
    if (!haveDims)
        fail(path, "the legacy VTK header has no DIMENSIONS");
    const int bpv = valueTypeSize(*type);
    const std::int64_t count = checkVolumeSize(path, dims, bpv, opt, "DIMENSIONS");
    if (points != count)
        fail(path, "POINT_DATA " + std::to_string(points) + " does not match DIMENSIONS " + std::to_string(dims[0]) + " " +
                       std::to_string(dims[1]) + " " + std::to_string(dims[2]));
    FileVolume v;
    v.format = binary ? "legacy VTK (binary)" : "legacy VTK (ascii)";
    v.type = *type;
    v.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));
    v.axes = glm::dmat3(glm::dvec3(spacing.x, 0, 0), glm::dvec3(0, spacing.y, 0), glm::dvec3(0, 0, spacing.z));
    v.origin = origin;
    v.values.resize(std::size_t(count));
    if (binary) {
        const std::uint64_t need = std::uint64_t(count) * std::uint64_t(bpv);
        if (pos > file.size() || need > file.size() - pos)
            fail(path, "DIMENSIONS claim " + std::to_string(count) + " " + typeName + " values (" + std::to_string(need) +
                           " bytes), but only " + std::to_string(pos > file.size() ? 0 : file.size() - pos) + " bytes of data follow");
        convertToFloat(file.data() + pos, count, *type, !hostIsBigEndian(), v.values.data()); // legacy binary is big-endian
    } else {
        const std::size_t from = std::min(pos, file.size()); // the last header line may end the file without '\n'
        asciiValues(path, reinterpret_cast<const char*>(file.data()) + from, file.size() - from, count, v.values.data(), true);
    }
    return v;
}

} // namespace polyiso::io
