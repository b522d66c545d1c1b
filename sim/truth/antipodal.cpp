#include "sim/truth/antipodal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "engine/core/error.hpp"

namespace eta::sim {
namespace {

struct WorldTriangle {
  Eigen::Vector3d a, b, c, normal;
  double area;
};

// Moller-Trumbore; returns the distance along `direction` or a negative number.
double RayTriangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                   const WorldTriangle& t) {
  const Eigen::Vector3d e1 = t.b - t.a, e2 = t.c - t.a;
  const Eigen::Vector3d p = direction.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return -1.0;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = origin - t.a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return -1.0;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = direction.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return -1.0;
  return e2.dot(q) * inv;
}

}  // namespace

std::vector<TruthGrasp> SampleAntipodalGrasps(const TriangleMesh& mesh,
                                              const Eigen::Isometry3d& pose,
                                              const AntipodalSettings& s) {
  mesh.Validate("antipodal sampler mesh");
  std::vector<WorldTriangle> triangles;
  std::vector<double> cumulative;
  double total_area = 0.0;
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    WorldTriangle t;
    t.a = pose * mesh.positions[mesh.indices[i]].cast<double>();
    t.b = pose * mesh.positions[mesh.indices[i + 1]].cast<double>();
    t.c = pose * mesh.positions[mesh.indices[i + 2]].cast<double>();
    const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
    t.area = 0.5 * n.norm();
    if (t.area < 1e-12) continue;
    t.normal = n.normalized();
    total_area += t.area;
    triangles.push_back(t);
    cumulative.push_back(total_area);
  }
  if (triangles.empty()) Fail(ErrorKind::kInvalid, "antipodal sampler", "mesh has no area");
  const double cone_cos = std::cos(std::atan(s.friction));
  const double tilt_cos = std::cos(s.max_approach_tilt_deg * std::numbers::pi / 180.0);
  std::mt19937_64 rng(s.seed * 0x9E3779B97F4A7C15ull + 3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<TruthGrasp> found;
  for (int sample = 0; sample < s.surface_samples; ++sample) {
    const double pick = unit(rng) * total_area;
    const size_t index = std::min<size_t>(
        triangles.size() - 1,
        static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) -
                            cumulative.begin()));
    const WorldTriangle& t = triangles[index];
    double r1 = unit(rng), r2 = unit(rng);
    if (r1 + r2 > 1.0) {
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    const Eigen::Vector3d p = t.a + r1 * (t.b - t.a) + r2 * (t.c - t.a);
    // Inward along the normal. Two contacts per line: the first surface beyond the start (a pinch
    // of a wall: a tape roll's side, a washer's ring) and, when the start is on the outside along
    // this line, the last surface (fingers closing from outside across a hollow: a pipe's
    // diameter, a washer's rim to rim). With the first alone, a pipe lying down would have no
    // truth across its 40 mm diameter, the grasp a gripper makes of it.
    const Eigen::Vector3d inward = -t.normal;
    constexpr double kStartOffset = 1e-6;  // off the start surface, counted back into the width
    double nearest = std::numeric_limits<double>::infinity();
    double farthest = -1.0;
    const WorldTriangle* nearest_hit = nullptr;
    const WorldTriangle* farthest_hit = nullptr;
    for (const auto& other : triangles) {
      if (&other == &t) continue;
      const double d = RayTriangle(p + inward * kStartOffset, inward, other);
      if (d > 1e-5) {
        if (d + kStartOffset < nearest) {
          nearest = d + kStartOffset;
          nearest_hit = &other;
        }
        if (d + kStartOffset > farthest) {
          farthest = d + kStartOffset;
          farthest_hit = &other;
        }
      }
    }
    // No surface behind the start, against the closing axis. Only asked when the line crosses
    // more than one surface (never on a convex object, where it would double the ray casts).
    const auto outside_along_line = [&] {
      for (const auto& other : triangles) {
        if (&other != &t && RayTriangle(p - inward * kStartOffset, -inward, other) > 1e-5) {
          return false;
        }
      }
      return true;
    };
    const Eigen::Vector3d axis = inward;  // contact 1 -> contact 2
    const auto add_candidate = [&](const WorldTriangle* hit, double width) {
      // Inclusive within float precision: a tray's or a pipe's 4 mm wall measures 3.9999998 mm
      // on some faces and 4.0000002 on others, which dropped every pinch of the tray's short
      // walls against the 4 mm minimum.
      constexpr double kWidthTolerance = 1e-6;
      if (hit == nullptr || width < s.min_width_m - kWidthTolerance ||
          width > s.max_width_m + kWidthTolerance) {
        return;
      }
      // Friction cone at both contacts: each outward normal opposes the squeezing direction.
      const double cos1 = -t.normal.dot(axis);
      const double cos2 = hit->normal.dot(axis);
      if (cos1 < cone_cos || cos2 < cone_cos) return;
      TruthGrasp g;
      g.centre = p + axis * (width / 2.0);
      g.closing_axis = axis;
      g.width_m = width;
      g.quality = std::min(cos1, cos2);
      // Approach: as close to straight down as the closing axis allows.
      Eigen::Vector3d approach = -Eigen::Vector3d::UnitZ();
      approach -= approach.dot(axis) * axis;
      if (approach.norm() < 1e-6) return;  // vertical closing axis: not a top grasp
      approach.normalize();
      if (-approach.z() < tilt_cos) return;
      g.approach = approach;
      if (g.centre.z() < s.min_centre_height_m) return;
      found.push_back(g);
    };
    add_candidate(nearest_hit, nearest);
    if (farthest - nearest > 1e-6 && outside_along_line()) {
      add_candidate(farthest_hit, farthest);
    }
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const TruthGrasp& a, const TruthGrasp& b) { return a.quality > b.quality; });
  // Non-maximum suppression: keep the best of grasps at nearly the same place and angle.
  std::vector<TruthGrasp> kept;
  const double angle_cos = std::cos(s.duplicate_angle_deg * std::numbers::pi / 180.0);
  for (const auto& g : found) {
    bool duplicate = false;
    for (const auto& k : kept) {
      if ((g.centre - k.centre).norm() < s.duplicate_distance_m &&
          std::abs(g.closing_axis.dot(k.closing_axis)) > angle_cos) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) kept.push_back(g);
  }
  return kept;
}

