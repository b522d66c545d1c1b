#pragma once
// The worker thread behind the GUI. It owns the simulated scenario, the robot and its own EGL
// context for camera rendering; the UI thread only posts commands and reads the latest published
// snapshot (a copy, swapped under one mutex), so nothing in the UI waits for physics, rendering,
// inference or session writes.
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/adapt/network_memory.hpp"
#include "engine/eval/rectangle_metric.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/knowledge/knowledge_module.hpp"
#include "engine/loop/episode.hpp"
#include "engine/loop/step_recorder.hpp"
#include "engine/robot_binding.hpp"
#include "engine/session/session.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/experiment/methods.hpp"
#include "sim/scenario/evaluation.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::ui {

// One view step of the current episode, for the S-per-step plot.
struct StepScore {
  int step = 0;
  int viewpoint = -1;
  int group = -1;
  double best_score = std::numeric_limits<double>::quiet_NaN();  // NaN: no kept candidate
  bool grasp = false;                                            // the view decided "grasp"
};

// What adapting on one object did to the network (docs/method.md §7, "Change and forgetting"):
// its top-1 on the object's t1 evaluation view (captured at setup, scored against the truth)
// when the object was set up and after its latest adaptation, and the top-1 accuracy on the
// held-out source split before its first adaptation and after its latest.
struct AdaptationEffect {
  bool t1_scored = false;  // a t1 view with ground truth was captured at setup
  int t1_truth_rectangles = 0;
  ImageGrasp top1_before;
  bool correct_before = false;
  int adaptations = 0;           // attempted on this object (automatic and "Adapt now")
  bool weights_changed = false;  // some adaptation was kept (not rolled back)
  bool scored_after = false;     // the t1 view was scored after an adaptation
  ImageGrasp top1_after;
  bool correct_after = false;
  bool moved = false;  // the top-1 moved (centre, angle or width) between before and after
  // Top-1 accuracy on the held-out source split (NaN: no source samples).
  double source_before = std::numeric_limits<double>::quiet_NaN();
  double source_after = std::numeric_limits<double>::quiet_NaN();
  int source_views = 0;
};

// One finished object of the sequence (EE, accuracy, loss and retrieval plots).
struct FinishedObject {
  std::string object;
  std::string category;
  int visit = 1;              // how many times this object has been met, this one included
  std::string start_network;  // the network it explored with and adapted from
  int views_visited = 0;
  double ee = 0.0;
  bool decided_grasp = false;
  bool grasp_success = false;
  bool evaluated = false;     // ground truth was computed (evaluation only)
  bool rect_correct = false;  // the decided grasp vs the ground truth in its view
  // Retrieval at the start of the object (NaN: knowledge off or an empty pool).
  double retrieval_similarity = std::numeric_limits<double>::quiet_NaN();
  bool retrieval_matched = false;
  int predicted_group = -1;
  double l_know = std::numeric_limits<double>::quiet_NaN();  // OPNet after its update
  // The adaptations run on this object (automatic after the episode, or "Adapt now").
  std::vector<AdaptReport> adaptations;
  AdaptationEffect effect;
};

// What the rectangle metric says about a step once ground truth exists for it.
struct AnnotationMetric {
  std::filesystem::path session;
  int step = -1;
  int truth_rectangles = 0;                 // merged ground truth (>= 2 accepting votes)
  std::vector<GraspMatch> candidate_match;  // per candidate of the step, in candidate order
  int chosen = -1;                          // the step's best candidate, -1 when none
  // Over every annotated step of the session with a best candidate.
  int session_annotated_steps = 0;
  int session_correct = 0;
  std::string message;
};

