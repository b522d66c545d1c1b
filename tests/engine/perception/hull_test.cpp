#include "engine/perception/hull.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"

namespace eta {
namespace {

TEST(ObjectHull, RectangleMaskHasFourCornersAndItsCentre) {
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  mask(cv::Rect(100, 50, 41, 21)).setTo(255);  // pixels x 100..140, y 50..70
  const ObjectHull hull = ComputeObjectHull(mask);
  ASSERT_FALSE(hull.empty());
  EXPECT_EQ(hull.polygon.size(), 4u);
  EXPECT_NEAR(hull.centroid.x(), 120.0, 1e-9);
  EXPECT_NEAR(hull.centroid.y(), 60.0, 1e-9);
  EXPECT_NEAR(hull.hull_area_px, 40.0 * 20.0, 1e-9);  // through the boundary pixel centres
  EXPECT_EQ(hull.mask_area_px, 41.0 * 21.0);
  EXPECT_EQ(hull.components, 1);
  EXPECT_FALSE(hull.degenerate);
  EXPECT_GT(SignedDistanceToHull(hull, {120, 60}), 9.9);  // 10 px from the nearest edge
  EXPECT_NEAR(SignedDistanceToHull(hull, {150, 60}), -10.0, 1e-6);
  EXPECT_NEAR(SignedDistanceToHull(hull, {140, 60}), 0.0, 1e-6);
  EXPECT_TRUE(InsideHull(hull, {140, 60}));  // on the edge counts as inside
  EXPECT_FALSE(InsideHull(hull, {141, 60}));
  EXPECT_TRUE(InsideHull(hull, {141, 60}, 1.0));
}

TEST(ObjectHull, CentroidIsTheHullsNotThePixels) {
  // An L shape: the hull (a triangle-ish polygon) has a different centroid from the pixels.
  cv::Mat mask = cv::Mat::zeros(200, 200, CV_8UC1);
  mask(cv::Rect(20, 20, 10, 100)).setTo(255);
  mask(cv::Rect(20, 110, 100, 10)).setTo(255);
  const ObjectHull hull = ComputeObjectHull(mask);
  const cv::Moments pixels = cv::moments(mask, true);
  const cv::Moments polygon = cv::moments(hull.polygon);
  EXPECT_NEAR(hull.centroid.x(), polygon.m10 / polygon.m00, 1e-9);
  EXPECT_GT(std::abs(hull.centroid.x() - pixels.m10 / pixels.m00), 5.0);
}

TEST(ObjectHull, LargestComponentOrAllPoints) {
  cv::Mat mask = cv::Mat::zeros(200, 300, CV_8UC1);
  mask(cv::Rect(10, 10, 30, 30)).setTo(255);    // big
  mask(cv::Rect(250, 150, 10, 10)).setTo(255);  // small, far away
  const ObjectHull largest = ComputeObjectHull(mask, HullSource::kLargestComponent);
  EXPECT_EQ(largest.components, 2);
  EXPECT_EQ(largest.mask_area_px, 900.0);
  EXPECT_NEAR(largest.centroid.x(), 24.5, 1e-9);
  EXPECT_FALSE(InsideHull(largest, {255, 155}));
  const ObjectHull all = ComputeObjectHull(mask, HullSource::kAllPoints);
  EXPECT_EQ(all.mask_area_px, 1000.0);
  EXPECT_TRUE(InsideHull(all, {255, 155}));
  EXPECT_TRUE(InsideHull(all, {150, 90}));  // between the two blobs
}

TEST(ObjectHull, EmptyAndDegenerateMasks) {
  const ObjectHull none = ComputeObjectHull(cv::Mat::zeros(48, 64, CV_8UC1));
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(none.components, 0);
  EXPECT_FALSE(InsideHull(none, {10, 10}));
  EXPECT_TRUE(std::isinf(SignedDistanceToHull(none, {10, 10})));

  cv::Mat dot = cv::Mat::zeros(48, 64, CV_8UC1);
  dot.at<uint8_t>(20, 30) = 255;
  const ObjectHull point = ComputeObjectHull(dot);
  ASSERT_FALSE(point.empty());
  EXPECT_TRUE(point.degenerate);
  EXPECT_NEAR(point.centroid.x(), 30.0, 1e-12);
  EXPECT_NEAR(point.centroid.y(), 20.0, 1e-12);
  EXPECT_TRUE(InsideHull(point, {30, 20}));
  EXPECT_NEAR(SignedDistanceToHull(point, {33, 24}), -5.0, 1e-9);

  cv::Mat line = cv::Mat::zeros(48, 64, CV_8UC1);
  line(cv::Rect(10, 5, 30, 1)).setTo(255);
  const ObjectHull segment = ComputeObjectHull(line);
  EXPECT_TRUE(segment.degenerate);
  EXPECT_NEAR(segment.centroid.x(), 24.5, 1e-9);
  EXPECT_NEAR(segment.centroid.y(), 5.0, 1e-9);
}

TEST(ObjectHull, RejectsWrongMaskTypes) {
  EXPECT_THROW(ComputeObjectHull(cv::Mat()), Error);
  EXPECT_THROW(ComputeObjectHull(cv::Mat::zeros(10, 10, CV_32FC1)), Error);
  EXPECT_THROW(ComputeObjectHull(cv::Mat::zeros(10, 10, CV_8UC3)), Error);
}

TEST(OnMask, RoundsToTheNearestPixelAndRejectsOutside) {
  cv::Mat mask = cv::Mat::zeros(10, 10, CV_8UC1);
  mask.at<uint8_t>(4, 6) = 255;  // row 4, column 6
  EXPECT_TRUE(OnMask(mask, {6, 4}));
  EXPECT_TRUE(OnMask(mask, {6.4, 3.6}));
  EXPECT_FALSE(OnMask(mask, {6.6, 4}));
  EXPECT_FALSE(OnMask(mask, {-3, 4}));
  EXPECT_FALSE(OnMask(mask, {6, 1e300}));
  EXPECT_FALSE(OnMask(mask, {NAN, 4}));
  EXPECT_EQ(NearestPixel({10, 10}, {-0.5, 9.49}), cv::Point(0, 9));
  EXPECT_FALSE(NearestPixel({10, 10}, {9.5, 0}).has_value());
}

}  // namespace
}  // namespace eta
