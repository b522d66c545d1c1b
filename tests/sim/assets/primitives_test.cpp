#include "sim/assets/primitives.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tests/sim/assets/test_util.hpp"

namespace eta::sim {
namespace {

using eta::sim::testing::ExpectError;
using eta::sim::testing::IsClosedOutwardShell;
constexpr double kPi = std::numbers::pi;

// Relative error of `value` against `expected`.
double RelativeError(double value, double expected) {
  return std::abs(value - expected) / expected;
}

TEST(Primitives, BoxFromSkeletonIsClosedWithTheRightVolume) {
  const TriangleMesh box = MakeBox(Eigen::Vector3f(0.05f, 0.02f, 0.01f));
  EXPECT_TRUE(IsClosedOutwardShell(box));
  EXPECT_NEAR(SignedVolume(box), 0.1 * 0.04 * 0.02, 1e-9);
}

TEST(Primitives, CylinderVolumeApproachesPiRSquaredH) {
  const TriangleMesh cylinder = MakeCylinder(0.03f, 0.1f, 64);
  EXPECT_TRUE(IsClosedOutwardShell(cylinder));
  // A 64-gon has area (n/2) r^2 sin(2 pi / n), 0.16 % below the circle.
  const double polygon = 32 * 0.03 * 0.03 * std::sin(2 * kPi / 64) * 0.1;
  EXPECT_LT(RelativeError(SignedVolume(cylinder), polygon), 1e-5);
  EXPECT_NEAR(cylinder.Bounds().min().z(), 0.0f, 1e-7f);
  EXPECT_NEAR(cylinder.Bounds().max().z(), 0.1f, 1e-7f);
}

TEST(Primitives, ConeApexKeepsFacetNormals) {
  const TriangleMesh cone = MakeFrustum(0.03f, 0.0f, 0.06f, 24);
  EXPECT_TRUE(IsClosedOutwardShell(cone));
  EXPECT_LT(RelativeError(SignedVolume(cone), kPi * 0.03 * 0.03 * 0.06 / 3), 0.02);
  // Every vertex at the apex carries a slanted side normal, not a smeared +Z.
  for (size_t i = 0; i < cone.positions.size(); ++i) {
    if (cone.positions[i].z() > 0.0599f) {
      EXPECT_LT(cone.normals[i].z(), 0.9f);
    }
  }
}

TEST(Primitives, SphereAndCapsuleAreSmoothAndClosed) {
  const TriangleMesh sphere = MakeEllipsoid(Eigen::Vector3f(0.04f, 0.04f, 0.04f), 48, 24);
  EXPECT_TRUE(IsClosedOutwardShell(sphere));
  EXPECT_LT(RelativeError(SignedVolume(sphere), 4.0 / 3.0 * kPi * 0.04 * 0.04 * 0.04), 0.02);
  for (size_t i = 0; i < sphere.positions.size(); ++i) {
    EXPECT_GT(sphere.normals[i].dot(sphere.positions[i].normalized()), 0.99f);
  }
  const TriangleMesh capsule = MakeCapsule(0.01f, 0.05f, 32, 8);
  EXPECT_TRUE(IsClosedOutwardShell(capsule));
  const double expected = kPi * 0.01 * 0.01 * 0.05 + 4.0 / 3.0 * kPi * 1e-6;
  EXPECT_LT(RelativeError(SignedVolume(capsule), expected), 0.02);
  EXPECT_NEAR(capsule.Bounds().sizes().z(), 0.07f, 1e-6f);
}

TEST(Primitives, TorusVolumeIsTwoPiSquaredRr2) {
  const TriangleMesh torus = MakeTorus(0.04f, 0.01f, 64, 24);
  EXPECT_TRUE(IsClosedOutwardShell(torus));
  EXPECT_LT(RelativeError(SignedVolume(torus), 2 * kPi * kPi * 0.04 * 0.01 * 0.01), 0.02);
}

TEST(Primitives, LatheAcceptsEitherProfileOrientation) {
  const std::vector<Eigen::Vector2f> up = {{0, 0}, {0.02f, 0}, {0.02f, 0.03f}, {0, 0.03f}};
  const std::vector<Eigen::Vector2f> down(up.rbegin(), up.rend());
  const double a = SignedVolume(MakeLathe(up)), b = SignedVolume(MakeLathe(down));
  EXPECT_GT(a, 0.0);
  EXPECT_NEAR(a, b, 1e-12);
}

TEST(Primitives, ClosedLatheMakesAnAnnulus) {
  LatheOptions options;
  options.closed_profile = true;
  options.segments = 64;
  const TriangleMesh ring =
      MakeLathe({{0.02f, 0.0f}, {0.03f, 0.0f}, {0.03f, 0.01f}, {0.02f, 0.01f}}, options);
  EXPECT_TRUE(IsClosedOutwardShell(ring));
  const double n = 64,
               polygon = 0.5 * n * std::sin(2 * kPi / n) * (0.03 * 0.03 - 0.02 * 0.02) * 0.01;
  EXPECT_LT(RelativeError(SignedVolume(ring), polygon), 1e-4);
}

TEST(Primitives, LatheRejectsBadProfiles) {
  ExpectError(ErrorKind::kInvalid, [] { MakeLathe({{0, 0}, {0.01f, 0}}); }, {"MakeLathe"});
  ExpectError(ErrorKind::kInvalid,
              [] {
                MakeLathe({{0.01f, 0}, {0.02f, 0}, {0, 0.01f}});
              },
              {"axis"});
  ExpectError(ErrorKind::kInvalid,
              [] {
                MakeLathe({{0, 0}, {-0.01f, 0.01f}, {0, 0.02f}});
              },
              {"positive"});
}

TEST(Primitives, ExtrudedConcaveOutlineKeepsItsArea) {
  // An L with a notch: concave, so ear clipping must avoid the reflex corners.
  const std::vector<Eigen::Vector2f> outline = {{0, 0},         {0.06f, 0},     {0.06f, 0.02f},
                                                {0.03f, 0.02f}, {0.03f, 0.05f}, {0.0f, 0.05f}};
  std::vector<Eigen::Vector2f> cleaned;
  const auto triangles = TriangulatePolygon(outline, &cleaned);
  ASSERT_EQ(triangles.size(), 3u * (cleaned.size() - 2));
  double area = 0.0;
  for (size_t t = 0; t < triangles.size(); t += 3) {
    const Eigen::Vector2d a = cleaned[triangles[t]].cast<double>(),
                          b = cleaned[triangles[t + 1]].cast<double>(),
                          c = cleaned[triangles[t + 2]].cast<double>();
    const double twice = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    EXPECT_GT(twice, 0.0) << "every cap triangle is counter-clockwise";
    area += 0.5 * twice;
  }
  const double expected = 0.06 * 0.02 + 0.03 * 0.03;
  EXPECT_NEAR(area, expected, 1e-9);
  const TriangleMesh prism = MakeExtrusion(outline, 0.0f, 0.01f);
  EXPECT_TRUE(IsClosedOutwardShell(prism));
  EXPECT_NEAR(SignedVolume(prism), expected * 0.01, 1e-10);
}

TEST(Primitives, ExtrusionDropsCollinearAndDuplicatePoints) {
  const std::vector<Eigen::Vector2f> square = {
      {0, 0}, {0.01f, 0}, {0.02f, 0}, {0.02f, 0.02f}, {0.02f, 0.02f}, {0, 0.02f}, {0, 0}};
  std::vector<Eigen::Vector2f> cleaned;
  TriangulatePolygon(square, &cleaned);
  EXPECT_EQ(cleaned.size(), 4u);
  EXPECT_TRUE(IsClosedOutwardShell(MakeExtrusion(square, 0.01f, 0.0f)));  // heights either way
}

TEST(Primitives, SelfIntersectingOutlineIsRejected) {
  const std::vector<Eigen::Vector2f> bow_tie = {{0, 0}, {0.02f, 0.02f}, {0.02f, 0}, {0, 0.02f}};
  ExpectError(ErrorKind::kInvalid, [&] { MakeExtrusion(bow_tie, 0.0f, 0.01f); },
              {"simple polygon"});
  ExpectError(ErrorKind::kInvalid, [] { MakeExtrusion({{0, 0}, {1, 0}}, 0.0f, 0.01f); }, {"3"});
  ExpectError(ErrorKind::kInvalid,
              [] {
                MakeExtrusion({{0, 0}, {1, 0}, {0, 1}}, 0.01f, 0.01f);
              },
              {"heights"});
}

TEST(Primitives, SweepTubeAndRingAreClosed) {
  std::vector<SweepSection> arc;
  for (int i = 0; i <= 12; ++i) {
    const float a = static_cast<float>(kPi) * i / 12;
    arc.push_back(
        {Eigen::Vector3f(0.05f * std::cos(a), 0.05f * std::sin(a), 0.01f), 0.006f, 0.004f});
  }
  EXPECT_TRUE(IsClosedOutwardShell(MakeSweep(arc)));
  SweepOptions ring;
  ring.closed_path = true;
  ring.segments = 24;
  std::vector<SweepSection> loop;
  for (int i = 0; i < 48; ++i) {
    const float a = 2.0f * static_cast<float>(kPi) * i / 48;
    loop.push_back({Eigen::Vector3f(0.04f * std::cos(a), 0.04f * std::sin(a), 0.0f), 0.01f, 0.01f});
  }
  const TriangleMesh torus = MakeSweep(loop, ring);
  EXPECT_TRUE(IsClosedOutwardShell(torus));
  EXPECT_LT(RelativeError(SignedVolume(torus), 2 * kPi * kPi * 0.04 * 0.01 * 0.01), 0.03);
  // A vertical path cannot use the default +Z up hint.
  ExpectError(ErrorKind::kInvalid,
              [] {
                MakeSweep({{Eigen::Vector3f(0, 0, 0), 0.01f, 0.01f},
                           {Eigen::Vector3f(0, 0, 0.1f), 0.01f, 0.01f}});
              },
              {"parallel"});
}

TEST(Primitives, SuperellipsoidGoesFromEllipsoidTowardsBox) {
  const Eigen::Vector3f radii(0.03f, 0.02f, 0.01f);
  const double box = 8.0 * radii.prod(), ellipsoid = 4.0 / 3.0 * kPi * radii.prod();
  const TriangleMesh round = MakeSuperellipsoid(radii, 1.0f, 1.0f, 48, 24);
  const TriangleMesh boxy = MakeSuperellipsoid(radii, 0.1f, 0.1f, 48, 24);
  EXPECT_TRUE(IsClosedOutwardShell(round));
  EXPECT_TRUE(IsClosedOutwardShell(boxy));
  EXPECT_LT(RelativeError(SignedVolume(round), ellipsoid), 0.02);
  EXPECT_GT(SignedVolume(boxy), 0.85 * box);
  EXPECT_LT(SignedVolume(boxy), box);
  // Very flat and boxy: non-planar quads must still split into outward triangles.
  EXPECT_TRUE(IsClosedOutwardShell(
      MakeSuperellipsoid(Eigen::Vector3f(0.08f, 0.03f, 0.001f), 0.2f, 0.45f, 40, 6)));
}

TEST(MeshOps, MirrorTransformKeepsFacesOutward) {
  TriangleMesh mesh = MakeCylinder(0.01f, 0.02f, 16);
  Eigen::Affine3f mirror = Eigen::Affine3f::Identity();
  mirror.linear() = Eigen::Vector3f(-1.0f, 1.0f, 1.0f).asDiagonal();
  TransformMesh(mesh, mirror);
  EXPECT_TRUE(IsClosedOutwardShell(mesh));
}

TEST(MeshOps, CreaseNormalsSplitSharpCornersOnly) {
  // A cube with 8 shared corners gets 24 flat-shaded vertices back.
  const TriangleMesh box = MakeBox(Eigen::Vector3f::Constant(0.01f));
  TriangleMesh shared;
  shared.positions = box.positions;
  shared.indices = box.indices;
  const TriangleMesh flat = WithCreaseNormals(shared, 60.0f);
  EXPECT_EQ(flat.positions.size(), 24u);
  EXPECT_TRUE(IsClosedOutwardShell(flat));
  for (size_t t = 0; t < flat.indices.size(); t += 3) {
    const Eigen::Vector3f& a = flat.positions[flat.indices[t]];
    const Eigen::Vector3f face = (flat.positions[flat.indices[t + 1]] - a)
                                     .cross(flat.positions[flat.indices[t + 2]] - a)
                                     .normalized();
    EXPECT_GT(face.dot(flat.normals[flat.indices[t]]), 0.9999f);
  }
  // A sphere keeps one smooth normal per position.
  const TriangleMesh sphere = MakeEllipsoid(Eigen::Vector3f::Constant(0.02f), 24, 12);
  const TriangleMesh smooth = WithCreaseNormals(sphere, 60.0f);
  EXPECT_EQ(smooth.positions.size(), sphere.positions.size());
  for (size_t i = 0; i < smooth.positions.size(); ++i) {
    EXPECT_GT(smooth.normals[i].dot(smooth.positions[i].normalized()), 0.98f);
  }
}

TEST(MeshOps, TopologyFindsHolesAndFlippedFaces) {
  TriangleMesh box = MakeBox(Eigen::Vector3f(0.01f, 0.01f, 0.01f));
  TriangleMesh holed = box;
  holed.indices.resize(holed.indices.size() - 3);
  EXPECT_EQ(AnalyzeTopology(holed).boundary_edges, 3u);
  TriangleMesh flipped = box;
  std::swap(flipped.indices[1], flipped.indices[2]);
  EXPECT_GT(AnalyzeTopology(flipped).misoriented_edges, 0u);
  TriangleMesh doubled = box;
  AppendMesh(doubled, box);  // the same shell twice: every edge used four times
  EXPECT_EQ(AnalyzeTopology(doubled).non_manifold_edges, AnalyzeTopology(box).edges);
  TriangleMesh inside_out = box;
  for (size_t t = 0; t < inside_out.indices.size(); t += 3)
    std::swap(inside_out.indices[t + 1], inside_out.indices[t + 2]);
  EXPECT_TRUE(AnalyzeTopology(inside_out).closed());
  EXPECT_LT(AnalyzeTopology(inside_out).signed_volume, 0.0);
}

}  // namespace
}  // namespace eta::sim
