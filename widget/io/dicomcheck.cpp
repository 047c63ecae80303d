// The structural walk (dicomStructureProblem) and the codec stream checks (dicomCodecProblem):
// see dicomcheck.h. Each rule names the GDCM behaviour it keeps away.
#include "io/dicomcheck.h"

#include <zlib.h>

#include <cstdio>
#include <set>

namespace polyiso::io {

namespace {

std::string trimmedUid(std::string s)
{
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
        s.pop_back();
    return s;
}

/// Raw deflate (no zlib or gzip header) appended to `out`, at most 1 GiB; false if damaged.
bool inflateRaw(const unsigned char* data, std::size_t size, std::vector<unsigned char>& out)
{
    z_stream zs{};
    if (inflateInit2(&zs, -15) != Z_OK)
        return false;
    zs.next_in = const_cast<unsigned char*>(data);
    zs.avail_in = unsigned(std::min<std::size_t>(size, 0xFFFFFFFFu));
    unsigned char chunk[16384];
    int rc = Z_OK;
    while (rc == Z_OK) {
        zs.next_out = chunk;
        zs.avail_out = sizeof chunk;
        rc = inflate(&zs, Z_NO_FLUSH);
        if (rc != Z_OK && rc != Z_STREAM_END)
            break;
        out.insert(out.end(), chunk, chunk + (sizeof chunk - zs.avail_out));
        if (out.size() > (std::size_t(1) << 30) || (rc == Z_OK && zs.avail_in == 0 && zs.avail_out != 0)) {
            rc = Z_DATA_ERROR;
            break;
        }
    }
    inflateEnd(&zs);
    return rc == Z_STREAM_END;
}

/// A structural walk over a DICOM Part 10 file before GDCM sees it: every element, item and
/// fragment must lie inside the file (and inside its enclosing sequence or item), nesting is
/// bounded. Debian's GDCM is built with assertions, and some truncated or lying files make it
/// abort instead of failing; this check turns those into a clear error. Returns "" or the problem.
class StructureCheck {
public:
    explicit StructureCheck(std::vector<unsigned char> bytes) : m_b(std::move(bytes)) {}

    std::string run()
    {
        try {
            std::size_t pos = 132;
            std::string ts;
            // File meta group (0002): always explicit VR little endian. GDCM's meta reader
            // (FileMetaInformation::Read) wants the group length (0002,0000) UL first (otherwise
            // it guesses in a fallback that asserts), then reads every element of group 0002 that
            // follows, whatever that length says, and asserts on a sequence, an undefined length,
            // a value past the end, or a file that ends before the tag after the group. So the
            // group must start with its length, its elements ascend, and it must end exactly
            // where the length says, with a data set element after it.
            need(pos, 12, m_b.size());
            if (u16(pos, false) != 0x0002 || u16(pos + 2, false) != 0x0000 || m_b[pos + 4] != 'U' || m_b[pos + 5] != 'L' ||
                u16(pos + 6, false) != 4)
                throw std::string("the file meta information does not start with its group length (0002,0000), a UL of 4 bytes");
            const std::size_t glen = u32(pos + 8, false);
            need(pos + 12, glen, m_b.size());
            const std::size_t metaEnd = pos + 12 + glen;
            pos += 12;
            int prevElem = 0;
            while (pos + 4 <= m_b.size() && u16(pos, false) == 0x0002) {
                const std::uint16_t elem = u16(pos + 2, false);
                if (int(elem) <= prevElem)
                    throw std::string("the file meta elements are not in ascending order") + at(pos);
                prevElem = int(elem);
                std::size_t start = 0, len = 0;
                const std::size_t headerAt = pos;
                pos = header(pos, true, false, start, len);
                if (m_b[headerAt + 4] == 'S' && m_b[headerAt + 5] == 'Q')
                    throw std::string("the file meta element (0002,") + hex4(elem) + ")" + at(headerAt) + " is a sequence";
                if (len == kUndefined)
                    throw std::string("a file meta element has an undefined length");
                need(start, len, m_b.size());
                if (elem == 0x0010)
                    ts = trimmedUid(std::string(reinterpret_cast<const char*>(&m_b[start]), len));
                pos = start + len;
            }
            if (pos != metaEnd)
                throw std::string("the file meta group does not end where its group length says (byte ") + std::to_string(metaEnd) +
                    ")" + at(pos);
            if (pos + 4 > m_b.size())
                throw std::string("the file ends after its file meta information, with no data set");
            if (ts.empty())
                throw std::string("the file meta information has no Transfer Syntax UID");
            if (ts == "1.2.840.10008.1.2.1.99") {
                // Deflated explicit VR little endian: the data set after the meta group is raw
                // deflate (RFC 1951); it is inflated here and walked like any other.
                std::vector<unsigned char> plain(m_b.begin(), m_b.begin() + std::ptrdiff_t(pos));
                if (!inflateRaw(m_b.data() + pos, m_b.size() - pos, plain))
                    throw std::string("its deflated data set cannot be inflated (damaged, or larger than 1 GiB)");
                m_b = std::move(plain);
                ts = "1.2.840.10008.1.2.1";
            }
            const bool explicitVr = ts != "1.2.840.10008.1.2";
            const bool big = ts == "1.2.840.10008.1.2.2";
            dataset(pos, m_b.size(), explicitVr, big, 0, false);
            if (ts == "1.2.840.10008.1.2.5")
                rleFrames();
        } catch (const std::string& why) {
            return why;
        }
        return {};
    }

private:
    static constexpr std::size_t kUndefined = 0xFFFFFFFFu;
    std::vector<unsigned char> m_b;
    std::vector<std::pair<std::size_t, std::size_t>> m_fragments; ///< encapsulated Pixel Data: (start, length)
    unsigned m_rows = 0, m_columns = 0, m_samples = 1, m_bitsAllocated = 0;

