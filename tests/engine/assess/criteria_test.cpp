// Each criterion on hand-built masks and rectangles, with values computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/assess/assessor.hpp"

namespace eta {
namespace {

constexpr double kPi = std::numbers::pi;

cv::Mat BarMask() {  // a vertical bar: x 314..325, y 200..279
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  mask(cv::Rect(314, 200, 12, 80)).setTo(255);
  return mask;
}

TEST(Criteria, WidthRange) {
  EmbodiedParameters p;  // 2F-85: [0.0085, 0.02125] m
  p.width_rule = WidthRule::kOpening;
  EXPECT_EQ(CheckWidth(0.015, p).verdict, Verdict::kPass);
  EXPECT_DOUBLE_EQ(CheckWidth(0.015, p).value, 0.015);
  EXPECT_EQ(CheckWidth(0.0084, p).verdict, Verdict::kFail);
  EXPECT_EQ(CheckWidth(0.0214, p).verdict, Verdict::kFail);
  EXPECT_NE(CheckWidth(0.0214, p).detail.find("W_max/4"), std::string::npos);
  EXPECT_EQ(CheckWidth(std::nan(""), p).verdict, Verdict::kFail);
  EmbodiedParameters wide = p;
  wide.gripper_max_opening_m = 0.140;  // 2F-140: [0.014, 0.035] m
  EXPECT_EQ(CheckWidth(0.0214, wide).verdict, Verdict::kPass);
  EXPECT_EQ(CheckWidth(0.012, wide).verdict, Verdict::kFail);
}

TEST(Criteria, GgcnnWidthRuleBoundsHalfTheOpening) {
  const EmbodiedParameters p;  // ggcnn: opening in [0.017, 0.0425] m
  EXPECT_EQ(CheckWidth(0.016, p).verdict, Verdict::kFail);
  EXPECT_EQ(CheckWidth(0.018, p).verdict, Verdict::kPass);
  EXPECT_DOUBLE_EQ(CheckWidth(0.018, p).value, 0.009);
  EXPECT_EQ(CheckWidth(0.042, p).verdict, Verdict::kPass);
  EXPECT_EQ(CheckWidth(0.043, p).verdict, Verdict::kFail);
  EmbodiedParameters gripper;
  gripper.width_rule = WidthRule::kGripper;  // [0.005, 0.085] m
  EXPECT_EQ(CheckWidth(0.004, gripper).verdict, Verdict::kFail);
  EXPECT_EQ(CheckWidth(0.080, gripper).verdict, Verdict::kPass);
  EXPECT_EQ(CheckWidth(0.090, gripper).verdict, Verdict::kFail);
}

TEST(Criteria, DepthRange) {
  const EmbodiedParameters p;  // [0.2, 1.5] m
  EXPECT_EQ(CheckDepth(0.45, p).verdict, Verdict::kPass);
  EXPECT_EQ(CheckDepth(0.15, p).verdict, Verdict::kFail);
  EXPECT_EQ(CheckDepth(1.6, p).verdict, Verdict::kFail);
  EXPECT_DOUBLE_EQ(CheckDepth(1.6, p).value, 1.6);
  const Criterion missing = CheckDepth(std::nan(""), p);
  EXPECT_EQ(missing.verdict, Verdict::kFail);
  EXPECT_TRUE(std::isnan(missing.value));
  EXPECT_EQ(missing.detail, "no depth reading at centre");
  EXPECT_EQ(CheckDepth(0.0, p).verdict, Verdict::kFail);
}

TEST(Criteria, DepthAtPixelHandlesHolesAndWindows) {
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0.5f));
  depth.at<float>(240, 320) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(241, 320) = 0.7f;
  EXPECT_TRUE(std::isnan(DepthAtPixel(depth, {320, 240}, 0)));
  EXPECT_TRUE(std::isnan(DepthAtPixel(depth, {320.3, 240.4}, 0))) << "rounds to (320, 240)";
  EXPECT_FLOAT_EQ(static_cast<float>(DepthAtPixel(depth, {320, 240}, 1)), 0.5f);  // median
  EXPECT_FLOAT_EQ(static_cast<float>(DepthAtPixel(depth, {320, 241}, 0)), 0.7f);
  EXPECT_TRUE(std::isnan(DepthAtPixel(depth, {-5, 240}, 2)));
  EXPECT_TRUE(std::isnan(DepthAtPixel(depth, {NAN, 240}, 2)));
  cv::Mat holes(10, 10, CV_32FC1, cv::Scalar(0.0f));
  EXPECT_TRUE(std::isnan(DepthAtPixel(holes, {5, 5}, 3)));
}

TEST(Criteria, CentreOnOrOffTheMask) {
  const cv::Mat mask = BarMask();
  EXPECT_EQ(CheckCentreOnMask(mask, {320, 240}).verdict, Verdict::kPass);
  EXPECT_EQ(CheckCentreOnMask(mask, {325.4, 240}).verdict, Verdict::kPass);  // rounds to 325
  EXPECT_EQ(CheckCentreOnMask(mask, {325.6, 240}).verdict, Verdict::kFail);
  EXPECT_EQ(CheckCentreOnMask(mask, {400, 240}).detail, "centre off the object mask");
  EXPECT_EQ(CheckCentreOnMask(mask, {700, 240}).detail, "centre outside the image");
  const Criterion empty = CheckCentreOnMask(cv::Mat::zeros(480, 640, CV_8UC1), {320, 240});
  EXPECT_EQ(empty.verdict, Verdict::kFail);
  EXPECT_EQ(empty.detail, "empty mask");
}

