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
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace polyiso::meshimpl {

/// Append-only storage of trivially copyable T in blocks, for a chunk's output. A vector's
/// doubling moved each chunk's vertices and indices about once more and touched about twice
/// their memory, 4 KiB at a time; on a virtual machine those page faults made up a third of an
/// extraction. Here each element is written once. The first block is small (64 KiB: a small
/// mesh stays small even where every aligned 2 MiB is backed by a huge page); the others are one
/// huge page each, aligned to it and advised onto it before they are touched.
template <class T>
class BlockBuffer {
    static_assert(std::is_trivially_copyable_v<T>, "blocks are raw memory");

public:
    static constexpr std::size_t kFirst = (std::size_t(64) << 10) / sizeof(T); // elements of block 0
    static constexpr std::size_t kBlock = kHugePage / sizeof(T);                // of the others
    void push_back(const T& v)
    {
        if (m_left == 0)
            grow();
        *m_next++ = v;
        --m_left;
        ++m_size;
    }
    std::size_t size() const { return m_size; }
    /// Calls f(pointer, count) on the runs of elements [from, size()) in order.
    template <class F>
    void forRuns(std::size_t from, F&& f) const
    {
        for (std::size_t i = from; i < m_size;) {
            const std::size_t b = i < kFirst ? 0 : 1 + (i - kFirst) / kBlock;
            const std::size_t begin = b == 0 ? 0 : kFirst + (b - 1) * kBlock;
            const std::size_t end = std::min(b == 0 ? kFirst : begin + kBlock, m_size);
            f(m_blocks[b].get() + (i - begin), end - i);
            i = end;
        }
    }

private:
    struct Free {
        std::size_t align;
        void operator()(T* p) const { ::operator delete(static_cast<void*>(p), std::align_val_t(align)); }
    };
    void grow()
    {
        const bool first = m_blocks.empty();
        const std::size_t align = first ? alignof(std::max_align_t) : kHugePage;
        const std::size_t bytes = first ? kFirst * sizeof(T) : kHugePage;
        std::unique_ptr<T, Free> block(static_cast<T*>(::operator new(bytes, std::align_val_t(align))), Free{align});
        if (!first)
            adviseHugePages(block.get(), bytes);
        m_blocks.push_back(std::move(block)); // may throw: then nothing changed
        m_next = m_blocks.back().get();
        m_left = first ? kFirst : kBlock;
    }
    std::vector<std::unique_ptr<T, Free>> m_blocks;
    T* m_next = nullptr;
    std::size_t m_left = 0, m_size = 0;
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
