// Chord refinement of an isosurface mesh whose vertices lie on the spline: every edge whose chord
// strays from the surface by more than a tolerance gets a new vertex, the root of g = iso near
// the edge's midpoint, and the triangles around it are split.
//
// Every vertex is on the surface already, so what is left of a mesh's distance to it is the
// chords' sagitta: an edge of length L between points whose surface normals are theta apart
// strays by L/2 tan(theta/4) on a circular arc (L theta / 8 for small theta), and a triangle's
// interior by at most 4/3 of its edges' largest for a quadratic patch. The estimate needs no
// evaluation of the field: the vertex normals are the analytic gradient. Where it exceeds the
// tolerance the edge's midpoint is moved onto g = iso along the mean of the two normals
// (safeguarded Newton, at most half the edge away; an edge whose root is not found there keeps
// its chord and is counted), and the halves are looked at in turn, down to a depth limit. The
// triangles are split by templates (one, two or three split sides), recursively, and the edges
// the templates make inside a triangle are decided the same way. A decision depends on the edge
// alone, so both triangles that share an edge see it alike: the mesh stays closed, manifold and
// consistently oriented (children keep their parent's winding), and its topology does not
// change. Only what the geometry needs is added: flat parts keep their triangles, curved ones
// get the vertices (the graded density that uniform lattice refinement cannot give).
#pragma once

#include "core/mesher.h"

#include <cstdint>

namespace polyiso {


/// Splits the edges of `mesh` (vertices on g = iso, normals pointing away from the inside side
/// `insideAbove`) whose estimated chord deviation exceeds `toleranceWS` (world units, > 0), each
/// mesh edge at most `depth` (1-7) times (an edge the templates make inside a triangle as often,
/// down to 2 x depth template levels). New vertices stay inside `regionWS` (the box the mesh was cut
/// to); edges on the mesh's boundary (domain or clip faces) and edges whose midpoint no stored
/// cell holds keep their chords. Parallel; the same mesh for any thread count. Throws
/// InputError on a bad tolerance or depth, BuildCancelled.
/// Throws InputError unless tolerance is 0 (off) or a positive length and depth is 1 to 7.
void checkChordOptions(double tolerance, int depth);

ChordRefineReport refineChords(const MeshField& field, double iso, bool insideAbove, double toleranceWS, int depth,
                               const Box3& regionWS, Mesh& mesh, Interrupter* intr = nullptr);

} // namespace polyiso
