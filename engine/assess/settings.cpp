#include "engine/assess/settings.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/error.hpp"

namespace eta {
namespace {

template <typename T>
void ReadField(const nlohmann::json& json, const std::string& prefix, const char* key, T& out) {
  const auto it = json.find(key);
  if (it == json.end()) return;
  try {
    out = it->get<T>();
  } catch (const nlohmann::json::exception&) {
    Fail(ErrorKind::kParse, prefix + key,
         std::string("expected a ") +
             (std::is_same_v<T, bool>          ? "boolean"
              : std::is_same_v<T, std::string> ? "string"
              : std::is_integral_v<T>          ? "integer"
                                               : "number") +
             ", got " + it->dump());
  }
}

const nlohmann::json& Section(const nlohmann::json& json, const char* key,
                              const nlohmann::json& fallback) {
  const auto it = json.find(key);
  if (it == json.end()) return fallback;
  if (!it->is_object()) Fail(ErrorKind::kParse, std::string("assess.") + key, "expected an object");
  return *it;
}

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) Fail(ErrorKind::kInvalid, std::string("assess.") + field, what);
}

bool Finite(double v) { return std::isfinite(v); }

const char* ToString(HullSource source) {
  return source == HullSource::kAllPoints ? "all_points" : "largest_component";
}

}  // namespace

const char* ToString(WidthRule rule) {
  switch (rule) {
    case WidthRule::kGgcnn:
      return "ggcnn";
    case WidthRule::kOpening:
      return "opening";
    case WidthRule::kGripper:
      return "gripper";
  }
  return "ggcnn";
}

WidthRule ParseWidthRule(const std::string& text, const std::string& what) {
  for (WidthRule rule : {WidthRule::kGgcnn, WidthRule::kOpening, WidthRule::kGripper}) {
    if (text == ToString(rule)) return rule;
  }
  Fail(ErrorKind::kInvalid, what, "expected ggcnn, opening or gripper, got \"" + text + "\"");
}

void AssessSettings::Validate() const {
  const EmbodiedParameters& e = embodied;
  Require(Finite(e.gripper_max_opening_m) && e.gripper_max_opening_m > 0,
          "embodied.gripper_max_opening_m", "must be a positive opening in metres");
  Require(Finite(e.width_min_fraction) && Finite(e.width_max_fraction) &&
              e.width_min_fraction >= 0 && e.width_min_fraction <= e.width_max_fraction &&
              e.width_max_fraction <= 1,
          "embodied.width_min_fraction/width_max_fraction", "need 0 <= min <= max <= 1");
  Require(Finite(e.camera_min_range_m) && Finite(e.camera_max_range_m) &&
              e.camera_min_range_m >= 0 && e.camera_min_range_m < e.camera_max_range_m,
          "embodied.camera_min_range_m/camera_max_range_m", "need 0 <= min < max (metres)");
  Require(Finite(e.approach_margin_m) && e.approach_margin_m >= 0, "embodied.approach_margin_m",
          "must be a finite margin >= 0 (metres)");
  Require(Finite(e.finger_depth_m) && e.finger_depth_m >= 0 && e.finger_depth_m <= 0.1,
          "embodied.finger_depth_m", "must be a depth in [0, 0.1] m");
  Require(Finite(e.gripper_min_opening_m) && e.gripper_min_opening_m >= 0 &&
              e.gripper_min_opening_m <= e.gripper_max_opening_m,
          "embodied.gripper_min_opening_m", "need 0 <= min <= gripper_max_opening_m (metres)");
  const QualitySettings& q = quality;
  Require(Finite(q.lambda1) && q.lambda1 >= 0, "quality.lambda1", "must be finite and >= 0");
  Require(Finite(q.lambda2) && q.lambda2 >= 0, "quality.lambda2", "must be finite and >= 0");
  Require(Finite(q.epsilon), "quality.epsilon", "must be finite");
  Require(Finite(q.min_centroid_distance_px) && q.min_centroid_distance_px > 0,
          "quality.min_centroid_distance_px", "must be > 0 (it guards a division)");
  Require(Finite(q.min_width_px) && q.min_width_px > 0, "quality.min_width_px",
          "must be > 0 (it guards a division)");
  Require(q.depth_window_px >= 0 && q.depth_window_px <= 32, "quality.depth_window_px",
          "must be in [0, 32]");
}

