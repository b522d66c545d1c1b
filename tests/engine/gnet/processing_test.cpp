#include "engine/gnet/processing.hpp"

#include <gtest/gtest.h>
#include <opencv2/photo.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "tests/engine/gnet/test_support.hpp"

namespace eta {
namespace {

using test::ExpectError;

// scipy.ndimage.gaussian_filter(mode='nearest', truncate=4) written out directly: axis 0 then
// axis 1, each a 1-D correlation with clamped indices, in double.
cv::Mat NaiveGaussian(const cv::Mat& image, double sigma) {
  const int radius = static_cast<int>(4.0 * sigma + 0.5);
  std::vector<double> w(2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i)
    sum += w[i + radius] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : w) v /= sum;
  cv::Mat in;
  image.convertTo(in, CV_64F);
  cv::Mat pass1(in.size(), CV_64F), pass2(in.size(), CV_64F);
  for (int r = 0; r < in.rows; ++r) {
    for (int c = 0; c < in.cols; ++c) {
      double acc = 0;
      for (int k = -radius; k <= radius; ++k)
        acc += w[k + radius] * in.at<double>(std::clamp(r + k, 0, in.rows - 1), c);
      pass1.at<double>(r, c) = acc;
    }
  }
  for (int r = 0; r < in.rows; ++r) {
    for (int c = 0; c < in.cols; ++c) {
      double acc = 0;
      for (int k = -radius; k <= radius; ++k)
        acc += w[k + radius] * pass1.at<double>(r, std::clamp(c + k, 0, in.cols - 1));
      pass2.at<double>(r, c) = acc;
    }
  }
  return pass2;
}

TEST(Gaussian, MatchesScipyDefinition) {
  cv::Mat image(37, 53, CV_32FC1);
  cv::randu(image, -1.0, 1.0);
  for (double sigma : {1.0, 2.0, 0.7}) {
    cv::Mat expected;
    NaiveGaussian(image, sigma).convertTo(expected, CV_32F);
    EXPECT_LT(cv::norm(GaussianFilterNearest(image, sigma), expected, cv::NORM_INF), 1e-6) << sigma;
  }
}

TEST(Gaussian, KernelRadiusIsTruncateTimesSigma) {
  cv::Mat impulse = cv::Mat::zeros(41, 41, CV_32FC1);
  impulse.at<float>(20, 20) = 1.0f;
  const cv::Mat out = GaussianFilterNearest(impulse, 2.0);  // radius int(8.5) = 8
  EXPECT_GT(out.at<float>(20, 28), 0.0f);
  EXPECT_EQ(out.at<float>(20, 29), 0.0f);
  EXPECT_NEAR(cv::sum(out)[0], 1.0, 1e-6);
  // 'nearest' border: a constant image stays constant.
  const cv::Mat constant(10, 10, CV_32FC1, cv::Scalar(0.25));
  EXPECT_LT(cv::norm(GaussianFilterNearest(constant, 2.0), constant, cv::NORM_INF), 1e-7);
}

cv::Mat Bumps(const std::vector<std::tuple<int, int, float>>& bumps) {
  cv::Mat image = cv::Mat::zeros(300, 300, CV_32FC1);
  for (const auto& [x, y, height] : bumps) {
    for (int r = 0; r < 300; ++r) {
      for (int c = 0; c < 300; ++c) {
        const double d2 = (r - y) * (r - y) + (c - x) * (c - x);
        image.at<float>(r, c) =
            std::max(image.at<float>(r, c), static_cast<float>(height * std::exp(-d2 / 50.0)));
      }
    }
  }
  return image;
}

TEST(PeakLocalMax, OrdersByValueAndAppliesThresholdBorderAndDistance) {
  const cv::Mat image = Bumps({{100, 100, 0.5f},
                               {200, 150, 0.9f},
                               {60, 250, 0.7f},
                               {10, 150, 0.95f},    // within 20 px of the border: excluded
                               {150, 40, 0.15f},    // below the threshold
                               {212, 150, 0.6f}});  // 12 px from a higher peak: not a local max
  const auto peaks = PeakLocalMax(image, PeakSettings{}, 10);
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_EQ(peaks[0], cv::Point(200, 150));
  EXPECT_EQ(peaks[1], cv::Point(60, 250));
  EXPECT_EQ(peaks[2], cv::Point(100, 100));
  const auto top1 = PeakLocalMax(image, PeakSettings{}, 1);
  ASSERT_EQ(top1.size(), 1u);
  EXPECT_EQ(top1[0], cv::Point(200, 150));
  EXPECT_TRUE(PeakLocalMax(image, PeakSettings{}, 0).empty());
}

TEST(PeakLocalMax, ThresholdIsStrictAndConstantImagesHaveNoPeaks) {
  // 0.25 is exact in float and double (0.2f would be 0.2000000030 > 0.2, as in NumPy).
  cv::Mat image = cv::Mat::zeros(100, 100, CV_32FC1);
  image.at<float>(50, 50) = 0.25f;
  EXPECT_TRUE(PeakLocalMax(image, {20, 0.25}, 5).empty());
  image.at<float>(50, 50) = 0.2501f;
  EXPECT_EQ(PeakLocalMax(image, {20, 0.25}, 5).size(), 1u);
  EXPECT_TRUE(PeakLocalMax(cv::Mat(100, 100, CV_32FC1, cv::Scalar(0.9)), {20, 0.2}, 5).empty());
}

TEST(PeakLocalMax, PlateauGivesOnePeakFirstInRasterOrder) {
  cv::Mat image = cv::Mat::zeros(100, 100, CV_32FC1);
  image.at<float>(50, 50) = image.at<float>(50, 51) = image.at<float>(51, 50) = 0.8f;
  const auto peaks = PeakLocalMax(image, {20, 0.2}, 5);
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_EQ(peaks[0], cv::Point(50, 50));
  // Two equal peaks 25 px apart (beyond min_distance) are both kept, raster order.
  image.at<float>(50, 51) = image.at<float>(51, 50) = 0.0f;
  image.at<float>(75, 30) = 0.8f;
  const auto two = PeakLocalMax(image, {20, 0.2}, 5);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], cv::Point(50, 50));
  EXPECT_EQ(two[1], cv::Point(30, 75));
}

