// Shared checks of the io tests.
#pragma once

#include "core/build.h"
#include "core/camera.h"
#include "core/tracer.h"
#include "io/open.h"

#include <QDir>
#include <QObject>
#include <QString>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace polyiso::testio {

/// A fresh scratch folder under the build tree for one test executable.
inline std::string scratchDir(const char* name)
{
    const QString dir = QStringLiteral(POLYISO_TEST_OUT) + "/io/" + QString::fromUtf8(name);
    QDir(dir).removeRecursively();
    QDir().mkpath(dir);
    return dir.toStdString();
}

/// The base of the io test classes that write files. Their scratch folder is scratchDir of the
/// class name without "TestIo", in lower case (TestIoTiff: "tiff"), made afresh at the first use.
class ScratchTest : public QObject {
protected:
    /// The scratch folder.
    const std::string& dir()
    {
        if (m_dir.empty()) {
            const QString name = QString::fromLatin1(metaObject()->className()).remove(QLatin1String("TestIo")).toLower();
            m_dir = scratchDir(name.toUtf8().constData());
        }
        return m_dir;
    }
    /// The path of file `n` in the scratch folder.
    std::string path(const std::string& n) { return dir() + "/" + n; }

private:
    std::string m_dir;
};

/// a within `rel` of b, relative to |b| (spacings: 0.2% by default).
inline bool near(double a, double b, double rel = 0.002) { return std::fabs(a - b) <= rel * std::fabs(b); }

/// The strings of `v`, each followed by a newline (for failure messages).
inline std::string joined(const std::vector<std::string>& v)
{
    std::string s;
    for (const auto& x : v)
        s += x + "\n";
    return s;
}

/// Builds the grid of `in` (default options) and traces it from the front, orthographic, at 96 x 96
/// and isovalue `radius`: for a distance field from the volume's centre the hit fraction must be
/// within 0.03 of the sphere's disc, pi radius^2, over the box's front face. Returns "" or the error.
inline std::string checkSphereFrame(const FieldInput& in, double radius)
{
    const BuiltGrid g = buildGrid(in, {});
    const Box3 box = g.grid->grid().box;
    const RenderImage img = renderReference(*g.grid, g.pyramid.get(), Camera::orthoFront(box), 96, 96, radius);
    const double want = M_PI * (radius * radius) / ((box.hi.x - box.lo.x) * (box.hi.y - box.lo.y));
    const double got = double(img.hitCount()) / (96.0 * 96.0);
    if (std::fabs(got - want) < 0.03)
        return {};
    return QString("hit fraction %1, expected %2").arg(got).arg(want).toStdString();
}

/// Checks that every file voxel (i,j,k), whose world position is origin + cols * (i,j,k), is a
/// cell centre of `f` and holds float(value(i,j,k)) (within tol). Returns "" or the first error.
inline std::string checkVoxels(const SampledField& f, const glm::ivec3& fileDims, const glm::dmat3& cols, const glm::dvec3& origin,
                               const std::function<double(int, int, int)>& value, double tol = 0.0)
{
    if (f.values.size() != std::size_t(fileDims.x) * fileDims.y * fileDims.z)
        return "voxel count " + std::to_string(f.values.size()) + " differs from the file's";
    if (!f.grid.box.valid())
        return "box is not valid (lo < hi)";
    for (int k = 0; k < fileDims.z; ++k)
        for (int j = 0; j < fileDims.y; ++j)
            for (int i = 0; i < fileDims.x; ++i) {
                const glm::dvec3 p = origin + cols * glm::dvec3(i, j, k);
                const glm::dvec3 s = f.grid.worldToGrid(p) - 0.5;
                glm::ivec3 c;
                for (int a = 0; a < 3; ++a) {
                    c[a] = int(std::lround(s[a]));
                    if (std::fabs(s[a] - c[a]) > 1e-6 || c[a] < 0 || c[a] >= f.grid.dims[a]) {
                        std::ostringstream os;
                        os << "file voxel (" << i << "," << j << "," << k << ") at world (" << p.x << "," << p.y << "," << p.z
                           << ") is not a cell centre: grid coordinate " << s[a] << " on axis " << a;
                        return os.str();
                    }
                }
                const double want = double(float(value(i, j, k)));
                const double got = f.at(c.x, c.y, c.z);
                if (!(std::fabs(got - want) <= tol)) {
                    std::ostringstream os;
                    os << "file voxel (" << i << "," << j << "," << k << ") -> cell (" << c.x << "," << c.y << "," << c.z << "): got "
                       << got << ", expected " << want;
                    return os.str();
                }
            }
    return {};
}

inline glm::dmat3 diag(double x, double y, double z) { return glm::dmat3(glm::dvec3(x, 0, 0), glm::dvec3(0, y, 0), glm::dvec3(0, 0, z)); }

/// The message of the InputError thrown by openInput(spec), or "" if it did not throw.
inline std::string openError(const std::string& spec, const OpenOptions& opt = {})
{
    try {
        openInput(spec, opt);
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}

/// A broken file (or folder) and a phrase that its one clear error must contain.
struct BadFile {
    std::string file, phrase;
};

/// The cases whose openInput(folder/file) error does not name the file or lacks the phrase, or
/// that open without error, one a line; "" if none.
inline std::string unclearErrors(const std::string& folder, const std::vector<BadFile>& cases)
{
    std::string failures;
    for (const BadFile& c : cases) {
        const std::string err = openError(folder + "/" + c.file);
        if (err.find(c.file) == std::string::npos || err.find(c.phrase) == std::string::npos)
            failures += c.file + ": " + (err.empty() ? "opened without error" : err) + "\n";
    }
    return failures;
}

} // namespace polyiso::testio
