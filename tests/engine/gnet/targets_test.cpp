#include "engine/gnet/targets.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/gnet/processing.hpp"
#include "tests/engine/gnet/test_support.hpp"

namespace eta {
namespace {

bool Contains(const std::vector<cv::Point>& pixels, cv::Point p) {
  return std::find(pixels.begin(), pixels.end(), p) != pixels.end();
}

TEST(PolygonPixels, PixelCentreCrossingRuleLikeSkimage) {
  // Corners on pixel centres: the crossing rule keeps the top/left edges and drops bottom/right.
  const auto pixels = PolygonPixels({{0, 0}, {3, 0}, {3, 2}, {0, 2}}, cv::Size(10, 10));
  EXPECT_EQ(pixels.size(), 6u);
  EXPECT_TRUE(Contains(pixels, {0, 0}));
  EXPECT_TRUE(Contains(pixels, {2, 1}));
  EXPECT_FALSE(Contains(pixels, {3, 1}));
  EXPECT_FALSE(Contains(pixels, {0, 2}));
  const auto inner =
      PolygonPixels({{0.5, 0.5}, {2.5, 0.5}, {2.5, 2.5}, {0.5, 2.5}}, cv::Size(10, 10));
  EXPECT_EQ(inner.size(), 4u);
  // Clipped to the image.
  const auto clipped = PolygonPixels({{-5, -5}, {4.5, -5}, {4.5, 1.5}, {-5, 1.5}}, cv::Size(3, 3));
  EXPECT_EQ(clipped.size(), 6u);  // columns 0..2, rows 0..1
}

TEST(Targets, CompactRectangleIsTheCentralThird) {
  const GraspRectangle r = ToRectangle({100, 80, 60, 0.4, 1, 24});
  const GraspRectangle compact = CompactRectangle(r);
  EXPECT_NEAR(compact.length(), 20.0, 1e-9);
  EXPECT_NEAR(compact.jaw(), 24.0, 1e-9);
  EXPECT_NEAR((compact.centre() - r.centre()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(GraspAngleDistance(compact.angle(), r.angle()), 0.0, 1e-12);
}

TEST(Targets, DrawsQualityAngleWidthOverTheCompactPolygon) {
  const double angle = 0.3;
  const GraspRectangle r = ToRectangle({150, 150, 90, angle, 1, 30});
  const TargetMaps maps = DrawTargetMaps({r}, cv::Size(300, 300));
  EXPECT_EQ(maps.quality.at<float>(150, 150), 1.0f);
  EXPECT_NEAR(maps.cos2.at<float>(150, 150), std::cos(2 * angle), 1e-6);
  EXPECT_NEAR(maps.sin2.at<float>(150, 150), std::sin(2 * angle), 1e-6);
  EXPECT_NEAR(maps.width.at<float>(150, 150), 90.0 / 150.0, 1e-6);
  // Background: no grasp, angle 0 -> cos 1, sin 0.
  EXPECT_EQ(maps.quality.at<float>(10, 10), 0.0f);
  EXPECT_EQ(maps.cos2.at<float>(10, 10), 1.0f);
  EXPECT_EQ(maps.sin2.at<float>(10, 10), 0.0f);
  // Along the closing axis only the central third (15 px each side) is drawn.
  const double ux = std::cos(angle), uy = -std::sin(angle);
  EXPECT_EQ(maps.quality.at<float>(cvRound(150 + 10 * uy), cvRound(150 + 10 * ux)), 1.0f);
  EXPECT_EQ(maps.quality.at<float>(cvRound(150 + 25 * uy), cvRound(150 + 25 * ux)), 0.0f);
  const double area = cv::sum(maps.quality)[0];
  EXPECT_NEAR(area, 30.0 * 30.0, 60.0);
  // Width clipped at 150 px.
  const TargetMaps wide =
      DrawTargetMaps({ToRectangle({150, 150, 240, 0, 1, 30})}, cv::Size(300, 300));
  EXPECT_EQ(wide.width.at<float>(150, 150), 1.0f);
}

DatasetSample SyntheticCornell(cv::Point object, double angle) {
  DatasetSample sample;
  sample.name = "synthetic";
  sample.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.0));
  // An elongated object (0.1 m above the table) under the grasp.
  const GraspRectangle r = ToRectangle({double(object.x), double(object.y), 50, angle, 1, 20});
  const GraspRectangle body = ToRectangle({double(object.x), double(object.y), 30, angle, 1, 60});
  std::vector<cv::Point> polygon;
  for (const auto& c : body.corners) polygon.emplace_back(cvRound(c.x()), cvRound(c.y()));
  cv::fillConvexPoly(sample.depth, polygon, cv::Scalar(0.9));
  sample.rectangles = {r};
  sample.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(10, 20, 30));
  return sample;
}

TEST(Samples, AugmentationKeepsLabelsOnTheObject) {
  const DatasetSample sample = SyntheticCornell({300, 200}, 0.5);
  for (int turns = 0; turns < 4; ++turns) {
    for (double zoom : {1.0, 0.7, 0.5}) {
      const GnetSample s = MakeGnetSample(sample, DatasetLayout::kCornell, 1, {turns, zoom});
      ASSERT_EQ(s.input.size(), 1u);
      ASSERT_EQ(s.rectangles.size(), 1u);
      const Eigen::Vector2d c = s.rectangles[0].centre();
      const cv::Point pixel(cvRound(c.x()), cvRound(c.y()));
      // The object is nearer than the table: below the crop mean after normalisation.
      EXPECT_LT(s.input[0].at<float>(pixel), -0.01f) << turns << " " << zoom;
      EXPECT_EQ(s.targets.quality.at<float>(pixel), 1.0f);
      // Length scales with the zoom, angle turns with the image (counter-clockwise).
      EXPECT_NEAR(s.rectangles[0].length(),
                  50.0 / (1.0 - 2.0 * static_cast<int>(300 * (1 - zoom)) / 2 / 300.0), 0.5);
      EXPECT_NEAR(GraspAngleDistance(s.rectangles[0].angle(), 0.5 + turns * std::numbers::pi / 2),
                  0.0, 1e-6);
      // The object's long axis (across the grasp) matches the drawn rectangle's jaw direction.
      const Eigen::Vector2d across =
          (s.rectangles[0].corners[2] - s.rectangles[0].corners[1]).normalized();
      const Eigen::Vector2d probe = c + across * 20.0 * (1.0 / zoom) * 0.5;
      EXPECT_LT(s.input[0].at<float>(cvRound(probe.y()), cvRound(probe.x())), -0.01f);
    }
  }
}

TEST(Samples, CornellWindowIsCentredAndClamped) {
  EXPECT_EQ(SampleWindow(SyntheticCornell({300, 200}, 0), DatasetLayout::kCornell),
            cv::Rect(150, 50, 300, 300));
  EXPECT_EQ(SampleWindow(SyntheticCornell({620, 20}, 0), DatasetLayout::kCornell),
            cv::Rect(340, 0, 300, 300));
  const GnetSample s =
      MakeGnetSample(SyntheticCornell({620, 100}, 0.0), DatasetLayout::kCornell, 4, {});
  EXPECT_EQ(s.input.size(), 4u);
  EXPECT_NEAR(s.rectangles[0].centre().x(), 280.0, 1e-9);
}

TEST(Samples, JacquardImageIsResizedWhole) {
  DatasetSample sample;
  sample.depth = cv::Mat(1024, 1024, CV_32FC1, cv::Scalar(1.0));
  sample.rectangles = {ToRectangle({512, 256, 102.4, 0.0, 1, 51.2})};
  const GnetSample s = MakeGnetSample(sample, DatasetLayout::kJacquard, 1, {});
  const double scale = 300.0 / 1024.0;
  EXPECT_NEAR(s.rectangles[0].length(), 102.4 * scale, 1e-9);
  EXPECT_NEAR(s.rectangles[0].centre().x(), (512 + 0.5) * scale - 0.5, 1e-9);
  EXPECT_NEAR(s.rectangles[0].centre().y(), (256 + 0.5) * scale - 0.5, 1e-9);
  test::ExpectError([&] { MakeGnetSample(sample, DatasetLayout::kJacquard, 4, {}); },
                    ErrorKind::kInvalid, {"RGB"});
  test::ExpectError(
      [&] {
        MakeGnetSample(sample, DatasetLayout::kJacquard, 1, {4, 1.0});
      },
      ErrorKind::kInvalid, {"quarter"});
}

}  // namespace
}  // namespace eta