void PhysicsCheckTally::Add(const PhysicsCheckTally& other) {
  unreachable += other.unreachable;
  checked += other.checked;
  held += other.held;
  for (const auto& [message, count] : other.failures) failures[message] += count;
}

WorldGrasp ToWorldGrasp(const TruthGrasp& grasp, const GripperSettings& gripper) {
  WorldGrasp w;
  w.approach = grasp.approach;
  w.closing_axis = grasp.closing_axis;
  w.centre = grasp.centre - grasp.approach * gripper.insertion_m;
  w.opening_m = std::min(gripper.max_opening_m, grasp.width_m + 0.01);
  return w;
}

std::vector<TruthGrasp> CheckGraspsInPhysics(const std::vector<TruthGrasp>& candidates,
                                             const ObjectSpec& object,
                                             const Eigen::Isometry3d& object_pose,
                                             const TableSettings& table,
                                             const SimRobotSettings& robot_settings,
                                             int max_checked, int max_kept,
                                             PhysicsCheckTally* tally) {
  std::vector<TruthGrasp> held;
  int checked = 0;
  for (const auto& candidate : candidates) {
    if (checked >= max_checked || static_cast<int>(held.size()) >= max_kept) break;
    SimScene scene(table);
    const uint32_t id = scene.AddObject(object, 0.0, 0.0);
    scene.physics().SetPose(scene.object(id).body, object_pose);
    SimRobot robot(scene, robot_settings);
    const WorldGrasp world = ToWorldGrasp(candidate, robot_settings.gripper);
    if (!robot.GraspReachable(world)) {
      if (tally) ++tally->unreachable;
      continue;
    }
    ++checked;
    const GraspOutcome outcome = robot.ExecuteGrasp(world);
    if (tally) {
      ++tally->checked;
      if (outcome.success) {
        ++tally->held;
      } else {
        ++tally->failures[outcome.message];
      }
    }
    TruthGrasp g = candidate;
    g.checked = true;
    g.held = outcome.success;
    if (g.held) held.push_back(g);
  }
  return held;
}

std::vector<GraspRectangle> ProjectTruthGrasps(const std::vector<TruthGrasp>& grasps,
                                               const Intrinsics& k, const CameraPose& pose,
                                               double opening_margin_m) {
  std::vector<GraspRectangle> rectangles;
  for (const auto& g : grasps) {
    const double half = 0.5 * (g.width_m + opening_margin_m);
    const auto c = ProjectWorld(k, pose, g.centre);
    const auto a = ProjectWorld(k, pose, g.centre - g.closing_axis * half);
    const auto b = ProjectWorld(k, pose, g.centre + g.closing_axis * half);
    if (!c || !a || !b) continue;
    if (c->x() < 0 || c->y() < 0 || c->x() > k.width - 1 || c->y() > k.height - 1) continue;
    const Eigen::Vector2d d = *b - *a;
    if (d.norm() < 1.0) continue;  // closing axis along the view ray: not a rectangle here
    ImageGrasp image;
    image.x = c->x();
    image.y = c->y();
    image.width = d.norm();
    image.angle = WrapGraspAngle(std::atan2(-d.y(), d.x()));
    image.jaw = image.width / 2.0;
    rectangles.push_back(ToRectangle(image));
  }
  return rectangles;
}

}  // namespace eta::sim
