#include "engine/grasp/grasp.hpp"

#include <cmath>
#include <numbers>

namespace eta {

double WrapGraspAngle(double angle) {
  constexpr double kPi = std::numbers::pi;
  double wrapped = std::fmod(angle + kPi / 2.0, kPi);
  if (wrapped < 0.0) wrapped += kPi;
  wrapped -= kPi / 2.0;
  // fmod can land exactly on +pi/2 through rounding; the interval is half-open.
  if (wrapped >= kPi / 2.0) wrapped -= kPi;
  return wrapped;
}

double GraspAngleDistance(double a, double b) {
  const double d = std::abs(WrapGraspAngle(a - b));
  return std::min(d, std::numbers::pi - d);
}

Eigen::Vector2d GraspRectangle::centre() const {
  return (corners[0] + corners[1] + corners[2] + corners[3]) / 4.0;
}

double GraspRectangle::angle() const {
  const Eigen::Vector2d d = corners[1] - corners[0];
  return WrapGraspAngle(std::atan2(-d.y(), d.x()));
}

double GraspRectangle::length() const { return (corners[1] - corners[0]).norm(); }
double GraspRectangle::jaw() const { return (corners[2] - corners[1]).norm(); }

GraspRectangle ToRectangle(const ImageGrasp& g) {
  const double xo = std::cos(g.angle);
  const double yo = std::sin(g.angle);
  const double half_length = g.width / 2.0;
  const double half_jaw = g.JawSize() / 2.0;
  // Finger ends along the closing axis (x, y) = centre -/+ half_length * (cos, -sin).
  const Eigen::Vector2d end1(g.x - half_length * xo, g.y + half_length * yo);
  const Eigen::Vector2d end2(g.x + half_length * xo, g.y - half_length * yo);
  // Across the closing axis: (sin, cos) in (x, y), as in the reference code's corner order.
  const Eigen::Vector2d across(yo, xo);
  GraspRectangle r;
  r.corners[0] = end1 - half_jaw * across;
  r.corners[1] = end2 - half_jaw * across;
  r.corners[2] = end2 + half_jaw * across;
  r.corners[3] = end1 + half_jaw * across;
  return r;
}

ImageGrasp FromRectangle(const GraspRectangle& r, double quality) {
  ImageGrasp g;
  const Eigen::Vector2d c = r.centre();
  g.x = c.x();
  g.y = c.y();
  g.width = r.length();
  g.jaw = r.jaw();
  g.angle = r.angle();
  g.quality = quality;
  return g;
}

std::optional<CameraGrasp> ToCameraGrasp(const ImageGrasp& g, double depth_m,
                                         const Intrinsics& k) {
  if (!std::isfinite(depth_m) || depth_m <= 0.0) return std::nullopt;
  CameraGrasp out;
  out.centre = DeprojectCamera(k, g.centre(), depth_m);
  out.approach = Eigen::Vector3d::UnitZ();
  // Image closing direction (cos a, -sin a) in (x, y) is the same direction in camera x/y.
  out.closing_axis = Eigen::Vector3d(std::cos(g.angle), -std::sin(g.angle), 0.0);
  out.angle = g.angle;
  out.metric_width = g.width * depth_m / k.fx;
  out.quality = g.quality;
  return out;
}

}  // namespace eta
