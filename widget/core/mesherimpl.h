// Internals of the mesher shared by its translation units (not installed, not an API): the
// marching-cubes case table built from the inside region's boundary on the cube faces and the
// exact topology checks of a lattice cube against the spline (meshertopology.cpp); the lattice
// axes, edge roots and cell lookup (mesherlattice.cpp).
#pragma once

#include "core/memory.h"
#include "core/mesher.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace polyiso::meshimpl {

/// Append-only storage of trivially copyable T in fixed blocks of one huge page each, for a
/// chunk's output. A vector's doubling moved each chunk's vertices and indices about once more
/// and touched about twice their memory, 4 KiB at a time; on a virtual machine those page faults
/// made up a third of an extraction. Here each element is written once, and every block after
/// the first (a small mesh stays small) is advised onto a huge page before it is touched.
template <class T>
class BlockBuffer {
    static_assert(std::is_trivially_copyable_v<T>, "blocks are raw memory");

public:
    static constexpr std::size_t kBlock = kHugePage / sizeof(T); // elements per block
    void push_back(const T& v)
    {
        if (m_size % kBlock == 0) {
            void* p = std::aligned_alloc(kHugePage, kHugePage);
            if (!p)
                throw std::bad_alloc();
            m_blocks.emplace_back(static_cast<T*>(p));
            if (m_blocks.size() > 1)
                adviseHugePages(p, kHugePage);
        }
        m_blocks.back().get()[m_size % kBlock] = v;
        ++m_size;
    }
    std::size_t size() const { return m_size; }
    /// Calls f(pointer, count) on the runs of elements [from, size()) in order.
    template <class F>
    void forRuns(std::size_t from, F&& f) const
    {
        for (std::size_t i = from; i < m_size;) {
            const std::size_t n = std::min(kBlock - i % kBlock, m_size - i);
            f(m_blocks[i / kBlock].get() + i % kBlock, n);
            i += n;
        }
    }

private:
    struct Free {
        void operator()(T* p) const { std::free(p); }
    };
    std::vector<std::unique_ptr<T, Free>> m_blocks;
    std::size_t m_size = 0;
};

/// Which side of iso is inside.
struct Side {
    double iso = 0.0;
    bool above = false;
    bool operator()(double v) const { return above ? v > iso : v < iso; }
};

// Corner c = x + 2y + 4z (bits). Edge e = 4 * axis + (the other two corner bits, lower axis
// first). Face f = 2 * axis + side.

/// The four corners of face f, counter-clockwise seen from outside the cube.
std::array<int, 4> faceCorners(int f);

struct CaseEntry {
    std::uint8_t count = 0; // triangles
    std::uint8_t edges[30] = {};
};

struct CaseTable {
    std::vector<CaseEntry> entries; // config * 64 + connected faces
    std::uint8_t ambiguous[256];    // faces whose diagonal corners are inside (bit f)
    CaseTable();
};

const CaseTable& caseTable();

/// Cells per brick edge of the activity masks: a brick (kBrick x kBrick cells in x and y, one cell
/// in z) whose coefficients all lie on one side of iso holds no part of the surface and is skipped.
constexpr int kBrick = 4;

/// One axis of the lattice: point positions (grid space), the cell each point is evaluated in and
/// its weights, and per edge (point i to i+1) its cell and local bracket.
struct LatticeAxis {
    std::vector<double> pos;
    std::vector<int> pcell;
    std::vector<std::array<double, 3>> pw;
    std::vector<int> ecell;
    std::vector<double> eua, eub;
    std::vector<int> bBeg, bEnd; // per brick of kBrick cells: its edges [bBeg, bEnd)
    std::vector<int> pbLo, pbHi; // per point: the bricks of the edges before and after it
    int edges() const { return int(pos.size()) - 1; }
};

LatticeAxis makeAxis(double lo, double hi, int n, int k);

/// Root of the quadratic g(u) = sum d_m w_m(u) = iso on [ua, ub] (a bracket by the caller's corner
/// signs): safeguarded Newton, bisection whenever a step leaves the bracket.
double edgeRoot(const double d[3], double ua, double ub, double iso);

/// The 27 coefficients of a cell holding grid point `s` (trying the cells that share it when
/// the first is not stored) and the local coordinates; false if none is stored.
bool gatherCell(const MeshField& field, const glm::dvec3& s, double c[27], glm::ivec3& cell, glm::dvec3& u);

/// A lattice cube that disagrees with the exact surface: its cell and its box in the cell.
struct FlaggedCube {
    glm::ivec3 cell;
    double ua[3], ub[3];
};

/// True when g is strictly monotone along each of the three axes in the whole box whose
/// Bernstein net is b (x fastest): every one of the 3 x 18 differences of the net along an axis
/// has that axis's sign, with a margin for the net's rounding. Then g attains its extremes over
/// any axis-aligned box inside at the box's corners, on every box face at the face's corners
/// and on every axis-parallel edge at its ends: no lattice cube there hides a crossing, a curve
/// or a component from its corners (checkSubCube would return 0), and no face is ambiguous.
bool netMonotone(const double b[27]);

/// 0 = the cube agrees with the exact surface, 1 = disagrees (proven), 2 = undecided; c = the
/// cell's coefficients, the cube [ua, ub] in its local coordinates, config = its corners'
/// inside bits.
/// `monotoneShortcut` false: without the netMonotone test (for tests: the checks it replaces).
int checkSubCube(const Side& inside, const double c[27], const double ua[3], const double ub[3], std::uint8_t config,
                 bool monotoneShortcut = true);

/// How many of the halved sub-cubes of the flagged cubes still disagree (a cheap forecast of the
/// count at twice the refinement, from the flagged cells alone; from an evenly spaced sample of
/// at most 2048 of them, scaled to the whole list).
double forecastHalved(const MeshField& field, const Side& inside, const std::vector<FlaggedCube>& flagged);

} // namespace polyiso::meshimpl