struct WorkbenchSnapshot {
  uint64_t version = 0;
  std::vector<sim::Drawable> drawables;  // scene + robot; meshes are shared and immutable
  std::vector<Viewpoint> viewpoints;
  std::vector<bool> reachable;  // per viewpoint
  int current_view = -1;
  Intrinsics intrinsics;
  CameraPose view_pose;  // of the current view
  cv::Mat rgb;           // CV_8UC3 of the current view
  cv::Mat depth;         // CV_32F metres
  cv::Mat depth_rgb;     // colour-mapped with scale bar
  cv::Mat mask_rgb;      // the mask the loop used (or the exact instance mask)
  // The object's ground truth (evaluation only, computed once at setup) projected into the
  // current view, for the camera view's truth toggle; nothing in the episode reads it.
  bool truth_available = false;
  std::string truth_unavailable_reason;
  int truth_grasps = 0;  // in the world
  std::vector<GraspRectangle> truth_rectangles;
  sim::ScenarioSettings scenario;
  std::string category;
  std::string backend = "simulated (Bullet)";
  bool real_robot_available = false;  // a real-robot backend can be switched to
  bool real_robot_active = false;
  // Dry run of the real robot: the motion waiting for the operator (empty: none).
  std::string confirmation;
  // The exploration loop (when weights are loaded): the last view step's assessment, the visiting
  // order, which viewpoints were visited, and the episode so far.
  bool loop_available = false;
  std::string loop_unavailable_reason;
  LoopSettings settings;
  bool running = false;
  double steps_per_second = 0.0;  // measured over the last run
  uint64_t loop_steps_total = 0;  // every loop step since the worker started
  bool episode_done = false;
  std::vector<int> order;
  std::vector<int> visited;
  ViewDecision decision;  // candidates with criteria, terms and S; hull and centroid
  bool has_decision = false;
  std::optional<WorldGrasp> chosen_grasp;  // the grasp decided (and executed) this episode
  // The poses the robot moves through for it (pre-grasp, grasp, lift), the finger gap it
  // approaches with, and the robot's gripper geometry: the 3D view's ghost gripper. The fingers'
  // tips at the grasp pose projected into the current view: the camera view's footprint.
  std::optional<GraspPoses> chosen_poses;
  double chosen_gap_m = 0.0;
  GraspMotion grasp_motion;
  std::vector<std::array<Eigen::Vector2d, 4>> gripper_footprint;
  std::vector<StepScore> step_scores;
  std::vector<FinishedObject> objects;  // finished episodes, in order
  // Knowledge and adaptation (ETA): what the current object retrieved, the pool, the last update.
  bool knowledge_available = false;
  std::string knowledge_unavailable_reason;
  RetrievalResult retrieval;  // of the current object
  size_t pool_entries = 0;
  double novelty_threshold = 0.0;  // the pool's: a similarity at or above it is a match
  bool auto_adapt = true;          // adapt GNet after every finished episode (the method)
  std::optional<AdaptReport> last_adaptation;
  int adaptations_total = 0;
  // The network the current object explores with and adapts from (docs/method.md §7; empty until
  // an episode begins) and the adaptation mode.
  std::optional<NetworkStart> start_network;
  std::string adapt_mode;
  AdaptationEffect current_effect;  // of the current object, so far
  std::string source_status;        // the source split's state ("16 held-out views", why none)
  std::vector<std::string> step_log;
  EpisodeSummary summary;
  // The live session every step is recorded into (empty: not recording) and the current view's
  // step index there (-1: the view is not a recorded step).
  std::filesystem::path session_dir;
  int session_step = -1;
  std::optional<AnnotationMetric> annotation_metric;
  std::string status;  // one line for the status bar
  std::string error;   // last error, if any (bad input never crashes the worker)
};

// Rectangles of one annotator for one session step, plus the votes of the step.
struct AnnotationRequest {
  std::filesystem::path session;
  int step = -1;
  std::string annotator;
  std::vector<GraspRectangle> rectangles;
  std::vector<RectangleVotes> votes;   // replaces the step's votes
  std::vector<ImageGrasp> candidates;  // the step's candidates, for the metric
  int chosen = -1;
};

struct WorkerCommand {
  enum class Kind {
    kLoadScenario,
    kMoveToView,
    kStep,
    kRun,  // step until the episode ends or kPause arrives
    kPause,
    kSetSettings,
    kSaveAnnotation,
    kAdaptNow,      // adapt GNet now on the current episode's pseudo-labels
    kResetGnet,     // GNet, the consolidated base and the buffer back to the source weights
    kSetAutoAdapt,  // flag: adapt after every finished episode
    kSetBackend,    // flag: true = the real robot, false = the simulated one
    kQuit
  };
  Kind kind = Kind::kQuit;
  sim::ScenarioSettings scenario;  // kLoadScenario
  int view = 0;                    // kMoveToView
  LoopSettings settings;           // kSetSettings
  AnnotationRequest annotation;    // kSaveAnnotation
  bool flag = false;               // kSetAutoAdapt, kSetBackend

  static WorkerCommand Of(Kind kind) {
    WorkerCommand c;
    c.kind = kind;
    return c;
  }
};

struct WorkerOptions {
  std::filesystem::path weights;  // GG-CNN weights; empty or missing: the loop is unavailable
  LoopSettings loop_settings;
  std::filesystem::path record_session;  // empty: steps are not recorded
  std::filesystem::path encoder;  // knowledge encoder; empty or missing: no retrieval / OPNet
  AdaptSettings adapt;            // test-time adaptation of GNet (docs/method.md §7)
  bool auto_adapt = true;         // adapt after every finished episode, as the method does
  bool evaluate = true;  // ground truth per object (evaluation only): accuracy, truth, t1 top-1
  // Source-domain samples, generated once into this folder: replayed by the adaptation and the
  // held-out split scored for forgetting. Empty: none (no replay, no forgetting measure).
  std::filesystem::path source_cache;
  int source_replay_samples = 16;
  int source_split_samples = 16;
  // The real-robot backend, built on the worker thread when the operator switches to it (empty:
  // none in this build). The simulated scenario stays loaded as the 3D view's twin.
  std::function<RobotBinding(sim::Scenario&)> real_robot;
};

