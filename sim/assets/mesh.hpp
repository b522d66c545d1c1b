#pragma once
// Triangle meshes as the simulator uses them: metres, object frame, counter-clockwise outward
// faces. Rendering, collision shapes and the ground-truth grasp sampler all read this one type.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace eta::sim {

// A colour image drawn onto a mesh through its texture coordinates (an OBJ material's map_Kd).
struct MeshTexture {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3 bytes, RGB, row 0 = the top of the image
  std::string source;        // the file it was read from, for messages
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;  // per vertex, same size as positions
  std::vector<uint32_t> indices;         // three per triangle
  // Optional, together: one (u, v) per vertex, v up as in OBJ files (v = 0 is the image's bottom
  // row), and the image. Untextured meshes leave both empty and render in their object's colour.
  std::vector<Eigen::Vector2f> texcoords;
  std::shared_ptr<const MeshTexture> texture;

  size_t triangle_count() const { return indices.size() / 3; }
  bool textured() const { return texture != nullptr; }
  Eigen::AlignedBox3f Bounds() const;
  // Throws eta::Error(kInvalid) naming `source` when empty, indices out of range, non-finite
  // coordinates, mismatched normals, or texture coordinates without a texture (or vice versa).
  void Validate(const std::string& source) const;
  // Recomputes area-weighted vertex normals from the faces.
  void ComputeNormals();
};

// False for a normal that cannot shade anything: non-finite or (nearly) zero length.
bool IsUsableNormal(const Eigen::Vector3f& normal);

// Replaces the normals of the vertices flagged in `replace` (one flag per vertex) by the
// area-weighted normal of the faces around the vertex's position that lie within
// `crease_degrees` of a face using the vertex: what WithCreaseNormals would give it. Every other
// normal, the vertex layout and the texture coordinates stay as they are.
void RecomputeNormals(TriangleMesh& mesh, const std::vector<bool>& replace,
                      float crease_degrees = 60.0f);

// An axis-aligned box centred at the origin with flat-shaded faces (24 vertices).
TriangleMesh MakeBox(const Eigen::Vector3f& half_extents);

// ---- Operations on meshes (added for the procedural object library) ----

// Appends `part` to `into` (indices shifted). Parts stay separate closed shells: a union by
// concatenation, which renders and collides correctly as long as each shell is closed. The result
// keeps a texture only when every appended part shares the same one (a mesh carries one image);
// otherwise it is untextured.
void AppendMesh(TriangleMesh& into, const TriangleMesh& part);

// Applies an affine transform to positions, normals (inverse transpose, renormalised) and, when the
// transform mirrors, flips the winding so faces stay outward.
void TransformMesh(TriangleMesh& mesh, const Eigen::Affine3f& transform);

// Volume enclosed by the triangles (divergence theorem, double precision). Positive for a closed
// mesh whose faces are wound counter-clockwise seen from outside.
double SignedVolume(const TriangleMesh& mesh);

// Edge structure of a mesh after welding vertices that share a position (within `weld_tolerance`
// metres): flat-shaded meshes duplicate vertices per face, so closedness is a property of
// positions, not of vertex indices.
struct MeshTopology {
  size_t welded_vertices = 0;
  size_t edges = 0;                 // undirected edges
  size_t boundary_edges = 0;        // used by one triangle: a hole
  size_t non_manifold_edges = 0;    // used by more than two triangles
  size_t misoriented_edges = 0;     // two triangles traverse it in the same direction
  size_t degenerate_triangles = 0;  // two corners weld together or zero area
  double signed_volume = 0.0;

  bool closed() const {
    return boundary_edges == 0 && non_manifold_edges == 0 && misoriented_edges == 0 &&
           degenerate_triangles == 0;
  }
};
MeshTopology AnalyzeTopology(const TriangleMesh& mesh, float weld_tolerance = 1e-6f);

// The same surface with normals rebuilt from the faces: faces meeting at a vertex share its normal
// only when they differ by less than `crease_degrees`, otherwise the vertex is split (a cube keeps
// flat faces, a sphere stays smooth). Normals of shared vertices in indexed files (PLY, glTF) are
// otherwise averaged over sharp corners. Texture coordinates and the texture are kept (vertices
// are shared only where both position and texture coordinate agree).
TriangleMesh WithCreaseNormals(const TriangleMesh& mesh, float crease_degrees = 60.0f);

}  // namespace eta::sim
