#include "engine/perception/depth_plane_segmenter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "engine/core/error.hpp"

namespace eta {
namespace {

struct Box {
  Eigen::Vector3d lo, hi;
};

// Ray parameter of the first hit with an axis-aligned box (slab method), or +inf.
double HitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double inv = 1.0 / d[i];
    double a = (b.lo[i] - o[i]) * inv, c = (b.hi[i] - o[i]) * inv;
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// A table (z = 0) with boxes on it, seen by an oblique camera 0.4 m from the first box.
// Depth = camera z (the ray is scaled so that its camera z component is 1). `truth` marks the
// pixels that see the first box.
struct Scene {
  Frame frame;
  cv::Mat truth;
};

Scene Render(double noise_m, bool range_instead_of_z = false, uint64_t seed = 3) {
  const Box object{{0.45, -0.03, 0.0}, {0.55, 0.03, 0.04}};
  const Box clutter{{0.62, 0.12, 0.0}, {0.75, 0.3, 0.06}};  // partly out of view at the edge
  const Eigen::Vector3d target(0.5, 0.0, 0.02);
  const double elevation = 60.0 * 3.14159265358979 / 180.0;
  const Eigen::Vector3d eye =
      target + 0.4 * Eigen::Vector3d(-std::cos(elevation), 0.0, std::sin(elevation));
  Scene s;
  s.frame.intrinsics = Intrinsics::D435();
  s.frame.pose = CameraPose::LookAt(eye, target);
  const Intrinsics& k = s.frame.intrinsics;
  s.frame.depth.create(k.height, k.width, CV_32FC1);
  s.truth = cv::Mat::zeros(k.height, k.width, CV_8UC1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  const Eigen::Matrix3d r = s.frame.pose.camera_to_world.linear();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d d = r * ray_cam;
      double t = d.z() < 0 ? -eye.z() / d.z() : std::numeric_limits<double>::infinity();
      const double t_object = HitBox(eye, d, object);
      const double t_clutter = HitBox(eye, d, clutter);
      if (t_object < t && t_object <= t_clutter) s.truth.at<uint8_t>(v, u) = 255;
      t = std::min({t, t_object, t_clutter});
      double z = std::isfinite(t) ? t : 0.0;
      if (range_instead_of_z) z *= ray_cam.norm();
      if (z > 0 && noise_m > 0) z += noise(rng);
      s.frame.depth.at<float>(v, u) = static_cast<float>(z);
    }
  }
  return s;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b);
  const int uni = cv::countNonZero(a | b);
  return uni > 0 ? static_cast<double>(inter) / uni : 0.0;
}

TEST(DepthPlaneSegmenter, FindsTheBoxOnAnObliqueTable) {
  const Scene scene = Render(0.0);
  ASSERT_GT(cv::countNonZero(scene.truth), 5000);
  DepthPlaneSegmenter seg;
  const cv::Mat mask = seg.Segment(scene.frame);
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_GT(IoU(mask, scene.truth), 0.93);
  ASSERT_TRUE(seg.last_surface().has_value());
  EXPECT_EQ(seg.last_surface()->model, SurfaceModel::kPlane);
  // The table normal in the camera frame is world +z, and the camera is 0.4 m sin 60 above it
  // (plus the 2 cm of the look-at target).
  const Eigen::Vector3d up_in_camera =
      scene.frame.pose.camera_to_world.linear().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(seg.last_surface()->normal.dot(up_in_camera), 0.9999);
  EXPECT_NEAR(seg.last_surface()->offset, 0.02 + 0.4 * std::sin(60.0 * 3.14159265358979 / 180.0),
              1e-3);
}

TEST(DepthPlaneSegmenter, RobustToSensorNoiseAndHoles) {
  Scene scene = Render(0.0015);
  scene.frame.depth(cv::Rect(40, 300, 80, 60)).setTo(std::numeric_limits<float>::quiet_NaN());
  scene.frame.depth(cv::Rect(500, 50, 60, 40)).setTo(0.0f);
  DepthPlaneSegmenter seg;
  const cv::Mat mask = seg.Segment(scene.frame);
  EXPECT_GT(IoU(mask, scene.truth), 0.85);
  // Deterministic: the same frame and seed give the same mask.
  EXPECT_EQ(cv::countNonZero(mask != DepthPlaneSegmenter().Segment(scene.frame)), 0);
}