TEST(Criteria, CornersInsideOrOutsideTheHull) {
  const ObjectHull hull = ComputeObjectHull(BarMask());  // hull x 314..325, y 200..279
  // Closing across the bar (angle 0), opening 20 px: finger ends at x 310 and 330 -> outside.
  double inside = 0;
  const Criterion across = CheckCornersOffHull(hull, ToRectangle({320, 240, 20, 0, 1, 0}), &inside);
  EXPECT_EQ(across.verdict, Verdict::kPass);
  EXPECT_EQ(across.value, 0.0);
  EXPECT_NEAR(inside, -4.0, 1e-6);  // the nearest corner is 4 px outside (x 310 vs 314)
  // Along the bar (angle pi/2): every corner lands on the object.
  const Criterion along = CheckCornersOffHull(hull, ToRectangle({320, 240, 20, kPi / 2, 1, 0}));
  EXPECT_EQ(along.verdict, Verdict::kFail);
  EXPECT_EQ(along.value, 4.0);
  // Too narrow an opening across the bar: 10 px puts the finger ends at x 315 / 325, inside.
  const Criterion narrow = CheckCornersOffHull(hull, ToRectangle({320, 240, 10, 0, 1, 0}));
  EXPECT_EQ(narrow.verdict, Verdict::kFail);
  EXPECT_EQ(narrow.value, 4.0);
  // Near the bar's end only two corners are on it.
  const Criterion end = CheckCornersOffHull(hull, ToRectangle({320, 279, 10, 0, 1, 0}));
  EXPECT_EQ(end.value, 2.0);
  // An empty mask has no hull.
  const Criterion none = CheckCornersOffHull(ObjectHull{}, ToRectangle({320, 240, 20, 0, 1, 0}));
  EXPECT_EQ(none.verdict, Verdict::kFail);
  EXPECT_EQ(none.detail, "empty mask");
}

TEST(Criteria, ScoreByHand) {
  ObjectHull hull;
  hull.polygon = {{0, 0}, {200, 0}, {200, 200}, {0, 200}};
  hull.centroid = {100, 100};
  const QualitySettings q;
  // d = 30 px -> 90 / 30 = 3; w = 61 px -> 122 / 61 = 2; S = 5.
  const ScoreTerms t = ComputeScore({130, 100}, hull, 61.0, q);
  ASSERT_TRUE(t.valid);
  EXPECT_DOUBLE_EQ(t.centroid_distance_px, 30.0);
  EXPECT_DOUBLE_EQ(t.centre_term, 3.0);
  EXPECT_DOUBLE_EQ(t.width_term, 2.0);
  EXPECT_DOUBLE_EQ(t.score, 5.0);
  EXPECT_FALSE(t.centre_capped);
  // d = 50 (a 3-4-5 triangle), w = 40: 1.8 + 3.05 = 4.85.
  EXPECT_DOUBLE_EQ(ComputeScore({130, 140}, hull, 40.0, q).score, 90.0 / 50.0 + 122.0 / 40.0);
}

TEST(Criteria, DivisionGuards) {
  ObjectHull hull;
  hull.polygon = {{0, 0}, {200, 0}, {200, 200}, {0, 200}};
  hull.centroid = {100, 100};
  const QualitySettings q;
  // Exactly on the centroid: the distance is clamped to 1 px, the term to lambda1 = 90.
  const ScoreTerms on = ComputeScore({100, 100}, hull, 61.0, q);
  ASSERT_TRUE(on.valid);
  EXPECT_TRUE(on.centre_capped);
  EXPECT_DOUBLE_EQ(on.centroid_distance_px, 0.0);
  EXPECT_DOUBLE_EQ(on.centre_term, 90.0);
  EXPECT_DOUBLE_EQ(on.score, 92.0);
  EXPECT_DOUBLE_EQ(ComputeScore({100.5, 100}, hull, 61.0, q).centre_term, 90.0);
  // Bad widths are rejected with a reason, never scored.
  for (double w : {0.0, -12.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const ScoreTerms bad = ComputeScore({130, 100}, hull, w, q);
    EXPECT_FALSE(bad.valid) << w;
    EXPECT_TRUE(std::isnan(bad.score));
    EXPECT_NE(bad.reason.find("width"), std::string::npos) << bad.reason;
  }
  EXPECT_FALSE(ComputeScore({130, 100}, hull, 0.5, q).valid);  // below min_width_px
  EXPECT_EQ(ComputeScore({130, 100}, ObjectHull{}, 61.0, q).reason, "empty mask");
  EXPECT_FALSE(ComputeScore({NAN, 100}, hull, 61.0, q).valid);
}

}  // namespace
}  // namespace eta
