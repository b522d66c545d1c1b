// Exact checks on ids and depth (a box at a known pose), one tolerant golden for a composite image.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/renderer.hpp"
#include "sim/world/scene.hpp"
#include "sim/world/scene_renderer.hpp"
#include "tests/support/golden.hpp"

namespace eta::sim {
namespace {

class RenderTest : public ::testing::Test {
 protected:
  void SetUp() override { context_ = CreateHeadlessContext(); }
  std::unique_ptr<GlContext> context_;
};

// Box top face: half extents (hx, hy) at height `top`, camera straight down from `eye_z`.
// A pixel is covered when its centre lies inside the projected rectangle (GL's rasterisation
// rule); the extents are chosen so no edge passes through a pixel centre.
int AnalyticTopFacePixels(const Intrinsics& k, double hx, double hy, double depth) {
  int count = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d p = DeprojectCamera(k, {u, v}, depth);
      if (std::abs(p.x()) < hx && std::abs(p.y()) < hy) ++count;
    }
  }
  return count;
}

TEST_F(RenderTest, BoxMaskPixelCountAndDepthAreExact) {
  Renderer renderer;
  const double hx = 0.0503, hy = 0.0311, hz = 0.0207;
  const int box = renderer.UploadMesh(MakeBox(Eigen::Vector3f(hx, hy, hz)), "box");
  DrawItem item;
  item.mesh = box;
  item.instance_id = 7;
  Eigen::Affine3f model = Eigen::Affine3f::Identity();
  model.translation() = Eigen::Vector3f(0, 0, static_cast<float>(hz));
  item.model = model.matrix();
  RenderRequest request;
  const double eye_z = 0.5;
  request.pose = CameraPose::LookAt({0, 0, eye_z}, {0, 0, 0}, Eigen::Vector3d::UnitY());
  const RenderImages images = renderer.Render({item}, request);
  ASSERT_EQ(images.instance_ids.type(), CV_32SC1);
  ASSERT_EQ(images.depth.type(), CV_32FC1);
  ASSERT_EQ(images.rgb.type(), CV_8UC3);

  const double top_depth = eye_z - 2 * hz;
  const int expected = AnalyticTopFacePixels(request.intrinsics, hx, hy, top_depth);
  const int mask_pixels = cv::countNonZero(images.instance_ids == 7);
  EXPECT_EQ(mask_pixels, expected);
  EXPECT_EQ(cv::countNonZero(images.instance_ids), mask_pixels);  // nothing else drawn

  // Depth at the principal point: the top face, 1 mm tolerance (float32 depth buffer gives ~1e-6).
  const float centre_depth = images.depth.at<float>(240, 320);
  EXPECT_NEAR(centre_depth, top_depth, 1e-3);
  EXPECT_NEAR(centre_depth, top_depth, 1e-5);
  // Background has no reading.
  EXPECT_EQ(images.depth.at<float>(5, 5), 0.0f);
  EXPECT_EQ(images.instance_ids.at<int32_t>(5, 5), 0);
}

TEST_F(RenderTest, ObliqueViewDepthMatchesRayPlaneIntersection) {
  Renderer renderer;
  const int plane = renderer.UploadMesh(MakeBox(Eigen::Vector3f(1.0f, 1.0f, 0.01f)), "slab");
  DrawItem item;
  item.mesh = plane;
  item.instance_id = 1;
  Eigen::Affine3f model = Eigen::Affine3f::Identity();
  model.translation() = Eigen::Vector3f(0, 0, -0.01f);  // top surface at z = 0
  item.model = model.matrix();
  RenderRequest request;
  request.pose = CameraPose::LookAt({0.3, -0.2, 0.4}, {0, 0, 0});
  const RenderImages images = renderer.Render({item}, request);
  // For a few pixels, the de-projected point must lie on z = 0.
  for (const auto& pixel : {Eigen::Vector2d(320, 240), Eigen::Vector2d(100, 400),
                            Eigen::Vector2d(600, 300), Eigen::Vector2d(200, 150)}) {
    const float depth = images.depth.at<float>(static_cast<int>(pixel.y()), static_cast<int>(pixel.x()));
    ASSERT_GT(depth, 0.0f);
    const Eigen::Vector3d world = DeprojectWorld(request.intrinsics, request.pose, pixel, depth);
    EXPECT_NEAR(world.z(), 0.0, 1e-3) << "pixel " << pixel.transpose();
  }
}