TEST(Inpaint, NoHolesIsIdentityUpToFloatRounding) {
  cv::Mat depth(300, 300, CV_32FC1);
  cv::randu(depth, 0.5, 0.8);
  const cv::Mat out = InpaintDepth(depth);
  EXPECT_LT(cv::norm(out, depth, cv::NORM_INF), 1e-7);
  // The shortcut in InpaintDepth relies on cv::inpaint leaving an unmasked image untouched.
  cv::Mat inpainted;
  cv::inpaint(depth, cv::Mat::zeros(depth.size(), CV_8UC1), inpainted, 1.0, cv::INPAINT_NS);
  EXPECT_EQ(cv::norm(inpainted, depth, cv::NORM_INF), 0.0);
}

TEST(Inpaint, FillsZeroNanAndInfHolesSmoothly) {
  cv::Mat depth(60, 80, CV_32FC1);
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) depth.at<float>(r, c) = 0.6f + 0.001f * c;
  }
  cv::Mat holed = depth.clone();
  holed(cv::Rect(30, 20, 5, 4)).setTo(0.0f);
  holed(cv::Rect(5, 40, 3, 3)).setTo(std::nanf(""));
  holed(cv::Rect(77, 57, 3, 3)).setTo(std::nanf(""));  // at the bottom-right border
  holed.at<float>(40, 70) = std::numeric_limits<float>::infinity();
  const cv::Mat out = InpaintDepth(holed);
  EXPECT_TRUE(cv::checkRange(out));
  EXPECT_LT(cv::norm(out, depth, cv::NORM_INF), 0.005);
  ExpectError([] { InpaintDepth(cv::Mat::zeros(10, 10, CV_32FC1)); }, ErrorKind::kInvalid,
              {"no valid depth"});
}

TEST(Inpaint, KeepsTheReferenceQuirkInTheFirstRowAndColumn) {
  // OpenCV 4.6's INPAINT_NS leaves a hole at row or column index 1 near zero, and GG-CNN's 1 px
  // border puts the crop's first row/column exactly there. The reference pipeline has the same
  // behaviour with this OpenCV; we reproduce it rather than silently differ (see processing.hpp).
  cv::Mat img(10, 10, CV_32FC1, cv::Scalar(0.5));
  cv::Mat mask = cv::Mat::zeros(10, 10, CV_8UC1);
  img.at<float>(1, 1) = 0.0f;
  mask.at<uchar>(1, 1) = 1;
  cv::Mat inpainted;
  cv::inpaint(img, mask, inpainted, 1.0, cv::INPAINT_NS);
  const bool opencv_quirk = inpainted.at<float>(1, 1) < 0.1f;
  cv::Mat depth(20, 20, CV_32FC1, cv::Scalar(0.5));
  depth.at<float>(0, 0) = 0.0f;
  const float filled = InpaintDepth(depth).at<float>(0, 0);
  EXPECT_EQ(filled < 0.1f, opencv_quirk) << filled;
}

