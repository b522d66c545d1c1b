#include "sim/real_robot/ros_config.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/error.hpp"

namespace eta::ros1 {
namespace {

using nlohmann::json;

// Strict object reader: every key read is remembered, leftovers are errors.
class Reader {
 public:
  Reader(const json& object, std::string where) : object_(object), where_(std::move(where)) {
    if (!object_.is_object()) Fail(ErrorKind::kParse, where_, "expected a JSON object");
  }
  ~Reader() noexcept(false) {
    if (std::uncaught_exceptions() > 0) return;
    for (const auto& [key, value] : object_.items()) {
      if (!used_.count(key)) Fail(ErrorKind::kParse, where_ + "." + key, "unknown key");
    }
  }
  const json* Get(const std::string& key) {
    used_.insert(key);
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  std::string Where(const std::string& key) const { return where_ + "." + key; }
  void Number(const std::string& key, double& out) {
    if (const json* v = Get(key)) {
      if (!v->is_number()) Fail(ErrorKind::kParse, Where(key), "expected a number");
      out = v->get<double>();
    }
  }
  void Integer(const std::string& key, int& out) {
    if (const json* v = Get(key)) {
      if (!v->is_number_integer()) Fail(ErrorKind::kParse, Where(key), "expected an integer");
      out = v->get<int>();
    }
  }
  void Bool(const std::string& key, bool& out) {
    if (const json* v = Get(key)) {
      if (!v->is_boolean()) Fail(ErrorKind::kParse, Where(key), "expected true or false");
      out = v->get<bool>();
    }
  }
  void String(const std::string& key, std::string& out) {
    if (const json* v = Get(key)) {
      if (!v->is_string()) Fail(ErrorKind::kParse, Where(key), "expected a string");
      out = v->get<std::string>();
    }
  }
  template <int N>
  void Vector(const std::string& key, Eigen::Matrix<double, N, 1>& out) {
    if (const json* v = Get(key)) {
      if (!v->is_array() || v->size() != N) {
        Fail(ErrorKind::kParse, Where(key),
             "expected an array of " + std::to_string(N) + " numbers");
      }
      for (int i = 0; i < N; ++i) {
        if (!(*v)[static_cast<size_t>(i)].is_number())
          Fail(ErrorKind::kParse, Where(key), "expected numbers");
        out[i] = (*v)[static_cast<size_t>(i)].get<double>();
      }
    }
  }
  void Transform(const std::string& key, Eigen::Isometry3d& out) {
    if (const json* v = Get(key)) {
      Reader r(*v, Where(key));
      Eigen::Vector3d t = out.translation();
      Eigen::Quaterniond q(out.linear());
      Eigen::Vector4d xyzw(q.x(), q.y(), q.z(), q.w());
      r.Vector<3>("translation", t);
      r.Vector<4>("rotation_xyzw", xyzw);
      if (std::abs(xyzw.norm() - 1.0) > 1e-3) {
        Fail(ErrorKind::kInvalid, Where(key) + ".rotation_xyzw", "expected a unit quaternion");
      }
      out = Eigen::Translation3d(t) *
            Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]).normalized();
    }
  }

