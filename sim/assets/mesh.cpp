#include "sim/assets/mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include "engine/core/error.hpp"

namespace eta::sim {

Eigen::AlignedBox3f TriangleMesh::Bounds() const {
  Eigen::AlignedBox3f box;
  for (const auto& p : positions) box.extend(p);
  return box;
}

void TriangleMesh::Validate(const std::string& source) const {
  if (positions.empty() || indices.empty())
    Fail(ErrorKind::kInvalid, source, "mesh has no triangles");
  if (indices.size() % 3 != 0)
    Fail(ErrorKind::kInvalid, source, "index count is not a multiple of 3");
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
  if (texture == nullptr) {
    if (!texcoords.empty())
      Fail(ErrorKind::kInvalid, source, "texture coordinates without a texture");
    return;
  }
  if (texcoords.size() != positions.size()) {
    Fail(ErrorKind::kInvalid, source, "texture coordinate count differs from vertex count");
  }
  for (const auto& uv : texcoords) {
    if (!uv.allFinite()) Fail(ErrorKind::kInvalid, source, "non-finite texture coordinate");
  }
  if (texture->width <= 0 || texture->height <= 0 ||
      texture->rgb.size() != static_cast<size_t>(texture->width) * texture->height * 3) {
    Fail(ErrorKind::kInvalid, source,
         "texture '" + texture->source + "' has no pixels or a size that does not match its data");
  }
}

bool IsUsableNormal(const Eigen::Vector3f& normal) {
  return normal.allFinite() && normal.squaredNorm() > 1e-24f;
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
        mesh.indices.insert(mesh.indices.end(),
                            {base, base + 1, base + 2, base, base + 2, base + 3});
      } else {
        mesh.indices.insert(mesh.indices.end(),
                            {base, base + 2, base + 1, base, base + 3, base + 2});
      }
    }
  }
  return mesh;
}

void AppendMesh(TriangleMesh& into, const TriangleMesh& part) {
  const uint32_t base = static_cast<uint32_t>(into.positions.size());
  if (base == 0) {
    into.texture = part.texture;
    into.texcoords = part.texcoords;
  } else if (into.texture == part.texture) {
    into.texcoords.insert(into.texcoords.end(), part.texcoords.begin(), part.texcoords.end());
  } else {  // different images (or one part without): one mesh cannot carry both
    into.texture.reset();
    into.texcoords.clear();
  }
  into.positions.insert(into.positions.end(), part.positions.begin(), part.positions.end());
  into.normals.insert(into.normals.end(), part.normals.begin(), part.normals.end());
  into.indices.reserve(into.indices.size() + part.indices.size());
  for (uint32_t i : part.indices) into.indices.push_back(base + i);
}

void TransformMesh(TriangleMesh& mesh, const Eigen::Affine3f& transform) {
  const Eigen::Matrix3f linear = transform.linear();
  const Eigen::Matrix3f normal_matrix = linear.inverse().transpose();
  for (auto& p : mesh.positions) p = transform * p;
  for (auto& n : mesh.normals) {
    const Eigen::Vector3f m = normal_matrix * n;
    const float len = m.norm();
    n = len > 1e-20f ? Eigen::Vector3f(m / len) : Eigen::Vector3f::UnitZ();
  }
  if (linear.determinant() < 0.0f) {
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
    }
  }
}

