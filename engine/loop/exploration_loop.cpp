#include "engine/loop/exploration_loop.hpp"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"

namespace eta {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json ToJson(const LoopSettings& s) {
  return {{"viewpoints", ToJson(s.viewpoints)},
          {"assess", ToJson(s.assess)},
          {"strategy", std::string(ToString(s.strategy))},
          {"candidates_per_view", s.candidates_per_view},
          {"candidate_spacing_px", s.candidate_spacing_px},
          {"candidate_threshold", s.candidate_threshold},
          {"execute_grasp", s.execute_grasp},
          {"stop_at_decision", s.stop_at_decision},
          {"seed", s.seed}};
}

void ValidateCandidateSettings(const LoopSettings& s) {
  if (s.candidates_per_view < 1 || s.candidates_per_view > 5000) {
    Fail(ErrorKind::kInvalid, "loop settings: candidates_per_view", "expected 1..5000");
  }
  if (s.candidate_spacing_px < 1 || s.candidate_spacing_px > 100) {
    Fail(ErrorKind::kInvalid, "loop settings: candidate_spacing_px", "expected 1..100 pixels");
  }
  if (!(s.candidate_threshold >= 0.0 && s.candidate_threshold < 1.0)) {
    Fail(ErrorKind::kInvalid, "loop settings: candidate_threshold", "expected a quality in [0, 1)");
  }
}

LoopSettings LoopSettingsFromJson(const nlohmann::json& j) {
  LoopSettings s;
  if (!j.is_object()) Fail(ErrorKind::kParse, "loop settings", "expected a JSON object");
  try {
    if (j.contains("viewpoints")) s.viewpoints = ViewpointSettingsFromJson(j.at("viewpoints"));
    if (j.contains("assess")) s.assess = AssessSettingsFromJson(j.at("assess"));
    if (j.contains("strategy"))
      s.strategy = ParseStartStrategy(j.at("strategy").get<std::string>());
    if (j.contains("candidates_per_view"))
      s.candidates_per_view = j.at("candidates_per_view").get<int>();
    if (j.contains("candidate_spacing_px"))
      s.candidate_spacing_px = j.at("candidate_spacing_px").get<int>();
    if (j.contains("candidate_threshold"))
      s.candidate_threshold = j.at("candidate_threshold").get<double>();
    if (j.contains("execute_grasp")) s.execute_grasp = j.at("execute_grasp").get<bool>();
    if (j.contains("stop_at_decision")) s.stop_at_decision = j.at("stop_at_decision").get<bool>();
    if (j.contains("seed")) s.seed = j.at("seed").get<uint64_t>();
  } catch (const nlohmann::json::exception& e) {
    Fail(ErrorKind::kParse, "loop settings", e.what());
  }
  ValidateCandidateSettings(s);
  return s;
}

nlohmann::json ToJson(const StepRecord& step) {
  nlohmann::json j = {{"index", step.index},
                      {"kind", step.kind == StepKind::kView ? "view" : "grasp"},
                      {"visit", step.visit},
                      {"viewpoint", step.viewpoint},
                      {"group", step.group},
                      {"reachable", step.reachable},
                      {"message", step.message},
                      {"timings_ms",
                       {{"move", step.timings.move_ms},
                        {"capture", step.timings.capture_ms},
                        {"detect", step.timings.detect_ms},
                        {"segment", step.timings.segment_ms},
                        {"assess", step.timings.assess_ms},
                        {"execute", step.timings.execute_ms}}}};
  if (step.kind == StepKind::kView && step.reachable) {
    j["decision"] = ToJson(step.decision);
    const auto& k = step.frame.intrinsics;
    j["intrinsics"] = {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
                       {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
    const Eigen::Matrix4d m = step.frame.pose.camera_to_world.matrix();
    j["camera_to_world"] = std::vector<double>(m.data(), m.data() + 16);  // column-major
    j["stamp_s"] = step.frame.stamp_s;
  }
  if (step.grasp) {
    j["grasp"] = {{"centre", Vec(step.grasp->centre)},
                  {"approach", Vec(step.grasp->approach)},
                  {"closing_axis", Vec(step.grasp->closing_axis)},
                  {"opening_m", step.grasp->opening_m}};
  }
  if (step.outcome) {
    j["outcome"] = {
        {"attempted", step.outcome->attempted},     {"success", step.outcome->success},
        {"lifted_m", step.outcome->lifted_m},       {"finger_gap_m", step.outcome->finger_gap_m},
        {"result", ToString(step.outcome->result)}, {"message", step.outcome->message}};
  }
  return j;
}

nlohmann::json ToJson(const EpisodeSummary& s) {
  return {{"object", s.object},
          {"category", s.category},
          {"strategy", std::string(ToString(s.strategy))},
          {"knowledge_group", s.knowledge_group},
          {"steps", s.views_visited},
          {"ee", s.ee()},
          {"decided_grasp", s.decided_grasp},
          {"grasp_view", s.grasp_view},
          {"grasp_group", s.grasp_group},
          {"grasp_score", s.grasp_score},
          {"grasp_attempted", s.grasp_attempted},
          {"grasp_success", s.grasp_success},
          {"grasp_result", ToString(s.grasp_result)},
          {"outcome", s.outcome_message},
          {"best_group", s.best_group},
          {"best_group_score", s.best_group_score}};
}

ExplorationLoop::ExplorationLoop(Robot& robot, GraspDetector& detector, Segmenter& segmenter,
                                 std::shared_ptr<const Reachability> reachability,
                                 LoopSettings settings)
    : robot_(robot),
      detector_(detector),
      segmenter_(segmenter),
      reachability_(std::move(reachability)) {
  set_settings(settings);
}

void ExplorationLoop::set_settings(const LoopSettings& settings) {
  settings.viewpoints.Validate();
  ValidateCandidateSettings(settings);
  settings_ = settings;
  assessor_ = std::make_unique<GraspAssessor>(settings_.assess, reachability_);
}

void ExplorationLoop::BeginObject(const std::string& name, const std::string& category,
                                  const Eigen::Vector3d& target, int knowledge_group) {
  viewpoints_ = MakeViewpoints(settings_.viewpoints, target);
  const int groups = settings_.viewpoints.observation_groups;
  const int per_group = settings_.viewpoints.views_per_group;
  // Each object draws its own random start from (seed, episode number).
  const uint64_t seed = settings_.seed * 1000003ull + static_cast<uint64_t>(episodes_);
  order_ = VisitOrder(settings_.strategy, groups, per_group, seed,
                      settings_.strategy == StartStrategy::kKnowledge ? knowledge_group : 0);
  group_best_.assign(static_cast<size_t>(groups), -std::numeric_limits<double>::infinity());
  next_visit_ = 0;
  step_index_ = 0;
  pending_.reset();
  summary_ = EpisodeSummary{};
  summary_.object = name;
  summary_.category = category;
  summary_.strategy = settings_.strategy;
  summary_.knowledge_group = knowledge_group;
  phase_ = Phase::kExploring;
  ++episodes_;
}

StepRecord ExplorationLoop::Step() {
  if (phase_ == Phase::kIdle) Fail(ErrorKind::kRuntime, "exploration loop", "no object begun");
  if (phase_ == Phase::kDone) Fail(ErrorKind::kRuntime, "exploration loop", "episode is over");
  StepRecord record = phase_ == Phase::kGraspPending ? GraspStep() : ViewStep();
  record.index = step_index_++;
  return record;
}

WorldGrasp ExplorationLoop::ToWorld(const CandidateRecord& candidate,
                                    const CameraPose& camera) const {
  const EmbodiedParameters& e = settings_.assess.embodied;
  return ExecutableGrasp(*candidate.camera_grasp, camera, e.grasp_approach, robot_.max_opening_m(),
                         e.approach_margin_m);
}

StepRecord ExplorationLoop::ViewStep() {
  StepRecord record;
  record.kind = StepKind::kView;
  record.visit = next_visit_;
  record.viewpoint = order_[static_cast<size_t>(next_visit_)];
  const Viewpoint& view = viewpoints_[static_cast<size_t>(record.viewpoint)];
  record.group = view.group;
  ++next_visit_;
  auto t0 = Clock::now();
  const MotionResult moved = robot_.MoveCameraTo(view.pose);
  auto t1 = Clock::now();
  record.timings.move_ms = Ms(t0, t1);
  if (!moved.ok) {
    // An unreachable viewpoint costs no exploration step; it is recorded and skipped.
    record.reachable = false;
    record.message = "t" + std::to_string(record.viewpoint + 1) + " skipped: " + moved.message;
  } else {
    // After a decision (stop_at_decision off) the views are recorded, the summary is kept.
    const bool summarise = !summary_.decided_grasp;
    if (summarise) ++summary_.views_visited;
    record.frame = robot_.camera().Capture();
    auto t2 = Clock::now();
    record.timings.capture_ms = Ms(t1, t2);
    const PeakSettings peaks{settings_.candidate_spacing_px, settings_.candidate_threshold};
    const std::vector<ImageGrasp> candidates = detector_.Predict(
        record.frame.depth, std::nullopt, record.frame.rgb, settings_.candidates_per_view, peaks);
    auto t3 = Clock::now();
    record.timings.detect_ms = Ms(t2, t3);
    record.mask = segmenter_.Segment(record.frame);
    auto t4 = Clock::now();
    record.timings.segment_ms = Ms(t3, t4);
    record.decision = assessor_->Assess(record.frame, candidates, record.mask);
    record.timings.assess_ms = Ms(t4, Clock::now());
    const CandidateRecord* best = record.decision.best_candidate();
    if (best != nullptr && summarise) {
      double& group_best = group_best_[static_cast<size_t>(view.group)];
      if (best->score.score > group_best) group_best = best->score.score;
      if (group_best > summary_.best_group_score || summary_.best_group < 0) {
        summary_.best_group = view.group;
        summary_.best_group_score = group_best;
      }
    }
    char text[160];
    std::snprintf(text, sizeof(text), "t%d (o%d): %zu candidates, %s", record.viewpoint + 1,
                  view.group + 1, record.decision.candidates.size(),
                  record.decision.reason.c_str());
    record.message = text;
    if (record.decision.action == ViewAction::kGrasp && summarise) {
      const CandidateRecord& best = *record.decision.best_candidate();
      summary_.decided_grasp = true;
      summary_.grasp_view = record.viewpoint;
      summary_.grasp_group = view.group;
      summary_.grasp_step = record.visit;
      summary_.grasp_score = best.score.score;
      summary_.accepted = best.grasp;
      if (!settings_.stop_at_decision) {
        // Visit on (the view profile); nothing is executed.
      } else if (settings_.execute_grasp && best.camera_grasp) {
        pending_ = best;
        pending_camera_ = record.frame.pose;
        phase_ = Phase::kGraspPending;
        return record;
      } else {
        phase_ = Phase::kDone;
        return record;
      }
    }
  }
  if (next_visit_ >= static_cast<int>(order_.size())) {
    phase_ = Phase::kDone;
    if (!summary_.decided_grasp) summary_.outcome_message = "no view reached epsilon";
  }
  return record;
}

StepRecord ExplorationLoop::GraspStep() {
  StepRecord record;
  record.kind = StepKind::kGrasp;
  record.viewpoint = summary_.grasp_view;
  record.group = summary_.grasp_group;
  const WorldGrasp grasp = ToWorld(*pending_, pending_camera_);
  const auto t0 = Clock::now();
  const GraspOutcome outcome = robot_.ExecuteGrasp(grasp);
  record.timings.execute_ms = Ms(t0, Clock::now());
  record.grasp = grasp;
  record.outcome = outcome;
  record.message =
      std::string("grasp ") + (outcome.success ? "succeeded: " : "failed: ") + outcome.message;
  summary_.grasp_attempted = outcome.attempted;
  summary_.grasp_success = outcome.success;
  summary_.grasp_result = outcome.result;
  summary_.outcome_message = outcome.message;
  pending_.reset();
  phase_ = Phase::kDone;
  return record;
}

}  // namespace eta
