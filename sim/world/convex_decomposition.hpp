#pragma once
// Convex pieces for collision, so non-convex objects — a tape roll's hole, a mug's cavity and
// handle, a bowl — collide as they look instead of as their filled convex hull. Each closed part
// of an object that is convex (its hull holds < 4 % more volume) stays one piece; a non-convex part
// is voxelised (inside by ray parity, one ray per column) and its voxels are merged greedily into
// boxes. Bullet's own HACD was tried first: seconds to minutes per object here, and it left
// rings (washer, pipe) as one filled piece.
#include <Eigen/Core>
#include <vector>

#include "sim/assets/mesh.hpp"

namespace eta::sim {

using ConvexPiece = std::vector<Eigen::Vector3f>;  // the vertices of one convex hull

struct DecompositionSettings {
  double convex_volume_tolerance = 0.04;  // hull volume / mesh volume - 1 below this = convex
  int voxels_along_longest_side = 40;
  double min_voxel_m = 0.0015;
};

// (The volume of a closed mesh is sim/assets/mesh.hpp's SignedVolume.)
double ConvexHullVolume(const std::vector<Eigen::Vector3f>& points);

// Pieces in the mesh frame for one closed part.
std::vector<ConvexPiece> DecomposePart(const TriangleMesh& part,
                                       const DecompositionSettings& settings = {});
// All parts of an object.
std::vector<ConvexPiece> DecomposeParts(const std::vector<TriangleMesh>& parts,
                                        const DecompositionSettings& settings = {});

}  // namespace eta::sim