    /// RLE Lossless frames (PS3.5 G): GDCM's RLE decoder divides by the header's segment count
    /// and asserts on segments that do not decode to exactly one byte plane ending where the
    /// next begins, so each frame fragment is decoded here first (PackBits, without writing
    /// anything): a 64-byte header of one segment per sample byte, each segment within the
    /// fragment, starting where the previous ended (or 1-2 pad bytes later) and giving exactly
    /// rows x columns bytes.
    void rleFrames() const
    {
        const unsigned bytes = m_bitsAllocated / 8;
        if (m_rows == 0 || m_columns == 0 || (bytes != 1 && bytes != 2 && bytes != 4))
            throw std::string("RLE pixel data with ") + std::to_string(m_rows) + "x" + std::to_string(m_columns) + " pixels of " +
                std::to_string(m_bitsAllocated) + " bits";
        const std::size_t plane = std::size_t(m_rows) * m_columns;
        const unsigned segments = m_samples * bytes;
        for (std::size_t f = 1; f < m_fragments.size(); ++f) { // fragment 0 is the offset table
            const auto [start, len] = m_fragments[f];
            const std::string where = " in RLE frame " + std::to_string(f) + at(start);
            if (len < 64)
                throw std::string("an RLE header shorter than 64 bytes") + where;
            if (u32(start, false) != segments)
                throw std::string("an RLE header of ") + std::to_string(u32(start, false)) + " segments (" + std::to_string(segments) +
                    " expected)" + where;
            std::size_t pos = 64;
            for (unsigned i = 0; i < segments; ++i) {
                const std::size_t offset = u32(start + 4 + 4 * i, false);
                if (offset < pos || offset > pos + 2 || offset >= len)
                    throw std::string("RLE segment ") + std::to_string(i + 1) + " starts at " + std::to_string(offset) +
                        " (expected " + std::to_string(pos) + ")" + where;
                pos = offset;
                std::size_t out = 0;
                while (out < plane) {
                    if (pos >= len)
                        throw std::string("RLE segment ") + std::to_string(i + 1) + " ends early" + where;
                    const int b = int(static_cast<signed char>(m_b[start + pos++]));
                    std::size_t take = 0;
                    if (b >= 0) {
                        take = std::size_t(b) + 1;
                        out += take;
                    } else if (b >= -127) {
                        take = 1;
                        out += std::size_t(1 - b);
                    }
                    if (take > len - pos)
                        throw std::string("RLE segment ") + std::to_string(i + 1) + " ends early" + where;
                    pos += take;
                }
                if (out != plane)
                    throw std::string("RLE segment ") + std::to_string(i + 1) + " decodes to " + std::to_string(out) + " bytes, not " +
                        std::to_string(plane) + where;
            }
        }
    }

