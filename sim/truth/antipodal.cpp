#include "sim/truth/antipodal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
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

// The triangles a horizontal ray at height z can hit, by height slab: horizontal closing lines
// test a few dozen triangles instead of all of them.
class HeightSlabs {
 public:
  HeightSlabs(const std::vector<WorldTriangle>& triangles, double slab_m) {
    low_ = std::numeric_limits<double>::infinity();
    double high = -low_;
    for (const auto& t : triangles) {
      low_ = std::min({low_, t.a.z(), t.b.z(), t.c.z()});
      high = std::max({high, t.a.z(), t.b.z(), t.c.z()});
    }
    const int count = std::clamp(static_cast<int>(std::ceil((high - low_) / slab_m)), 1, 512);
    slab_m_ = std::max((high - low_) / count, 1e-9);
    slabs_.resize(static_cast<size_t>(count));
    for (uint32_t i = 0; i < triangles.size(); ++i) {
      const auto& t = triangles[i];
      const int first = Index(std::min({t.a.z(), t.b.z(), t.c.z()}));
      const int last = Index(std::max({t.a.z(), t.b.z(), t.c.z()}));
      for (int k = first; k <= last; ++k) slabs_[static_cast<size_t>(k)].push_back(i);
    }
  }
  const std::vector<uint32_t>& At(double z) const { return slabs_[static_cast<size_t>(Index(z))]; }

 private:
  int Index(double z) const {
    return std::clamp(static_cast<int>(std::floor((z - low_) / slab_m_)), 0,
                      static_cast<int>(slabs_.size()) - 1);
  }
  double low_ = 0.0, slab_m_ = 1.0;
  std::vector<std::vector<uint32_t>> slabs_;
};

// Separating-axis test (Akenine-Moller) of a triangle against the box |x| <= half, both in the
// box's frame. Touching counts as overlapping.
bool TriangleOverlapsBox(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                         const Eigen::Vector3d& v2, const Eigen::Vector3d& half) {
  for (int k = 0; k < 3; ++k) {
    if (std::min({v0[k], v1[k], v2[k]}) > half[k] || std::max({v0[k], v1[k], v2[k]}) < -half[k]) {
      return false;
    }
  }
  const auto separates = [&](const Eigen::Vector3d& axis) {
    const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
    const double r = half.dot(axis.cwiseAbs());
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  const Eigen::Vector3d edges[3] = {v1 - v0, v2 - v1, v0 - v2};
  if (separates(edges[0].cross(edges[1]))) return false;
  for (const auto& edge : edges) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k).cross(edge);
      if (axis.squaredNorm() > 1e-24 && separates(axis)) return false;
    }
  }
  return true;
}

struct GripperBox {
  Eigen::Vector3d low, high;  // grasp frame
};

// Whether the fingers of `body`, lowered along the grasp's approach from above the object to the
// grasp depth, stay clear of every triangle and of the table. Each finger stands `contact_gap_m`
// outside its contact and sweeps a column from 5 mm above the object's top down to the
// fingertips, which reach `fingertip_reach_m` past the centre, less what keeps them
// `table_clearance_m` above the table; they must still reach the contacts' depth.
bool GripperClears(const TruthGrasp& g, const std::vector<WorldTriangle>& triangles,
                   const GripperBody& body) {
  Eigen::Matrix3d frame;  // grasp -> world
  frame.col(0) = g.closing_axis;
  frame.col(2) = g.approach;
  frame.col(1) = g.approach.cross(g.closing_axis);
  const Eigen::Matrix3d to_grasp = frame.transpose();
  const double inner = g.width_m / 2 + body.contact_gap_m;
  const double outer = inner + body.finger_thickness_m;
  const double half_pad = body.finger_width_m / 2;
  // Table: the lowest fingertip corner at the nominal reach, raised along the approach.
  double reach = body.fingertip_reach_m;
  double lowest = std::numeric_limits<double>::infinity();
  for (double x : {-outer, -inner, inner, outer}) {
    for (double y : {-half_pad, half_pad}) {
      lowest = std::min(lowest, (g.centre + frame * Eigen::Vector3d(x, y, reach)).z());
    }
  }
  const double deficit = body.table_clearance_m - lowest;
  if (deficit > 0.0) {
    const double descent_per_metre = -g.approach.z();
    if (descent_per_metre < 0.2) return false;  // near-horizontal approach along the table
    reach -= deficit / descent_per_metre;
  }
  if (reach < 0.0) return false;  // the fingertips stop above the contacts
  // The object's top along the approach, in the grasp frame (z grows along the approach).
  std::vector<std::array<Eigen::Vector3d, 3>> local(triangles.size());
  double top = 0.0;
  for (size_t i = 0; i < triangles.size(); ++i) {
    local[i] = {to_grasp * (triangles[i].a - g.centre), to_grasp * (triangles[i].b - g.centre),
                to_grasp * (triangles[i].c - g.centre)};
    top = std::min({top, local[i][0].z(), local[i][1].z(), local[i][2].z()});
  }
  const double above = top - 0.005;  // the sweep starts 5 mm above the object
  const GripperBox boxes[] = {
      {{-outer, -half_pad, above}, {-inner, half_pad, reach}},
      {{inner, -half_pad, above}, {outer, half_pad, reach}},
  };
  for (const auto& box : boxes) {
    const Eigen::Vector3d mid = 0.5 * (box.low + box.high);
    const Eigen::Vector3d half = 0.5 * (box.high - box.low);
    for (const auto& t : local) {
      if (TriangleOverlapsBox(t[0] - mid, t[1] - mid, t[2] - mid, half)) return false;
    }
  }
  return true;
}

}  // namespace

