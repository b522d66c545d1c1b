#pragma once
// Model-free object segmentation for real RGB-D images: RANSAC-fit the dominant support surface
// (the table), keep the valid pixels standing above it (towards the camera) by more than a
// threshold, and choose the object among the connected components: big, near the image centre,
// not touching the image border. Morphology removes speckle and fills small holes.
// Deterministic: RANSAC is seeded from the settings on every call.
//
// Surface models:
// - plane: the depth is de-projected with the frame's intrinsics and a 3D plane is fitted; the
//   height of a pixel is its signed distance to the plane (metres, positive towards the camera).
//   Right for any true camera-z depth image (our renderer, a RealSense).
// - quadric: depth modelled as a 2nd-order polynomial of the pixel coordinates; the height is
//   (surface depth - measured depth). Needed for depth images that are not camera z, e.g. the
//   Cornell dataset's, which store the norm of point coordinates that are not camera-centred:
//   its table is curved in every camera model (measured: best plane RMS 11 mm, quadric 2.9 mm).
// - auto (default): the plane when it explains at least `auto_plane_inlier_fraction` of the
//   valid samples, otherwise the quadric.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/perception/segmenter.hpp"

namespace eta {

enum class SurfaceModel { kPlane, kQuadric, kAuto };

struct DepthPlaneSettings {
  SurfaceModel surface = SurfaceModel::kAuto;
  // 1 = full resolution; 2 or 4 = work on a nearest-neighbour down-sampled depth image (about
  // 4x / 16x less work; the mask edge is then quantised to 2 / 4 px). Pixel radii below are in
  // the working resolution; area fractions are resolution-free.
  int downsample = 1;
  int sample_stride_px = 4;  // surface fit on every 4th pixel in x and y
  // RANSAC stops early once an all-inlier minimal sample is 99.9 % likely; these are the caps.
  int ransac_iterations = 200;   // plane hypotheses (3-point samples)
  int quadric_iterations = 600;  // quadric hypotheses (6-point samples need more)
  int ransac_eval_points = 500;  // random subset used to count inliers per hypothesis
  double inlier_m = 0.006;       // residual counted as "on the table"
  double auto_plane_inlier_fraction = 0.4;
  double min_height_m = 0.008;  // object pixels stand at least this far above the table
  double max_height_m = 0.40;   // ...and at most this far (rejects walls, people)
  int open_radius_px = 1;       // morphological opening (speckle), 0 = off
  int close_radius_px = 3;      // closing of the chosen blob (fills gaps), 0 = off
  // Re-estimate the table locally around the chosen blob (a linear correction fitted on the
  // pixels around it) and re-threshold there: fixes objects cut short by a slightly wrong
  // global surface.
  bool local_refine = true;
  double min_area_fraction = 0.0003;    // of the image: smaller blobs are noise
  double max_area_fraction = 0.5;       // larger blobs are background structure
  double centre_sigma_fraction = 0.25;  // Gaussian preference for the centre, x min(w, h)
  bool prefer_off_border = true;        // blobs touching the border lose to any that do not
  double min_depth_m = 0.05;            // readings outside this range are invalid
  double max_depth_m = 5.0;
  uint64_t seed = 1;

  void Validate() const;  // Error(kInvalid) naming the field
};

// "plane", "quadric", "auto"; Error(kInvalid) for anything else.
const char* ToString(SurfaceModel model);
SurfaceModel ParseSurfaceModel(const std::string& name);

nlohmann::json ToJson(const DepthPlaneSettings& settings);
DepthPlaneSettings DepthPlaneSettingsFromJson(const nlohmann::json& json);

// The support surface found in one frame.
struct SurfaceFit {
  SurfaceModel model = SurfaceModel::kPlane;  // kPlane or kQuadric, never kAuto
  // Plane (camera frame): height = normal . p + offset, the normal pointing to the camera.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  // Quadric: depth = c0 + c1 x + c2 y + c3 x^2 + c4 x y + c5 y^2 with x = (u - cx) / fx,
  // y = (v - cy) / fy.
  Eigen::Matrix<double, 6, 1> quadric = Eigen::Matrix<double, 6, 1>::Zero();
  int inliers = 0;  // among the strided samples
  int samples = 0;
  double inlier_fraction() const { return samples > 0 ? double(inliers) / samples : 0.0; }
};

class DepthPlaneSegmenter : public Segmenter {
 public:
  explicit DepthPlaneSegmenter(DepthPlaneSettings settings = {});

  // Throws Error(kInvalid) for a missing / non-CV_32F depth or intrinsics of another size.
  // Returns an all-zero mask when no surface or no object blob is found.
  cv::Mat Segment(const Frame& frame) override;
  std::string name() const override { return "depth-plane"; }

  const DepthPlaneSettings& settings() const { return settings_; }
  // The surface found by the last Segment() call (empty before, or when none was found).
  const std::optional<SurfaceFit>& last_surface() const { return last_surface_; }

 private:
  cv::Mat SegmentDepth(const cv::Mat& depth, const Intrinsics& k, int sample_stride);

  DepthPlaneSettings settings_;
  std::optional<SurfaceFit> last_surface_;
  // Scratch kept between frames to avoid re-allocating (and page-faulting) every call.
  cv::Mat heights_, foreground_, labels_;
  std::vector<Eigen::Vector3d> samples_;
};

}  // namespace eta