 private:
  const json& object_;
  std::string where_;
  std::set<std::string> used_;
};

json TransformJson(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return {{"translation", {t.translation().x(), t.translation().y(), t.translation().z()}},
          {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

void Require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) Fail(ErrorKind::kInvalid, "ros config field " + field, "expected " + expected);
}

}  // namespace

RosRobotConfig::RosRobotConfig() {
  constexpr double kHalfPi = 1.57079632679489661923;  // C++17 TU: no std::numbers
  home_joints << kHalfPi, -kHalfPi, kHalfPi, -kHalfPi, -kHalfPi, 0.0;
}

void RosRobotConfig::Validate() const {
  for (const auto& [name, topic] : {std::pair{"topics.rgb", &topics.rgb},
                                    {"topics.depth", &topics.depth},
                                    {"topics.camera_info", &topics.camera_info},
                                    {"topics.goal", &topics.goal},
                                    {"topics.feedback", &topics.feedback},
                                    {"topics.gripper_command", &topics.gripper_command},
                                    {"topics.gripper_status", &topics.gripper_status},
                                    {"topics.speed_scaling", &topics.speed_scaling},
                                    {"topics.stop", &topics.stop}}) {
    Require(!topic->empty(), name, "a topic name");
  }
  Require(feedback == FeedbackKind::kPose || joint_names.empty() || joint_names.size() == 6,
          "joint_names", "six names (or none)");
  Require(flange_to_tcp_m >= 0 && flange_to_tcp_m < 0.5, "flange_to_tcp_m", "0..0.5 m");
  Require(max_opening_m > 0.01 && max_opening_m < 0.5, "max_opening_m", "0.01..0.5 m");
  Require(position_tolerance_m > 0 && orientation_tolerance_rad > 0, "tolerances",
          "positive values");
  Require(frame_sync_tolerance_s >= 0, "tolerances.frame_sync_s", ">= 0");
  Require(motion_timeout_s > 0 && camera_timeout_s > 0 && gripper_timeout_s > 0 &&
              connect_timeout_s > 0 && watchdog_s > 0,
          "timeouts", "positive seconds");
  Require(workspace.min().allFinite() && workspace.max().allFinite() &&
              (workspace.max().array() > workspace.min().array()).all(),
          "workspace", "min < max on every axis");
  Require(speed_scaling > 0 && speed_scaling <= 1, "speed_scaling", "a value in (0, 1]");
  Require(insertion_m >= 0 && pre_grasp_distance_m > 0 && lift_m > 0 && hold_s >= 0, "grasp",
          "non-negative distances and hold time");
  Require(table_clearance_m >= 0 && fingertip_reach_m >= 0 && finger_thickness_m >= 0 &&
              pad_width_m >= 0,
          "grasp.table_clearance_m / fingertip_reach_m / finger_thickness_m / pad_width_m",
          "non-negative metres");
  Require(gripper_speed >= 0 && gripper_speed <= 255 && gripper_force >= 0 && gripper_force <= 255,
          "gripper.speed / gripper.force", "0..255");
  Require(closed_position > 0 && closed_position <= 255, "gripper.closed_position", "1..255");
  Require(target.allFinite(), "target", "finite numbers");
}

json ToJson(const RosRobotConfig& c) {
  json j;
  j["topics"] = {{"rgb", c.topics.rgb},
                 {"depth", c.topics.depth},
                 {"camera_info", c.topics.camera_info},
                 {"goal", c.topics.goal},
                 {"feedback", c.topics.feedback},
                 {"gripper_command", c.topics.gripper_command},
                 {"gripper_status", c.topics.gripper_status},
                 {"speed_scaling", c.topics.speed_scaling},
                 {"stop", c.topics.stop}};
  j["feedback"] = c.feedback == FeedbackKind::kPose ? "pose" : "joint_state";
  j["joint_names"] = c.joint_names;
  j["frame_id"] = c.frame_id;
  j["base_to_world"] = TransformJson(c.base_to_world);
  j["flange_to_camera"] = TransformJson(c.flange_to_camera);
  j["flange_to_tcp_m"] = c.flange_to_tcp_m;
  j["home_joints"] = std::vector<double>(c.home_joints.data(), c.home_joints.data() + 6);
  j["max_opening_m"] = c.max_opening_m;
  j["tolerances"] = {{"position_m", c.position_tolerance_m},
                     {"orientation_rad", c.orientation_tolerance_rad},
                     {"frame_sync_s", c.frame_sync_tolerance_s}};
  j["timeouts"] = {{"motion_s", c.motion_timeout_s},
                   {"camera_s", c.camera_timeout_s},
                   {"gripper_s", c.gripper_timeout_s},
                   {"connect_s", c.connect_timeout_s},
                   {"watchdog_s", c.watchdog_s}};
  j["workspace"] = {{"min", {c.workspace.min().x(), c.workspace.min().y(), c.workspace.min().z()}},
                    {"max", {c.workspace.max().x(), c.workspace.max().y(), c.workspace.max().z()}}};
  j["dry_run"] = c.dry_run;
  j["speed_scaling"] = c.speed_scaling;
  j["grasp"] = {{"insertion_m", c.insertion_m},
                {"pre_grasp_distance_m", c.pre_grasp_distance_m},
                {"lift_m", c.lift_m},
                {"hold_s", c.hold_s},
                {"min_tcp_height_m", c.min_tcp_height_m},
                {"table_clearance_m", c.table_clearance_m},
                {"fingertip_reach_m", c.fingertip_reach_m},
                {"finger_thickness_m", c.finger_thickness_m},
                {"pad_width_m", c.pad_width_m}};
  j["gripper"] = {{"speed", c.gripper_speed},
                  {"force", c.gripper_force},
                  {"closed_position", c.closed_position}};
  j["target"] = {c.target.x(), c.target.y(), c.target.z()};
  return j;
}

RosRobotConfig RosRobotConfigFromJson(const json& j, const std::string& where) {
  RosRobotConfig c;
  {
    Reader r(j, where);
    if (const json* t = r.Get("topics")) {
      Reader topics(*t, r.Where("topics"));
      topics.String("rgb", c.topics.rgb);
      topics.String("depth", c.topics.depth);
      topics.String("camera_info", c.topics.camera_info);
      topics.String("goal", c.topics.goal);
      topics.String("feedback", c.topics.feedback);
      topics.String("gripper_command", c.topics.gripper_command);
      topics.String("gripper_status", c.topics.gripper_status);
      topics.String("speed_scaling", c.topics.speed_scaling);
      topics.String("stop", c.topics.stop);
    }
    std::string feedback = c.feedback == FeedbackKind::kPose ? "pose" : "joint_state";
    r.String("feedback", feedback);
    if (feedback == "pose") {
      c.feedback = FeedbackKind::kPose;
    } else if (feedback == "joint_state") {
      c.feedback = FeedbackKind::kJointState;
    } else {
      Fail(ErrorKind::kInvalid, r.Where("feedback"),
           "expected \"pose\" or \"joint_state\", got \"" + feedback + "\"");
    }
    if (const json* names = r.Get("joint_names")) {
      if (!names->is_array())
        Fail(ErrorKind::kParse, r.Where("joint_names"), "expected an array of strings");
      c.joint_names.clear();
      for (const auto& n : *names) {
        if (!n.is_string()) Fail(ErrorKind::kParse, r.Where("joint_names"), "expected strings");
        c.joint_names.push_back(n.get<std::string>());
      }
    }
    r.String("frame_id", c.frame_id);
    r.Transform("base_to_world", c.base_to_world);
    r.Transform("flange_to_camera", c.flange_to_camera);
    r.Number("flange_to_tcp_m", c.flange_to_tcp_m);
    Eigen::Matrix<double, 6, 1> home = c.home_joints;
    r.Vector<6>("home_joints", home);
    c.home_joints = home;
    r.Number("max_opening_m", c.max_opening_m);
    if (const json* t = r.Get("tolerances")) {
      Reader tol(*t, r.Where("tolerances"));
      tol.Number("position_m", c.position_tolerance_m);
      tol.Number("orientation_rad", c.orientation_tolerance_rad);
      tol.Number("frame_sync_s", c.frame_sync_tolerance_s);
    }
    if (const json* t = r.Get("timeouts")) {
      Reader to(*t, r.Where("timeouts"));
      to.Number("motion_s", c.motion_timeout_s);
      to.Number("camera_s", c.camera_timeout_s);
      to.Number("gripper_s", c.gripper_timeout_s);
      to.Number("connect_s", c.connect_timeout_s);
      to.Number("watchdog_s", c.watchdog_s);
    }
    if (const json* w = r.Get("workspace")) {
      Reader box(*w, r.Where("workspace"));
      Eigen::Vector3d lo = c.workspace.min(), hi = c.workspace.max();
      box.Vector<3>("min", lo);
      box.Vector<3>("max", hi);
      c.workspace = Eigen::AlignedBox3d(lo, hi);
    }
    r.Bool("dry_run", c.dry_run);
    r.Number("speed_scaling", c.speed_scaling);
    if (const json* g = r.Get("grasp")) {
      Reader grasp(*g, r.Where("grasp"));
      grasp.Number("insertion_m", c.insertion_m);
      grasp.Number("pre_grasp_distance_m", c.pre_grasp_distance_m);
      grasp.Number("lift_m", c.lift_m);
      grasp.Number("hold_s", c.hold_s);
      grasp.Number("min_tcp_height_m", c.min_tcp_height_m);
      grasp.Number("table_clearance_m", c.table_clearance_m);
      grasp.Number("fingertip_reach_m", c.fingertip_reach_m);
      grasp.Number("finger_thickness_m", c.finger_thickness_m);
      grasp.Number("pad_width_m", c.pad_width_m);
    }
    if (const json* g = r.Get("gripper")) {
      Reader gripper(*g, r.Where("gripper"));
      gripper.Integer("speed", c.gripper_speed);
      gripper.Integer("force", c.gripper_force);
      gripper.Integer("closed_position", c.closed_position);
    }
    r.Vector<3>("target", c.target);
  }
  c.Validate();
  return c;
}

RosRobotConfig LoadRosRobotConfig(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) Fail(ErrorKind::kNotFound, path.string(), "cannot open the ROS robot config");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    Fail(ErrorKind::kParse, path.string(), std::string("not valid JSON: ") + e.what());
  }
  return RosRobotConfigFromJson(j, path.string());
}

}  // namespace eta::ros1