    std::uint16_t u16(std::size_t p, bool big) const
    {
        return big ? std::uint16_t(m_b[p] << 8 | m_b[p + 1]) : std::uint16_t(m_b[p] | m_b[p + 1] << 8);
    }
    std::uint32_t u32(std::size_t p, bool big) const
    {
        return big ? std::uint32_t(u16(p, true)) << 16 | u16(p + 2, true) : std::uint32_t(u16(p + 2, false)) << 16 | u16(p, false);
    }
    static std::string at(std::size_t p) { return " at byte " + std::to_string(p); }
    static std::string hex4(std::uint16_t v)
    {
        char buf[8];
        std::snprintf(buf, sizeof buf, "%04X", unsigned(v));
        return buf;
    }
    static void need(std::size_t start, std::size_t len, std::size_t end)
    {
        if (start > end || len > end - start)
            throw std::string("an element of ") + std::to_string(len) + " bytes" + at(start) +
                " runs past the end of the file or of its sequence (truncated or damaged)";
    }
    /// Parses an element header at p; returns the value's start in `start` and length in `len`.
    std::size_t header(std::size_t p, bool explicitVr, bool big, std::size_t& start, std::size_t& len) const
    {
        need(p, 8, m_b.size());
        const std::uint16_t g = u16(p, big);
        if (g == 0xFFFE || !explicitVr) {
            len = u32(p + 4, big);
            start = p + 8;
            // GDCM reads an implicit-VR length of 13 as 10 (a GE workstation's bug) and one
            // Papyrus length as 202, then parses bytes this walk takes for the value.
            const std::uint16_t e = u16(p + 2, big);
            if (g != 0xFFFE && ((len == 13 && !(g == 0x0008 && (e == 0x0070 || e == 0x0080))) ||
                                (g == 0x031E && e == 0x0324 && len == 0x031F031C)))
                throw std::string("element (") + hex4(g) + "," + hex4(e) + ")" + at(p) + " has an odd length of " +
                    std::to_string(len) + " bytes that GDCM reads as another";
            return start;
        }
        const char vr[2] = {char(m_b[p + 4]), char(m_b[p + 5])};
        // An unknown VR makes GDCM guess (and assert in its implicit-VR fallback): refuse it here.
        static const char* vrs[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO", "LT", "OB", "OD", "OF", "OL", "OV",
                                    "OW", "PN", "SH", "SL", "SQ", "SS", "ST", "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
        bool known = false;
        for (const char* k : vrs)
            known = known || (vr[0] == k[0] && vr[1] == k[1]);
        if (!known)
            throw std::string("element (") + hex4(g) + "," + hex4(u16(p + 2, big)) + ")" + at(p) + " has an invalid VR";
        static const char* longVrs[] = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "UC", "UR", "UT", "UN", "SV", "UV"};
        bool longForm = false;
        for (const char* l : longVrs)
            longForm = longForm || (vr[0] == l[0] && vr[1] == l[1]);
        if (longForm) {
            need(p, 12, m_b.size());
            len = u32(p + 8, big);
            start = p + 12;
        } else {
            len = u16(p + 6, big);
            start = p + 8;
            // GDCM reads a 6-byte UL of group 0009 as 4 bytes (a Siemens scanner's bug).
            if (g == 0x0009 && vr[0] == 'U' && vr[1] == 'L' && len == 6)
                throw std::string("element (0009,") + hex4(u16(p + 2, big)) + ")" + at(p) + " is a UL of 6 bytes, which GDCM reads as 4";
        }
        return start;
    }
    /// Elements from `pos` to `end` (or to an item delimiter if `delimited`); returns the end.
    std::size_t dataset(std::size_t pos, std::size_t end, bool explicitVr, bool big, int depth, bool delimited)
    {
        if (depth > 16)
            throw std::string("sequences are nested more than 16 deep");
        std::set<std::uint32_t> tags; // GDCM keeps the first of two equal tags, this walk the last
        while (pos < end) {
            need(pos, 8, end);
            const std::uint16_t g = u16(pos, big), e = u16(pos + 2, big);
            if (g == 0xFFFE && e == 0xE00D) {
                if (!delimited)
                    throw std::string("an item delimiter") + at(pos) + " outside an item";
                if (u32(pos + 4, big) != 0)
                    throw std::string("an item delimiter has a non-zero length") + at(pos);
                return pos + 8;
            }
            if (g == 0xFFFE)
                throw std::string("an item tag") + at(pos) + " outside a sequence";
            if (!tags.insert(std::uint32_t(g) << 16 | e).second)
                throw std::string("element (") + hex4(g) + "," + hex4(e) + ") appears twice in one data set" + at(pos);
            std::size_t start = 0, len = 0;
            header(pos, explicitVr, big, start, len);
            const bool undefined = len == kUndefined;
            const bool pixelData = g == 0x7FE0 && e == 0x0010;
            const char vr0 = explicitVr ? char(m_b[pos + 4]) : 0, vr1 = explicitVr ? char(m_b[pos + 5]) : 0;
            const bool sq = vr0 == 'S' && vr1 == 'Q', un = vr0 == 'U' && vr1 == 'N';
            const bool ob = vr0 == 'O' && (vr1 == 'B' || vr1 == 'W');
            // GDCM asserts on an explicit-VR element of undefined length other than a sequence,
            // an undefined-length UN (read as an implicit-VR sequence, CP-246) or encapsulated
            // Pixel Data (OB/OW), and on Pixel Data given as a sequence.
            if (pixelData && (sq || (undefined && explicitVr && !ob)))
                throw std::string("the Pixel Data element") + at(pos) + " has the VR or length of a sequence";
            if (undefined && explicitVr && !sq && !un && !pixelData)
                throw std::string("element (") + hex4(g) + "," + hex4(e) + ") has an undefined length but is not a sequence" + at(pos);
            // In implicit VR a value that starts with an item tag is read as a sequence.
            const bool implicitSeq = !explicitVr && !undefined && len >= 8 && start + 4 <= end &&
                                     u16(start, big) == 0xFFFE && u16(start + 2, big) == 0xE000;
            if (implicitSeq && pixelData)
                throw std::string("the Pixel Data element") + at(pos) + " holds sequence items in an implicit-VR file";
            const bool seq = sq || implicitSeq || (undefined && !pixelData);
            const bool nestedExplicit = explicitVr && !un; // CP-246: the items of an undefined-length UN are implicit VR
            if (undefined && pixelData) {
                pos = items(start, end, explicitVr, big, depth, true, true);
            } else if (seq) {
                if (undefined) {
                    pos = items(start, end, nestedExplicit, big, depth, true, false);
                } else {
                    need(start, len, end);
                    items(start, start + len, explicitVr, big, depth, false, false);
                    pos = start + len;
                }
            } else {
                if (undefined)
                    throw std::string("element (") + hex4(g) + "," + hex4(e) + ") has an undefined length" + at(pos);
                need(start, len, end);
                // GDCM asserts on other sample counts instead of failing.
                if (g == 0x0028 && e == 0x0002 && depth == 0) {
                    const unsigned spp = len == 2 ? u16(start, big) : 0;
                    if (spp != 1 && spp != 3 && spp != 4)
                        throw std::string("Samples per Pixel (0028,0002) is ") + std::to_string(spp) + " (1, 3 or 4 expected)";
                    m_samples = spp;
                }
                if (g == 0x0028 && depth == 0 && len == 2 && (e == 0x0010 || e == 0x0011 || e == 0x0100))
                    (e == 0x0010 ? m_rows : e == 0x0011 ? m_columns : m_bitsAllocated) = u16(start, big);
                pos = start + len;
            }
        }
        if (delimited)
            throw std::string("an item has no delimiter before the end of the file");
        return pos;
    }
    /// Items of a sequence (or fragments of encapsulated pixel data).
    std::size_t items(std::size_t pos, std::size_t end, bool explicitVr, bool big, int depth, bool delimited, bool fragments)
    {
        while (pos < end) {
            need(pos, 8, end);
            const std::uint16_t g = u16(pos, big), e = u16(pos + 2, big);
            const std::size_t len = u32(pos + 4, big);
            if (g == 0xFFFE && e == 0xE0DD) {
                // GDCM reads a delimiter's length as a fragment length (and allocates it).
                if (len != 0)
                    throw std::string("a sequence delimiter has a length of ") + std::to_string(len) + " bytes" + at(pos) + " (it must be 0)";
                return pos + 8;
            }
            if (g != 0xFFFE || e != 0xE000)
                throw std::string("a sequence holds something other than items") + at(pos);
            if (len == kUndefined) {
                if (fragments)
                    throw std::string("a pixel data fragment has an undefined length") + at(pos);
                pos = dataset(pos + 8, end, explicitVr, big, depth + 1, true);
            } else {
                need(pos + 8, len, end);
                if (!fragments)
                    dataset(pos + 8, pos + 8 + len, explicitVr, big, depth + 1, false);
                else if (depth == 0)
                    m_fragments.emplace_back(pos + 8, len);
                pos += 8 + len;
            }
        }
        if (delimited)
            throw std::string("a sequence has no delimiter before the end of the file");
        return pos;
    }
};

std::uint16_t be16(const unsigned char* p) { return std::uint16_t(p[0] << 8 | p[1]); }
std::uint32_t be32(const unsigned char* p) { return std::uint32_t(be16(p)) << 16 | be16(p + 2); }
int bytesFor(int precision) { return precision <= 8 ? 1 : precision <= 16 ? 2 : 4; }

/// The frame's start-of-frame values (precision, rows, columns, components) and marker.
struct Frame {
    int marker = 0, precision = 0, rows = 0, cols = 0, components = 0;
};

/// JPEG (ITU T.81) markers from SOI to the first SOS. The IJG decoder GDCM bundles asserts on
/// any warning while it reads the header (bytes between segments, a JFIF version other than 1)
/// and GDCM dereferences null when the precision needs a decoder it lacks, so the segments must
/// follow each other exactly and the start-of-frame is returned for the caller to match.
std::string jpegFrame(const unsigned char* d, std::size_t n, bool jpegLs, Frame& f)
{
    if (n < 4 || d[0] != 0xFF || d[1] != 0xD8)
        return "does not start with a JPEG start-of-image marker";
    std::size_t p = 2;
    while (true) {
        if (p + 2 > n || d[p] != 0xFF)
            return "has bytes between its segments before the scan (at byte " + std::to_string(p) + ")";
        while (p + 1 < n && d[p + 1] == 0xFF) // fill bytes
            ++p;
        if (p + 4 > n)
            return "ends before its scan";
        const int m = d[p + 1];
        if (m == 0xD8 || m == 0xD9 || m == 0x01 || (m >= 0xD0 && m <= 0xD7) || m == 0x00)
            return "has a marker FF" + std::to_string(m) + " before its scan";
        const std::size_t len = be16(d + p + 2);
        if (len < 2 || p + 2 + len > n)
            return "has a segment that runs past the end of its fragment";
        const unsigned char* s = d + p + 4;
        if (m == 0xDA) {
            if (f.marker == 0)
                return "has no start-of-frame before its scan";
            return {};
        }
        if (m == 0xE0 && len >= 7 && std::equal(s, s + 5, reinterpret_cast<const unsigned char*>("JFIF\0")) && (len < 8 || s[5] != 1))
            return "has a JFIF header of a version other than 1";
        const bool sof = jpegLs ? m == 0xF7 : (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC);
        if (sof) {
            if (f.marker != 0)
                return "has two start-of-frame markers";
            if (len < 8)
                return "has a start-of-frame shorter than 8 bytes";
            f.marker = m;
            f.precision = s[0];
            f.rows = be16(s + 1);
            f.cols = be16(s + 3);
            f.components = s[5];
            if (len != 8 + 3 * std::size_t(f.components))
                return "has a start-of-frame whose length does not match its " + std::to_string(f.components) + " components";
        }
        p += 2 + len;
    }
}

} // namespace

std::string dicomStructureProblem(std::vector<unsigned char> bytes) { return StructureCheck(std::move(bytes)).run(); }

std::string dicomCodecProblem(const DicomPixels& p)
{
    const std::string& ts = p.transferSyntax;
    auto is = [&](std::initializer_list<const char*> uids) {
        for (const char* u : uids)
            if (ts == u)
                return true;
        return false;
    };
    const bool rle = ts == "1.2.840.10008.1.2.5";
    const bool jpeg = is({"1.2.840.10008.1.2.4.50", "1.2.840.10008.1.2.4.51", "1.2.840.10008.1.2.4.57", "1.2.840.10008.1.2.4.70"});
    const bool jpegLs = is({"1.2.840.10008.1.2.4.80", "1.2.840.10008.1.2.4.81"});
    const bool j2k = is({"1.2.840.10008.1.2.4.90", "1.2.840.10008.1.2.4.91"});
    if (!rle && !jpeg && !jpegLs && !j2k)
        return "its transfer syntax " + ts + " is not one PolyIso decodes (RLE, JPEG, JPEG-LS and JPEG 2000 are)";
    if (p.fragments.empty())
        return "its compressed pixel data holds no fragments";
    if (rle)
        return {};
    if (p.fragments.size() != 1)
        return "its compressed image is split into " + std::to_string(p.fragments.size()) +
               " fragments (GDCM's JPEG decoders read one; a split frame is not read)";
    if (p.bitsAllocated != 8 && p.bitsAllocated != 16)
        return "compressed pixels of " + std::to_string(p.bitsAllocated) + " bits allocated (8 or 16 are decoded)";
    const unsigned char* d = p.fragments[0].first;
    const std::size_t n = p.fragments[0].second;
    Frame f;
    if (j2k) {
        // A raw codestream (SOC, SIZ): OpenJPEG writes the stream's own size and precision into
        // a buffer GDCM sized from the header's, so both must match it.
        if (n < 47 || be16(d) != 0xFF4F || be16(d + 2) != 0xFF51)
            return "its JPEG 2000 data is not a raw codestream starting with SOC and SIZ markers (a JP2 file or damaged)";
        const std::uint32_t xs = be32(d + 8), ys = be32(d + 12), xo = be32(d + 16), yo = be32(d + 20);
        f.cols = xs > xo ? int(std::min<std::uint32_t>(xs - xo, 1u << 30)) : 0;
        f.rows = ys > yo ? int(std::min<std::uint32_t>(ys - yo, 1u << 30)) : 0;
        f.components = be16(d + 40);
        f.precision = (d + 42)[0] & 0x7F;
        ++f.precision;
        if (d[43] != 1 || d[44] != 1)
            return "its JPEG 2000 component is subsampled";
    } else {
        const std::string why = jpegFrame(d, n, jpegLs, f);
        if (!why.empty())
            return "its " + std::string(jpegLs ? "JPEG-LS" : "JPEG") + " stream " + why;
        if (!jpegLs && f.marker != 0xC0 && f.marker != 0xC1 && f.marker != 0xC3)
            return "its JPEG stream is neither baseline, extended nor lossless (start-of-frame FF" + std::to_string(f.marker) + ")";
        const bool lossy = !jpegLs && f.marker != 0xC3;
        if (lossy && f.precision != (p.bitsAllocated == 8 ? 8 : 12))
            return "its lossy JPEG stream has " + std::to_string(f.precision) + "-bit samples in " + std::to_string(p.bitsAllocated) +
                   " bits allocated";
        if (f.precision < 2)
            return "its stream has samples of " + std::to_string(f.precision) + " bits";
    }
    const char* what = j2k ? "JPEG 2000" : jpegLs ? "JPEG-LS" : "JPEG";
    if (f.components != 1)
        return "its " + std::string(what) + " stream has " + std::to_string(f.components) + " components (1 is read)";
    if (f.rows != p.rows || f.cols != p.cols)
        return "its " + std::string(what) + " stream is " + std::to_string(f.cols) + "x" + std::to_string(f.rows) + " pixels, its header says " +
               std::to_string(p.cols) + "x" + std::to_string(p.rows);
    if (f.precision > 16 || bytesFor(f.precision) != p.bitsAllocated / 8)
        return "its " + std::string(what) + " stream has " + std::to_string(f.precision) + "-bit samples in " +
               std::to_string(p.bitsAllocated) + " bits allocated";
    return {};
}

} // namespace polyiso::io
