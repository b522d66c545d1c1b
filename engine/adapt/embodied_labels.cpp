#include "engine/adapt/embodied_labels.hpp"

#include <cmath>

#include "engine/assess/assessor.hpp"
#include "engine/geometry/camera.hpp"

namespace eta {
namespace {

// Depth of a label's centre: the median of a 5x5 window (the sensor's holes and noise).
constexpr int kDepthWindowPx = 2;

bool InImage(const Intrinsics& k, const Eigen::Vector2d& p) {
  return p.x() >= 0 && p.y() >= 0 && p.x() <= k.width - 1 && p.y() <= k.height - 1;
}

}  // namespace

std::optional<ImageGrasp> ProjectLabel(const ImageGrasp& grasp, const Frame& from, const Frame& to,
                                       const cv::Mat& to_mask, double tolerance_m) {
  const double depth = DepthAtPixel(from.depth, grasp.centre(), kDepthWindowPx);
  if (!std::isfinite(depth) || depth <= 0.0) return std::nullopt;
  // Image direction of the closing axis: the angle is measured with y up (GG-CNN convention).
  const Eigen::Vector2d axis(std::cos(grasp.angle), -std::sin(grasp.angle));
  const Eigen::Vector2d half = axis * (0.5 * grasp.width);
  const auto world = [&](const Eigen::Vector2d& pixel) {
    return DeprojectWorld(from.intrinsics, from.pose, pixel, depth);
  };
  const Eigen::Vector3d centre = world(grasp.centre());
  const Eigen::Vector3d end_a = world(grasp.centre() - half);
  const Eigen::Vector3d end_b = world(grasp.centre() + half);

  const auto c = ProjectWorld(to.intrinsics, to.pose, centre);
  const auto a = ProjectWorld(to.intrinsics, to.pose, end_a);
  const auto b = ProjectWorld(to.intrinsics, to.pose, end_b);
  if (!c || !a || !b || !InImage(to.intrinsics, *c)) return std::nullopt;
  const cv::Point pixel(static_cast<int>(std::lround(c->x())),
                        static_cast<int>(std::lround(c->y())));
  if (!to_mask.empty() && to_mask.at<uint8_t>(pixel) == 0) return std::nullopt;
  const double z = (to.pose.camera_to_world.inverse() * centre).z();
  const double seen = DepthAtPixel(to.depth, *c, kDepthWindowPx);
  if (!std::isfinite(seen) || std::abs(seen - z) > tolerance_m) return std::nullopt;
  const Eigen::Vector2d d = *b - *a;
  if (d.norm() < 1.0) return std::nullopt;  // the closing axis along B's rays: no rectangle
  ImageGrasp out = grasp;
  out.x = c->x();
  out.y = c->y();
  out.width = d.norm();
  out.angle = WrapGraspAngle(std::atan2(-d.y(), d.x()));
  out.jaw = grasp.width > 0.0 ? grasp.JawSize() * out.width / grasp.width : 0.0;
  return out;
}

}  // namespace eta
