#include "core/meshio.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

namespace polyiso {

MeshFormat meshFormatForPath(const std::string& path)
{
    const std::size_t dot = path.find_last_of('.');
    const std::size_t slash = path.find_last_of('/');
    std::string ext = dot == std::string::npos || (slash != std::string::npos && dot < slash) ? std::string() : path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    if (ext == "ply")
        return MeshFormat::Ply;
    if (ext == "obj")
        return MeshFormat::Obj;
    if (ext == "stl")
        return MeshFormat::Stl;
    throw InputError("cannot tell the mesh format of '" + path + "': use the extension .ply, .obj or .stl");
}

const char* meshFormatName(MeshFormat format)
{
    switch (format) {
    case MeshFormat::Ply:
        return "ply";
    case MeshFormat::Obj:
        return "obj";
    case MeshFormat::Stl:
        return "stl";
    }
    return "?";
}

namespace {

// A buffered writer on a temporary file; commit() renames it over the target, the destructor
// removes it unless committed.
class TempFileWriter {
public:
    explicit TempFileWriter(const std::string& path) : m_path(path)
    {
        static std::atomic<unsigned> counter{0};
        std::random_device rd;
        m_temp = path + ".part-" + std::to_string(rd()) + "-" + std::to_string(counter++);
        m_file = std::fopen(m_temp.c_str(), "wb");
        if (!m_file)
            throw InputError("cannot write '" + path + "': " + std::strerror(errno));
        m_buffer.reserve(std::size_t(1) << 20);
    }
    ~TempFileWriter()
    {
        if (m_file)
            std::fclose(m_file);
        if (!m_committed)
            std::remove(m_temp.c_str());
    }
    TempFileWriter(const TempFileWriter&) = delete;
    TempFileWriter& operator=(const TempFileWriter&) = delete;

    void write(const void* data, std::size_t n)
    {
        const char* p = static_cast<const char*>(data);
        m_buffer.insert(m_buffer.end(), p, p + n);
        if (m_buffer.size() >= (std::size_t(1) << 20))
            flush();
    }
    void text(const char* s) { write(s, std::strlen(s)); }
    template <class T>
    void pod(const T& v)
    {
        write(&v, sizeof v);
    }
    void flush()
    {
        if (!m_buffer.empty() && std::fwrite(m_buffer.data(), 1, m_buffer.size(), m_file) != m_buffer.size())
            fail();
        m_buffer.clear();
    }
    void commit()
    {
        flush();
        if (std::fflush(m_file) != 0)
            fail();
        const int rc = std::fclose(m_file);
        m_file = nullptr;
        if (rc != 0)
            fail();
        if (std::rename(m_temp.c_str(), m_path.c_str()) != 0)
            fail();
        m_committed = true;
    }

private:
    [[noreturn]] void fail() { throw InputError("cannot write '" + m_path + "': " + std::strerror(errno)); }