TEST_F(RenderTest, InstanceIdsSeparateObjects) {
  SimScene scene;
  auto cube = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.02f, 0.02f, 0.02f)));
  const uint32_t a = scene.AddObject({"a", "box", cube, {1, 0, 0}, 0.1, 0.8, nullptr}, -0.06, 0.0);
  const uint32_t b = scene.AddObject({"b", "box", cube, {0, 1, 0}, 0.1, 0.8, nullptr}, 0.06, 0.0);
  scene.Settle();
  SceneRenderer renderer;
  RenderRequest request;
  request.pose = CameraPose::LookAt({0, 0, 0.5}, {0, 0, 0}, Eigen::Vector3d::UnitY());
  const RenderImages images = renderer.Render(scene.Drawables(), request);
  const int pixels_a = cv::countNonZero(images.instance_ids == static_cast<int>(a));
  const int pixels_b = cv::countNonZero(images.instance_ids == static_cast<int>(b));
  EXPECT_GT(pixels_a, 2000);
  EXPECT_NEAR(pixels_a, pixels_b, pixels_a * 0.02);  // symmetric placement
  // Object a is on the left (smaller column).
  cv::Moments ma = cv::moments(images.instance_ids == static_cast<int>(a), true);
  cv::Moments mb = cv::moments(images.instance_ids == static_cast<int>(b), true);
  EXPECT_LT(ma.m10 / ma.m00, mb.m10 / mb.m00);
}

TEST_F(RenderTest, GoldenTexturedTableScene) {
  TableSettings table;
  table.pattern = SurfacePattern::kChecker;
  table.colour = {0.55f, 0.42f, 0.30f};
  SimScene scene(table);
  auto box = std::make_shared<TriangleMesh>(MakeBox(Eigen::Vector3f(0.04f, 0.025f, 0.03f)));
  scene.AddObject({"box", "box", box, {0.2f, 0.4f, 0.8f}, 0.2, 0.8, nullptr}, 0.0, 0.0,
                  Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  scene.Settle();
  SceneRenderer renderer;
  RenderRequest request;
  request.pose = CameraPose::LookAt({0.25, -0.25, 0.35}, {0, 0, 0.02});
  request.light.background = {0.1f, 0.1f, 0.12f};
  const RenderImages images = renderer.Render(scene.Drawables(), request);
  const auto result = testing::CompareWithGolden(images.rgb, ETA_GOLDEN_DIR "/textured_table_box.png");
  EXPECT_TRUE(result.matched) << result.message;
}

TEST_F(RenderTest, BadInputsGiveClearErrors) {
  Renderer renderer;
  TriangleMesh empty;
  try {
    renderer.UploadMesh(empty, "empty.obj");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_NE(std::string(e.what()).find("empty.obj"), std::string::npos);
  }
  TriangleMesh broken = MakeBox(Eigen::Vector3f(0.1f, 0.1f, 0.1f));
  broken.indices.push_back(999);
  broken.indices.push_back(0);
  broken.indices.push_back(1);
  EXPECT_THROW(renderer.UploadMesh(broken, "broken"), Error);
  RenderRequest request;
  request.intrinsics.fx = std::nan("");
  EXPECT_THROW(renderer.Render({}, request), Error);
  DrawItem unknown;
  unknown.mesh = 42;
  EXPECT_THROW(renderer.Render({unknown}, RenderRequest{}), Error);
}

}  // namespace
}  // namespace eta::sim
