#pragma once
// The paper's Algorithm 1 as an explicit state machine. Step() advances exactly one thing: one
// viewpoint (move, capture, detect, segment, constrain and score, decide) or, after a view decided
// "grasp", the grasp execution. It runs the same headless, under the GUI's worker thread, and on
// the real robot: it touches the world only through the Robot and Camera interfaces.
#include <Eigen/Core>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/assess/assessor.hpp"
#include "engine/assess/settings.hpp"
#include "engine/explore/start_strategy.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/perception/segmenter.hpp"
#include "engine/robot.hpp"

namespace eta {

struct LoopSettings {
  ViewpointSettings viewpoints;
  AssessSettings assess;
  StartStrategy strategy = StartStrategy::kSequential;
  // Candidates (docs/method.md §6): every local maximum of the smoothed quality map at least
  // `candidate_spacing_px` apart and above `candidate_threshold`, at most `candidates_per_view`
  // (best q first). Chosen on validation objects (docs/results.md, "Candidate sweep"): with the
  // reference spacing of 20 px the peaks on a small object are suppressed by stronger ones on
  // the textured table beside it.
  int candidates_per_view = 200;
  int candidate_spacing_px = 2;
  double candidate_threshold = 0.2;
  bool execute_grasp = true;  // false: stop at the decision (no physics / no real motion)
  // false: visit every viewpoint even after one decided (`eta bench views`, the view profile);
  // the summary keeps the first decision, SG and the best group as they were then.
  bool stop_at_decision = true;
  uint64_t seed = 0;
};

nlohmann::json ToJson(const LoopSettings& settings);
// Missing keys keep the defaults; bad values throw Error(kParse / kInvalid) naming the key.
LoopSettings LoopSettingsFromJson(const nlohmann::json& json);
// Error(kInvalid) naming the field when a candidate setting is out of range.
void ValidateCandidateSettings(const LoopSettings& settings);

struct StepTimings {
  double move_ms = 0, capture_ms = 0, detect_ms = 0, segment_ms = 0, assess_ms = 0, execute_ms = 0;
  // Perception cost of a view: capture (render) + detect + segment + assess (hull and score).
  double perception_ms() const { return capture_ms + detect_ms + segment_ms + assess_ms; }
};

enum class StepKind { kView, kGrasp };

struct StepRecord {
  int index = 0;  // 0-based within the object's episode
  StepKind kind = StepKind::kView;
  int visit = -1;      // position in the visiting order
  int viewpoint = -1;  // 0-based trajectory index (t_{viewpoint+1})
  int group = -1;      // observation group (o_{group+1})
  bool reachable = true;
  Frame frame;
  cv::Mat mask;
  ViewDecision decision;                // kView: every candidate with its criteria, terms and score
  std::optional<WorldGrasp> grasp;      // kGrasp
  std::optional<GraspOutcome> outcome;  // kGrasp
  StepTimings timings;
  std::string message;
};

nlohmann::json ToJson(const StepRecord& step);  // metadata + decision; images are separate files

struct EpisodeSummary {
  std::string object;
  std::string category;
  StartStrategy strategy = StartStrategy::kSequential;
  int knowledge_group = 0;
  int views_visited = 0;       // SG: exploration steps until the grasp decision (or all views)
  bool decided_grasp = false;  // some view reached S >= epsilon
  int grasp_view = -1, grasp_group = -1, grasp_step = -1;
  double grasp_score = 0.0;
  ImageGrasp accepted;  // the executed candidate, in its view's pixels
  bool grasp_attempted = false, grasp_success = false;
  GraspResult grasp_result = GraspResult::kNotExecuted;
  std::string outcome_message;
  // The observation group whose best S was highest over the visited views (the knowledge label).
  int best_group = -1;
  double best_group_score = 0.0;

  double ee() const { return decided_grasp && views_visited > 0 ? 1.0 / views_visited : 0.0; }
};

nlohmann::json ToJson(const EpisodeSummary& summary);

class ExplorationLoop {
 public:
  // The references must outlive the loop. `reachability` may be null (criterion skipped).
  ExplorationLoop(Robot& robot, GraspDetector& detector, Segmenter& segmenter,
                  std::shared_ptr<const Reachability> reachability, LoopSettings settings);

  // Starts an episode on the object at `target` (world; the viewpoints look at it). For the KR
  // strategy `knowledge_group` is the observation predicted by the knowledge module (0 = new).
  void BeginObject(const std::string& name, const std::string& category,
                   const Eigen::Vector3d& target, int knowledge_group = 0);
  bool done() const { return phase_ == Phase::kDone || phase_ == Phase::kIdle; }
  StepRecord Step();

  const EpisodeSummary& summary() const { return summary_; }
  const std::vector<Viewpoint>& viewpoints() const { return viewpoints_; }
  const std::vector<int>& order() const { return order_; }
  int next_visit() const { return next_visit_; }
  const LoopSettings& settings() const { return settings_; }
  // The world grasp the robot executes for `candidate` seen from `camera` (docs/method.md §1,
  // with this loop's approach settings).
  WorldGrasp ToWorld(const CandidateRecord& candidate, const CameraPose& camera) const;
  // Changes take effect at the next Step (GUI sliders); the viewpoints at the next object.
  void set_settings(const LoopSettings& settings);
  int episodes_started() const { return episodes_; }

 private:
  enum class Phase { kIdle, kExploring, kGraspPending, kDone };
  StepRecord ViewStep();
  StepRecord GraspStep();

  Robot& robot_;
  GraspDetector& detector_;
  Segmenter& segmenter_;
  std::shared_ptr<const Reachability> reachability_;
  LoopSettings settings_;
  std::unique_ptr<GraspAssessor> assessor_;
  Phase phase_ = Phase::kIdle;
  std::vector<Viewpoint> viewpoints_;
  std::vector<int> order_;
  std::vector<double> group_best_;
  int next_visit_ = 0;
  int step_index_ = 0;
  int episodes_ = 0;
  EpisodeSummary summary_;
  std::optional<CandidateRecord> pending_;
  CameraPose pending_camera_;
};

}  // namespace eta
