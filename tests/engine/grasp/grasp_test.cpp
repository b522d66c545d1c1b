#include "engine/grasp/grasp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace eta {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Grasp, RectangleRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(0, 300), angle(-kPi / 2, kPi / 2), width(2, 150);
  for (int i = 0; i < 500; ++i) {
    ImageGrasp g{pos(rng), pos(rng), width(rng), angle(rng), 0.5, 0.0};
    const ImageGrasp back = FromRectangle(ToRectangle(g), 0.5);
    EXPECT_NEAR(back.x, g.x, 1e-9);
    EXPECT_NEAR(back.y, g.y, 1e-9);
    EXPECT_NEAR(back.width, g.width, 1e-9);
    EXPECT_NEAR(back.jaw, g.width / 2, 1e-9);
    EXPECT_NEAR(GraspAngleDistance(back.angle, g.angle), 0.0, 1e-9);
  }
}

TEST(Grasp, ZeroAngleRectangleIsAxisAligned) {
  const GraspRectangle r = ToRectangle({100, 50, 40, 0.0, 1.0, 10});
  EXPECT_NEAR(r.corners[0].x(), 80, 1e-12);
  EXPECT_NEAR(r.corners[1].x(), 120, 1e-12);
  EXPECT_NEAR(r.corners[0].y(), 45, 1e-12);
  EXPECT_NEAR(r.corners[2].y(), 55, 1e-12);
}

TEST(Grasp, PositiveAngleTiltsUpInTheImage) {
  // Counter-clockwise as seen: the right finger end is higher (smaller row).
  const GraspRectangle r = ToRectangle({100, 100, 40, kPi / 4, 1.0, 0});
  EXPECT_LT(r.corners[1].y(), r.corners[0].y());
  EXPECT_GT(r.corners[1].x(), r.corners[0].x());
}

TEST(Grasp, AngleWrapIsHalfOpenAndPiPeriodic) {
  EXPECT_NEAR(WrapGraspAngle(kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(WrapGraspAngle(-kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(WrapGraspAngle(kPi), 0.0, 1e-12);
  EXPECT_NEAR(WrapGraspAngle(3 * kPi / 4), -kPi / 4, 1e-12);
  EXPECT_NEAR(GraspAngleDistance(kPi / 2 - 0.01, -kPi / 2 + 0.01), 0.02, 1e-12);
  EXPECT_NEAR(GraspAngleDistance(0.0, kPi / 2), kPi / 2, 1e-12);
}

TEST(Grasp, MetricWidthFollowsDepthOverFocal) {
  const Intrinsics k = Intrinsics::D435();
  const auto g3 = ToCameraGrasp({320, 240, 61.5, 0.0, 0.9, 0}, 0.5, k);
  ASSERT_TRUE(g3.has_value());
  EXPECT_NEAR(g3->metric_width, 0.05, 1e-12);
  EXPECT_NEAR(g3->centre.norm(), 0.5, 1e-12);
  EXPECT_FALSE(ToCameraGrasp({320, 240, 10, 0, 1, 0}, std::nan(""), k).has_value());
  EXPECT_FALSE(ToCameraGrasp({320, 240, 10, 0, 1, 0}, 0.0, k).has_value());
}

}  // namespace
}  // namespace eta