    std::string m_path, m_temp;
    std::FILE* m_file = nullptr;
    std::vector<char> m_buffer;
    bool m_committed = false;
};

bool littleEndian()
{
    const std::uint16_t one = 1;
    std::uint8_t b;
    std::memcpy(&b, &one, 1);
    return b == 1;
}

// Progress and cancellation every 64k elements.
void tick(Interrupter* intr, std::size_t i, std::size_t total)
{
    if (!intr || (i & 0xffff) != 0)
        return;
    if (intr->cancelled())
        throw BuildCancelled();
    intr->progress("write", total ? double(i) / double(total) : 1.0);
}

glm::vec3 facetNormal(const Mesh& m, std::size_t t)
{
    const glm::vec3& a = m.positions[m.indices[3 * t]];
    const glm::vec3& b = m.positions[m.indices[3 * t + 1]];
    const glm::vec3& c = m.positions[m.indices[3 * t + 2]];
    const glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
    const double len = glm::length(n);
    if (len > 0.0)
        return glm::vec3(n / len);
    // Degenerate (zero-area) triangle: the mean of its analytic vertex normals.
    const glm::vec3 s = m.normals[m.indices[3 * t]] + m.normals[m.indices[3 * t + 1]] + m.normals[m.indices[3 * t + 2]];
    const float sl = glm::length(s);
    return sl > 0.0f ? s / sl : glm::vec3(0.0f);
}

} // namespace

void writeMesh(const Mesh& mesh, const std::string& path, Interrupter* intr)
{
    const MeshFormat format = meshFormatForPath(path);
    if (mesh.triangleCount() == 0)
        throw InputError("the mesh is empty: nothing written to '" + path + "'");
    if (!littleEndian())
        throw InputError("binary mesh files are written on little-endian hosts only");
    TempFileWriter w(path);
    const std::size_t nv = mesh.vertexCount(), nt = mesh.triangleCount(), total = nv + nt;
    char line[160];
    switch (format) {
    case MeshFormat::Ply: {
        std::snprintf(line, sizeof line,
                      "ply\nformat binary_little_endian 1.0\ncomment PolyIso isosurface on the spline\nelement vertex %zu\n", nv);
        w.text(line);
        w.text("property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n");
        std::snprintf(line, sizeof line, "element face %zu\nproperty list uchar uint vertex_indices\nend_header\n", nt);
        w.text(line);
        for (std::size_t v = 0; v < nv; ++v) {
            tick(intr, v, total);
            const float rec[6] = {mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z,
                                  mesh.normals[v].x,   mesh.normals[v].y,   mesh.normals[v].z};
            w.write(rec, sizeof rec);
        }
        for (std::size_t t = 0; t < nt; ++t) {
            tick(intr, nv + t, total);
            const std::uint8_t three = 3;
            w.pod(three);
            w.write(&mesh.indices[3 * t], 3 * sizeof(std::uint32_t));
        }
        break;
    }
    case MeshFormat::Obj: {
        w.text("# PolyIso isosurface on the spline\n");
        for (std::size_t v = 0; v < nv; ++v) {
            tick(intr, v, total);
            std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", double(mesh.positions[v].x), double(mesh.positions[v].y),
                          double(mesh.positions[v].z));
            w.text(line);
        }
        for (std::size_t v = 0; v < nv; ++v) {
            std::snprintf(line, sizeof line, "vn %.7g %.7g %.7g\n", double(mesh.normals[v].x), double(mesh.normals[v].y),
                          double(mesh.normals[v].z));
            w.text(line);
        }
        for (std::size_t t = 0; t < nt; ++t) {
            tick(intr, nv + t, total);
            const unsigned long long a = mesh.indices[3 * t] + 1ull, b = mesh.indices[3 * t + 1] + 1ull,
                                     c = mesh.indices[3 * t + 2] + 1ull;
            std::snprintf(line, sizeof line, "f %llu//%llu %llu//%llu %llu//%llu\n", a, a, b, b, c, c);
            w.text(line);
        }
        break;
    }
    case MeshFormat::Stl: {
        if (nt > 0xffffffffull)
            throw InputError("binary STL holds at most 2^32 - 1 triangles");
        char header[80] = {};
        std::snprintf(header, sizeof header, "PolyIso isosurface on the spline (binary STL)");
        w.write(header, 80);
        w.pod(std::uint32_t(nt));
        for (std::size_t t = 0; t < nt; ++t) {
            tick(intr, t, nt);
            const glm::vec3 n = facetNormal(mesh, t);
            float rec[12] = {n.x, n.y, n.z};
            for (int k = 0; k < 3; ++k) {
                const glm::vec3& p = mesh.positions[mesh.indices[3 * t + std::size_t(k)]];
                rec[3 + 3 * k] = p.x, rec[4 + 3 * k] = p.y, rec[5 + 3 * k] = p.z;
            }
            w.write(rec, sizeof rec);
            w.pod(std::uint16_t(0));
        }
        break;
    }
    }
    if (intr && intr->cancelled())
        throw BuildCancelled();
    w.commit();
    if (intr)
        intr->progress("write", 1.0);
}

} // namespace polyiso
