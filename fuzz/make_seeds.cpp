// Writes the fuzzers' seed corpora: small valid files of every format and variant (the io
// tests' byte-level writers), into DIR/<reader>/. Usage: polyiso-fuzz-seeds DIR
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include "formatwriters.h"
#include "testwriters.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/stat.h>

using namespace polyiso;
using namespace polyiso::testio;

namespace {

void writeSeedFile(const std::string& path, const std::string& text)
{
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fclose(f) != 0) {
        std::fprintf(stderr, "cannot write %s\n", path.c_str());
        std::exit(1);
    }
}

template <typename T>
void put(std::string& out, T v, bool bigEndian)
{
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (std::size_t i = 0; i < sizeof v; ++i)
        out.push_back(char(b[bigEndian ? sizeof v - 1 - i : i]));
}

// Point-set seeds (fuzz_points, fuzz_csv, fuzz_ply): the forms tests/scattered reads.
void writePointSeeds(const std::string& root)
{
    const char* texts[] = {
        "0 0 0 1\n1 0 0 2\n0 1 0 3\n",
        "# oriented\n0 0 1 0 0 1\n1, 0, 0, 1, 0, 0\n// comment\n\n0 1 0 0 1 0\n",
        "3\n0.5 1e-3 -2 4.25\n1 2 3 -1\n-1.5 0 0 0\n",
        "2\n0 0 0 0 0 -1\n1 1 1 0.57 0.57 0.57\n",
    };
    int n = 0;
    for (const char* t : texts)
        writeSeedFile(root + "/points/seed" + std::to_string(n++) + ".xyz", t);
    const char* csvs[] = {
        "x,y,z,value\n0,0,0,1\n1,0,0,2\n0,1,0,3\n",
        "\"X\",\"Y\",\"Z\",\"Density\"\n1,2,3,4\n# c\n5, 6 ,7,8\n",
        "nx,ny,nz,x,y,z\n0,0,1,1,2,3\n1,0,0,0,0,0\n",
        "x,y,z,pressure\n1,2,3,9\n",
        "@b\nx,y,z,a,b\n1,2,3,9,10\n4,5,6,7,8\n", // the harness reads '@column' as the value column
    };
    n = 0;
    for (const char* c : csvs)
        writeSeedFile(root + "/csv/seed" + std::to_string(n++) + ".csv", c);
    n = 0;
    writeSeedFile(root + "/ply/seed" + std::to_string(n++) + ".ply",
              "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty double x\r\nproperty double y\r\n"
              "property double z\r\nproperty float nx\r\nproperty float ny\r\nproperty float nz\r\n"
              "property float value\r\nelement face 1\r\nproperty list uchar uint vertex_indices\r\n"
              "end_header\r\n1 2 3 0 0 1 5\r\n4 5 6 1 0 0 6\r\n3 0 1 1\r\n");
    writeSeedFile(root + "/ply/seed" + std::to_string(n++) + ".ply",
              "ply\nformat ascii 1.0\ncomment values\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nproperty float density\nend_header\n0 0 0 1\n1 0 0 2\n0 1 0 3\n");
    for (bool big : {false, true}) {
        // Faces (lists) before the vertices, float positions, uchar colours, a float scalar.
        std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian")
            + " 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
              "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
              "property uchar green\nproperty uchar blue\nproperty float temperature\nend_header\n";
        put<std::uint8_t>(s, 3, big);
        for (int i : {0, 1, 2})
            put<std::int32_t>(s, i, big);
        put<std::uint8_t>(s, 4, big);
        for (int i : {0, 1, 2, 0})
            put<std::int32_t>(s, i, big);
        const float v[3][4] = {{0.5f, 1.5f, -2.0f, 10.0f}, {1.0f, 0.0f, 0.25f, 20.0f}, {-3.0f, 2.0f, 1.0f, 30.0f}};
        for (const auto& r : v) {
            for (int k = 0; k < 3; ++k)
                put<float>(s, r[k], big);
            for (int c : {200, 100, 50})
                put<std::uint8_t>(s, std::uint8_t(c), big);
            put<float>(s, r[3], big);
        }
        writeSeedFile(root + "/ply/seed" + std::to_string(n++) + ".ply", s);
        // Doubles with normals, no other properties.
        std::string o = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian")
            + " 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
              "property double nx\nproperty double ny\nproperty double nz\nend_header\n";
        for (double d : {0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 3.0, 1.0, 0.0, 0.0})
            put<double>(o, d, big);
        writeSeedFile(root + "/ply/seed" + std::to_string(n++) + ".ply", o);
    }
}

} // namespace

