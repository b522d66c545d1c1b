#include "sim/world/convex_decomposition.hpp"

#include <gtest/gtest.h>

#include "sim/assets/primitives.hpp"

namespace eta::sim {
namespace {

bool InsideSomePiece(const std::vector<ConvexPiece>& pieces, const Eigen::Vector3f& p) {
  for (const auto& piece : pieces) {
    Eigen::AlignedBox3f box;
    for (const auto& v : piece) box.extend(v);
    if (box.contains(p)) return true;
  }
  return false;
}

TEST(ConvexDecomposition, ConvexPartStaysOneHull) {
  const TriangleMesh box = MakeBox(Eigen::Vector3f(0.02f, 0.03f, 0.04f));
  EXPECT_NEAR(SignedVolume(box), 0.04 * 0.06 * 0.08, 1e-9);
  EXPECT_NEAR(ConvexHullVolume(box.positions), 0.04 * 0.06 * 0.08, 1e-9);
  EXPECT_EQ(DecomposePart(box).size(), 1u);
}

TEST(ConvexDecomposition, RingKeepsItsHoleOpen) {
  const TriangleMesh ring = MakeTorus(0.04f, 0.01f);
  const auto pieces = DecomposePart(ring);
  EXPECT_GT(pieces.size(), 4u);
  EXPECT_FALSE(InsideSomePiece(pieces, Eigen::Vector3f(0, 0, 0)));      // the hole
  EXPECT_TRUE(InsideSomePiece(pieces, Eigen::Vector3f(0.04f, 0, 0)));   // the tube
  EXPECT_TRUE(InsideSomePiece(pieces, Eigen::Vector3f(0, -0.04f, 0)));
}

}  // namespace
}  // namespace eta::sim
