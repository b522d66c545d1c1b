#pragma once
// What the camera and annotation panels show: either the live view of the worker or a step of a
// recorded session. Recorded steps are decoded from the session's files (candidates.json and
// step.json, documented in sessions/README.md) back into the loop's own structures.
#include <array>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/assess/assessor.hpp"
#include "engine/session/session.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {

struct DisplayedView {
  std::string key;    // changes whenever the pictures change (texture uploads)
  std::string title;  // "live: t3 (o1)", "session run-a, step 7"
  cv::Mat rgb, depth, depth_rgb, mask_rgb;
  ViewDecision decision;
  bool has_decision = false;
  // The simulator's ground truth projected into this view (live views of the simulated robot).
  bool has_truth = false;
  std::vector<GraspRectangle> truth;
  std::string truth_unavailable;  // why there is none
  // The fingertips of the decided grasp's gripper at its grasp pose, in this view's pixels (live
  // views with a decided grasp; empty otherwise).
  std::vector<std::array<Eigen::Vector2d, 4>> gripper_footprint;
  std::filesystem::path session;  // the session holding this view, empty when none
  int session_step = -1;          // its step index there, -1 when it is not a recorded step
};

DisplayedView LiveView(const WorkbenchSnapshot& snapshot);

// candidates.json + the step's meta.decision -> the decision the loop made (NaN written as null
// comes back as NaN). Throws Error(kParse) naming the step on malformed JSON.
ViewDecision DecisionFromJson(const nlohmann::json& candidates, const nlohmann::json& decision,
                              const std::string& where);

// Decodes one recorded step (images, candidates, decision) for display.
DisplayedView LoadSessionView(const SessionReader& reader, int step);

}  // namespace eta::ui
