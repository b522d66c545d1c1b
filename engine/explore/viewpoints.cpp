#include "engine/explore/viewpoints.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "engine/core/error.hpp"

namespace eta {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

template <typename T>
void ReadField(const nlohmann::json& json, const char* key, T& out) {
  const auto it = json.find(key);
  if (it == json.end()) return;
  try {
    out = it->get<T>();
  } catch (const nlohmann::json::exception&) {
    Fail(ErrorKind::kParse, std::string("viewpoints.") + key,
         std::string("expected a ") + (std::is_integral_v<T> ? "integer" : "number") + ", got " +
             it->dump());
  }
}

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) Fail(ErrorKind::kInvalid, std::string("viewpoints.") + field, what);
}

}  // namespace

void ViewpointSettings::Validate() const {
  Require(observation_groups >= 1 && observation_groups <= 64, "observation_groups",
          "must be in [1, 64], got " + std::to_string(observation_groups));
  Require(views_per_group >= 1 && views_per_group <= 64, "views_per_group",
          "must be in [1, 64], got " + std::to_string(views_per_group));
  Require(std::isfinite(radius_m) && radius_m > 0.0, "radius_m", "must be a positive distance");
  Require(std::isfinite(elevation_min_deg) && std::isfinite(elevation_max_deg) &&
              elevation_min_deg <= elevation_max_deg && elevation_min_deg >= -90.0 &&
              elevation_max_deg <= 90.0,
          "elevation_min_deg/elevation_max_deg", "need -90 <= min <= max <= 90 degrees");
  Require(std::isfinite(azimuth_min_deg) && std::isfinite(azimuth_max_deg) &&
              azimuth_min_deg <= azimuth_max_deg && azimuth_max_deg - azimuth_min_deg <= 360.0,
          "azimuth_min_deg/azimuth_max_deg", "need min <= max and a span of at most 360 degrees");
}

nlohmann::json ToJson(const ViewpointSettings& s) {
  return {{"observation_groups", s.observation_groups},
          {"views_per_group", s.views_per_group},
          {"radius_m", s.radius_m},
          {"elevation_min_deg", s.elevation_min_deg},
          {"elevation_max_deg", s.elevation_max_deg},
          {"azimuth_min_deg", s.azimuth_min_deg},
          {"azimuth_max_deg", s.azimuth_max_deg}};
}

ViewpointSettings ViewpointSettingsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) Fail(ErrorKind::kParse, "viewpoints", "expected a JSON object");
  ViewpointSettings s;
  ReadField(json, "observation_groups", s.observation_groups);
  ReadField(json, "views_per_group", s.views_per_group);
  ReadField(json, "radius_m", s.radius_m);
  ReadField(json, "elevation_min_deg", s.elevation_min_deg);
  ReadField(json, "elevation_max_deg", s.elevation_max_deg);
  ReadField(json, "azimuth_min_deg", s.azimuth_min_deg);
  ReadField(json, "azimuth_max_deg", s.azimuth_max_deg);
  s.Validate();
  return s;
}

std::vector<Viewpoint> MakeViewpoints(const ViewpointSettings& s,
                                      const Eigen::Vector3d& object_centre) {
  s.Validate();
  if (!object_centre.allFinite()) {
    Fail(ErrorKind::kInvalid, "MakeViewpoints", "object centre must be finite");
  }
  const int groups = s.observation_groups, per_group = s.views_per_group;
  const double sector = (s.azimuth_max_deg - s.azimuth_min_deg) / groups;
  std::vector<Viewpoint> views;
  views.reserve(groups * per_group);
  for (int g = 0; g < groups; ++g) {
    for (int slot = 0; slot < per_group; ++slot) {
      Viewpoint v;
      v.index = g * per_group + slot;
      v.group = g;
      v.slot = slot;
      const double azimuth_deg = s.azimuth_min_deg + sector * (g + (slot + 0.5) / per_group);
      const double elevation_deg =
          per_group == 1 ? 0.5 * (s.elevation_min_deg + s.elevation_max_deg)
                         : s.elevation_max_deg -
                               slot * (s.elevation_max_deg - s.elevation_min_deg) / (per_group - 1);
      v.azimuth_rad = azimuth_deg * kDegToRad;
      v.elevation_rad = elevation_deg * kDegToRad;
      v.target = object_centre;
      const Eigen::Vector3d horizontal(std::cos(v.azimuth_rad), std::sin(v.azimuth_rad), 0.0);
      const Eigen::Vector3d direction = std::cos(v.elevation_rad) * horizontal +
                                        std::sin(v.elevation_rad) * Eigen::Vector3d::UnitZ();
      // Image up = the direction of increasing elevation on the sphere: world up projected
      // into the image, and still defined straight above the object (far side at the top).
      const Eigen::Vector3d up = -std::sin(v.elevation_rad) * horizontal +
                                 std::cos(v.elevation_rad) * Eigen::Vector3d::UnitZ();
      v.pose = CameraPose::LookAt(object_centre + s.radius_m * direction, object_centre, up);
      views.push_back(v);
    }
  }
  return views;
}

int ObjectTurnSectors(double t1_axis_degrees, const ViewpointSettings& s) {
  const double span = s.azimuth_max_deg - s.azimuth_min_deg;
  if (!std::isfinite(t1_axis_degrees) || std::abs(span - 180.0) > 1e-9) return 0;
  const double turn = std::remainder(-t1_axis_degrees, 180.0);  // [-90, 90]
  return static_cast<int>(std::lround(turn / (180.0 / s.observation_groups)));
}

int ToObjectFrameGroup(int world_group, double t1_axis_degrees, const ViewpointSettings& s) {
  const int g = s.observation_groups;
  return ((world_group - ObjectTurnSectors(t1_axis_degrees, s)) % g + g) % g;
}

int ToWorldGroup(int object_group, double t1_axis_degrees, const ViewpointSettings& s) {
  const int g = s.observation_groups;
  return ((object_group + ObjectTurnSectors(t1_axis_degrees, s)) % g + g) % g;
}

ViewpointReachReport CheckViewpointReachability(const std::vector<Viewpoint>& viewpoints,
                                                const ArmKinematics& arm,
                                                const Eigen::Isometry3d& flange_to_camera,
                                                const JointVector& seed) {
  ViewpointReachReport report;
  const Eigen::Isometry3d camera_to_flange = flange_to_camera.inverse();
  JointVector previous = seed;
  for (const Viewpoint& v : viewpoints) {
    ViewpointReach reach;
    reach.index = v.index;
    reach.joints = arm.SolveFlangeNearest(v.pose.camera_to_world * camera_to_flange, previous);
    reach.reachable = reach.joints.has_value();
    if (reach.reachable) {
      previous = *reach.joints;
    } else {
      report.unreachable.push_back(v.index);
    }
    report.views.push_back(reach);
  }
  return report;
}

}  // namespace eta