nlohmann::json ToJson(const AssessSettings& s) {
  const EmbodiedParameters& e = s.embodied;
  const QualitySettings& q = s.quality;
  return {{"embodied",
           {{"gripper_max_opening_m", e.gripper_max_opening_m},
            {"width_min_fraction", e.width_min_fraction},
            {"width_max_fraction", e.width_max_fraction},
            {"camera_min_range_m", e.camera_min_range_m},
            {"camera_max_range_m", e.camera_max_range_m},
            {"check_reachability", e.check_reachability},
            {"grasp_approach", ToString(e.grasp_approach)},
            {"approach_margin_m", e.approach_margin_m},
            {"finger_depth_m", e.finger_depth_m},
            {"width_rule", ToString(e.width_rule)},
            {"gripper_min_opening_m", e.gripper_min_opening_m}}},
          {"quality",
           {{"lambda1", q.lambda1},
            {"lambda2", q.lambda2},
            {"epsilon", q.epsilon},
            {"min_centroid_distance_px", q.min_centroid_distance_px},
            {"min_width_px", q.min_width_px},
            {"hull_source", ToString(q.hull_source)},
            {"depth_window_px", q.depth_window_px}}}};
}

AssessSettings AssessSettingsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) Fail(ErrorKind::kParse, "assess", "expected a JSON object");
  AssessSettings s;
  const nlohmann::json none = nlohmann::json::object();
  const nlohmann::json& e = Section(json, "embodied", none);
  const std::string ep = "assess.embodied.";
  ReadField(e, ep, "gripper_max_opening_m", s.embodied.gripper_max_opening_m);
  ReadField(e, ep, "width_min_fraction", s.embodied.width_min_fraction);
  ReadField(e, ep, "width_max_fraction", s.embodied.width_max_fraction);
  ReadField(e, ep, "camera_min_range_m", s.embodied.camera_min_range_m);
  ReadField(e, ep, "camera_max_range_m", s.embodied.camera_max_range_m);
  ReadField(e, ep, "check_reachability", s.embodied.check_reachability);
  std::string approach = ToString(s.embodied.grasp_approach);
  ReadField(e, ep, "grasp_approach", approach);
  s.embodied.grasp_approach = ParseGraspApproach(approach, ep + "grasp_approach");
  ReadField(e, ep, "approach_margin_m", s.embodied.approach_margin_m);
  ReadField(e, ep, "finger_depth_m", s.embodied.finger_depth_m);
  std::string rule = ToString(s.embodied.width_rule);
  ReadField(e, ep, "width_rule", rule);
  s.embodied.width_rule = ParseWidthRule(rule, ep + "width_rule");
  ReadField(e, ep, "gripper_min_opening_m", s.embodied.gripper_min_opening_m);
  const nlohmann::json& q = Section(json, "quality", none);
  const std::string qp = "assess.quality.";
  ReadField(q, qp, "lambda1", s.quality.lambda1);
  ReadField(q, qp, "lambda2", s.quality.lambda2);
  ReadField(q, qp, "epsilon", s.quality.epsilon);
  ReadField(q, qp, "min_centroid_distance_px", s.quality.min_centroid_distance_px);
  ReadField(q, qp, "min_width_px", s.quality.min_width_px);
  std::string hull = ToString(s.quality.hull_source);
  ReadField(q, qp, "hull_source", hull);
  if (hull == "largest_component") {
    s.quality.hull_source = HullSource::kLargestComponent;
  } else if (hull == "all_points") {
    s.quality.hull_source = HullSource::kAllPoints;
  } else {
    Fail(ErrorKind::kInvalid, qp + "hull_source",
         "expected \"largest_component\" or \"all_points\", got \"" + hull + "\"");
  }
  ReadField(q, qp, "depth_window_px", s.quality.depth_window_px);
  s.Validate();
  return s;
}

}  // namespace eta
