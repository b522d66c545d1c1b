#include "sim/world/convex_decomposition.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"

namespace eta::sim {

double ConvexHullVolume(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 4) return 0.0;
  btConvexHullComputer hull;
  hull.compute(points.data()->data(), sizeof(Eigen::Vector3f), static_cast<int>(points.size()), 0, 0);
  double six_volume = 0.0;
  for (int f = 0; f < hull.faces.size(); ++f) {
    // Fan-triangulate each face polygon.
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btVector3& origin = hull.vertices[first->getSourceVertex()];
    const btConvexHullComputer::Edge* edge = first->getNextEdgeOfFace();
    while (edge->getTargetVertex() != first->getSourceVertex()) {
      const btVector3& b = hull.vertices[edge->getSourceVertex()];
      const btVector3& c = hull.vertices[edge->getTargetVertex()];
      six_volume += origin.dot(b.cross(c));
      edge = edge->getNextEdgeOfFace();
    }
  }
  return std::abs(six_volume) / 6.0;
}

namespace {

std::vector<ConvexPiece> VoxelBoxes(const TriangleMesh& part, const DecompositionSettings& s) {
  const Eigen::AlignedBox3f bounds = part.Bounds();
  const Eigen::Vector3f extent = bounds.sizes();
  const double voxel = std::max<double>(s.min_voxel_m, extent.maxCoeff() / s.voxels_along_longest_side);
  const int nx = std::max(1, static_cast<int>(std::ceil(extent.x() / voxel)));
  const int ny = std::max(1, static_cast<int>(std::ceil(extent.y() / voxel)));
  const int nz = std::max(1, static_cast<int>(std::ceil(extent.z() / voxel)));
  std::vector<char> filled(static_cast<size_t>(nx) * ny * nz, 0);
  const auto at = [&](int x, int y, int z) -> char& {
    return filled[(static_cast<size_t>(z) * ny + y) * nx + x];
  };
  // One vertical ray per column through the voxel centres: inside between entry/exit pairs.
  std::vector<double> hits;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double x = bounds.min().x() + (ix + 0.5) * voxel;
      const double y = bounds.min().y() + (iy + 0.5) * voxel;
      hits.clear();
      for (size_t t = 0; t + 2 < part.indices.size(); t += 3) {
        const Eigen::Vector3d a = part.positions[part.indices[t]].cast<double>();
        const Eigen::Vector3d b = part.positions[part.indices[t + 1]].cast<double>();
        const Eigen::Vector3d c = part.positions[part.indices[t + 2]].cast<double>();
        // 2D point-in-triangle in xy, then the plane's z there.
        const double d = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
        if (std::abs(d) < 1e-18) continue;
        const double l1 = ((b.y() - c.y()) * (x - c.x()) + (c.x() - b.x()) * (y - c.y())) / d;
        const double l2 = ((c.y() - a.y()) * (x - c.x()) + (a.x() - c.x()) * (y - c.y())) / d;
        const double l3 = 1.0 - l1 - l2;
        if (l1 < 0 || l2 < 0 || l3 < 0) continue;
        hits.push_back(l1 * a.z() + l2 * b.z() + l3 * c.z());
      }
      std::sort(hits.begin(), hits.end());
      hits.erase(std::unique(hits.begin(), hits.end(),
                             [](double p, double q) { return std::abs(p - q) < 1e-9; }),
                 hits.end());
      for (size_t h = 0; h + 1 < hits.size(); h += 2) {
        for (int iz = 0; iz < nz; ++iz) {
          const double z = bounds.min().z() + (iz + 0.5) * voxel;
          if (z > hits[h] && z < hits[h + 1]) at(ix, iy, iz) = 1;
        }
      }
    }
  }
  // Greedy box merge: grow along x, then y, then z over still-unclaimed filled voxels.
  std::vector<ConvexPiece> boxes;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        if (!at(x, y, z)) continue;
        int x1 = x;
        while (x1 + 1 < nx && at(x1 + 1, y, z)) ++x1;
        int y1 = y;
        const auto row_full = [&](int yy, int zz) {
          for (int xx = x; xx <= x1; ++xx) {
            if (!at(xx, yy, zz)) return false;
          }
          return true;
        };
        while (y1 + 1 < ny && row_full(y1 + 1, z)) ++y1;
        int z1 = z;
        const auto slab_full = [&](int zz) {
          for (int yy = y; yy <= y1; ++yy) {
            if (!row_full(yy, zz)) return false;
          }
          return true;
        };
        while (z1 + 1 < nz && slab_full(z1 + 1)) ++z1;
        for (int zz = z; zz <= z1; ++zz) {
          for (int yy = y; yy <= y1; ++yy) {
            for (int xx = x; xx <= x1; ++xx) at(xx, yy, zz) = 0;
          }
        }
        const Eigen::Vector3f lo = bounds.min() + Eigen::Vector3f(x, y, z) * static_cast<float>(voxel);
        const Eigen::Vector3f hi =
            bounds.min() + Eigen::Vector3f(x1 + 1, y1 + 1, z1 + 1) * static_cast<float>(voxel);
        ConvexPiece box;
        for (int corner = 0; corner < 8; ++corner) {
          box.emplace_back(corner & 1 ? hi.x() : lo.x(), corner & 2 ? hi.y() : lo.y(),
                           corner & 4 ? hi.z() : lo.z());
        }
        boxes.push_back(std::move(box));
      }
    }
  }
  return boxes;
}

}  // namespace

std::vector<ConvexPiece> DecomposePart(const TriangleMesh& part, const DecompositionSettings& s) {
  part.Validate("collision part");
  const double volume = SignedVolume(part);
  const double hull_volume = ConvexHullVolume(part.positions);
  if (!(volume > 0.0) || hull_volume <= volume * (1.0 + s.convex_volume_tolerance)) {
    // Convex (or not a closed outward shell, where voxels would be meaningless): its hull.
    return {ConvexPiece(part.positions.begin(), part.positions.end())};
  }
  auto boxes = VoxelBoxes(part, s);
  if (boxes.empty()) return {ConvexPiece(part.positions.begin(), part.positions.end())};
  return boxes;
}

std::vector<ConvexPiece> DecomposeParts(const std::vector<TriangleMesh>& parts,
                                        const DecompositionSettings& s) {
  std::vector<ConvexPiece> pieces;
  for (const auto& part : parts) {
    auto part_pieces = DecomposePart(part, s);
    pieces.insert(pieces.end(), std::make_move_iterator(part_pieces.begin()),
                  std::make_move_iterator(part_pieces.end()));
  }
  return pieces;
}

}  // namespace eta::sim
