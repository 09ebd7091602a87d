// Reading a mesh file for the collision checker: assimp behind an IOSystem of ours.
//
// Assimp opens every file through our IOSystem: the mesh file and whatever it names (an
// OBJ's mtllib...). Only regular files are opened (a FIFO or a device is refused without
// blocking), each read once when opened (assimp parses the bytes that were checked) and
// no larger than the byte budget, and all the distinct files together within it; an OBJ
// and the files it names hold at most kMaxObjNamed usemtl/newmtl/mtllib/o/g lines. Only the formats whose memory is bounded by their bytes are read (kFormats:
// STL, OBJ with its material files, COLLADA): no zip container (3MF, ZAE) inflates
// inside assimp, no glTF accessor allocates what its buffers do not hold. The triangles
// are counted before they are copied (a COLLADA node tree can instance one mesh many
// times), and the vertices are placed as coal's loader places them (each node's
// transform times its parents' up to, not including, the root), so the triangles are
// those coal::MeshLoader gives for the same file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace cukekin::col {

// The file extensions read (lower case, without the dot), space-separated.
inline constexpr const char* kMeshFormats = "dae obj stl";

// The most usemtl, newmtl, mtllib, o and g lines an OBJ and the files it names may hold
// together: each makes a material (~25 KB), a mesh or a group, found by a linear search.
inline constexpr std::uint64_t kMaxObjNamed = 1024;

struct MeshFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct MeshData {
  std::vector<double> vertices;       // V x 3 [the file's units times scale]
  std::vector<std::int32_t> triangles;  // T x 3 vertex indices
  std::vector<std::string> files;     // every file assimp opened, the mesh file first
};

// Reads `path` (its extension one of kMeshFormats) with every vertex coordinate multiplied
// by scale[0..2]. Throws MeshFileError on a refused file (not regular, missing, over
// max_bytes alone or with the others), a format not read, a file assimp cannot read, no
// triangles or more than max_triangles: its message is a predicate of the mesh file ("has
// no triangles"), which the caller names; a file it names is in it, quoted.
MeshData load_mesh_file(const std::string& path, const double scale[3], std::uint64_t max_bytes,
                        std::uint64_t max_triangles);

}  // namespace cukekin::col