TEST(Normalise, SubtractsMeanAndClips) {
  cv::Mat depth(2, 2, CV_32FC1);
  depth.at<float>(0, 0) = 0.0f;
  depth.at<float>(0, 1) = 1.0f;
  depth.at<float>(1, 0) = 2.0f;
  depth.at<float>(1, 1) = 5.0f;  // mean 2
  const cv::Mat n = NormaliseDepth(depth);
  EXPECT_FLOAT_EQ(n.at<float>(0, 0), -1.0f);  // -2 clipped
  EXPECT_FLOAT_EQ(n.at<float>(0, 1), -1.0f);
  EXPECT_FLOAT_EQ(n.at<float>(1, 0), 0.0f);
  EXPECT_FLOAT_EQ(n.at<float>(1, 1), 1.0f);  // 3 clipped
  const auto rgb = NormaliseRgb(cv::Mat(2, 2, CV_8UC3, cv::Scalar(255, 0, 0)));
  ASSERT_EQ(rgb.size(), 3u);
  EXPECT_NEAR(rgb[0].at<float>(0, 0), 1.0 - 1.0 / 3.0, 1e-6);  // R first
  EXPECT_NEAR(rgb[1].at<float>(0, 0), -1.0 / 3.0, 1e-6);
}

TEST(PrepareInput, CropsAtTheOriginAndValidates) {
  cv::Mat depth(480, 640, CV_32FC1);
  for (int r = 0; r < 480; ++r) {
    for (int c = 0; c < 640; ++c) depth.at<float>(r, c) = 0.001f * r + 0.0001f * c;
  }
  EXPECT_EQ(CentredCropOrigin(depth.size()), cv::Point(170, 90));
  const auto planes = PrepareGnetInput(depth, {170, 90}, cv::Mat(), 1);
  ASSERT_EQ(planes.size(), 1u);
  ASSERT_EQ(planes[0].size(), cv::Size(300, 300));
  // Mean-subtracted crop: the difference of two pixels is preserved.
  EXPECT_NEAR(planes[0].at<float>(10, 0) - planes[0].at<float>(0, 0), 0.01f, 1e-5);
  ExpectError(
      [&] {
        PrepareGnetInput(depth, {341, 90}, cv::Mat(), 1);
      },
      ErrorKind::kInvalid, {"does not fit"});
  ExpectError(
      [&] {
        PrepareGnetInput(depth, {-1, 0}, cv::Mat(), 1);
      },
      ErrorKind::kInvalid, {"does not fit"});
  ExpectError([&] { PrepareGnetInput(depth, {0, 0}, cv::Mat(), 4); }, ErrorKind::kInvalid, {"RGB"});
  ExpectError(
      [&] {
        PrepareGnetInput(depth, {0, 0}, cv::Mat(10, 10, CV_8UC3), 4);
      },
      ErrorKind::kInvalid, {"sizes differ"});
  cv::Mat wrong_type(480, 640, CV_64FC1, cv::Scalar(1));
  ExpectError(
      [&] {
        PrepareGnetInput(wrong_type, {0, 0}, cv::Mat(), 1);
      },
      ErrorKind::kInvalid, {"CV_32FC1"});
  const auto rgbd =
      PrepareGnetInput(depth, {0, 0}, cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)), 4);
  EXPECT_EQ(rgbd.size(), 4u);
}

TEST(PostProcess, DecodesAngleAndWidthAndShiftsGrasps) {
  GnetRawMaps raw;
  raw.quality = Bumps({{120, 80, 0.8f}});
  raw.cos2 = cv::Mat(300, 300, CV_32FC1, cv::Scalar(0.0));
  raw.sin2 = cv::Mat(300, 300, CV_32FC1, cv::Scalar(-1.0));
  raw.width = cv::Mat(300, 300, CV_32FC1, cv::Scalar(0.4));
  const GraspMaps maps = PostProcessMaps(raw);
  EXPECT_NEAR(maps.angle.at<float>(5, 5), -std::numbers::pi / 4, 1e-6);
  EXPECT_NEAR(maps.width.at<float>(5, 5), 60.0, 1e-4);
  const auto grasps = DetectGrasps(maps, 3, {170, 90});
  ASSERT_EQ(grasps.size(), 1u);
  EXPECT_EQ(grasps[0].x, 290);
  EXPECT_EQ(grasps[0].y, 170);
  EXPECT_NEAR(grasps[0].width, 60.0, 1e-4);
  EXPECT_NEAR(grasps[0].JawSize(), 30.0, 1e-4);
  EXPECT_NEAR(grasps[0].quality, maps.quality.at<float>(80, 120), 1e-7);
  EXPECT_LT(grasps[0].quality, 0.8);  // blurred
}

}  // namespace
}  // namespace eta