/// Overwrites the 36-character UUID that OpenVDB writes after the header's first 21 bytes
/// (magic, format version, library version, the offsets flag) with a fixed one.
static void fixVdbUuid(const std::string& path)
{
    std::FILE* f = std::fopen(path.c_str(), "r+b");
    if (!f || std::fseek(f, 21, SEEK_SET) != 0 || std::fwrite("00000000-0000-4000-8000-000000000000", 1, 36, f) != 36) {
        std::fprintf(stderr, "cannot fix the UUID of %s\n", path.c_str());
        std::exit(1);
    }
    std::fclose(f);
}

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
        return 2;
    }
    const std::string root = argv[1];
    for (const char* r : {"", "/nrrd", "/nifti", "/metaimage", "/mrc", "/cube", "/vdb", "/raw", "/expr", "/dicom", "/tiff", "/vti", "/vtk", "/points", "/csv", "/ply", "/scene"})
        ::mkdir((root + r).c_str(), 0755);
    const glm::ivec3 small(3, 2, 2);
    int n = 0;
    for (const char* enc : {"raw", "gzip", "bzip2", "ascii"})
        for (ValueType t : {ValueType::UInt8, ValueType::Int16, ValueType::Float32, ValueType::Float64}) {
            NrrdSpec s;
            s.type = t;
            s.dims = small;
            s.encoding = enc;
            s.bigEndian = (n % 2) == 1;
            s.spaceDirections = (n % 3) == 0;
            s.directions = glm::dmat3(glm::dvec3(0, -1, 0), glm::dvec3(2, 0, 0), glm::dvec3(0, 0, 1));
            writeNrrd(root + "/nrrd/seed" + std::to_string(n++) + ".nrrd", s);
        }
    n = 0;
    for (int v : {1, 2})
        for (bool big : {false, true})
            for (ValueType t : {ValueType::Int8, ValueType::UInt16, ValueType::Float32}) {
                NiftiSpec s;
                s.version = v;
                s.bigEndian = big;
                s.type = t;
                s.dims = small;
                s.sformCode = 1;
                s.qformCode = 1;
                s.quatern = glm::dvec3(0, 0, 1);
                s.slope = (n % 2) ? 2.0 : 0.0;
                writeNifti(root + "/nifti/seed" + std::to_string(n++) + ".nii", s);
            }
    n = 0;
    for (bool comp : {false, true})
        for (bool msb : {false, true}) {
            MetaSpec s;
            s.dims = small;
            s.compressed = comp;
            s.msb = msb;
            s.writeTransform = msb;
            writeMetaImage(root + "/metaimage/seed" + std::to_string(n++) + ".mha", s);
        }
    n = 0;
    for (int mode : {0, 1, 2, 6})
        for (bool big : {false, true}) {
            MrcSpec s;
            s.mode = mode;
            s.n = small;
            s.bigEndian = big;
            s.mapcrs = big ? glm::ivec3(3, 1, 2) : glm::ivec3(1, 2, 3);
            s.nsymbt = mode == 2 ? 8 : 0;
            writeMrc(root + "/mrc/seed" + std::to_string(n++) + ".mrc", s);
        }
    for (int c = 0; c < 3; ++c) {
        CubeSpec s;
        s.n = small;
        s.angstrom = c == 1;
        if (c == 2)
            s.orbitals = {4, 5};
        writeCube(root + "/cube/seed" + std::to_string(c) + ".cube", s);
    }
    {
        openvdb::initialize();
        auto fog = openvdb::FloatGrid::create(0.0f);
        fog->setName("density");
        fog->tree().setValue(openvdb::Coord(0, 0, 0), 1.0f);
        fog->tree().setValue(openvdb::Coord(2, 1, 1), 2.0f);
        openvdb::io::File(root + "/vdb/seed0.vdb").write({fog});
        auto ls = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0), 0.5f, 2.0f);
        ls->setName("ls");
        openvdb::io::File(root + "/vdb/seed1.vdb").write({ls});
        auto d = openvdb::DoubleGrid::create(0.0);
        d->tree().setValue(openvdb::Coord(1, 1, 1), 3.0);
        openvdb::io::File(root + "/vdb/seed2.vdb").write({d, fog});
        for (int k = 0; k < 3; ++k) // OpenVDB writes a random file UUID: the seeds must be the same on every run
            fixVdbUuid(root + "/vdb/seed" + std::to_string(k) + ".vdb");
    }
    // scene: the demo's scene JSON (scripts/run-fuzzers.sh adds resources/scenes/*.json).
    writeText(root + "/scene/seed0.json",
              "{\"format\": \"polyiso-scene\", \"version\": 1, \"source\": \"analytic:torus\", \"properties\": {"
              "\"isovalue\": 0.1, \"surfaces\": [{\"value\": 0.2, \"color\": \"#80ff0000\", \"opacity\": 0.5}], "
              "\"clipEnabled\": true, \"clipMin\": [0.1, 0.2, 0.3], \"clipMax\": [0.9, 0.8, 0.7], \"valueWindow\": [-1, 1], "
              "\"renderMode\": \"PaperMarch\", \"maxSteps\": 300, \"lightDirection\": [0.3, -0.5, 1], "
              "\"interactiveScale\": 0.25, \"targetFrameMs\": 33, \"refineDelayMs\": 120, \"progressive\": false}, "
              "\"camera\": {\"projection\": \"Orthographic\", \"azimuth\": -120, \"elevation\": 60, \"distance\": 2.5, "
              "\"fieldOfView\": 45, \"target\": [0.5, 0.25, 0]}}");
    writeText(root + "/scene/seed1.json", "{\"properties\": {\"sliceEnabled\": true, \"sliceAxis\": \"X\", "
                                          "\"slicePosition\": 0.3, \"sliceOpacity\": 0.5, \"colorMap\": \"Grayscale\", "
                                          "\"backgroundColor\": \"#ff102030\", \"surfaceColor\": \"#ffaabbcc\", \"surfaceOpacity\": 0.4}}");
    // raw: 6 layout bytes (see fuzz_reader.cpp) then data.
    writeBytes(root + "/raw/seed0", {2, 1, 1, 2, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20});
    const char* exprs[] = {"x^4-5*x^2+y^4-5*y^2+z^4-5*z^2+11.8@-3,-3,-3,3,3,3", "sqrt(x*x+y*y)-0.5", "sin(x)*cos(y)+exp(-r)",
                           "x>0 ? y : z", "min(x,y)+max(z,1)*abs(-2)"};
    n = 0;
    for (const char* e : exprs)
        writeSeedFile(root + "/expr/seed" + std::to_string(n++), e);
    // dicom: two slices of a series as <4-byte length of the first><first><second>.
    n = 0;
    for (const char* ts : {"explicit", "implicit", "bigendian", "jpegls", "rle", "jpeg", "jpegbaseline", "j2k", "deflate"}) {
        DicomSeriesSpec s;
        s.dims = std::string(ts) == "j2k" ? glm::ivec3(24, 20, 2) : glm::ivec3(4, 3, 2); // OpenJPEG needs a few pixels
        if (std::string(ts) == "jpegbaseline")
            s.type = ValueType::UInt8;
        s.transferSyntax = ts;
        s.slope = n % 2 ? 2.0 : 1.0;
        s.modality = n % 2 ? "CT" : "MR";
        const std::string dir = root + "/dicom";
        const auto files = writeDicomSeries(dir, s, [](int k) { return "slice" + std::to_string(k); });
        const auto a = readBytes(files[0]), b = readBytes(files[1]);
        std::vector<unsigned char> seed = {static_cast<unsigned char>(a.size()), static_cast<unsigned char>(a.size() >> 8),
                                           static_cast<unsigned char>(a.size() >> 16), static_cast<unsigned char>(a.size() >> 24)};
        seed.insert(seed.end(), a.begin(), a.end());
        seed.insert(seed.end(), b.begin(), b.end());
        writeBytes(dir + "/seed" + std::to_string(n++), seed);
        for (const auto& f : files)
            std::remove(f.c_str());
    }
    n = 0;
    for (const char* md : {"imagej", "ome", "cm", "none"})
        for (ValueType t : {ValueType::UInt8, ValueType::Int16, ValueType::Float32}) {
            TiffSpec s;
            s.dims = {4, 3, 2};
            s.type = t;
            s.metadata = md;
            s.compression = n % 3 == 0 ? "none" : n % 3 == 1 ? "lzw" : "deflate";
            s.tiled = n % 4 == 3;
            writeTiff(root + "/tiff/seed" + std::to_string(n++) + ".tif", s);
        }
    n = 0;
    for (const char* f : {"ascii", "binary", "appended", "appended-base64"})
        for (bool z : {false, true}) {
            VtiSpec s;
            s.dims = {3, 2, 2};
            s.format = f;
            s.zlib = z && std::string(f) != "ascii";
            s.bigEndian = n % 3 == 1;
            s.header64 = n % 2 == 1;
            s.blockSize = 20;
            s.direction = n % 4 == 2;
            s.arrays = {"a", "b"};
            s.activeScalars = "b";
            writeVti(root + "/vti/seed" + std::to_string(n++) + ".vti", s);
        }
    n = 0;
    for (bool bin : {false, true})
        for (ValueType t : {ValueType::UInt8, ValueType::Int16, ValueType::Float32, ValueType::Float64}) {
            VtkLegacySpec s;
            s.dims = {3, 2, 2};
            s.binary = bin;
            s.type = t;
            writeVtkLegacy(root + "/vtk/seed" + std::to_string(n++) + ".vtk", s);
        }
    writePointSeeds(root);
    std::printf("seeds written to %s\n", root.c_str());
    return 0;
}
