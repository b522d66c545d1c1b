#include "sim/assets/mesh.hpp"

#include <cmath>

#include "engine/core/error.hpp"

namespace eta::sim {

Eigen::AlignedBox3f TriangleMesh::Bounds() const {
  Eigen::AlignedBox3f box;
  for (const auto& p : positions) box.extend(p);
  return box;
}

void TriangleMesh::Validate(const std::string& source) const {
  if (positions.empty() || indices.empty()) Fail(ErrorKind::kInvalid, source, "mesh has no triangles");
  if (indices.size() % 3 != 0) Fail(ErrorKind::kInvalid, source, "index count is not a multiple of 3");
  if (normals.size() != positions.size()) {
    Fail(ErrorKind::kInvalid, source, "normal count differs from vertex count");
  }
  for (const auto& p : positions) {
    if (!p.allFinite()) Fail(ErrorKind::kInvalid, source, "vertex with a non-finite coordinate");
  }
  for (uint32_t i : indices) {
    if (i >= positions.size()) {
      Fail(ErrorKind::kInvalid, source,
           "triangle index " + std::to_string(i) + " >= vertex count " +
               std::to_string(positions.size()));
    }
  }
}

void TriangleMesh::ComputeNormals() {
  normals.assign(positions.size(), Eigen::Vector3f::Zero());
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    const auto &a = positions[indices[t]], &b = positions[indices[t + 1]],
               &c = positions[indices[t + 2]];
    const Eigen::Vector3f n = (b - a).cross(c - a);  // length = 2 * area: area weighting
    for (int k = 0; k < 3; ++k) normals[indices[t + k]] += n;
  }
  for (auto& n : normals) {
    const float len = n.norm();
    n = len > 1e-20f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
  }
}

TriangleMesh MakeBox(const Eigen::Vector3f& h) {
  TriangleMesh mesh;
  // For each axis and sign, a face with outward normal; corners wound counter-clockwise.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = static_cast<float>(sign);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const uint32_t base = static_cast<uint32_t>(mesh.positions.size());
      const float su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
      for (int c = 0; c < 4; ++c) {
        Eigen::Vector3f p;
        p[axis] = sign * h[axis];
        p[u] = su[c] * h[u];
        p[v] = sv[c] * h[v];
        mesh.positions.push_back(p);
        mesh.normals.push_back(n);
      }
      // (u, v, n) is right-handed, so u->v is counter-clockwise seen from +n; flip for -n.
      if (sign > 0) {
        mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      } else {
        mesh.indices.insert(mesh.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
      }
    }
  }
  return mesh;
}

}  // namespace eta::sim
