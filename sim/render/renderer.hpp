#pragma once
// The offscreen renderer: one pass yields RGB (8-bit), metric depth (float32 metres, linearised
// from the depth buffer) and an instance-id image (uint32, 0 = background), so every object's mask
// is exact. Needs a current OpenGL 3.3 core context (sim/gl) on the calling thread for its whole
// life; GPU objects are released in the destructor, which must run with the same context current.
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/geometry/camera.hpp"
#include "sim/assets/mesh.hpp"

namespace eta::sim {

enum class SurfacePattern : int {
  kFlat = 0,
  kChecker = 1,  // a tiled cloth / laminate pattern: the textured target-domain table
  kWood = 2,     // streaky procedural wood grain
};

struct DrawItem {
  int mesh = -1;  // handle from Renderer::UploadMesh
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();  // object -> world
  Eigen::Vector3f colour{0.7f, 0.7f, 0.7f};             // linear RGB 0..1
  uint32_t instance_id = 0;                             // written to the id image; 0 = background
  SurfacePattern pattern = SurfacePattern::kFlat;
  float pattern_scale = 0.05f;  // metres per pattern period
};

// Line segments for overlays in the 3D view (viewpoint frusta, grasp axes): pairs of points.
struct LineBatch {
  std::vector<Eigen::Vector3f> points;  // 2 per segment, world frame
  Eigen::Vector3f colour{1.0f, 1.0f, 0.0f};
};

struct LightSettings {
  Eigen::Vector3f direction{-0.3f, -0.2f, -1.0f};  // world direction the light travels
  float ambient = 0.35f;
  float diffuse = 0.65f;
  float specular = 0.15f;
  Eigen::Vector3f background{0.0f, 0.0f, 0.0f};
};

struct RenderRequest {
  Intrinsics intrinsics;
  CameraPose pose;
  double near_m = 0.05;
  double far_m = 5.0;
  LightSettings light;
  bool read_rgb = true;
  bool read_depth = true;
  bool read_ids = true;
};

struct RenderImages {
  cv::Mat rgb;           // CV_8UC3, RGB order, row 0 at the top
  cv::Mat depth;         // CV_32FC1, camera z in metres; 0 where nothing was drawn
  cv::Mat instance_ids;  // CV_32SC1 (ids fit in 31 bits), 0 = background
};

class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads a validated mesh; returns its handle. Throws eta::Error(kInvalid) on a bad mesh.
  int UploadMesh(const TriangleMesh& mesh, const std::string& name = "mesh");

  // Renders the items and reads back what the request asks for.
  RenderImages Render(const std::vector<DrawItem>& items, const RenderRequest& request,
                      const std::vector<LineBatch>& lines = {});

  // Renders into the internal colour target only and returns its GL texture name (for the GUI's
  // ImGui::Image); valid until the next call.
  unsigned RenderToTexture(const std::vector<DrawItem>& items, const std::vector<LineBatch>& lines,
                           const RenderRequest& request);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eta::sim
