#pragma once
// Every parameter of the embodied constraints (docs/method.md §5) and the quality assessment
// (docs/method.md §6) in one structure, with the paper's defaults, read from and written to JSON.
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "engine/grasp/execution.hpp"
#include "engine/perception/hull.hpp"

namespace eta {

// Which quantity of a candidate the width constraint bounds (docs/method.md §5). GG-CNN's grasp
// carries the predicted opening as `length` and half of it as `width` (the rectangle's jaw), and
// the paper writes the constraint on that `width`:
//   kGgcnn    half the opening in [W_max * min_fraction, W_max * max_fraction] (default)
//   kOpening  the full opening in [W_max * min_fraction, W_max * max_fraction]
//   kGripper  the full opening in [gripper_min_opening_m, W_max] (what the gripper can close on)
// The score's width term (lambda2 / ||w||) uses the same quantity, in pixels.
enum class WidthRule { kGgcnn, kOpening, kGripper };
const char* ToString(WidthRule rule);  // "ggcnn" | "opening" | "gripper"
// Error(kInvalid) naming `what` and the accepted names.
WidthRule ParseWidthRule(const std::string& text, const std::string& what = "width rule");

struct EmbodiedParameters {
  // W_max, the gripper's maximum opening: Robotiq 2F-85 = 0.085 m (2F-140: 0.140 m).
  double gripper_max_opening_m = 0.085;
  // Metric opening w_r must lie in [W_max * min_fraction, W_max * max_fraction] (paper: 1/10,
  // 1/4).
  double width_min_fraction = 0.1;
  double width_max_fraction = 0.25;
  WidthRule width_rule = WidthRule::kGgcnn;
  // The gripper rule's lower bound: a finger pad needs a few millimetres to close on.
  double gripper_min_opening_m = 0.005;
  // Camera working range [CL_min, CL_max] for the depth of the grasp point. D435-like: its
  // minimum depth at 640x480 is about 0.2 m (0.28 m at 1280x720), and beyond ~1.5 m its depth
  // error (~2 % of range) exceeds a finger width. The viewpoints sit at 0.4 m.
  double camera_min_range_m = 0.2;
  double camera_max_range_m = 1.5;
  // Ask the injected reachability model (sim IK or the real robot); without one the criterion
  // is recorded as skipped.
  bool check_reachability = true;
  // How a decided grasp is executed and so which poses the reachability criterion checks
  // (docs/method.md §1): straight down with the closing axis on the table (default), or along the
  // camera axis.
  GraspApproach grasp_approach = GraspApproach::kVertical;
  // The fingers come down this much wider than the predicted opening (capped at W_max), so a
  // prediction narrower than the object does not land a finger on it (docs/method.md §1).
  double approach_margin_m = 0.02;
  // The grasp TCP goes this far below the seen surface (the finger depth; the fingertips reach
  // 12 mm further), clamped so the fingertips stay above the table (docs/method.md §1). The
  // simulated robot is built with it.
  double finger_depth_m = 0.015;

  double width_min_m() const { return gripper_max_opening_m * width_min_fraction; }
  double width_max_m() const { return gripper_max_opening_m * width_max_fraction; }
  // The quantity the rule bounds, from the metric (or pixel) opening, and its bounds in metres.
  double RuleWidth(double opening) const {
    return width_rule == WidthRule::kGgcnn ? 0.5 * opening : opening;
  }
  double rule_min_m() const {
    return width_rule == WidthRule::kGripper ? gripper_min_opening_m : width_min_m();
  }
  double rule_max_m() const {
    return width_rule == WidthRule::kGripper ? gripper_max_opening_m : width_max_m();
  }
};

struct QualitySettings {
  double lambda1 = 90.0;   // weight of 1 / ||q - m|| (pixels)
  double lambda2 = 122.0;  // weight of 1 / ||w|| (pixels)
  double epsilon = 4.0;    // grasp when the best S >= epsilon
  // Division guard: ||q - m|| is clamped to at least this many pixels, so a centre exactly on
  // the centroid scores lambda1 / 1 px = 90 for that term (finite, and the mask's own pixel
  // resolution is no finer than this anyway).
  double min_centroid_distance_px = 1.0;
  // Widths below this (and zero, negative or NaN widths) are rejected, not scored.
  double min_width_px = 1.0;
  HullSource hull_source = HullSource::kLargestComponent;
  // Depth of the grasp point: 0 = the reading at the centre pixel; r > 0 = the median of the
  // valid readings in the (2r + 1)^2 window around it (for sensors with holes).
  int depth_window_px = 0;
};

struct AssessSettings {
  EmbodiedParameters embodied;
  QualitySettings quality;

  // Throws Error(kInvalid) naming the field ("assess.embodied.camera_min_range_m", ...).
  void Validate() const;
};

nlohmann::json ToJson(const AssessSettings& settings);
// Missing keys keep their defaults; wrong types -> Error(kParse); bad values -> Error(kInvalid).
AssessSettings AssessSettingsFromJson(const nlohmann::json& json);

}  // namespace eta
