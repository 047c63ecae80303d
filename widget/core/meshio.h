// Writing isosurface meshes: binary PLY (positions and normals), OBJ (with normals), binary STL
// (facet normals). Streamed through a small buffer, never a second copy of the mesh; written to
// a temporary file in the target's folder and renamed over the target only when complete, so a
// failed or cancelled write leaves no partial file (and an existing target untouched).
#pragma once

#include "core/mesher.h"
#include "core/types.h"

#include <string>

namespace polyiso {

enum class MeshFormat { Ply, Obj, Stl };

/// The format named by the file's extension (.ply, .obj, .stl, any case). Throws InputError.
MeshFormat meshFormatForPath(const std::string& path);
/// "ply", "obj" or "stl".
const char* meshFormatName(MeshFormat format);

/// Writes `mesh` to `path` in the format of its extension. Progress stage "write". Throws
/// InputError (unknown extension, empty mesh, the file cannot be written: the message names
/// the path and the reason) and BuildCancelled; in every failure no file is left at `path`
/// (nor a temporary one beside it).
void writeMesh(const Mesh& mesh, const std::string& path, Interrupter* intr = nullptr);

} // namespace polyiso
