#pragma once
// Triangle meshes as the simulator uses them: metres, object frame, counter-clockwise outward
// faces. Rendering, collision shapes and the ground-truth grasp sampler all read this one type.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace eta::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;  // per vertex, same size as positions
  std::vector<uint32_t> indices;         // three per triangle

  size_t triangle_count() const { return indices.size() / 3; }
  Eigen::AlignedBox3f Bounds() const;
  // Throws eta::Error(kInvalid) naming `source` when empty, indices out of range, non-finite
  // coordinates or mismatched normals.
  void Validate(const std::string& source) const;
  // Recomputes area-weighted vertex normals from the faces.
  void ComputeNormals();
};

// An axis-aligned box centred at the origin with flat-shaded faces (24 vertices).
TriangleMesh MakeBox(const Eigen::Vector3f& half_extents);

}  // namespace eta::sim
