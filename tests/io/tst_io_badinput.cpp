// The bad-input corpus: generated from valid files of every format by truncation, wrong magic,
// headers that lie about size or type, zero and 10^6 x 10^6 x 10^6 dimensions, corrupt
// compressed data, missing data files, odd paths (non-UTF-8, directories), plus seeded random
// byte flips and the inputs kept from fuzzing (tests/io/fuzz-regressions). Every case must
// give an InputError that names the file (and, where stated, the problem); none may crash
// (CI also runs this under ASan/UBSan).
#include "iotest.h"
#include "formatwriters.h"
#include "testwriters.h"

#include "io/open.h"
#include "scattered/ply.h"
#include "scattered/pointset.h"

#include <QtTest>

#include <QDirIterator>

#include <cstring>
#include <random>

using namespace polyiso;
using namespace polyiso::testio;

namespace {

struct Case {
    std::string file;   ///< name inside the scratch dir
    std::string phrase; ///< must appear in the message ("" = any InputError)
};

std::string replaceOnce(std::string s, const std::string& from, const std::string& to)
{
    const std::size_t p = s.find(from);
    if (p != std::string::npos)
        s.replace(p, from.size(), to);
    return s;
}

std::vector<unsigned char> truncated(std::vector<unsigned char> b, std::size_t n)
{
    b.resize(std::min(n, b.size()));
    return b;
}

template <class T>
void poke(std::vector<unsigned char>& b, std::size_t off, T v)
{
    std::memcpy(b.data() + off, &v, sizeof(T));
}

bool validUtf8(const std::string& s)
{
    return QString::fromUtf8(s.data(), int(s.size())).toUtf8() == QByteArray(s.data(), int(s.size()));
}

} // namespace

class TestIoBadInput : public ScratchTest {
    Q_OBJECT
    std::vector<Case> m_cases;

    void add(const std::string& file, const std::vector<unsigned char>& bytes, const std::string& phrase)
    {
        writeBytes(path(file), bytes);
        m_cases.push_back({file, phrase});
    }
    void addText(const std::string& file, const std::string& text, const std::string& phrase)
    {
        add(file, std::vector<unsigned char>(text.begin(), text.end()), phrase);
    }

    /// Generic damage for a valid file: truncations and a wrong magic.
    void addGeneric(const std::string& stem, const std::string& ext, const std::vector<unsigned char>& good, std::size_t headerBytes,
                    std::size_t magicOffset)
    {
        const std::size_t cuts[] = {0, 1, 3, headerBytes / 2, headerBytes, good.size() - 1};
        for (std::size_t c : cuts)
            add(stem + "-cut" + std::to_string(c) + ext, truncated(good, c), "");
        if (magicOffset == std::string::npos)
            return; // no magic (MetaImage is plain text)
        auto wrong = good;
        for (std::size_t i = 0; i < 4 && magicOffset + i < wrong.size(); ++i)
            wrong[magicOffset + i] = 'Z';
        add(stem + "-magic" + ext, wrong, "");
    }

    /// Writes the valid file `good` with write(path), adds its generic damage (addGeneric) and
    /// returns its bytes.
    template <class Write>
    std::vector<unsigned char> addGood(const std::string& good, Write write, const std::string& stem, const std::string& ext,
                                       std::size_t headerBytes, std::size_t magicOffset)
    {
        write(path(good));
        const auto bytes = readBytes(path(good));
        addGeneric(stem, ext, bytes, headerBytes, magicOffset);
        return bytes;
    }

