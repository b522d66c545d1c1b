#include "engine/geometry/camera.hpp"

#include <gtest/gtest.h>

#include <random>

namespace eta {
namespace {

TEST(Camera, ProjectDeprojectRoundTripInCameraFrame) {
  const Intrinsics k = Intrinsics::D435();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479), z(0.1, 3.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d pixel(u(rng), v(rng));
    const double depth = z(rng);
    const Eigen::Vector3d p = DeprojectCamera(k, pixel, depth);
    EXPECT_NEAR(p.z(), depth, 1e-12);
    const auto back = ProjectCamera(k, p);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR((*back - pixel).norm(), 0.0, 1e-9);
  }
}

TEST(Camera, ProjectDeprojectRoundTripThroughPose) {
  const Intrinsics k = Intrinsics::D435();
  const CameraPose pose =
      CameraPose::LookAt({0.4, -0.3, 0.6}, {0.0, 0.0, 0.0}, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d target(0.0, 0.0, 0.0);
  const auto pixel = ProjectWorld(k, pose, target);
  ASSERT_TRUE(pixel.has_value());
  // The look-at target projects onto the principal point.
  EXPECT_NEAR(pixel->x(), k.cx, 1e-9);
  EXPECT_NEAR(pixel->y(), k.cy, 1e-9);
  const double depth = (target - pose.position()).norm();
  EXPECT_NEAR((DeprojectWorld(k, pose, *pixel, depth) - target).norm(), 0.0, 1e-9);
}

TEST(Camera, PointBehindCameraDoesNotProject) {
  EXPECT_FALSE(ProjectCamera(Intrinsics::D435(), {0.1, 0.1, -0.5}).has_value());
  EXPECT_FALSE(ProjectCamera(Intrinsics::D435(), {0.1, 0.1, 0.0}).has_value());
}

TEST(Camera, LookAtKeepsUpUpInImage) {
  const Intrinsics k = Intrinsics::D435();
  const CameraPose pose = CameraPose::LookAt({1.0, 0.0, 0.3}, {0.0, 0.0, 0.3});
  const auto above = ProjectWorld(k, pose, {0.0, 0.0, 0.5});
  ASSERT_TRUE(above.has_value());
  EXPECT_LT(above->y(), k.cy);  // higher in the world = smaller row
}

TEST(Camera, LookStraightDownIsWellDefined) {
  const CameraPose pose = CameraPose::LookAt({0.0, 0.0, 1.0}, {0.0, 0.0, 0.0});
  EXPECT_NEAR(pose.optical_axis().z(), -1.0, 1e-12);
  EXPECT_NEAR(pose.camera_to_world.linear().determinant(), 1.0, 1e-12);
}

TEST(Camera, OpenGlProjectionMatchesPinhole) {
  const Intrinsics k{640, 480, 600.0, 610.0, 317.0, 243.0};
  const double n = 0.05, f = 4.0;
  const Eigen::Matrix4d p = OpenGlProjection(k, n, f).cast<double>();
  const Eigen::Vector3d cam(0.07, -0.04, 0.9);  // CV frame
  const Eigen::Vector4d gl(cam.x(), -cam.y(), -cam.z(), 1.0);
  const Eigen::Vector4d clip = p * gl;
  const double x_ndc = clip.x() / clip.w(), y_ndc = clip.y() / clip.w(), z_ndc = clip.z() / clip.w();
  const double col = (x_ndc + 1.0) * 0.5 * k.width - 0.5;
  const double gl_row = (y_ndc + 1.0) * 0.5 * k.height - 0.5;
  const Eigen::Vector2d expected = *ProjectCamera(k, cam);
  EXPECT_NEAR(col, expected.x(), 1e-4);
  EXPECT_NEAR(k.height - 1 - gl_row, expected.y(), 1e-4);
  EXPECT_NEAR(LinearizeDepth((z_ndc + 1.0) * 0.5, n, f), cam.z(), 1e-5);
}

TEST(Camera, ScaledIntrinsicsKeepTheImageEdges) {
  const Intrinsics k = Intrinsics::D435().Scaled(0.5);
  EXPECT_EQ(k.width, 320);
  EXPECT_EQ(k.height, 240);
  EXPECT_DOUBLE_EQ(k.fx, 307.5);
  EXPECT_DOUBLE_EQ(k.cx, 159.75);
}

}  // namespace
}  // namespace eta