AntipodalSettings AnnotatorAntipodalSettings(double friction, uint64_t seed) {
  AntipodalSettings s;
  s.friction = friction;
  s.seed = seed;
  s.horizontal_closing = true;
  s.check_finger_clearance = true;
  // The table check (fingertips above the table, reaching the contacts) replaces the 6 mm
  // minimum, which left no truth on a comb or a wrench: their contacts are 2.5-3 mm up.
  s.min_centre_height_m = 0.0;
  // Where density stops growing on the 27 target objects at their benchmark placements (grasps
  // kept after suppression): comb 13 -> 17 -> 17, scissors 12 -> 15 -> 17 at 1500 -> 3000 -> 6000
  // samples, at 11 -> 27 -> 49 ms per object on average. Opening range, duplicate radius and angle
  // keep the sampler's defaults (8 mm and 15 degrees: distinct under the rectangle metric's 30).
  s.surface_samples = 3000;
  return s;
}

std::vector<TruthGrasp> SampleAntipodalGrasps(const TriangleMesh& mesh,
                                              const Eigen::Isometry3d& pose,
                                              const AntipodalSettings& s) {
  mesh.Validate("antipodal sampler mesh");
  std::vector<WorldTriangle> triangles;
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    WorldTriangle t;
    t.a = pose * mesh.positions[mesh.indices[i]].cast<double>();
    t.b = pose * mesh.positions[mesh.indices[i + 1]].cast<double>();
    t.c = pose * mesh.positions[mesh.indices[i + 2]].cast<double>();
    const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a);
    t.area = 0.5 * n.norm();
    if (t.area < 1e-12) continue;
    t.normal = n.normalized();
    triangles.push_back(t);
  }
  if (triangles.empty()) Fail(ErrorKind::kInvalid, "antipodal sampler", "mesh has no area");
  const double cone_cos = std::cos(std::atan(s.friction));
  const double tilt_cos = std::cos(s.max_approach_tilt_deg * std::numbers::pi / 180.0);
  // Where samples are drawn (area-weighted): every face, or for horizontal closing the faces
  // whose normal can be inside the cone of a horizontal line (|n_z| <= sin of the cone angle).
  const double cone_sin = std::sin(std::atan(s.friction));
  std::vector<uint32_t> sampled;
  std::vector<double> cumulative;
  double total_area = 0.0;
  for (uint32_t i = 0; i < triangles.size(); ++i) {
    if (s.horizontal_closing && std::abs(triangles[i].normal.z()) > cone_sin) continue;
    total_area += triangles[i].area;
    sampled.push_back(i);
    cumulative.push_back(total_area);
  }
  if (sampled.empty()) return {};  // nothing but flat tops and bottoms
  std::vector<uint32_t> all(triangles.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  // 2 mm slabs: a horizontal line meets a few dozen triangles of a catalogue mesh.
  std::optional<HeightSlabs> slabs;
  if (s.horizontal_closing) slabs.emplace(triangles, 0.002);
  std::mt19937_64 rng(s.seed * 0x9E3779B97F4A7C15ull + 3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<TruthGrasp> found;
  for (int sample = 0; sample < s.surface_samples; ++sample) {
    const double pick = unit(rng) * total_area;
    const size_t slot = std::min<size_t>(
        sampled.size() - 1,
        static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) -
                            cumulative.begin()));
    const uint32_t index = sampled[slot];
    const WorldTriangle& t = triangles[index];
    double r1 = unit(rng), r2 = unit(rng);
    if (r1 + r2 > 1.0) {
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    const Eigen::Vector3d p = t.a + r1 * (t.b - t.a) + r2 * (t.c - t.a);
    // Inward along the normal (horizontal closing: its horizontal part). Two contacts per line:
    // the first surface beyond the start (a pinch of a wall: a tape roll's side, a washer's ring)
    // and, when the start is on the outside along this line, the last surface (fingers closing
    // from outside across a hollow: a pipe's diameter, a washer's rim to rim). With the first
    // alone, a pipe lying down would have no truth across its 40 mm diameter, the grasp a gripper
    // makes of it.
    Eigen::Vector3d inward = -t.normal;
    if (s.horizontal_closing) {
      inward.z() = 0.0;
      if (inward.norm() < 1e-9) continue;
      inward.normalize();
    }
    const std::vector<uint32_t>& crossed = slabs ? slabs->At(p.z()) : all;
    constexpr double kStartOffset = 1e-6;  // off the start surface, counted back into the width
    double nearest = std::numeric_limits<double>::infinity();
    double farthest = -1.0;
    const WorldTriangle* nearest_hit = nullptr;
    const WorldTriangle* farthest_hit = nullptr;
    for (const uint32_t i : crossed) {
      if (i == index) continue;
      const WorldTriangle& other = triangles[i];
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
      for (const uint32_t i : crossed) {
        if (i != index && RayTriangle(p - inward * kStartOffset, -inward, triangles[i]) > 1e-5) {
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
  // Non-maximum suppression: keep the best of grasps at nearly the same place and angle. A grasp
  // the gripper cannot make is dropped before it can suppress a neighbour that it can.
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
    if (duplicate) continue;
    if (s.check_finger_clearance && !GripperClears(g, triangles, s.gripper)) continue;
    kept.push_back(g);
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
