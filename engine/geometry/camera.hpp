#pragma once
// Pinhole camera shared by the renderer, the engine and the real-robot backend.
// Conventions (OpenCV): camera frame x right, y down, z forward (optical axis); pixel (u, v) has
// its centre at integer coordinates, u = column, v = row from the top. Depth is the camera-frame z
// in metres, not the range along the ray.
#include <Eigen/Geometry>
#include <optional>

namespace eta {

struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 615.0;
  double fy = 615.0;
  double cx = 320.0;
  double cy = 240.0;

  // RealSense D435 colour stream at 640x480, the default everywhere.
  static Intrinsics D435() { return {}; }
  // Same field of view at another resolution (e.g. 300x300 crops are not this: see gnet).
  Intrinsics Scaled(double factor) const;
  bool Valid() const;
};

// A camera pose: the transform taking camera-frame points to world-frame points.
struct CameraPose {
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();

  // Camera at `eye` looking at `target`; `up` is the world direction that should appear upward in
  // the image (the camera's -y axis is aligned with it as far as possible).
  static CameraPose LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                           const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());
  Eigen::Vector3d position() const { return camera_to_world.translation(); }
  Eigen::Vector3d optical_axis() const { return camera_to_world.linear().col(2); }
};

// Camera-frame point -> pixel. Empty when the point is at or behind the camera plane.
std::optional<Eigen::Vector2d> ProjectCamera(const Intrinsics& k, const Eigen::Vector3d& p_cam);
// Pixel + depth (camera z, metres) -> camera-frame point.
Eigen::Vector3d DeprojectCamera(const Intrinsics& k, const Eigen::Vector2d& pixel, double depth);

// World-frame versions through the pose.
std::optional<Eigen::Vector2d> ProjectWorld(const Intrinsics& k, const CameraPose& pose,
                                            const Eigen::Vector3d& p_world);
Eigen::Vector3d DeprojectWorld(const Intrinsics& k, const CameraPose& pose,
                               const Eigen::Vector2d& pixel, double depth);

// OpenGL clip-space projection matching these intrinsics exactly: the centre of image pixel (u, v)
// maps to the centre of framebuffer pixel (u, height - 1 - v). Camera GL frame = CV frame with y
// and z negated.
Eigen::Matrix4f OpenGlProjection(const Intrinsics& k, double near_m, double far_m);
// World -> GL eye space (the inverse pose with the y/z flip applied).
Eigen::Matrix4f OpenGlView(const CameraPose& pose);
// Depth-buffer value in [0, 1] -> camera z in metres, for the projection above.
double LinearizeDepth(double buffer_depth, double near_m, double far_m);

}  // namespace eta
