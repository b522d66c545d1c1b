// User meshes through the headless renderer: a mesh whose file has NaN normals draws the same mask
// as the same mesh without normals (and nearly the same colours), and an OBJ + MTL + PNG draws its
// texture the right way up without changing how untextured meshes next to it are drawn.
#include <gtest/gtest.h>

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/geometry/camera.hpp"
#include "sim/assets/mesh_io.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/renderer.hpp"
#include "tests/sim/assets/user_mesh_files.hpp"

namespace eta::sim {
namespace {

namespace fs = std::filesystem;
using testing::SphereObj;
using testing::SphereObjOptions;
using testing::WriteTextFile;

class UserMeshRender : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = CreateHeadlessContext();
    dir_ = fs::temp_directory_path() / ("eta_user_mesh_render_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  RenderImages Draw(Renderer& renderer, const std::vector<DrawItem>& items,
                    const Eigen::Vector3d& eye) const {
    RenderRequest request;
    request.pose = CameraPose::LookAt(eye, {0, 0, 0.03}, Eigen::Vector3d::UnitY());
    return renderer.Render(items, request);
  }

  std::unique_ptr<GlContext> context_;
  fs::path dir_;
};

DrawItem Item(int mesh, uint32_t id, const Eigen::Vector3f& at = Eigen::Vector3f::Zero()) {
  DrawItem item;
  item.mesh = mesh;
  item.instance_id = id;
  item.colour = {0.8f, 0.5f, 0.2f};
  Eigen::Affine3f model = Eigen::Affine3f::Identity();
  model.translation() = at;
  item.model = model.matrix();
  return item;
}

TEST_F(UserMeshRender, NanNormalsRenderTheSameMaskAsTheMeshWithoutNormals) {
  SphereObjOptions with_nan;
  with_nan.texcoords = false;
  for (int v = 60; v < 400; v += 7) with_nan.nan_normals.insert(v);  // 49 of them, all over
  SphereObjOptions stripped = with_nan;
  stripped.normals = false;
  stripped.nan_normals.clear();
  WriteTextFile(dir_ / "025_mug.obj", SphereObj(with_nan));
  WriteTextFile(dir_ / "stripped.obj", SphereObj(stripped));
  Renderer renderer;
  const int repaired = renderer.UploadMesh(LoadMesh(dir_ / "025_mug.obj"), "repaired");
  const int plain = renderer.UploadMesh(LoadMesh(dir_ / "stripped.obj"), "stripped");
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(0, 0, 0.35), Eigen::Vector3d(0.2, -0.15, 0.2)}) {
    const RenderImages a = Draw(renderer, {Item(repaired, 5)}, eye);
    const RenderImages b = Draw(renderer, {Item(plain, 5)}, eye);
    const cv::Mat mask = a.instance_ids == 5;
    ASSERT_GT(cv::countNonZero(mask), 5000);
    EXPECT_EQ(cv::countNonZero(a.instance_ids != b.instance_ids), 0);
    EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
    // Shading: the file's normals are analytic, the rebuilt ones area-weighted; both smooth.
    cv::Mat difference;
    cv::absdiff(a.rgb, b.rgb, difference);
    double largest = 0.0;
    cv::minMaxLoc(difference.reshape(1), nullptr, &largest);
    EXPECT_LE(largest, 10.0);  // measured 7 and 3; normals left at +Z: 118
    EXPECT_LE(cv::mean(difference, mask)[0], 1.5) << "mean over the object";
  }
}

TEST_F(UserMeshRender, MtlTextureIsDrawnTheRightWayUpAndUntexturedMeshesAreUnchanged) {
  // A 10 cm square in z = 0 with (u, v) = (0, 0) at (-x, -y), as OBJ counts v from the bottom.
  WriteTextFile(dir_ / "card.obj",
                "mtllib material.mtl\nusemtl material_0\n"
                "v -0.05 -0.05 0\nv 0.05 -0.05 0\nv 0.05 0.05 0\nv -0.05 0.05 0\n"
                "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n");
  WriteTextFile(dir_ / "material.mtl", testing::MaterialMtl("quadrants.png"));
  cv::Mat bgr(64, 64, CV_8UC3);
  bgr(cv::Rect(0, 0, 32, 32)).setTo(cv::Scalar(0, 0, 255));      // top left: red
  bgr(cv::Rect(32, 0, 32, 32)).setTo(cv::Scalar(0, 255, 0));     // top right: green
  bgr(cv::Rect(0, 32, 32, 32)).setTo(cv::Scalar(255, 0, 0));     // bottom left: blue
  bgr(cv::Rect(32, 32, 32, 32)).setTo(cv::Scalar(0, 255, 255));  // bottom right: yellow
  ASSERT_TRUE(cv::imwrite((dir_ / "quadrants.png").string(), bgr));
  const TriangleMesh card = LoadMesh(dir_ / "card.obj");
  ASSERT_TRUE(card.textured());

  Renderer renderer;
  const int textured = renderer.UploadMesh(card, "card");
  const int box = renderer.UploadMesh(MakeBox(Eigen::Vector3f(0.015f, 0.015f, 0.015f)), "box");
  const Eigen::Vector3d eye(0, 0, 0.45);
  const Eigen::Vector3f box_at(0.09f, 0.0f, 0.015f);
  const RenderImages both = Draw(renderer, {Item(textured, 1), Item(box, 2, box_at)}, eye);
  RenderRequest request;
  request.pose = CameraPose::LookAt(eye, {0, 0, 0.03}, Eigen::Vector3d::UnitY());
  auto colour_at = [&](double x, double y) {
    const auto pixel = ProjectWorld(request.intrinsics, request.pose, {x, y, 0.0});
    EXPECT_TRUE(pixel.has_value());
    EXPECT_EQ(
        both.instance_ids.at<int32_t>(static_cast<int>(pixel->y()), static_cast<int>(pixel->x())),
        1);
    return both.rgb.at<cv::Vec3b>(static_cast<int>(pixel->y()), static_cast<int>(pixel->x()));
  };
  const cv::Vec3b top_left = colour_at(-0.025, 0.025), top_right = colour_at(0.025, 0.025),
                  bottom_left = colour_at(-0.025, -0.025), bottom_right = colour_at(0.025, -0.025);
  EXPECT_GT(top_left[0], 150);  // RGB order
  EXPECT_LT(top_left[1], 60);
  EXPECT_GT(top_right[1], 150);
  EXPECT_LT(top_right[0], 60);
  EXPECT_GT(bottom_left[2], 150);
  EXPECT_LT(bottom_left[0], 60);
  EXPECT_GT(bottom_right[0], 150);
  EXPECT_GT(bottom_right[1], 150);
  EXPECT_LT(bottom_right[2], 60);

  // The untextured box drawn after the textured card: the same pixels as the box on its own.
  const RenderImages alone = Draw(renderer, {Item(box, 2, box_at)}, eye);
  const cv::Mat box_pixels = alone.instance_ids == 2;
  ASSERT_GT(cv::countNonZero(box_pixels), 1000);
  EXPECT_EQ(cv::countNonZero((both.instance_ids == 2) != box_pixels), 0);
  cv::Mat difference;
  cv::absdiff(both.rgb, alone.rgb, difference);
  std::vector<cv::Mat> channels;
  cv::split(difference, channels);
  EXPECT_EQ(cv::countNonZero((channels[0] | channels[1] | channels[2]) & box_pixels), 0);
}

}  // namespace
}  // namespace eta::sim
