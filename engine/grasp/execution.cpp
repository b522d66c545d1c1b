#include "engine/grasp/execution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.hpp"

namespace eta {
namespace {

// Where the ray from `origin` along `direction` meets the horizontal plane z = height; empty when
// it runs parallel to or away from the plane.
std::optional<Eigen::Vector3d> HitHorizontalPlane(const Eigen::Vector3d& origin,
                                                  const Eigen::Vector3d& direction, double height) {
  if (std::abs(direction.z()) < 1e-6) return std::nullopt;
  const double t = (height - origin.z()) / direction.z();
  if (!(t > 0.0)) return std::nullopt;
  return origin + t * direction;
}

Eigen::Isometry3d Translated(const Eigen::Isometry3d& pose, const Eigen::Vector3d& offset) {
  Eigen::Isometry3d out = pose;
  out.translation() += offset;
  return out;
}

}  // namespace

bool HasFiniteAxes(const WorldGrasp& g) {
  return g.centre.allFinite() && g.approach.allFinite() && g.closing_axis.allFinite() &&
         g.approach.norm() > 1e-9;
}

const char* ToString(GraspResult result) {
  switch (result) {
    case GraspResult::kNotExecuted:
      return "not-executed";
    case GraspResult::kUnreachable:
      return "unreachable";
    case GraspResult::kLifted:
      return "lifted";
    case GraspResult::kClosedOnNothing:
      return "closed-on-nothing";
    case GraspResult::kOutsideFrictionCone:
      return "outside-friction-cone";
    case GraspResult::kSlipped:
      return "slipped";
  }
  return "not-executed";
}

GraspResult ParseGraspResult(const std::string& text, const std::string& what) {
  for (GraspResult r :
       {GraspResult::kNotExecuted, GraspResult::kUnreachable, GraspResult::kLifted,
        GraspResult::kClosedOnNothing, GraspResult::kOutsideFrictionCone, GraspResult::kSlipped}) {
    if (text == ToString(r)) return r;
  }
  Fail(ErrorKind::kInvalid, what,
       "expected one of not-executed, unreachable, lifted, closed-on-nothing, "
       "outside-friction-cone, slipped; got '" +
           text + "'");
}

const char* ToString(GraspApproach approach) {
  return approach == GraspApproach::kVertical ? "vertical" : "camera";
}

GraspApproach ParseGraspApproach(const std::string& text, const std::string& what) {
  if (text == "vertical") return GraspApproach::kVertical;
  if (text == "camera") return GraspApproach::kCamera;
  Fail(ErrorKind::kInvalid, what, "expected 'vertical' or 'camera', got '" + text + "'");
}

WorldGrasp ExecutableGrasp(const CameraGrasp& grasp, const CameraPose& camera,
                           GraspApproach approach, double max_opening_m, double approach_margin_m) {
  const Eigen::Matrix3d r = camera.camera_to_world.linear();
  WorldGrasp world;
  world.centre = camera.camera_to_world * grasp.centre;
  world.opening_m = grasp.metric_width;
  if (approach == GraspApproach::kCamera) {
    world.approach = (r * grasp.approach).normalized();
    world.closing_axis = (r * grasp.closing_axis).normalized();
  } else {
    world.approach = -Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d half = 0.5 * grasp.metric_width * grasp.closing_axis;
    const Eigen::Vector3d origin = camera.position();
    const auto a = HitHorizontalPlane(origin, r * (grasp.centre - half), world.centre.z());
    const auto b = HitHorizontalPlane(origin, r * (grasp.centre + half), world.centre.z());
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    if (a && b && (*b - *a).norm() > 1e-9) {
      axis = *b - *a;
      world.opening_m = axis.norm();
    } else {
      // A ray along the horizon: keep the camera's opening, drop the axis' vertical part.
      axis = r * grasp.closing_axis;
      axis.z() = 0.0;
    }
    world.closing_axis = axis.norm() > 1e-9 ? axis.normalized() : Eigen::Vector3d::UnitX();
  }
  world.opening_m = std::min(world.opening_m, max_opening_m);
  world.approach_opening_m = std::min(world.opening_m + approach_margin_m, max_opening_m);
  return world;
}

GraspPoses PlanGraspPoses(const WorldGrasp& grasp, const GraspMotion& motion, bool half_turn) {
  const Eigen::Vector3d z = grasp.approach.normalized();
  Eigen::Vector3d x = grasp.closing_axis - grasp.closing_axis.dot(z) * z;
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  if (half_turn) x = -x;
  GraspPoses poses;
  Eigen::Isometry3d& tcp = poses.grasp;
  tcp.linear().col(0) = x;
  tcp.linear().col(1) = z.cross(x);
  tcp.linear().col(2) = z;
  tcp.translation() = grasp.centre + z * motion.insertion_m;
  // The lowest fingertip corner, fingers at full opening (the worst case while approaching).
  double lowest = std::numeric_limits<double>::infinity();
  for (double sx : {-motion.finger_outer_half_span_m, motion.finger_outer_half_span_m}) {
    for (double sy : {-motion.pad_half_width_m, motion.pad_half_width_m}) {
      lowest = std::min(lowest, (tcp * Eigen::Vector3d(sx, sy, motion.fingertip_reach_m)).z());
    }
  }
  const double deficit = motion.table_height_m + motion.table_clearance_m - lowest;
  if (deficit > 0.0) {
    const double rise_per_metre_back = -z.z();
    if (rise_per_metre_back > 0.2) {
      tcp.translation() -= z * (deficit / rise_per_metre_back);
    } else {
      tcp.translation().z() += deficit;
    }
  }
  poses.pre_grasp = Translated(tcp, -z * motion.pre_grasp_distance_m);
  poses.lift = Translated(tcp, Eigen::Vector3d(0, 0, motion.lift_m));
  return poses;
}

std::optional<GraspPoses> ReachableGraspPoses(
    const WorldGrasp& grasp, const GraspMotion& motion,
    const std::function<bool(const Eigen::Isometry3d&)>& reachable) {
  if (!HasFiniteAxes(grasp)) return std::nullopt;
  for (bool half_turn : {false, true}) {
    const GraspPoses poses = PlanGraspPoses(grasp, motion, half_turn);
    if (reachable(poses.pre_grasp) && reachable(poses.grasp) && reachable(poses.lift)) {
      return poses;
    }
  }
  return std::nullopt;
}

std::array<std::array<Eigen::Vector3d, 8>, 2> FingerBoxCorners(const Eigen::Isometry3d& tcp,
                                                               double gap_m,
                                                               const GraspMotion& motion) {
  std::array<std::array<Eigen::Vector3d, 8>, 2> boxes;
  const double inner = std::max(0.0, gap_m) / 2, outer = inner + motion.finger_thickness_m;
  const double tip = motion.fingertip_reach_m, root = tip - motion.finger_length_m;
  for (int side = 0; side < 2; ++side) {
    const double lo = side == 0 ? -outer : inner, hi = side == 0 ? -inner : outer;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d local((i & 1) ? hi : lo,
                                  (i & 2) ? motion.pad_half_width_m : -motion.pad_half_width_m,
                                  (i & 4) ? tip : root);
      boxes[side][i] = tcp * local;
    }
  }
  return boxes;
}

}  // namespace eta
