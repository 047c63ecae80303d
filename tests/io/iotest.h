// Shared checks of the io tests.
#pragma once

#include "io/open.h"

#include <QDir>
#include <QString>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>

namespace polyiso::testio {

/// A fresh scratch folder under the build tree for one test executable.
inline std::string scratchDir(const char* name)
{
    const QString dir = QStringLiteral(POLYISO_TEST_OUT) + "/io/" + QString::fromUtf8(name);
    QDir(dir).removeRecursively();
    QDir().mkpath(dir);
    return dir.toStdString();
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

} // namespace polyiso::testio