    /// `good` with the values `at` written at their byte offsets, as `file` (expected message
    /// `phrase`).
    template <class T>
    void addPoked(const std::string& file, const std::vector<unsigned char>& good, std::initializer_list<std::pair<std::size_t, T>> at,
                  const std::string& phrase)
    {
        auto b = good;
        for (const auto& [offset, value] : at)
            poke<T>(b, offset, value);
        add(file, b, phrase);
    }

private slots:
    void initTestCase()
    {
        // ------------------------------------------------------------ NRRD
        NrrdSpec ns;
        ns.type = ValueType::Float32;
        writeNrrd(path("good.nrrd"), ns);
        const auto nrrd = readBytes(path("good.nrrd"));
        const std::string nrrdText(nrrd.begin(), nrrd.end());
        const std::size_t nrrdHeader = nrrdText.find("\n\n") + 2;
        addGeneric("nrrd", ".nrrd", nrrd, nrrdHeader, 0);
        auto nrrdWith = [&](const std::string& from, const std::string& to) {
            const std::string t = replaceOnce(nrrdText, from, to);
            return std::vector<unsigned char>(t.begin(), t.end());
        };
        add("nrrd-huge.nrrd", nrrdWith("sizes: 5 4 3", "sizes: 1000000 1000000 1000000"), "1000000x1000000x1000000");
        add("nrrd-zero.nrrd", nrrdWith("sizes: 5 4 3", "sizes: 5 0 3"), "size is zero");
        add("nrrd-liesize.nrrd", nrrdWith("sizes: 5 4 3", "sizes: 5 4 30"), "only");
        add("nrrd-liestype.nrrd", nrrdWith("type: float", "type: double"), "only");
        add("nrrd-badtype.nrrd", nrrdWith("type: float", "type: uint9"), "");
        add("nrrd-block.nrrd", nrrdWith("type: float", "type: block\nblock size: 4"), "block");
        add("nrrd-vector.nrrd", nrrdWith("dimension: 3\nsizes: 5 4 3", "dimension: 4\nsizes: 3 5 4 1"), "");
        add("nrrd-4d.nrrd", nrrdWith("dimension: 3\nsizes: 5 4 3\nspacings: 1 1 1", "dimension: 4\nsizes: 5 2 2 3\nspacings: 1 1 1 1"),
            "only scalar volumes");
        {
            NrrdSpec g = ns;
            g.encoding = "gzip";
            writeNrrd(path("gz.nrrd"), g);
            auto gz = readBytes(path("gz.nrrd"));
            const std::string t(gz.begin(), gz.end());
            const std::size_t h = t.find("\n\n") + 2;
            auto corrupt = gz;
            for (std::size_t i = h + 12; i < corrupt.size() - 8; i += 3)
                corrupt[i] ^= 0x5A;
            add("nrrd-gzcorrupt.nrrd", corrupt, "");
            add("nrrd-gzshort.nrrd", truncated(gz, h + (gz.size() - h) / 2), "");
            NrrdSpec b = ns;
            b.encoding = "bzip2";
            writeNrrd(path("bz.nrrd"), b);
            auto bz = readBytes(path("bz.nrrd"));
            add("nrrd-bzshort.nrrd", truncated(bz, bz.size() / 2), "");
            NrrdSpec a = ns;
            a.encoding = "ascii";
            writeNrrd(path("ascii.nrrd"), a);
            auto asc = readBytes(path("ascii.nrrd"));
            add("nrrd-asciishort.nrrd", truncated(asc, asc.size() - 30), "");
            std::string garbage(asc.begin(), asc.end());
            garbage.replace(garbage.size() - 20, 5, "abc!?");
            add("nrrd-asciigarbage.nrrd", std::vector<unsigned char>(garbage.begin(), garbage.end()), "");
        }
        addText("nrrd-missingdata.nhdr", replaceOnce(nrrdText.substr(0, nrrdHeader - 1), "endian: little\n",
                                                     "endian: little\ndata file: no-such-file.raw\n"),
                "no-such-file.raw\" (data file 1 of 1)");
        addText("nrrd-selfdata.nhdr", "NRRD0004\ntype: float\ndimension: 3\nsizes: 5 4 3\nencoding: raw\ndata file: nrrd-selfdata.nhdr\n", "");

        // ------------------------------------------------------------ NIfTI
        const auto nii = addGood("good.nii", [](const std::string& p) { writeNifti(p, NiftiSpec{}); }, "nifti", ".nii", 348, 0);
        {
            addPoked<std::int16_t>("nifti-huge.nii", nii, {{42, 32767}, {44, 32767}, {46, 32767}}, "32767x32767x32767");
            addPoked<std::int16_t>("nifti-zero.nii", nii, {{44, 0}}, "");
            addPoked<std::int16_t>("nifti-negative.nii", nii, {{42, -5}}, "");
            addPoked<std::int16_t>("nifti-liesize.nii", nii, {{46, 300}}, "only");
            addPoked<std::int16_t>("nifti-rgb.nii", nii, {{70, 128}, {72, 24}}, "datatype"); // RGB24
            addPoked<std::int16_t>("nifti-badtype.nii", nii, {{70, 9999}}, "");
            addPoked<float>("nifti-voxoffset.nii", nii, {{108, 1e9f}}, "");
            addPoked<std::int16_t>("nifti-dim0.nii", nii, {{40, 9}}, "");
            add("nifti-gzshort.nii.gz", truncated(gzipBytes(nii), 60), "");
            add("nifti-gztrailer.nii.gz", truncated(gzipBytes(nii), gzipBytes(nii).size() - 4), "damaged");
            auto gz = gzipBytes(nii);
            add("nifti-gzdatashort.nii.gz", gzipBytes(truncated(nii, nii.size() - 7)), "ends early");
            gz[gz.size() / 2] ^= 0xFF;
            gz[gz.size() / 2 + 1] ^= 0xFF;
            add("nifti-gzcorrupt.nii.gz", gz, "");
            add("nifti-notgzip.nii.gz", std::vector<unsigned char>(100, 0x1f), "");
        }
        auto writeNifti2 = [](const std::string& p) {
            NiftiSpec s;
            s.version = 2;
            writeNifti(p, s);
        };
        const auto nii2 = addGood("good2.nii", writeNifti2, "nifti2", ".nii", 540, 4);
        addPoked<std::int64_t>("nifti2-huge.nii", nii2, {{24, std::int64_t(1) << 40}}, "");
        addPoked<std::int64_t>("nifti2-negative.nii", nii2, {{24, -1}}, "");

        // ------------------------------------------------------------ MetaImage
        MetaSpec ms;
        writeMetaImage(path("good.mha"), ms);
        const auto mha = readBytes(path("good.mha"));
        const std::string mhaText(mha.begin(), mha.end());
        const std::size_t mhaHeader = mhaText.find("LOCAL\n") + 6;
        addGeneric("meta", ".mha", mha, mhaHeader, std::string::npos);
        auto metaWith = [&](const std::string& from, const std::string& to) {
            const std::string t = replaceOnce(mhaText, from, to);
            return std::vector<unsigned char>(t.begin(), t.end());
        };
        add("meta-huge.mha", metaWith("DimSize = 5 4 3", "DimSize = 1000000 1000000 1000000"), "1000000x1000000x1000000");
        add("meta-zero.mha", metaWith("DimSize = 5 4 3", "DimSize = 5 0 3"), "");
        add("meta-liesize.mha", metaWith("DimSize = 5 4 3", "DimSize = 5 4 9"), "only");
        add("meta-liestype.mha", metaWith("MET_USHORT", "MET_DOUBLE"), "only");
        add("meta-badtype.mha", metaWith("MET_USHORT", "MET_FOO"), "MET_FOO");
        add("meta-notype.mha", metaWith("ElementType = MET_USHORT\n", ""), "ElementType");
        add("meta-ndims.mha", metaWith("NDims = 3", "NDims = 4"), "NDims");
        add("meta-dimcount.mha", metaWith("DimSize = 5 4 3", "DimSize = 5 4"), "DimSize");
        add("meta-channels.mha", metaWith("ElementType", "ElementNumberOfChannels = 3\nElementType"), "channels");
        add("meta-nodatafile.mha", metaWith("ElementDataFile = LOCAL\n", ""), "ElementDataFile");
        add("meta-missingfile.mha", metaWith("ElementDataFile = LOCAL", "ElementDataFile = nowhere.raw"), "nowhere.raw");
        add("meta-list.mha", metaWith("ElementDataFile = LOCAL", "ElementDataFile = LIST"), "LIST");
        add("meta-nan.mha", metaWith("ElementSpacing = 1 1 1", "ElementSpacing = nan 1 1"), "");
        add("meta-text.mha", metaWith("NDims = 3", "NDims = three"), "NDims");
        add("meta-noequals.mha", metaWith("NDims = 3", "NDims 3"), "");
        {
            MetaSpec c = ms;
            c.compressed = true;
            writeMetaImage(path("z.mha"), c);
            const auto z = readBytes(path("z.mha"));
            const std::string zt(z.begin(), z.end());
            const std::size_t zh = zt.find("LOCAL\n") + 6;
            add("meta-zshort.mha", truncated(z, zh + (z.size() - zh) / 2), "");
            auto corrupt = z;
            for (std::size_t i = zh + 2; i < corrupt.size(); i += 2)
                corrupt[i] ^= 0xA5;
            add("meta-zcorrupt.mha", corrupt, "corrupt");
            add("meta-zsizelie.mha",
                [&] {
                    std::string t = replaceOnce(zt, "CompressedDataSize = ", "CompressedDataSize = 9999");
                    return std::vector<unsigned char>(t.begin(), t.end());
                }(),
                "CompressedDataSize");
        }

        // ------------------------------------------------------------ MRC
        const auto mrc = addGood("good.mrc", [](const std::string& p) { writeMrc(p, MrcSpec{}); }, "mrc", ".mrc", 1024, 208);
        {
            addPoked<std::int32_t>("mrc-huge.mrc", mrc, {{0, 1000000}, {4, 1000000}, {8, 1000000}}, "1000000x1000000x1000000");
            addPoked<std::int32_t>("mrc-zero.mrc", mrc, {{4, 0}}, "");
            addPoked<std::int32_t>("mrc-liesize.mrc", mrc, {{8, 30}}, "only");
            addPoked<std::int32_t>("mrc-complex.mrc", mrc, {{12, 3}}, "mode 3");
            addPoked<std::int32_t>("mrc-badmode.mrc", mrc, {{12, -7}}, "mode");
            addPoked<std::int32_t>("mrc-axes.mrc", mrc, {{64, 1}, {68, 1}}, "MAPC");
            addPoked<std::int32_t>("mrc-nsymbt.mrc", mrc, {{92, 1 << 30}}, "only");
            addPoked<std::int32_t>("mrc-negnsymbt.mrc", mrc, {{92, -100}}, "NSYMBT");
            auto b = mrc;
            poke<std::int32_t>(b, 28, 0), poke<float>(b, 40, std::numeric_limits<float>::quiet_NaN());
            add("mrc-badcell.mrc", truncated(b, 1000), ""); // also too short
        }

        // ------------------------------------------------------------ cube
        CubeSpec cs;
        writeCube(path("good.cube"), cs);
        const auto cube = readBytes(path("good.cube"));
        const std::string cubeText(cube.begin(), cube.end());
        {
            const std::size_t cuts[] = {0, 10, 60, 120, cubeText.size() / 2, cubeText.size() - 20};
            for (std::size_t c : cuts)
                add("cube-cut" + std::to_string(c) + ".cube", truncated(cube, c), "");
        }
        auto cubeWith = [&](const std::string& from, const std::string& to) {
            const std::string t = replaceOnce(cubeText, from, to);
            return std::vector<unsigned char>(t.begin(), t.end());
        };
        add("cube-huge.cube", cubeWith("    5 0.5", "1000000 0.5"), "");
        add("cube-atoms.cube", cubeWith("    2 -1", "999999999 -1"), "atoms");
        add("cube-mixed.cube", cubeWith("    4 0 0.25", "   -4 0 0.25"), "mix");
        add("cube-word.cube", cubeWith("    5 0.5", "  five 0.5"), "not a number");
        add("cube-zero.cube", cubeWith("    5 0.5", "    0 0.5"), "");
        add("cube-nval.cube", cubeWith("    2 -1 -2 -3", "    2 -1 -2 -3 0"), "values per point");
        {
            CubeSpec o = cs;
            o.orbitals = {1, 2};
            writeCube(path("orb.cube"), o);
            auto ob = readBytes(path("orb.cube"));
            std::string ot(ob.begin(), ob.end());
            addText("cube-noorbitals.cube", replaceOnce(ot, "    2 1 2", "    0"), "orbitals");
            addText("cube-orbitalnan.cube", replaceOnce(ot, "    2 1 2", "    nan 1 2"), "");
        }

        // ------------------------------------------------------------ OpenVDB (magic, truncation)
        add("vdb-empty.vdb", {}, "");
        add("vdb-magic.vdb", std::vector<unsigned char>(64, 0x42), "not an OpenVDB file");
        {
            std::vector<unsigned char> head = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0, 0xE0, 0, 0, 0, 7, 0, 0, 0};
            add("vdb-headonly.vdb", head, "");
            head.resize(300, 0xFF);
            add("vdb-junk.vdb", head, "");
            // A current-format header whose file metadata claims a 2 GiB string value.
            std::vector<unsigned char> lie = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0, 224, 0, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, 1};
            const std::string uuid = "c3d74ad9-ba85-4b5c-9976-e53bbecb8e6e";
            lie.insert(lie.end(), uuid.begin(), uuid.end());
            const unsigned char meta[] = {1, 0, 0, 0, 4, 0, 0, 0, 'n', 'a', 'm', 'e', 6, 0, 0, 0, 's', 't', 'r', 'i', 'n', 'g', 0xff, 0xff, 0xff, 0x7f};
            lie.insert(lie.end(), std::begin(meta), std::end(meta));
            lie.resize(lie.size() + 64, 'x');
            add("vdb-metalength.vdb", lie, "metadata value of 2147483647 bytes");
        }

        // ------------------------------------------------------------ DICOM, TIFF, VTK
        // DICOM and TIFF cases live in their own folders: a DICOM file opens its folder's series,
        // and a folder holding TIFF files is a stack (the scratch folder itself must stay neither).
        QDir().mkpath(QString::fromStdString(path("dicom")));
        QDir().mkpath(QString::fromStdString(path("tiff")));
        {
            DicomSeriesSpec d;
            d.dims = {4, 3, 1};
            const std::string tmp = path("dicom-good");
            QDir().mkpath(QString::fromStdString(tmp));
            const auto f = writeDicomSeries(tmp, d, [](int) { return "slice.dcm"; });
            const auto dcm = readBytes(f[0]);
            addGeneric("dicom/dicom", ".dcm", dcm, 300, 128);
            auto b = dcm;
            poke<std::uint32_t>(b, 132 + 8, 0x7FFFFFF0u); // file meta group length
            add("dicom/dicom-metalength.dcm", b, "");
            // The file meta group as GDCM's meta reader takes it (it asserts on each of these):
            // its elements, from the group length at byte 132 to the first of another group.
            auto u32At = [&](std::size_t at) { return std::uint32_t(dcm[at] | dcm[at + 1] << 8 | dcm[at + 2] << 16 | dcm[at + 3] << 24); };
            const std::size_t metaEnd = 144 + u32At(140);
            std::size_t lastMeta = 144;
            for (std::size_t at = 144; at < metaEnd;) {
                lastMeta = at;
                const bool longForm = std::string("OBOWUNUTSQ").find(std::string{char(dcm[at + 4]), char(dcm[at + 5])}) != std::string::npos;
                at += longForm ? 12 + u32At(at + 8) : 8 + std::size_t(dcm[at + 6] | dcm[at + 7] << 8);
            }
            QVERIFY(dcm[144] == 0x02 && dcm[146] == 0x01 && dcm[148] == 'O' && dcm[149] == 'B' && lastMeta > 144);
            add("dicom/dicom-metaonly.dcm", truncated(dcm, metaEnd), "no data set");
            auto nolen = dcm;
            nolen.erase(nolen.begin() + 132, nolen.begin() + 144);
            add("dicom/dicom-nogrouplength.dcm", nolen, "does not start with its group length");
            auto sq = dcm; // (0002,0001) OB -> SQ, same layout, defined length
            sq[148] = 'S';
            sq[149] = 'Q';
            add("dicom/dicom-metasq.dcm", sq, "(0002,0001) at byte 144 is a sequence");
            auto past = dcm; // the group length ends before the last meta element
            poke<std::uint32_t>(past, 140, std::uint32_t(lastMeta - 144));
            add("dicom/dicom-metapast.dcm", past, "does not end where its group length says (byte " + std::to_string(lastMeta) + ")");
            QDir().mkpath(QString::fromStdString(path("dicom-single")));
            add("dicom-single/one.dcm", dcm, "single 2D DICOM image");
            writeDicomNonImage(path("dicom/dicom-sr.dcm"));
            m_cases.push_back({"dicom/dicom-sr.dcm", "without image data"});
            d.dims = {24, 20, 1};
            d.transferSyntax = "jpegls";
            const auto jf = writeDicomSeries(tmp, d, [](int) { return "jls.dcm"; });
            d.dims.z = 2;
            const std::string two = path("dicom-two");
            QDir().mkpath(QString::fromStdString(two));
            writeDicomSeries(two, d, [](int k) { return k ? "b.dcm" : "a.dcm"; });
            const auto jls = readBytes(jf[0]);
            auto jc = jls;
            for (std::size_t i = jls.size() - 120; i < jls.size() - 12; i += 3)
                jc[i] ^= 0x5A;
            add("dicom/dicom-jlscorrupt.dcm", jc, "");
        }
        {
            TiffSpec t;
            writeTiff(path("tiff/good.tif"), t);
            const auto tif = readBytes(path("tiff/good.tif"));
            addGeneric("tiff/tiff", ".tif", tif, 8, 0);
            TiffSpec c = t;
            c.compression = "lzw";
            writeTiff(path("tiff/lzw.tif"), c);
            auto lz = readBytes(path("tiff/lzw.tif"));
            for (std::size_t i = 8; i < lz.size() / 2; i += 2)
                lz[i] ^= 0xA5;
            add("tiff/tiff-lzwcorrupt.tif", lz, "");
            add("tiff/tiff-empty.tif", {}, "");
        }
        {
            VtiSpec v;
            v.format = "appended";
            v.zlib = true;
            writeVti(path("vti-good.vti"), v);
            const auto vti = readBytes(path("vti-good.vti"));
            const std::string vt(vti.begin(), vti.end());
            addGeneric("vti", ".vti", vti, 300, vt.find("VTKFile"));
            addText("vti-huge.vti", replaceOnce(replaceOnce(vt, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 999999 0 999999 0 999999\""),
                                                "Extent=\"0 4 0 3 0 2\"", "Extent=\"0 999999 0 999999 0 999999\""),
                    "1000000x1000000x1000000");
            addText("vti-zero.vti", replaceOnce(replaceOnce(vt, "WholeExtent=\"0 4 0 3 0 2\"", "WholeExtent=\"0 4 3 0 0 2\""),
                                                "Extent=\"0 4 0 3 0 2\"", "Extent=\"0 4 3 0 0 2\""),
                    "at least 1");
            addText("vti-blocks.vti", replaceOnce(vt, "<AppendedData encoding=\"raw\">\n   _\x01", "<AppendedData encoding=\"raw\">\n   _\xff"), "");
            VtkLegacySpec l;
            l.binary = true;
            writeVtkLegacy(path("vtk-good.vtk"), l);
            const auto vtk = readBytes(path("vtk-good.vtk"));
            addGeneric("vtk", ".vtk", vtk, 150, 2);
            const std::string lt(vtk.begin(), vtk.end());
            addText("vtk-huge.vtk", replaceOnce(lt, "DIMENSIONS 5 4 3", "DIMENSIONS 1000000 1000000 1000000"), "1000000x1000000x1000000");
            addText("vtk-negative.vtk", replaceOnce(lt, "DIMENSIONS 5 4 3", "DIMENSIONS 5 -4 3"), "");
            addText("vtk-pointsnegative.vtk", replaceOnce(lt, "POINT_DATA 60", "POINT_DATA -1e300"), "POINT_DATA on line");
        }

        // ------------------------------------------------------------ unknown, empty
        add("unknown.xyz", std::vector<unsigned char>(2000, 'q'), "unknown file format");
        add("empty.nrrd", {}, "not a NRRD file");
        add("empty.mha", {}, "");
        add("empty.mrc", {}, "");
        add("empty.cube", {}, "");
        add("empty.nii", {}, "");
        add("plain.raw", std::vector<unsigned char>(64, 1), "raw layout");
    }

    void everyCaseGivesAClearError()
    {
        QVERIFY(m_cases.size() > 100);
        std::string failures;
        for (const Case& c : m_cases) {
            const std::string err = openError(path(c.file));
            if (err.empty())
                failures += c.file + ": opened without error\n";
            else if (err.find(c.file) == std::string::npos)
                failures += c.file + ": message does not name the file: " + err + "\n";
            else if (!c.phrase.empty() && err.find(c.phrase) == std::string::npos)
                failures += c.file + ": expected \"" + c.phrase + "\" in: " + err + "\n";
            else if (!validUtf8(err))
                failures += c.file + ": message is not UTF-8\n";
            if (qEnvironmentVariableIsSet("POLYISO_SHOW_ERRORS"))
                qInfo("%s", err.c_str());
        }
        QVERIFY2(failures.empty(), failures.c_str());
    }

    void rawLayoutLies()
    {
        writeBytes(path("small.raw"), std::vector<unsigned char>(100, 7));
        OpenOptions opt;
        opt.raw = parseRawLayout("5x5x5:uint8");
        QVERIFY(openError(path("small.raw"), opt).find("needs 125") != std::string::npos);
        opt.raw = parseRawLayout("4x5x5:uint8:offset=1");
        QVERIFY(openError(path("small.raw"), opt).find("needs 101") != std::string::npos);
        opt.raw = parseRawLayout("4000x4000x4000:double");
        const std::string err = openError(path("small.raw"), opt);
        QVERIFY2(err.find("small.raw") != std::string::npos && err.find("4000x4000x4000") != std::string::npos, err.c_str());
        opt.raw = parseRawLayout("5x5x4:uint8");
        QVERIFY(openError(path("small.raw"), opt).empty());
    }

    void oddPaths()
    {
        // A non-UTF-8 name: the file opens; a missing one gives a UTF-8 message with \xNN.
        NrrdSpec s;
        const std::string odd = path(std::string("bad\xff\xfe-name.nrrd"));
        writeNrrd(odd, s);
        QVERIFY2(openError(odd).empty(), openError(odd).c_str());
        const std::string missing = path(std::string("missing\xc3\x28.nrrd"));
        const std::string err = openError(missing);
        QVERIFY2(err.find("missing\\xC3(.nrrd") != std::string::npos && err.find("No such file") != std::string::npos, err.c_str());
        QVERIFY(validUtf8(err));
        QVERIFY(openError(dir()).find("directory") != std::string::npos);
        QVERIFY(openError(path("dir.nrrd/")).find("dir.nrrd") != std::string::npos);
        QVERIFY(openError("").find("empty") != std::string::npos);
        for (const char* ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mhd", ".mha", ".vdb", ".mrc", ".cube", ".unknown"}) {
            const std::string e = openError(path(std::string("absent") + ext));
            QVERIFY2(e.find(std::string("absent") + ext) != std::string::npos && e.find("No such file") != std::string::npos, e.c_str());
        }
    }

    void failedOpenLeavesCallerFieldUntouched()
    {
        FieldInput current = openInput(path("good.nrrd"));
        const std::vector<float> before = current.volume->values;
        try {
            current = openInput(path("nrrd-liesize.nrrd"));
            QFAIL("no error");
        } catch (const InputError&) {
        }
        QVERIFY(current.volume);
        QCOMPARE(current.volume->values, before);
    }

    void randomByteFlipsNeverCrash()
    {
        // Seeded damage of each valid file: anything may happen except a crash or a foreign
        // exception type.
        std::mt19937 rng(12345);
        int errors = 0, opened = 0;
        for (const char* good : {"good.nrrd", "gz.nrrd", "good.nii", "good2.nii", "good.mha", "z.mha", "good.mrc", "good.cube",
                                 "vti-good.vti", "vtk-good.vtk", "tiff/good.tif", "dicom-two/b.dcm"}) {
            const auto base = readBytes(path(std::string(good)));
            const std::string name(good);
            const std::string ext = name.substr(name.find('.'));
            // DICOM: the damaged slice next to an intact one of its series, so that decoding is reached.
            const std::string sub = name.rfind("tiff", 0) == 0 ? "tiff/" : name.rfind("dicom", 0) == 0 ? "dicom-flip/" : "";
            if (sub == "dicom-flip/") {
                QDir().mkpath(QString::fromStdString(path(sub)));
                writeBytes(path(sub + "a.dcm"), readBytes(path("dicom-two/a.dcm")));
            }
            for (int trial = 0; trial < 60; ++trial) {
                auto b = base;
                const int flips = 1 + int(rng() % 8);
                for (int f = 0; f < flips; ++f)
                    b[rng() % b.size()] = static_cast<unsigned char>(rng());
                const std::string p = path(sub + "flip" + ext);
                writeBytes(p, b);
                try {
                    OpenOptions opt;
                    opt.memoryLimitBytes = 64 << 20;
                    openInput(p, opt);
                    ++opened;
                } catch (const InputError&) {
                    ++errors;
                }
            }
        }
        QVERIFY(errors > 0);
        qInfo("random flips: %d errors, %d opened", errors, opened);
    }

    void fuzzRegressionInputs()
    {
        // Inputs that crashed a fuzzer once (fuzz/README): each must now give an error or open.
        const QString dir = QStringLiteral(POLYISO_IO_REGRESSIONS);
        int n = 0;
        QDirIterator it(dir, QDir::Files);
        while (it.hasNext()) {
            const QString f = it.next();
            if (f.endsWith(".md"))
                continue;
            // The file name is <reader>-<id>; the reader's extension picks the format.
            const QString reader = QFileInfo(f).fileName().section('-', 0, 0);
            if (reader == "points" || reader == "csv" || reader == "ply") {
                // The point-set parsers (fuzz_pointset.cpp): the bytes as text, CSV (a first line
                // "@name" names the value column) or PLY; an InputError or a valid set.
                const auto raw = readBytes(f.toStdString());
                std::string bytes(raw.begin(), raw.end()), column;
                try {
                    PointSet set;
                    if (reader == "points") {
                        set = parsePointText(bytes, "regression.xyz");
                    } else if (reader == "csv") {
                        if (!bytes.empty() && bytes[0] == '@') {
                            const std::size_t nl = bytes.find('\n');
                            column = bytes.substr(1, nl == std::string::npos ? std::string::npos : nl - 1);
                            bytes.erase(0, nl == std::string::npos ? bytes.size() : nl + 1);
                        }
                        set = parsePointCsv(bytes, "regression.csv", column);
                    } else {
                        set = parsePly(bytes, "regression.ply");
                    }
                    set.validate();
                    // What fuzz_pointset asserts of a set that validates: unit normals.
                    if (set.kind == PointSet::Kind::Oriented)
                        for (const glm::dvec3& nrm : set.normals)
                            QVERIFY2(std::abs(glm::length(nrm) - 1.0) <= 1e-9, qPrintable(f));
                } catch (const InputError& e) {
                    QVERIFY2(validUtf8(e.what()), e.what());
                }
                ++n;
                continue;
            }
            const std::string ext = reader == "nifti"       ? ".nii"
                                    : reader == "metaimage" ? ".mha"
                                    : reader == "tiff"      ? ".tif"
                                                            : "." + reader.toStdString();
            const std::string p = path((reader == "tiff" ? "tiff/regression" : "regression") + ext);
            writeBytes(p, readBytes(f.toStdString()));
            std::string spec = p;
            if (reader == "dicom") {
                // fuzz_reader.cpp's layout: a 4-byte length, then two slices written into one folder.
                const auto all = readBytes(f.toStdString());
                std::size_t first = 0;
                for (std::size_t i = 0; i < 4 && i < all.size(); ++i)
                    first |= std::size_t(all[i]) << (8 * i);
                const std::size_t head = std::min<std::size_t>(all.size(), 4);
                first = std::min(first, all.size() - head);
                spec = path("regression-dicom");
                QDir().mkpath(QString::fromStdString(spec));
                writeBytes(spec + "/a", std::vector<unsigned char>(all.begin() + std::ptrdiff_t(head), all.begin() + std::ptrdiff_t(head + first)));
                writeBytes(spec + "/b", std::vector<unsigned char>(all.begin() + std::ptrdiff_t(head + first), all.end()));
            }
            const auto bytes = readBytes(f.toStdString());
            try {
                OpenOptions opt;
                opt.memoryLimitBytes = 64 << 20;
                openInput(reader == "expr" ? "expr:" + std::string(bytes.begin(), bytes.end()) : spec, opt);
            } catch (const InputError& e) {
                QVERIFY2(validUtf8(e.what()), e.what());
            }
            ++n;
        }
        qInfo("%d fuzz regression inputs", n);
    }
};

QTEST_GUILESS_MAIN(TestIoBadInput)
#include "tst_io_badinput.moc"
