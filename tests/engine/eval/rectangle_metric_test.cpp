#include "engine/eval/rectangle_metric.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace eta {
namespace {

constexpr double kPi = std::numbers::pi;

GraspRectangle Box(double x0, double y0, double x1, double y1) {
  GraspRectangle r;
  r.corners = {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, y1),
               Eigen::Vector2d(x0, y1)};
  return r;
}

TEST(RectangleIoU, IdenticalDisjointAndHalfShifted) {
  const GraspRectangle a = Box(0, 0, 10, 10);
  EXPECT_NEAR(RectangleIoU(a, a), 1.0, 1e-12);
  EXPECT_NEAR(RectangleIoU(a, Box(20, 0, 30, 10)), 0.0, 1e-12);
  EXPECT_NEAR(RectangleIoU(a, Box(5, 0, 15, 10)), 50.0 / 150.0, 1e-12);
  // Touching along an edge: zero intersection area.
  EXPECT_NEAR(RectangleIoU(a, Box(10, 0, 20, 10)), 0.0, 1e-12);
  // Contained.
  EXPECT_NEAR(RectangleIoU(a, Box(2, 2, 7, 7)), 25.0 / 100.0, 1e-12);
}

TEST(RectangleIoU, IndependentOfCornerOrderAndOrientation) {
  const GraspRectangle a = ToRectangle({50, 50, 40, 0.3, 1, 15});
  const GraspRectangle b = ToRectangle({55, 48, 30, -0.2, 1, 20});
  GraspRectangle reversed;
  for (int k = 0; k < 4; ++k) reversed.corners[k] = b.corners[3 - k];
  EXPECT_NEAR(RectangleIoU(a, b), RectangleIoU(a, reversed), 1e-12);
  EXPECT_NEAR(RectangleIoU(a, b), RectangleIoU(b, a), 1e-12);
}

TEST(RectangleIoU, RotatedSquareKnownValue) {
  // A unit-area square and the same square rotated 45 degrees about its centre: the intersection
  // is a regular octagon of area 2 (sqrt 2 - 1) for side 1.
  const GraspRectangle a = ToRectangle({0, 0, 1, 0.0, 1, 1});
  const GraspRectangle b = ToRectangle({0, 0, 1, kPi / 4, 1, 1});
  const double octagon = 2.0 * (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(RectangleIoU(a, b), octagon / (2.0 - octagon), 1e-12);
}

TEST(RectangleIoU, AgreesWithRasterisationOnRandomCases) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> centre(100, 140), angle(-kPi / 2, kPi / 2),
      length(20, 120), jaw(10, 60);
  int overlapping = 0;
  for (int i = 0; i < 60; ++i) {
    const GraspRectangle a =
        ToRectangle({centre(rng), centre(rng), length(rng), angle(rng), 1, jaw(rng)});
    const GraspRectangle b =
        ToRectangle({centre(rng), centre(rng), length(rng), angle(rng), 1, jaw(rng)});
    const double exact = RectangleIoU(a, b);
    const double raster = RasterRectangleIoU(a, b, 4);
    EXPECT_NEAR(exact, raster, 0.01) << "case " << i;
    overlapping += exact > 0.05;
  }
  EXPECT_GT(overlapping, 30);  // the cases exercise real overlaps, not only disjoint pairs
}

TEST(RectangleIoU, DegenerateRectanglesGiveZeroNotNaN) {
  const GraspRectangle a = Box(0, 0, 10, 10);
  const GraspRectangle line = Box(0, 5, 10, 5);  // zero jaw: zero area
  GraspRectangle point;
  point.corners.fill(Eigen::Vector2d(5, 5));
  EXPECT_EQ(RectangleIoU(a, line), 0.0);
  EXPECT_EQ(RectangleIoU(line, a), 0.0);
  EXPECT_EQ(RectangleIoU(line, line), 0.0);
  EXPECT_EQ(RectangleIoU(point, point), 0.0);
  EXPECT_EQ(RasterRectangleIoU(line, line, 4), 0.0);
  GraspRectangle broken = a;
  broken.corners[2] = Eigen::Vector2d(std::nan(""), 1);
  EXPECT_EQ(RectangleIoU(a, broken), 0.0);
  EXPECT_FALSE(MatchGrasp(a, {line, point}).correct);
  EXPECT_FALSE(MatchGrasp(line, {a}).correct);
}

TEST(GraspMatch, AngleWrapsAtPlusMinusNinetyDegrees) {
  const double deg = kPi / 180.0;
  // 89 and -89 degrees are 2 degrees apart on the pi-periodic circle.
  const GraspRectangle truth = ToRectangle({100, 100, 60, -89 * deg, 1, 30});
  const GraspRectangle prediction = ToRectangle({100, 100, 60, 89 * deg, 1, 30});
  const GraspMatch match = MatchGrasp(prediction, {truth});
  EXPECT_TRUE(match.correct);
  EXPECT_NEAR(match.best_angle_difference, 2 * deg, 1e-9);
  EXPECT_GT(match.best_iou, 0.8);
  // Exactly pi/2 and -pi/2 are the same grasp.
  EXPECT_TRUE(MatchGrasp(ToRectangle({100, 100, 60, kPi / 2, 1, 30}),
                         {ToRectangle({100, 100, 60, -kPi / 2, 1, 30})})
                  .correct);
}

TEST(GraspMatch, ThresholdsAreStrict) {
  const double deg = kPi / 180.0;
  const GraspRectangle truth = ToRectangle({100, 100, 60, 0.0, 1, 30});
  EXPECT_TRUE(MatchGrasp(ToRectangle({100, 100, 60, 29.9 * deg, 1, 30}), {truth}).correct);
  // 30 degrees off: rejected on angle even though the overlap is large.
  EXPECT_FALSE(MatchGrasp(ToRectangle({100, 100, 60, 30.001 * deg, 1, 30}), {truth}).correct);
  // IoU exactly 0.25 is not above 0.25: [0,5]x[0,1] vs [3,8]x[0,1] -> 2 / 8.
  EXPECT_NEAR(RectangleIoU(Box(0, 0, 5, 1), Box(3, 0, 8, 1)), 0.25, 1e-15);
  EXPECT_FALSE(MatchGrasp(Box(0, 0, 5, 1), {Box(3, 0, 8, 1)}).correct);
  EXPECT_TRUE(MatchGrasp(Box(0, 0, 5, 1), {Box(2.9, 0, 7.9, 1)}).correct);
}

TEST(GraspMatch, PicksAnyMatchingRectangleAndTopN) {
  const GraspRectangle far_away = ToRectangle({400, 400, 60, 0.0, 1, 30});
  const GraspRectangle wrong_angle = ToRectangle({100, 100, 60, 1.2, 1, 30});
  const GraspRectangle good = ToRectangle({104, 98, 50, 0.1, 1, 25});
  const ImageGrasp prediction{100, 100, 60, 0.0, 0.9, 30};
  const GraspMatch match = MatchGrasp(prediction, {far_away, wrong_angle, good});
  EXPECT_TRUE(match.correct);
  EXPECT_EQ(match.matched_index, 2);
  EXPECT_FALSE(AnyGraspCorrect({}, {good}));
  EXPECT_TRUE(AnyGraspCorrect({{300, 300, 60, 0, 0.9, 0}, prediction}, {good}));
  EXPECT_FALSE(AnyGraspCorrect({{300, 300, 60, 0, 0.9, 0}}, {good}));
}

}  // namespace
}  // namespace eta
