#include "ui/displayed_view.hpp"

#include <limits>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"
#include "sim/render/visualize.hpp"

namespace eta::ui {
namespace {

double Number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j.at(key).is_null()) return std::numeric_limits<double>::quiet_NaN();
  return j.at(key).get<double>();
}

Criterion CriterionFromJson(const nlohmann::json& j) {
  Criterion c;
  const std::string verdict = j.value("verdict", "fail");
  c.verdict = verdict == "pass"      ? Verdict::kPass
              : verdict == "skipped" ? Verdict::kSkipped
                                     : Verdict::kFail;
  c.value = Number(j, "value");
  c.detail = j.value("detail", "");
  return c;
}

}  // namespace

DisplayedView LiveView(const WorkbenchSnapshot& snapshot) {
  DisplayedView view;
  view.key = "live:" + std::to_string(snapshot.version);
  if (snapshot.current_view >= 0 &&
      snapshot.current_view < static_cast<int>(snapshot.viewpoints.size())) {
    view.title = "live: t" + std::to_string(snapshot.current_view + 1) + " (o" +
                 std::to_string(snapshot.viewpoints[snapshot.current_view].group + 1) + ")";
  } else {
    view.title = "live";
  }
  view.rgb = snapshot.rgb;
  view.depth = snapshot.depth;
  view.depth_rgb = snapshot.depth_rgb;
  view.mask_rgb = snapshot.mask_rgb;
  view.decision = snapshot.decision;
  view.has_decision = snapshot.has_decision;
  view.has_truth = snapshot.truth_available;
  view.truth = snapshot.truth_rectangles;
  view.gripper_footprint = snapshot.gripper_footprint;
  view.truth_unavailable = snapshot.truth_unavailable_reason;
  if (snapshot.session_step >= 0) {
    view.session = snapshot.session_dir;
    view.session_step = snapshot.session_step;
  }
  return view;
}

ViewDecision DecisionFromJson(const nlohmann::json& candidates, const nlohmann::json& decision,
                              const std::string& where) {
  ViewDecision d;
  try {
    d.action =
        decision.value("action", "explore") == "grasp" ? ViewAction::kGrasp : ViewAction::kExplore;
    d.best = decision.value("best", -1);
    d.best_score = Number(decision, "best_score");
    d.epsilon = decision.value("epsilon", 4.0);
    d.reason = decision.value("reason", "");
    if (decision.contains("hull")) {
      const auto& hull = decision.at("hull");
      for (const auto& p : hull.value("polygon", nlohmann::json::array())) {
        d.hull.polygon.emplace_back(p.at(0).get<int>(), p.at(1).get<int>());
      }
      if (hull.contains("centroid") && hull.at("centroid").is_array()) {
        d.hull.centroid = {hull.at("centroid").at(0).get<double>(),
                           hull.at("centroid").at(1).get<double>()};
      }
    }
    for (const auto& c : candidates) {
      CandidateRecord r;
      r.index = c.value("index", 0);
      const auto& g = c.at("grasp");
      r.grasp.x = Number(g, "x");
      r.grasp.y = Number(g, "y");
      r.grasp.width = Number(g, "width");
      r.grasp.angle = Number(g, "angle");
      r.grasp.quality = Number(g, "quality");
      r.grasp.jaw = Number(g, "jaw");
      const auto& corners = c.at("corners");
      for (size_t k = 0; k < 4 && k < corners.size(); ++k) {
        r.rectangle.corners[k] = {corners[k].at(0).get<double>(), corners[k].at(1).get<double>()};
      }
      r.depth = CriterionFromJson(c.at("depth"));
      r.width = CriterionFromJson(c.at("width"));
      r.reachable = CriterionFromJson(c.at("reachable"));
      r.centre_on_mask = CriterionFromJson(c.at("centre_on_mask"));
      r.corners_off_hull = CriterionFromJson(c.at("corners_off_hull"));
      const auto& s = c.at("score");
      r.score.valid = s.value("valid", false);
      r.score.centroid_distance_px = Number(s, "centroid_distance_px");
      r.score.centre_term = Number(s, "centre_term");
      r.score.width_term = Number(s, "width_term");
      r.score.score = Number(s, "S");
      r.score.reason = s.value("reason", "");
      r.constraints_passed = c.value("constraints_passed", false);
      r.primary_passed = c.value("primary_passed", false);
      r.kept = c.value("kept", false);
      r.drop_reason = c.value("drop_reason", "");
      d.candidates.push_back(std::move(r));
    }
  } catch (const nlohmann::json::exception& e) {
    Fail(ErrorKind::kParse, where, e.what());
  }
  if (d.best >= static_cast<int>(d.candidates.size())) d.best = -1;
  return d;
}

DisplayedView LoadSessionView(const SessionReader& reader, int step) {
  const StepData data = reader.LoadStep(step);
  DisplayedView view;
  view.key = reader.dir().string() + ":" + std::to_string(step);
  view.session = reader.dir();
  view.session_step = step;
  const std::string name = reader.name().empty() ? reader.dir().filename().string() : reader.name();
  view.title = name + ", step " + std::to_string(step);
  view.truth_unavailable = "recorded step: no simulator truth";
  if (data.meta.contains("viewpoint") && data.meta.at("viewpoint").is_number_integer()) {
    view.title += "  t" + std::to_string(data.meta.at("viewpoint").get<int>() + 1);
  }
  view.rgb = data.rgb;
  view.depth = data.depth;
  if (!data.depth.empty()) view.depth_rgb = sim::ColouriseDepth(data.depth);
  if (!data.mask.empty()) view.mask_rgb = sim::MaskToRgb(data.mask);
  if (data.meta.contains("decision") && data.meta.at("decision").is_object()) {
    view.decision = DecisionFromJson(data.candidates, data.meta.at("decision"),
                                     (reader.dir() / "steps" / std::to_string(step)).string());
    view.has_decision = true;
  }
  return view;
}

}  // namespace eta::ui
