// A check two point-set tests make on a box-shaped scan (cube.pwn): do the normals of the points
// on the box's faces point out of the box?
#pragma once

#include "scattered/pointset.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

namespace polyiso::test {

/// The share of the points of `s` on a face of `box` (within 1e-4, normal within ~25 degrees
/// of the face's axis) whose normal points out of the box (dot with the outward axis > 0.9);
/// `onFaces` gets how many points that is.
inline double outwardOnBoxFaces(const PointSet& s, const Box3& box, std::size_t& onFaces)
{
    std::size_t ok = 0;
    onFaces = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
        for (int a = 0; a < 3; ++a)
            for (int side = 0; side < 2; ++side) {
                const double d = side ? box.hi[a] - s.positions[i][a] : s.positions[i][a] - box.lo[a];
                if (d > 1e-4 || std::abs(s.normals[i][a]) < 0.9)
                    continue;
                ++onFaces;
                ok += (side ? s.normals[i][a] : -s.normals[i][a]) > 0.9 ? 1 : 0;
            }
    return double(ok) / double(std::max<std::size_t>(onFaces, 1));
}

/// A box-shaped scan read from `file` (and validated) with its bounding box, and the check
/// above against that box.
struct BoxScan {
    explicit BoxScan(const std::string& file) : points(readPointSet(file))
    {
        points.validate();
        box = points.bounds();
    }
    /// outwardOnBoxFaces(s, box, onFaces).
    double outward(const PointSet& s, std::size_t& onFaces) const { return outwardOnBoxFaces(s, box, onFaces); }

    PointSet points;
    Box3 box;
};

} // namespace polyiso::test
