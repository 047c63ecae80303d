// libFuzzer target for one PolyIso reader (POLYISO_FUZZ_READER selects it at compile time).
// The input is written to a private temporary file with the reader's extension and opened
// with openInput under a 64 MiB memory limit. InputError is the expected outcome for bad input;
// anything else (a crash, a sanitizer report, a foreign exception that openInput reports as an
// internal error, or a non-finite voxel in a volume that did open) aborts, which libFuzzer reports.
#include "io/open.h"
#include "io/readers.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef POLYISO_FUZZ_READER
#error "define POLYISO_FUZZ_READER (nrrd, nifti, metaimage, mrc, cube, vdb, raw, expr, dicom, tiff, vti or vtk)"
#endif

namespace {

const char* extension()
{
    const std::string r = POLYISO_FUZZ_READER;
    if (r == "nifti")
        return ".nii";
    if (r == "metaimage")
        return ".mha";
    if (r == "nrrd")
        return ".nrrd";
    if (r == "mrc")
        return ".mrc";
    if (r == "cube")
        return ".cube";
    if (r == "vdb")
        return ".vdb";
    if (r == "tiff")
        return ".tif";
    if (r == "vti")
        return ".vti";
    if (r == "vtk")
        return ".vtk";
    return ".raw";
}

/// A private path that is the same on every machine and run: /tmp/polyiso-fuzz-<reader>-<k>, k the
/// first slot whose lock file this process can hold (0 whenever one fuzzer of this reader runs;
/// the lock is held until the process exits). The readers' messages name the file, the code
/// that builds them is coverage-instrumented, and this harness compares them with strncmp, whose
/// operands libFuzzer's hooks put into its mutation dictionary: a path that differed between runs
/// (its length with a 4- or 5-digit pid, and its digits even when zero-padded) made a seeded
/// gate try other inputs on every run, so that CI and a local run did not test the same inputs.
std::string tempPath()
{
    for (int k = 0; k < 1000; ++k) {
        const std::string base = std::string("/tmp/polyiso-fuzz-") + POLYISO_FUZZ_READER + "-" + std::to_string(k);
        const int fd = ::open((base + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
        if (fd < 0)
            continue;
        if (::flock(fd, LOCK_EX | LOCK_NB) == 0)
            return base + extension(); // fd stays open: the slot is ours until exit
        ::close(fd);
    }
    std::fprintf(stderr, "fuzz_%s: no free slot for a temporary file under /tmp\n", POLYISO_FUZZ_READER);
    std::abort();
}

void check(const polyiso::FieldInput& in)
{
    if (in.volume)
        for (float v : in.volume->values)
            if (!std::isfinite(v))
                std::abort();
    if (in.blocks) {
        // A volume read block by block (OpenVDB): finite statistics, and its corner voxels read
        // back finite and agree with a uniform region's claimed value.
        const glm::dvec2 r = in.blocks->valueRange();
        if (!std::isfinite(r.x) || !std::isfinite(r.y) || r.x > r.y)
            std::abort();
        const glm::ivec3 d = in.blocks->grid().dims;
        for (const glm::ivec3 c : {glm::ivec3(0), d - 1}) {
            float v = 0.0f;
            in.blocks->readBlock(c, c + 1, &v);
            if (!std::isfinite(v) || v < r.x || v > r.y)
                std::abort();
            if (const std::optional<float> u = in.blocks->uniformValue(c, c + 1))
                if (!(*u == v))
                    std::abort();
        }
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    polyiso::OpenOptions opt;
    opt.memoryLimitBytes = 64 << 20;
    const std::string reader = POLYISO_FUZZ_READER;
    std::string spec;
    try {
        if (reader == "expr") {
            spec = "expr:" + std::string(reinterpret_cast<const char*>(data), size);
            const polyiso::FieldInput in = polyiso::openInput(spec, opt);
            if (in.source)
                (void)in.source->value({0.25, -0.5, 0.75});
            return 0;
        }
        if (reader == "dicom") {
            // Two slices of a series in a private folder, so that decoding is reached: the
            // first 4 bytes (little endian) give the first file's length, the rest is the second.
            static const std::string dir = tempPath() + ".d";
            static const int made = ::mkdir(dir.c_str(), 0700);
            (void)made; // EEXIST on a rerun is fine; a failed write below aborts
            std::size_t n = 0;
            for (int i = 0; i < 4 && std::size_t(i) < size; ++i)
                n |= std::size_t(data[i]) << (8 * i);
            const std::size_t head = std::min<std::size_t>(size, 4);
            n = std::min(n, size - head);
            const std::uint8_t* parts[2] = {data + head, data + head + n};
            const std::size_t lens[2] = {n, size - head - n};
            for (int f = 0; f < 2; ++f) {
                FILE* out = std::fopen((dir + (f ? "/b" : "/a")).c_str(), "wb");
                if (!out)
                    std::abort();
                if (lens[f] && std::fwrite(parts[f], 1, lens[f], out) != lens[f])
                    std::abort();
                std::fclose(out);
            }
            spec = dir;
            check(polyiso::openInput(dir, opt));
            return 0;
        }
        static const std::string path = tempPath();
        spec = path;
        FILE* f = std::fopen(path.c_str(), "wb");
        if (!f)
            std::abort();
        if (size && std::fwrite(data, 1, size, f) != size)
            std::abort();
        std::fclose(f);
        if (reader == "raw") {
            // The first 8 bytes choose a small layout; the rest is the data.
            polyiso::RawLayout l;
            l.dims = glm::ivec3(1 + (size > 0 ? data[0] % 16 : 0), 1 + (size > 1 ? data[1] % 16 : 0), 1 + (size > 2 ? data[2] % 16 : 0));
            l.type = polyiso::ValueType(size > 3 ? data[3] % 10 : 0);
            l.bigEndian = size > 4 && (data[4] & 1);
            l.byteOffset = size > 5 ? data[5] % 16 : 0;
            opt.raw = l;
        }
        check(polyiso::openInput(path, opt));
    } catch (const polyiso::InputError& e) {
        // openInput turns foreign exceptions into "<spec>: internal error while reading: ...";
        // the prefix cannot be produced by echoing the input inside a normal message.
        const std::string internal = polyiso::io::displayPath(spec) + ": internal error while reading: ";
        if (std::strncmp(e.what(), internal.c_str(), internal.size()) == 0) {
            std::fprintf(stderr, "internal error: %s\n", e.what());
            std::abort();
        }
    }
    return 0;
}