class SimWorker {
 public:
  SimWorker(sim::ObjectCatalogue catalogue, const sim::ScenarioSettings& initial,
            WorkerOptions options);
  ~SimWorker();
  SimWorker(const SimWorker&) = delete;
  SimWorker& operator=(const SimWorker&) = delete;

  void Post(const WorkerCommand& command);
  std::shared_ptr<const WorkbenchSnapshot> Latest() const;
  const sim::ObjectCatalogue& catalogue() const { return catalogue_; }
  // Blocks until a snapshot with version >= `version` exists or `timeout_s` passes.
  bool WaitForVersion(uint64_t version, double timeout_s) const;
  // True while commands are queued, one is being applied or a run is in progress.
  bool Busy() const;

  // Real-robot operator controls, callable from the UI thread at any time (also while the worker
  // waits for a confirmation): answer the pending dry-run motion, STOP (declines a pending one),
  // resume, and the backend's status line ("" when no real robot was built).
  void AnswerConfirmation(bool send);
  void StopRobot();
  void ResumeRobot();
  std::string RobotStatus() const;

 private:
  void Run();
  void Apply(const WorkerCommand& command, WorkbenchSnapshot& state);
  void Publish(const WorkbenchSnapshot& state);

  void SetUpObject(WorkbenchSnapshot& state);
  bool EnsureDetector(WorkbenchSnapshot& state);
  void ShowTruth(const Frame* frame, WorkbenchSnapshot& state);
  void BeginEpisode(WorkbenchSnapshot& state);
  void ApplyStep(WorkbenchSnapshot& state);
  void Record(const StepRecord& step, WorkbenchSnapshot& state);
  void SaveAnnotation(const AnnotationRequest& request, WorkbenchSnapshot& state);
  void LoadKnowledge(WorkbenchSnapshot& state);
  void SetBackend(bool real, WorkbenchSnapshot& state);
  Robot& ActiveRobot();
  bool AskOperator(const std::string& description);
  void FinishEpisode(WorkbenchSnapshot& state);
  void AdaptNow(WorkbenchSnapshot& state);
  std::vector<TrainingSample> PrepareAdaptation(WorkbenchSnapshot& state);
  double SourceAccuracy();
  void ReportAdaptation(const AdaptReport& report, WorkbenchSnapshot& state);

  const sim::ObjectCatalogue catalogue_;
  WorkerOptions options_;
  sim::MeshLibrary meshes_;
  std::unique_ptr<sim::Scenario> scenario_;
  std::unique_ptr<GraspDetector> detector_;
  std::unique_ptr<Segmenter> segmenter_;
  std::unique_ptr<Episode> episode_;          // the current object's ETA pipeline
  std::unique_ptr<AdaptationMemory> memory_;  // where adaptation keeps its knowledge
  std::unique_ptr<KnowledgeModule> knowledge_;
  std::optional<RobotBinding> real_;  // built on first use, kept for the worker's life
  bool real_active_ = false;
  WorkbenchSnapshot* current_ = nullptr;  // the worker's state, for publishing from inside a step
  bool knowledge_tried_ = false;
  // Where the object was when it was set up (the evaluation's ground truth is taken there).
  Eigen::Isometry3d episode_object_pose_ = Eigen::Isometry3d::Identity();
  // Evaluation only, once per object at setup: its ground truth, its t1 evaluation view and the
  // network's top-1 there; what the adaptations did to it.
  std::vector<sim::TruthGrasp> truth_;
  bool truth_valid_ = false;
  std::string truth_missing_;  // why there is no truth for this object
  sim::Evaluation t1_evaluation_;
  sim::NetworkScore t1_before_;
  AdaptationEffect effect_;
  // Source samples, loaded at the first adaptation; the current weights' split accuracy (reset
  // when an adaptation changes them).
  std::optional<sim::SourceSamples> source_;
  bool source_tried_ = false;
  std::optional<double> source_accuracy_;
  FinishedObject pending_object_;  // filled by the episode's evaluation hook
  std::optional<SessionWriter> session_;
  std::optional<StepRecorder> recorder_;
  nlohmann::json session_objects_ = nlohmann::json::array();

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::deque<WorkerCommand> queue_;
  bool applying_ = false;
  bool running_ = false;  // guarded by mutex_
  std::shared_ptr<const WorkbenchSnapshot> latest_;
  // Operator channel, separate from the command queue (the worker may be blocked in a step).
  mutable std::mutex operator_mutex_;
  std::condition_variable operator_changed_;
  std::string pending_confirmation_;
  std::optional<bool> confirmation_answer_;
  bool quitting_ = false;
  std::optional<OperatorControls> operator_controls_;
  uint64_t version_ = 0;
  std::thread thread_;
};

// The rectangle metric of a session's decisions against its merged ground truth (>= 2 votes):
// every annotated step with a best candidate counts; fills the session_* fields of `metric`.
void EvaluateSessionDecisions(const SessionReader& reader, AnnotationMetric& metric);

}  // namespace eta::ui