TEST(DepthPlaneSegmenter, DownsampledWorkingResolution) {
  const Scene scene = Render(0.001);
  for (int factor : {2, 4}) {
    DepthPlaneSettings settings;
    settings.downsample = factor;
    DepthPlaneSegmenter seg(settings);
    const cv::Mat mask = seg.Segment(scene.frame);
    ASSERT_EQ(mask.size(), scene.frame.depth.size());
    EXPECT_GT(IoU(mask, scene.truth), factor == 2 ? 0.9 : 0.85) << factor;
  }
  EXPECT_THROW(DepthPlaneSegmenter(DepthPlaneSettings{.downsample = 3}), Error);
}

TEST(DepthPlaneSegmenter, QuadricModelHandlesRangeImages) {
  // Depth stored as range along the ray (not camera z): the table is no longer planar in 3D.
  const Scene scene = Render(0.0, /*range_instead_of_z=*/true);
  DepthPlaneSettings settings;
  settings.surface = SurfaceModel::kQuadric;
  DepthPlaneSegmenter seg(settings);
  const cv::Mat mask = seg.Segment(scene.frame);
  EXPECT_EQ(seg.last_surface()->model, SurfaceModel::kQuadric);
  EXPECT_GT(IoU(mask, scene.truth), 0.85);
}

TEST(DepthPlaneSegmenter, NothingToFindGivesAnEmptyMask) {
  Frame frame;
  frame.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  DepthPlaneSegmenter seg;
  EXPECT_EQ(cv::countNonZero(seg.Segment(frame)), 0);
  EXPECT_FALSE(seg.last_surface().has_value());
  frame.depth.setTo(0.7f);  // a bare table seen straight on: a plane, no object
  EXPECT_EQ(cv::countNonZero(seg.Segment(frame)), 0);
  EXPECT_TRUE(seg.last_surface().has_value());
}

TEST(DepthPlaneSegmenter, MalformedFramesAreErrors) {
  DepthPlaneSegmenter seg;
  Frame no_depth;
  EXPECT_THROW(seg.Segment(no_depth), Error);
  Frame wrong_type;
  wrong_type.depth = cv::Mat::zeros(480, 640, CV_16UC1);
  EXPECT_THROW(seg.Segment(wrong_type), Error);
  Frame wrong_size;
  wrong_size.depth = cv::Mat::ones(240, 320, CV_32FC1);  // intrinsics still say 640x480
  try {
    seg.Segment(wrong_size);
    FAIL() << "accepted intrinsics of another size";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
  }
}

TEST(DepthPlaneSegmenter, SettingsJsonRoundTripAndValidation) {
  DepthPlaneSettings s;
  s.surface = SurfaceModel::kQuadric;
  s.min_height_m = 0.012;
  s.seed = 99;
  s.local_refine = false;
  s.downsample = 2;
  const DepthPlaneSettings back = DepthPlaneSettingsFromJson(ToJson(s));
  EXPECT_EQ(back.surface, SurfaceModel::kQuadric);
  EXPECT_DOUBLE_EQ(back.min_height_m, 0.012);
  EXPECT_EQ(back.seed, 99u);
  EXPECT_FALSE(back.local_refine);
  EXPECT_EQ(back.downsample, 2);
  EXPECT_THROW(DepthPlaneSettingsFromJson({{"surface", "cone"}}), Error);
  EXPECT_THROW(DepthPlaneSettingsFromJson({{"inlier_m", "thin"}}), Error);
  EXPECT_THROW(DepthPlaneSettingsFromJson({{"min_height_m", 0.5}, {"max_height_m", 0.1}}), Error);
  EXPECT_THROW(DepthPlaneSegmenter(DepthPlaneSettings{.sample_stride_px = 0}), Error);
}

}  // namespace
}  // namespace eta