double SignedVolume(const TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const Eigen::Vector3d a = mesh.positions[mesh.indices[t]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[mesh.indices[t + 1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[mesh.indices[t + 2]].cast<double>();
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

MeshTopology AnalyzeTopology(const TriangleMesh& mesh, float weld_tolerance) {
  MeshTopology topology;
  // Weld on a grid of `weld_tolerance` cells; ordered map keeps the result independent of hashing.
  std::map<std::array<int64_t, 3>, uint32_t> cell_to_vertex;
  std::vector<uint32_t> welded(mesh.positions.size());
  const double inverse_cell = 1.0 / static_cast<double>(weld_tolerance);
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    std::array<int64_t, 3> key;
    for (int k = 0; k < 3; ++k) key[k] = std::llround(mesh.positions[i][k] * inverse_cell);
    const auto [it, inserted] =
        cell_to_vertex.emplace(key, static_cast<uint32_t>(cell_to_vertex.size()));
    welded[i] = it->second;
  }
  topology.welded_vertices = cell_to_vertex.size();

  struct EdgeUse {
    uint32_t forward = 0;   // traversed low -> high index
    uint32_t backward = 0;  // traversed high -> low index
  };
  std::unordered_map<uint64_t, EdgeUse> edges;
  const double min_area = 0.5 * static_cast<double>(weld_tolerance) * weld_tolerance;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t v[3] = {welded[mesh.indices[t]], welded[mesh.indices[t + 1]],
                           welded[mesh.indices[t + 2]]};
    const Eigen::Vector3d a = mesh.positions[mesh.indices[t]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[mesh.indices[t + 1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[mesh.indices[t + 2]].cast<double>();
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] ||
        0.5 * (b - a).cross(c - a).norm() < min_area) {
      ++topology.degenerate_triangles;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const uint32_t from = v[k], to = v[(k + 1) % 3];
      const uint64_t key = (static_cast<uint64_t>(std::min(from, to)) << 32) | std::max(from, to);
      EdgeUse& use = edges[key];
      if (from < to) {
        ++use.forward;
      } else {
        ++use.backward;
      }
    }
  }
  topology.edges = edges.size();
  for (const auto& [key, use] : edges) {
    const uint32_t total = use.forward + use.backward;
    if (total == 1) {
      ++topology.boundary_edges;
    } else if (total > 2) {
      ++topology.non_manifold_edges;
    } else if (use.forward != 1) {
      ++topology.misoriented_edges;
    }
  }
  topology.signed_volume = SignedVolume(mesh);
  return topology;
}

namespace {

struct PositionKey {
  uint32_t bits[3];
  bool operator==(const PositionKey& other) const {
    return std::memcmp(bits, other.bits, sizeof(bits)) == 0;
  }
};
struct PositionKeyHash {
  size_t operator()(const PositionKey& key) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t b : key.bits) h = (h ^ b) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};

// Faces around each distinct position: flat-shaded and texture-seamed meshes duplicate vertices,
// so neighbourhood is a property of positions, not of vertex indices.
struct PositionAdjacency {
  std::vector<uint32_t> welded;  // vertex -> distinct position
  std::vector<Eigen::Vector3f> welded_positions;
  std::vector<Eigen::Vector3f> face_normal;     // length = twice the area
  std::vector<Eigen::Vector3f> face_unit;       // zero for a degenerate face
  std::vector<std::vector<uint32_t>> incident;  // distinct position -> faces
};

PositionAdjacency BuildAdjacency(const TriangleMesh& mesh) {
  PositionAdjacency adjacency;
  const size_t triangles = mesh.triangle_count();
  std::unordered_map<PositionKey, uint32_t, PositionKeyHash> weld;
  adjacency.welded.resize(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    PositionKey key;
    for (int k = 0; k < 3; ++k) {
      const float value = mesh.positions[i][k] == 0.0f ? 0.0f : mesh.positions[i][k];  // -0 == 0
      std::memcpy(&key.bits[k], &value, sizeof(float));
    }
    const auto [it, inserted] =
        weld.emplace(key, static_cast<uint32_t>(adjacency.welded_positions.size()));
    if (inserted) adjacency.welded_positions.push_back(mesh.positions[i]);
    adjacency.welded[i] = it->second;
  }
  adjacency.face_normal.resize(triangles);
  adjacency.face_unit.resize(triangles);
  adjacency.incident.resize(adjacency.welded_positions.size());
  for (size_t f = 0; f < triangles; ++f) {
    const Eigen::Vector3f& a = mesh.positions[mesh.indices[3 * f]];
    Eigen::Vector3f& normal = adjacency.face_normal[f];
    normal = (mesh.positions[mesh.indices[3 * f + 1]] - a)
                 .cross(mesh.positions[mesh.indices[3 * f + 2]] - a);
    const float length = normal.norm();
    adjacency.face_unit[f] =
        length > 0.0f ? Eigen::Vector3f(normal / length) : Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) {
      adjacency.incident[adjacency.welded[mesh.indices[3 * f + k]]].push_back(
          static_cast<uint32_t>(f));
    }
  }
  return adjacency;
}

float CosineOf(float degrees) { return std::cos(degrees * 3.14159265358979f / 180.0f); }

// The smooth normal of face f's corner at distinct position v: faces there within the crease.
Eigen::Vector3f CornerNormal(const PositionAdjacency& adjacency, size_t f, uint32_t v,
                             float cos_limit) {
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (uint32_t g : adjacency.incident[v]) {
    if (adjacency.face_unit[f].dot(adjacency.face_unit[g]) >= cos_limit) {
      sum += adjacency.face_normal[g];
    }
  }
  const float length = sum.norm();
  if (length > 1e-30f) return sum / length;
  return adjacency.face_unit[f].squaredNorm() > 0.0f ? adjacency.face_unit[f]
                                                     : Eigen::Vector3f::UnitZ();
}

}  // namespace

void RecomputeNormals(TriangleMesh& mesh, const std::vector<bool>& replace, float crease_degrees) {
  if (replace.size() != mesh.positions.size()) {
    Fail(ErrorKind::kInvalid, "RecomputeNormals", "one flag per vertex expected");
  }
  mesh.normals.resize(mesh.positions.size(), Eigen::Vector3f::Zero());
  const PositionAdjacency adjacency = BuildAdjacency(mesh);
  const float cos_limit = CosineOf(crease_degrees);
  std::vector<std::vector<uint32_t>> faces_using(mesh.positions.size());
  for (size_t corner = 0; corner < mesh.indices.size(); ++corner) {
    if (replace[mesh.indices[corner]]) {
      faces_using[mesh.indices[corner]].push_back(static_cast<uint32_t>(corner / 3));
    }
  }
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!replace[i]) continue;
    const std::vector<uint32_t>& own = faces_using[i];
    if (own.size() == 1) {  // the common case: exactly what WithCreaseNormals gives the corner
      mesh.normals[i] = CornerNormal(adjacency, own.front(), adjacency.welded[i], cos_limit);
      continue;
    }
    // Shared by several faces: every face around the position that is within the crease of one
    // of them, each counted once.
    std::vector<uint32_t> around = adjacency.incident[adjacency.welded[i]];
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (uint32_t g : around) {
      for (uint32_t f : own) {
        if (adjacency.face_unit[f].dot(adjacency.face_unit[g]) >= cos_limit) {
          sum += adjacency.face_normal[g];
          break;
        }
      }
    }
    const float length = sum.norm();
    mesh.normals[i] = length > 1e-30f ? Eigen::Vector3f(sum / length) : Eigen::Vector3f::UnitZ();
  }
}

