#pragma once
// The pre-distributed viewpoint trajectory (docs/method.md §4, paper Algorithm 1): V = G * m
// fine-grained viewpoints t_1..t_V on a spherical cap around the object, grouped into G coarse
// observation positions o_1..o_G of m consecutive viewpoints each (defaults G = 4, m = 3).
//
// Layout (our choice where the paper is silent, see docs):
// - azimuth is measured in the world frame about +z, from +x, of the direction object -> camera;
//   elevation is the angle of that direction above the horizontal plane through the object;
// - the azimuth range is cut into G equal sectors, one per observation group (coarse); the m
//   viewpoints of a group sit at evenly spaced azimuths inside its sector, so the whole
//   trajectory sweeps the range in V equal steps;
// - within a group, slot 0 is the highest elevation (closest to the top-down source domain) and
//   slot m-1 the lowest, evenly spaced (m = 1: the middle of the range);
// - every camera looks at the object centre; the image "up" direction is the direction of
//   increasing elevation (world up projected into the image, the far side of the object at the
//   top; well defined even straight above the object).
#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/geometry/camera.hpp"
#include "engine/kinematics/arm.hpp"

namespace eta {

struct ViewpointSettings {
  int observation_groups = 4;  // G, the paper's coarse observation positions
  int views_per_group = 3;     // m
  double radius_m = 0.40;      // camera distance from the object centre
  double elevation_min_deg = 45.0;
  double elevation_max_deg = 75.0;
  // Defaults suit an arm whose base is on the -x side of the object (cameras between the base
  // and the object, sweeping half a circle); change them with the scene layout.
  double azimuth_min_deg = 90.0;
  double azimuth_max_deg = 270.0;

  int viewpoint_count() const { return observation_groups * views_per_group; }
  // Throws eta::Error(kInvalid) naming the field.
  void Validate() const;
};

nlohmann::json ToJson(const ViewpointSettings& settings);
// Missing keys keep their defaults; wrong types -> Error(kParse), bad values -> Error(kInvalid).
ViewpointSettings ViewpointSettingsFromJson(const nlohmann::json& json);

struct Viewpoint {
  int index = 0;  // 0-based position in the trajectory (t_{index+1})
  int group = 0;  // 0-based observation group (o_{group+1})
  int slot = 0;   // 0-based position inside the group
  double azimuth_rad = 0.0;
  double elevation_rad = 0.0;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // the object centre it looks at
  CameraPose pose;                                   // camera -> world (OpenCV camera frame)
};

// Throws eta::Error(kInvalid) for invalid settings or a non-finite centre.
std::vector<Viewpoint> MakeViewpoints(const ViewpointSettings& settings,
                                      const Eigen::Vector3d& object_centre);

// Whether the arm can place its wrist camera at each viewpoint: the flange pose
// camera_in_world * flange_to_camera^-1 must have an IK solution within the joint limits.
// Groups in the object's frame (docs/method.md §4): the groups are world azimuth sectors, and an
// object placed anew at another yaw offers its sides to other sectors. The t1 mask's principal
// axis (MaskGeometry; OpenCV image coordinates, degrees) measures the yaw: t1 looks down, so an
// object turned by +d about +z turns its image axis by -d, known up to a half turn. When the
// azimuth range spans 180 deg, a half turn is the whole cycle of G groups, and a turn of d moves
// the groups by round(d / (180 / G)) sectors. These give 0 (the world frame) for an unknown
// (non-finite) axis or any other span.
int ObjectTurnSectors(double t1_axis_degrees, const ViewpointSettings& settings);
// The world group `world_group` of an object whose t1 axis is at `t1_axis_degrees`, expressed as
// the group it would be for the object turned to axis 0; ToWorldGroup is its inverse.
int ToObjectFrameGroup(int world_group, double t1_axis_degrees, const ViewpointSettings& settings);
int ToWorldGroup(int object_group, double t1_axis_degrees, const ViewpointSettings& settings);

struct ViewpointReach {
  int index = 0;
  bool reachable = false;
  std::optional<JointVector> joints;  // the solution used (nearest the previous viewpoint's)
};
struct ViewpointReachReport {
  std::vector<ViewpointReach> views;
  std::vector<int> unreachable;  // indices, ascending
  bool all_reachable() const { return unreachable.empty(); }
};
// Solutions are chained along the trajectory: each is the one nearest the previous reachable
// viewpoint's joints (the first nearest `seed`), i.e. what a smooth sweep would use.
ViewpointReachReport CheckViewpointReachability(const std::vector<Viewpoint>& viewpoints,
                                                const ArmKinematics& arm,
                                                const Eigen::Isometry3d& flange_to_camera,
                                                const JointVector& seed);

}  // namespace eta
