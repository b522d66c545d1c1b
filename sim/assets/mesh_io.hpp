#pragma once
// Reading and writing object meshes. Reading goes through assimp (OBJ, STL, PLY, glTF/GLB, and the
// other formats assimp knows); every mesh of the scene is merged with its node transform into one
// TriangleMesh in metres, Z up (glTF files, Y up by specification, are rotated to Z up). Writing
// produces plain OBJ text with one `o` group per part, byte-identical for identical input.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/assets/mesh.hpp"

namespace eta::sim {

// Meshes beyond these are refused with Error(kResource) before they can exhaust memory.
struct MeshLimits {
  uint64_t max_file_bytes = 256ull << 20;
  size_t max_vertices = 4'000'000;
  size_t max_triangles = 4'000'000;
};

// A named closed shell of an object (e.g. "body", "handle"); OBJ files keep parts as `o` groups.
struct MeshPart {
  std::string name;
  TriangleMesh mesh;
};

struct MeshLoadOptions {
  MeshLimits limits;
  // Off: a texture's file is looked for but not decoded (listing a folder needs no pixels).
  bool decode_textures = true;
};

// A loaded file and what the loader repaired or could not find on the way; none of it stopped
// the load.
struct MeshFileLoad {
  std::vector<MeshPart> parts;
  // Whole lines naming the file, one per kind of problem (never one per vertex or face):
  // non-finite or zero normals replaced, a missing material library or texture, parts with
  // different textures.
  std::vector<std::string> warnings;
  size_t replaced_normals = 0;    // vertex normals recomputed from the faces
  std::filesystem::path texture;  // the diffuse image every part is drawn with; empty: none
};

// The loader behind LoadMesh and LoadMeshParts, with its warnings. Normals that are non-finite or
// zero (trimesh writes `vn nan nan nan`) are replaced by RecomputeNormals, not refused; a part
// without normals gets WithCreaseNormals. A material's diffuse texture (OBJ: the MTL's map_Kd,
// relative to the mesh file; glTF: also embedded images) is decoded with OpenCV and attached to
// the parts that have texture coordinates; a missing material library or texture is a warning
// and the parts stay untextured.
MeshFileLoad LoadMeshFile(const std::filesystem::path& path, const MeshLoadOptions& options = {});

// Loads and merges every mesh of the file. Errors (all name the file): missing file -> kNotFound;
// file larger than the limits or too many vertices/triangles -> kResource; malformed/unparseable
// (assimp's message included; OBJ files are also checked line by line, so a truncated or corrupt
// OBJ is reported with its line number) -> kParse; an empty file or a scene without triangles,
// non-finite coordinates -> kInvalid.
TriangleMesh LoadMesh(const std::filesystem::path& path, const MeshLimits& limits = {});

// Same checks as LoadMesh, but one part per mesh instance in the scene, named after its node (or
// mesh) so a generated OBJ reads back as the parts it was written from.
std::vector<MeshPart> LoadMeshParts(const std::filesystem::path& path,
                                    const MeshLimits& limits = {});

// True for the file extensions the object library accepts (obj, stl, ply, gltf, glb, off, dae,
// fbx, 3ds), case-insensitive.
bool IsSupportedMeshFile(const std::filesystem::path& path);

// OBJ text: header comment lines, then per part `o name`, `v`, `vn` and `f v//vn` lines. Positions
// are printed with 5 decimals (10 micrometres), normals with 4; trailing zeros are trimmed.
std::string FormatObj(const std::vector<MeshPart>& parts,
                      const std::vector<std::string>& header_comments = {});
// Writes FormatObj(...) atomically. Throws Error(kInvalid) for a part that fails Validate().
void WriteObj(const std::filesystem::path& path, const std::vector<MeshPart>& parts,
              const std::vector<std::string>& header_comments = {});
void WriteObj(const std::filesystem::path& path, const TriangleMesh& mesh);

// Rounds a coordinate to the grid FormatObj prints (so in-memory meshes can match written ones).
float QuantizePosition(float value);

}  // namespace eta::sim