TriangleMesh WithCreaseNormals(const TriangleMesh& mesh, float crease_degrees) {
  const size_t triangles = mesh.triangle_count();
  const PositionAdjacency adjacency = BuildAdjacency(mesh);
  const float cos_limit = CosineOf(crease_degrees);
  const bool textured = mesh.textured() && mesh.texcoords.size() == mesh.positions.size();
  struct CornerKey {
    uint32_t vertex;
    int32_t n[3];
    uint32_t uv[2];  // bits of the texture coordinate; 0 for untextured meshes
    bool operator==(const CornerKey& o) const {
      return vertex == o.vertex && n[0] == o.n[0] && n[1] == o.n[1] && n[2] == o.n[2] &&
             uv[0] == o.uv[0] && uv[1] == o.uv[1];
    }
  };
  struct CornerKeyHash {
    size_t operator()(const CornerKey& key) const {
      uint64_t h = 1469598103934665603ull ^ key.vertex;
      for (int32_t v : key.n) h = (h ^ static_cast<uint32_t>(v)) * 1099511628211ull;
      for (uint32_t v : key.uv) h = (h ^ v) * 1099511628211ull;
      return static_cast<size_t>(h);
    }
  };
  std::unordered_map<CornerKey, uint32_t, CornerKeyHash> corners;
  TriangleMesh out;
  out.indices.reserve(mesh.indices.size());
  if (textured) out.texture = mesh.texture;
  for (size_t f = 0; f < triangles; ++f) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t source = mesh.indices[3 * f + k];
      const uint32_t v = adjacency.welded[source];
      const Eigen::Vector3f normal = CornerNormal(adjacency, f, v, cos_limit);
      CornerKey key{v,
                    {static_cast<int32_t>(std::lround(normal.x() * 1e6f)),
                     static_cast<int32_t>(std::lround(normal.y() * 1e6f)),
                     static_cast<int32_t>(std::lround(normal.z() * 1e6f))},
                    {0, 0}};
      if (textured) std::memcpy(key.uv, mesh.texcoords[source].data(), sizeof(key.uv));
      const auto [it, inserted] = corners.emplace(key, static_cast<uint32_t>(out.positions.size()));
      if (inserted) {
        out.positions.push_back(adjacency.welded_positions[v]);
        out.normals.push_back(normal);
        if (textured) out.texcoords.push_back(mesh.texcoords[source]);
      }
      out.indices.push_back(it->second);
    }
  }
  return out;
}

}  // namespace eta::sim
