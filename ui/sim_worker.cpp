#include "ui/sim_worker.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/visualize.hpp"
#include "sim/truth/antipodal.hpp"
#include "sim/truth/scenario_truth.hpp"

namespace eta::ui {
namespace {

constexpr size_t kMaxLogLines = 200;

void Log(WorkbenchSnapshot& state, std::string line) {
  state.step_log.push_back(std::move(line));
  if (state.step_log.size() > kMaxLogLines) {
    state.step_log.erase(state.step_log.begin(),
                         state.step_log.begin() + (state.step_log.size() - kMaxLogLines));
  }
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// The fingertip faces of the gripper at `tcp` projected into `frame` (the camera view's footprint);
// a finger whose tip leaves the image plane is left out.
std::vector<std::array<Eigen::Vector2d, 4>> FingertipFootprint(const Eigen::Isometry3d& tcp,
                                                               double gap_m,
                                                               const GraspMotion& motion,
                                                               const Frame& frame) {
  std::vector<std::array<Eigen::Vector2d, 4>> footprint;
  const int tip_face[4] = {4, 5, 7, 6};  // FingerBoxCorners' bit-2 corners, in ring order
  for (const auto& finger : FingerBoxCorners(tcp, gap_m, motion)) {
    std::array<Eigen::Vector2d, 4> quad;
    bool visible = true;
    for (int i = 0; i < 4 && visible; ++i) {
      const auto pixel = ProjectWorld(frame.intrinsics, frame.pose, finger[tip_face[i]]);
      visible = pixel.has_value();
      if (pixel) quad[i] = *pixel;
    }
    if (visible) footprint.push_back(quad);
  }
  return footprint;
}

}  // namespace

SimWorker::SimWorker(sim::ObjectCatalogue catalogue, const sim::ScenarioSettings& initial,
                     WorkerOptions options)
    : catalogue_(std::move(catalogue)), options_(std::move(options)) {
  latest_ = std::make_shared<WorkbenchSnapshot>();
  WorkerCommand load = WorkerCommand::Of(WorkerCommand::Kind::kLoadScenario);
  load.scenario = initial;
  queue_.push_back(load);
  queue_.push_back(WorkerCommand::Of(WorkerCommand::Kind::kMoveToView));
  thread_ = std::thread([this] { Run(); });
}

SimWorker::~SimWorker() {
  {
    // A step blocked on an operator confirmation gets "declined", so the worker can finish.
    std::lock_guard<std::mutex> lock(operator_mutex_);
    quitting_ = true;
  }
  operator_changed_.notify_all();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.clear();
    running_ = false;
    queue_.push_back(WorkerCommand::Of(WorkerCommand::Kind::kQuit));
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SimWorker::Post(const WorkerCommand& command) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Pause takes effect before anything else queued, so a run stops at the next step boundary.
    if (command.kind == WorkerCommand::Kind::kPause) running_ = false;
    queue_.push_back(command);
  }
  changed_.notify_all();
}

std::shared_ptr<const WorkbenchSnapshot> SimWorker::Latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

bool SimWorker::WaitForVersion(uint64_t version, double timeout_s) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                           [&] { return version_ >= version; });
}

bool SimWorker::Busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return applying_ || running_ || !queue_.empty();
}

void SimWorker::AnswerConfirmation(bool send) {
  {
    std::lock_guard<std::mutex> lock(operator_mutex_);
    if (pending_confirmation_.empty()) return;
    confirmation_answer_ = send;
  }
  operator_changed_.notify_all();
}

void SimWorker::StopRobot() {
  std::function<void()> stop;
  {
    std::lock_guard<std::mutex> lock(operator_mutex_);
    if (operator_controls_ && operator_controls_->stop) stop = operator_controls_->stop;
  }
  if (stop) stop();
  AnswerConfirmation(false);
  std::lock_guard<std::mutex> lock(mutex_);
  running_ = false;  // and the run ends at the next step boundary
}

void SimWorker::ResumeRobot() {
  std::function<void()> resume;
  {
    std::lock_guard<std::mutex> lock(operator_mutex_);
    if (operator_controls_ && operator_controls_->resume) resume = operator_controls_->resume;
  }
  if (resume) resume();
}

std::string SimWorker::RobotStatus() const {
  std::function<std::string()> status;
  {
    std::lock_guard<std::mutex> lock(operator_mutex_);
    if (operator_controls_ && operator_controls_->status) status = operator_controls_->status;
  }
  return status ? status() : std::string();
}

bool SimWorker::AskOperator(const std::string& description) {
  {
    std::lock_guard<std::mutex> lock(operator_mutex_);
    if (quitting_) return false;
    pending_confirmation_ = description;
    confirmation_answer_.reset();
  }
  if (current_ != nullptr) {
    current_->confirmation = description;
    current_->status = "dry run: confirm or decline the motion";
    Publish(*current_);
  }
  bool send = false;
  {
    std::unique_lock<std::mutex> lock(operator_mutex_);
    operator_changed_.wait(lock, [&] { return confirmation_answer_.has_value() || quitting_; });
    send = !quitting_ && confirmation_answer_.value_or(false);
    pending_confirmation_.clear();
    confirmation_answer_.reset();
  }
  if (current_ != nullptr) {
    current_->confirmation.clear();
    Log(*current_, send ? "operator sent the motion" : "operator declined the motion");
    Publish(*current_);
  }
  return send;
}

Robot& SimWorker::ActiveRobot() {
  if (real_active_ && real_) return *real_->robot;
  if (!scenario_) Fail(ErrorKind::kRuntime, "workbench", "no scenario loaded");
  return scenario_->robot();
}

void SimWorker::SetBackend(bool real, WorkbenchSnapshot& state) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  if (real) {
    if (!options_.real_robot)
      Fail(ErrorKind::kUnsupported, "backend", "this build has no real-robot backend");
    if (!scenario_) Fail(ErrorKind::kRuntime, "workbench", "no scenario loaded");
    if (!real_) {
      RobotBinding binding = options_.real_robot(*scenario_);  // throws: stays simulated
      if (binding.robot == nullptr)
        Fail(ErrorKind::kRuntime, "backend", "the real-robot backend returned no robot");
      if (binding.controls && binding.controls->set_confirmation) {
        binding.controls->set_confirmation(
            [this](const std::string& description) { return AskOperator(description); });
      }
      {
        std::lock_guard<std::mutex> lock(operator_mutex_);
        operator_controls_ = binding.controls;
      }
      real_ = std::move(binding);
    }
    real_active_ = true;
    state.backend = real_->robot->name();
  } else {
    real_active_ = false;
    state.backend = "simulated (Bullet)";
  }
  state.real_robot_active = real_active_;
  ShowTruth(nullptr, state);  // the real robot has none; the simulated one's returns next view
  BeginEpisode(state);
  state.status = "backend: " + state.backend;
  Log(state, state.status);
}

void SimWorker::Publish(const WorkbenchSnapshot& state) {
  auto copy = std::make_shared<WorkbenchSnapshot>(state);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    copy->running = running_;
    copy->version = ++version_;
    latest_ = std::move(copy);
  }
  changed_.notify_all();
}

void SimWorker::Run() {
  WorkbenchSnapshot state;
  state.real_robot_available = static_cast<bool>(options_.real_robot);
  state.source_status = options_.source_cache.empty()
                            ? "no source samples (no cache folder): no replay, no forgetting"
                            : "source samples load at the first adaptation";
  current_ = &state;
  std::unique_ptr<sim::GlContext> context;
  try {
    context = sim::CreateHeadlessContext();
  } catch (const Error& e) {
    state.error = e.what();
    state.status = "no OpenGL context for the camera: " + state.error;
    Publish(state);
  }
  auto run_started = std::chrono::steady_clock::now();
  int run_steps = 0;
  while (true) {
    WorkerCommand command;
    bool run_step = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty() || running_; });
      if (!queue_.empty()) {
        command = queue_.front();
        queue_.pop_front();
      } else {
        run_step = true;  // a run in progress, nothing else asked for
      }
      applying_ = true;
    }
    if (!run_step && command.kind == WorkerCommand::Kind::kQuit) break;
    if (context) {
      try {
        state.error.clear();
        if (run_step) {
          ApplyStep(state);
          ++run_steps;
          state.steps_per_second =
              run_steps / std::max(1e-6, Seconds(std::chrono::steady_clock::now() - run_started));
          if (state.episode_done) {
            std::lock_guard<std::mutex> lock(mutex_);
            running_ = false;
          }
        } else if (command.kind == WorkerCommand::Kind::kRun) {
          if (!episode_)
            Fail(ErrorKind::kRuntime, "workbench",
                 "the loop is unavailable: " + state.loop_unavailable_reason);
          std::lock_guard<std::mutex> lock(mutex_);
          running_ = !episode_->done();
          run_started = std::chrono::steady_clock::now();
          run_steps = 0;
        } else {
          Apply(command, state);
        }
      } catch (const std::exception& e) {
        // Bad input (a broken mesh, an unreachable view) is reported, never fatal.
        state.error = e.what();
        state.status = "error: " + state.error;
        std::lock_guard<std::mutex> lock(mutex_);
        running_ = false;
      }
    }
    if (scenario_) state.drawables = scenario_->Drawables();
    // Publish before the worker reads as idle: whoever waits for !Busy() then sees this state.
    Publish(state);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      applying_ = false;
    }
    changed_.notify_all();
  }
  // Camera renderers die with the scenario, while the context is still current.
  current_ = nullptr;
  episode_.reset();
  real_.reset();
  scenario_.reset();
}

void SimWorker::Apply(const WorkerCommand& command, WorkbenchSnapshot& state) {
  switch (command.kind) {
    case WorkerCommand::Kind::kLoadScenario: {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        running_ = false;
      }
      episode_.reset();
      scenario_.reset();
      {
        // The robot is built with the loop's finger depth (docs/method.md §1).
        sim::ScenarioSettings scenario = command.scenario;
        scenario.finger_depth_m = options_.loop_settings.assess.embodied.finger_depth_m;
        scenario_ = std::make_unique<sim::Scenario>(catalogue_, meshes_, scenario);
      }
      // What survives a new object: the sequence's results, the log, the session.
      WorkbenchSnapshot next;
      next.objects = std::move(state.objects);
      next.step_log = std::move(state.step_log);
      next.session_dir = state.session_dir;
      next.annotation_metric = state.annotation_metric;
      next.steps_per_second = state.steps_per_second;
      next.loop_steps_total = state.loop_steps_total;
      next.last_adaptation = state.last_adaptation;
      next.adaptations_total = state.adaptations_total;
      next.backend = state.backend;
      next.real_robot_available = state.real_robot_available;
      next.real_robot_active = state.real_robot_active;
      next.source_status = state.source_status;
      state = std::move(next);
      state.auto_adapt = options_.auto_adapt;
      state.scenario = command.scenario;
      state.settings = options_.loop_settings;
      state.category = scenario_->object().category;
      state.viewpoints =
          MakeViewpoints(options_.loop_settings.viewpoints, scenario_->ObjectCentre());
      for (const auto& v : state.viewpoints) {
        state.reachable.push_back(scenario_->robot().CameraPoseReachable(v.pose));
      }
      state.intrinsics = scenario_->robot().camera().intrinsics();
      SetUpObject(state);
      BeginEpisode(state);
      state.status = "loaded " + command.scenario.object + " (" + state.category + "), " +
                     std::string(sim::ToString(command.scenario.domain)) + " domain, seed " +
                     std::to_string(command.scenario.seed);
      Log(state, state.status);
      break;
    }
    case WorkerCommand::Kind::kMoveToView: {
      if (!scenario_) Fail(ErrorKind::kRuntime, "workbench", "no scenario loaded");
      if (command.view < 0 || command.view >= static_cast<int>(state.viewpoints.size())) {
        Fail(ErrorKind::kInvalid, "workbench", "no viewpoint " + std::to_string(command.view));
      }
      Robot& robot = ActiveRobot();
      const MotionResult moved = robot.MoveCameraTo(state.viewpoints[command.view].pose);
      if (!moved.ok) {
        Fail(ErrorKind::kInvalid, "viewpoint " + std::to_string(command.view), moved.message);
      }
      const Frame frame = robot.camera().Capture();
      state.current_view = command.view;
      state.view_pose = frame.pose;
      state.rgb = frame.rgb;
      state.depth = frame.depth;
      state.depth_rgb = sim::ColouriseDepth(frame.depth);
      state.mask_rgb =
          frame.instance_ids.empty()
              ? cv::Mat()  // a real camera has no instance ids
              : sim::MaskToRgb(frame.instance_ids == static_cast<int>(scenario_->object_id()));
      ShowTruth(&frame, state);
      state.has_decision = false;
      state.session_step = -1;
      state.status = "view t" + std::to_string(command.view + 1) + " (o" +
                     std::to_string(state.viewpoints[command.view].group + 1) + ")";
      break;
    }
    case WorkerCommand::Kind::kStep:
      ApplyStep(state);
      break;
    case WorkerCommand::Kind::kSetSettings: {
      command.settings.assess.Validate();
      command.settings.viewpoints.Validate();
      ValidateCandidateSettings(command.settings);
      options_.loop_settings = command.settings;
      if (episode_) {
        EpisodeSettings applied = episode_->settings();
        applied.loop = command.settings;
        episode_->set_settings(applied);
        state.settings = episode_->loop().settings();
      } else {
        state.settings = command.settings;
      }
      state.status = "settings applied (strategy and viewpoints from the next object)";
      break;
    }
    case WorkerCommand::Kind::kSaveAnnotation:
      SaveAnnotation(command.annotation, state);
      break;
    case WorkerCommand::Kind::kAdaptNow:
      AdaptNow(state);
      break;
    case WorkerCommand::Kind::kResetGnet:
      if (!memory_ || !detector_) {
        state.status = "no GNet loaded";
        break;
      }
      memory_->ResetToSource(detector_->network());
      source_accuracy_.reset();
      state.start_network = NetworkStart{};  // the source, from now on
      state.status = "GNet reset to the source weights (the consolidated base and its buffer too)";
      Log(state, state.status);
      break;
    case WorkerCommand::Kind::kSetBackend:
      SetBackend(command.flag, state);
      break;
    case WorkerCommand::Kind::kSetAutoAdapt:
      options_.auto_adapt = command.flag;
      state.auto_adapt = command.flag;
      if (episode_) {
        EpisodeSettings settings = episode_->settings();
        settings.adapt.enabled = command.flag;
        episode_->set_settings(settings);
      }
      state.status = command.flag ? "GNet adapts after every finished object"
                                  : "automatic adaptation off (use Adapt now)";
      break;
    case WorkerCommand::Kind::kRun:
    case WorkerCommand::Kind::kPause:
    case WorkerCommand::Kind::kQuit:
      break;
  }
}

void SimWorker::LoadKnowledge(WorkbenchSnapshot& state) {
  if (knowledge_tried_) {
    state.knowledge_available = knowledge_ != nullptr;
    if (knowledge_) {
      state.pool_entries = knowledge_->pool().size();
      state.novelty_threshold = knowledge_->pool().novelty_threshold();
    }
    return;
  }
  knowledge_tried_ = true;
  if (options_.encoder.empty() || !std::filesystem::exists(options_.encoder)) {
    state.knowledge_unavailable_reason = options_.encoder.empty()
                                             ? "no encoder given (--encoder FILE)"
                                             : "encoder not found: " + options_.encoder.string();
    return;
  }
  try {
    const LoopSettings& loop = options_.loop_settings;
    knowledge_ = std::make_unique<KnowledgeModule>(ImageEncoder::Load(options_.encoder),
                                                   loop.viewpoints, kDefaultNoveltyThreshold,
                                                   OpNetSettings{}, state.scenario.seed);
    state.knowledge_available = true;
  } catch (const std::exception& e) {
    // A broken encoder file disables knowledge; the loop itself still runs.
    state.knowledge_unavailable_reason = e.what();
    Log(state, std::string("knowledge disabled: ") + e.what());
  }
}

bool SimWorker::EnsureDetector(WorkbenchSnapshot& state) {
  if (detector_) return true;
  if (options_.weights.empty() || !std::filesystem::exists(options_.weights)) {
    state.loop_unavailable_reason = options_.weights.empty()
                                        ? "no GG-CNN weights given (start with --weights FILE)"
                                        : "weights not found: " + options_.weights.string();
    return false;
  }
  detector_ = std::make_unique<GraspDetector>(GraspDetector::Load(options_.weights));
  memory_ = std::make_unique<AdaptationMemory>(detector_->network(), options_.adapt);
  state.adapt_mode = ToString(options_.adapt.mode);
  return true;
}

// Evaluation only, once per object and before anything moves it (docs/method.md §8): the ground
// truth at its pose, the t1 evaluation view and the network's top-1 there. The episode never
// reads any of it; the camera view draws the truth, the plots tab what the adaptation changed.
void SimWorker::SetUpObject(WorkbenchSnapshot& state) {
  episode_object_pose_ = scenario_->scene().ObjectPose(scenario_->object_id());
  truth_.clear();
  truth_valid_ = false;
  t1_evaluation_ = sim::Evaluation{};
  t1_before_ = sim::NetworkScore{};
  effect_ = AdaptationEffect{};
  state.current_effect = effect_;
  state.truth_grasps = 0;
  truth_missing_ =
      real_active_ ? "set up on the real robot: reload it for its ground truth" : "no ground truth";
  if (options_.evaluate && !real_active_) {
    // The truth can take seconds: say so while the worker computes it.
    state.status =
        "computing the ground truth of " + scenario_->object().name + " (evaluation only)";
    state.drawables = scenario_->Drawables();
    state.loop_unavailable_reason = "setting up the object";
    Publish(state);
    try {
      truth_ = sim::ScenarioTruthGrasps(*scenario_, state.scenario.seed, episode_object_pose_);
      truth_valid_ = true;
    } catch (const std::exception& e) {
      // An object without truth still loads; the toggle says why there is none.
      truth_missing_ = std::string("no ground truth: ") + e.what();
      Log(state, truth_missing_);
    }
    state.truth_grasps = static_cast<int>(truth_.size());
  }
  ShowTruth(nullptr, state);
  if (!truth_valid_ || !EnsureDetector(state)) return;
  t1_evaluation_ =
      sim::CaptureEvaluation(scenario_->robot(), state.viewpoints, truth_, sim::EvalViews::kFirst);
  if (t1_evaluation_.views.empty()) return;  // no reachable viewpoint
  t1_before_ = sim::ScoreNetwork(*detector_, t1_evaluation_);
  effect_.t1_scored = true;
  effect_.t1_truth_rectangles = static_cast<int>(t1_evaluation_.views.front().truth.size());
  effect_.top1_before = t1_before_.top1.front();
  effect_.correct_before = t1_before_.view_correct.front();
  state.current_effect = effect_;
}

void SimWorker::ShowTruth(const Frame* frame, WorkbenchSnapshot& state) {
  state.truth_rectangles.clear();
  state.truth_available = truth_valid_ && !real_active_;
  if (real_active_) {
    state.truth_unavailable_reason = "real robot: no ground truth";
  } else if (!options_.evaluate) {
    state.truth_unavailable_reason = "evaluation off: no ground truth";
  } else {
    state.truth_unavailable_reason = truth_valid_ ? std::string() : truth_missing_;
  }
  if (state.truth_available && frame != nullptr) {
    state.truth_rectangles = sim::ProjectTruthGrasps(truth_, frame->intrinsics, frame->pose);
  }
}

void SimWorker::BeginEpisode(WorkbenchSnapshot& state) {
  episode_.reset();
  state.loop_available = false;
  if (!EnsureDetector(state)) return;
  // The robot the loop drives: the simulated one, or the real one (its own segmenter, IK and
  // target; the simulated scenario stays loaded as the 3D view's twin).
  const bool real = real_active_ && real_;
  Robot& robot = ActiveRobot();
  const Eigen::Vector3d target = real && real_->target ? *real_->target : scenario_->ObjectCentre();
  segmenter_ =
      std::make_unique<InstanceMaskSegmenter>(static_cast<int32_t>(scenario_->object_id()));
  Segmenter& segmenter = real && real_->segmenter ? *real_->segmenter : *segmenter_;
  const std::shared_ptr<const Reachability> reachability =
      real ? real_->reachability
           : std::make_shared<IkReachability>(scenario_->robot().arm(),
                                              scenario_->robot().grasp_motion());
  if (real) {
    state.viewpoints = MakeViewpoints(options_.loop_settings.viewpoints, target);
    state.reachable.clear();
    for (const auto& v : state.viewpoints)
      state.reachable.push_back(robot.CameraPoseReachable(v.pose));
  }
  // Knowledge (when an encoder is available) runs inside the episode: I_t1 -> f_I -> top entry
  // -> OPNet's start group, which steers the loop under the knowledge strategy.
  LoadKnowledge(state);
  EpisodeSettings settings{options_.loop_settings, options_.adapt};
  settings.adapt.enabled = options_.auto_adapt;
  EpisodeHooks hooks;
  // Evaluation only, before GNet adapts: the decided grasp against the object's ground truth in
  // its view (a real cell has no simulator truth).
  hooks.before_adapt = [this](const std::vector<StepRecord>& steps) {
    if (!truth_valid_ || real_active_ || !episode_->loop().summary().decided_grasp) return;
    pending_object_.rect_correct = sim::DecidedGraspMatchesTruth(truth_, steps);
    pending_object_.evaluated = true;
  };
  episode_ = std::make_unique<Episode>(robot, *detector_, segmenter, reachability, knowledge_.get(),
                                       settings, hooks);
  episode_->set_memory(memory_.get());
  EpisodeObject object;
  object.name = scenario_->object().name;
  object.category = scenario_->object().category;
  object.target = target;
  object.seed = state.scenario.seed;
  object.provenance = "workbench, seed " + std::to_string(state.scenario.seed);
  episode_->Begin(object);
  state.retrieval = episode_->retrieval();
  state.start_network = episode_->start();
  // The t1 top-1 "before" is the network this object starts from, loaded by Begin.
  if (effect_.t1_scored && !real_active_) {
    t1_before_ = sim::ScoreNetwork(*detector_, t1_evaluation_);
    effect_.top1_before = t1_before_.top1.front();
    effect_.correct_before = t1_before_.view_correct.front();
    state.current_effect = effect_;
  }
  state.settings = episode_->loop().settings();
  state.loop_available = true;
  state.episode_done = false;
  state.order = episode_->loop().order();
  state.visited.clear();
  state.step_scores.clear();
  state.has_decision = false;
  state.chosen_grasp.reset();
  state.chosen_poses.reset();
  state.gripper_footprint.clear();
}

void SimWorker::Record(const StepRecord& step, WorkbenchSnapshot& state) {
  state.session_step = -1;
  if (options_.record_session.empty() || step.frame.rgb.empty()) return;
  if (!session_) {
    SessionInfo info;
    info.settings = ToJson(state.settings);
    info.seed = state.scenario.seed;
    info.name = "workbench";
    info.models = {{"gnet", options_.weights.filename().string()}};
    session_.emplace(std::filesystem::exists(options_.record_session / "manifest.json")
                         ? SessionWriter::Resume(options_.record_session)
                         : SessionWriter::Create(options_.record_session, info));
    recorder_.emplace(*session_);
    state.session_dir = session_->dir();
  }
  state.session_step =
      recorder_->Record(step, state.scenario.object, static_cast<int>(state.objects.size()));
}

void SimWorker::ApplyStep(WorkbenchSnapshot& state) {
  if (!episode_) {
    Fail(ErrorKind::kRuntime, "workbench",
         "the loop is unavailable: " + state.loop_unavailable_reason);
  }
  if (episode_->done()) {
    Fail(ErrorKind::kRuntime, "workbench", "episode finished; reset or take the next object");
  }
  const StepRecord& step = episode_->Step();
  ++state.loop_steps_total;
  Log(state, "step " + std::to_string(step.index) + ": " + step.message);
  if (step.kind == StepKind::kView && step.reachable) {
    state.current_view = step.viewpoint;
    state.view_pose = step.frame.pose;
    state.visited.push_back(step.viewpoint);
    state.rgb = step.frame.rgb;
    state.depth = step.frame.depth;
    state.depth_rgb = sim::ColouriseDepth(step.frame.depth);
    state.mask_rgb = sim::MaskToRgb(step.mask);
    ShowTruth(&step.frame, state);
    state.decision = step.decision;
    state.has_decision = true;
    StepScore score;
    score.step = step.index;
    score.viewpoint = step.viewpoint;
    score.group = step.group;
    score.best_score = step.decision.best_score;
    score.grasp = step.decision.action == ViewAction::kGrasp;
    state.step_scores.push_back(score);
    const CandidateRecord* best = step.decision.best_candidate();
    if (score.grasp && best != nullptr && best->camera_grasp) {
      // The decided grasp in the world, drawn in the 3D view before it is executed.
      Robot& robot = ActiveRobot();
      state.chosen_grasp = episode_->loop().ToWorld(*best, step.frame.pose);
      // The ghost: the poses the robot will move through, before it moves.
      state.grasp_motion = robot.grasp_motion();
      state.chosen_poses = PlanGraspPoses(*state.chosen_grasp, state.grasp_motion);
      state.chosen_gap_m = state.chosen_grasp->ApproachOpening(robot.max_opening_m());
      state.gripper_footprint = FingertipFootprint(state.chosen_poses->grasp, state.chosen_gap_m,
                                                   state.grasp_motion, step.frame);
    }
  } else if (step.kind == StepKind::kView) {
    state.visited.push_back(step.viewpoint);
  }
  if (step.grasp) state.chosen_grasp = *step.grasp;
  Record(step, state);
  state.summary = episode_->loop().summary();
  state.episode_done = episode_->done();
  state.status = step.message;
  if (state.episode_done) FinishEpisode(state);
}

void SimWorker::FinishEpisode(WorkbenchSnapshot& state) {
  pending_object_ = FinishedObject{};
  const std::vector<TrainingSample> replay =
      options_.auto_adapt ? PrepareAdaptation(state) : std::vector<TrainingSample>{};
  // The evaluation hook, the adaptation (replaying source samples), the knowledge update.
  const EpisodeResult finished = episode_->Finish(replay);
  FinishedObject result = pending_object_;
  result.effect = effect_;
  result.object = state.summary.object;
  result.category = state.summary.category;
  result.start_network = finished.start.Describe();
  for (const FinishedObject& earlier : state.objects)
    if (earlier.object == result.object) ++result.visit;
  result.views_visited = state.summary.views_visited;
  result.ee = state.summary.ee();
  result.decided_grasp = state.summary.decided_grasp;
  result.grasp_success = state.summary.grasp_success;
  if (state.retrieval.queried && state.retrieval.entry >= 0) {
    result.retrieval_similarity = state.retrieval.similarity;
    result.retrieval_matched = state.retrieval.matched;
    result.predicted_group = state.retrieval.predicted_group;
  }
  if (finished.pool_added) result.l_know = finished.l_know;
  if (knowledge_) {
    state.pool_entries = knowledge_->pool().size();
    state.novelty_threshold = knowledge_->pool().novelty_threshold();
  }
  state.objects.push_back(result);
  if (session_) {
    session_objects_.push_back(ToJson(state.summary));
    session_->SetObjects(session_objects_);
  }
  char text[200];
  std::snprintf(text, sizeof(text), "episode done: SG = %d, EE = %.3f, grasp %s",
                state.summary.views_visited, state.summary.ee(),
                state.summary.grasp_attempted
                    ? (state.summary.grasp_success ? "succeeded" : "failed")
                    : "not attempted");
  Log(state, text);
  state.status = text;
  if (options_.auto_adapt) ReportAdaptation(finished.adapt, state);
}

void SimWorker::AdaptNow(WorkbenchSnapshot& state) {
  if (!episode_) {
    Fail(ErrorKind::kRuntime, "adapt", "the loop is unavailable: " + state.loop_unavailable_reason);
  }
  const std::vector<TrainingSample> replay = PrepareAdaptation(state);
  ReportAdaptation(episode_->Adapt(replay), state);
}

// Before an adaptation: the source samples (generated once into the cache folder; replayed
// against forgetting, their held-out split scores it) and the split accuracy the object's
// adaptations start from. Returns the replay samples (none without a cache folder).
std::vector<TrainingSample> SimWorker::PrepareAdaptation(WorkbenchSnapshot& state) {
  if (!source_tried_ && !options_.source_cache.empty() && detector_) {
    source_tried_ = true;
    state.status = "loading the source samples (generated once into " +
                   options_.source_cache.string() + ") ...";
    Publish(state);
    try {
      source_ = sim::LoadSourceSamples(
          catalogue_, meshes_, options_.source_cache, detector_->network().info().input_channels,
          options_.source_replay_samples, options_.source_split_samples);
      state.source_status = std::to_string(source_->split.size()) + " held-out source views, " +
                            std::to_string(source_->replay.size()) + " replay samples";
    } catch (const std::exception& e) {
      // Adaptation still runs, without replay and without the forgetting measure.
      state.source_status = std::string("no source samples: ") + e.what();
    }
    Log(state, state.source_status);
  }
  if (source_ && !std::isfinite(effect_.source_before)) {
    effect_.source_before = SourceAccuracy();
    effect_.source_views = static_cast<int>(source_->split.size());
  }
  return source_ ? source_->replay : std::vector<TrainingSample>{};
}

double SimWorker::SourceAccuracy() {
  if (!source_ || !detector_) return std::numeric_limits<double>::quiet_NaN();
  if (!source_accuracy_) source_accuracy_ = sim::SourceSplitAccuracy(*detector_, *source_);
  return *source_accuracy_;
}

void SimWorker::ReportAdaptation(const AdaptReport& report, WorkbenchSnapshot& state) {
  state.last_adaptation = report;
  if (report.attempted) ++state.adaptations_total;
  // What it changed, on the object's t1 view and on the source split (evaluation only).
  if (report.attempted) {
    ++effect_.adaptations;
    if (!report.rolled_back) {
      effect_.weights_changed = true;
      source_accuracy_.reset();
    }
    if (effect_.t1_scored) {
      const sim::NetworkScore after = sim::ScoreNetwork(*detector_, t1_evaluation_);
      effect_.scored_after = true;
      effect_.top1_after = after.top1.front();
      effect_.correct_after = after.view_correct.front();
      effect_.moved = sim::Top1Changed(t1_before_, after);
    }
    if (source_) effect_.source_after = SourceAccuracy();
  }
  state.current_effect = effect_;
  // The adaptation belongs to the finished object; while an episode runs, to the current one
  // (its FinishedObject takes the effect when it finishes).
  if (state.episode_done && !state.objects.empty()) {
    state.objects.back().adaptations.push_back(report);
    state.objects.back().effect = effect_;
  }
  char text[240];
  if (!report.attempted) {
    std::snprintf(text, sizeof(text), "adaptation skipped: %s", report.note.c_str());
  } else {
    std::snprintf(text, sizeof(text),
                  "adapted GNet on %d pseudo-label(s) from %d view(s): L_act %.4f -> %.4f in %d "
                  "steps, %.0f ms%s",
                  report.labels, report.views, report.loss_before, report.loss_after, report.steps,
                  report.ms, report.rolled_back ? " (rolled back)" : "");
  }
  Log(state, text);
  state.status = text;
  if (report.attempted && effect_.scored_after) {
    std::snprintf(text, sizeof(text), "  t1 top-1 %s -> %s (%s)",
                  effect_.correct_before ? "right" : "wrong",
                  effect_.correct_after ? "right" : "wrong", effect_.moved ? "moved" : "unchanged");
    Log(state, text);
  }
  if (report.attempted && std::isfinite(effect_.source_after)) {
    std::snprintf(text, sizeof(text), "  source split top-1 %.3f -> %.3f (%d views)",
                  effect_.source_before, effect_.source_after, effect_.source_views);
    Log(state, text);
  }
}

void SimWorker::SaveAnnotation(const AnnotationRequest& request, WorkbenchSnapshot& state) {
  if (request.session.empty() || request.step < 0) {
    Fail(ErrorKind::kInvalid, "annotation", "the view is not a recorded session step");
  }
  const auto write = [&](SessionWriter& writer) {
    writer.AddAnnotation(request.step, request.annotator, request.rectangles);
    writer.SetVotes(request.step, request.votes);
  };
  std::error_code ignored;
  if (session_ && std::filesystem::equivalent(session_->dir(), request.session, ignored)) {
    write(*session_);
  } else {
    SessionWriter writer = SessionWriter::Resume(request.session);
    write(writer);
  }
  // The metric straight away: this step's candidates against the merged ground truth, and the
  // session's decisions over every annotated step.
  const SessionReader reader = SessionReader::Open(request.session);
  AnnotationMetric metric;
  metric.session = request.session;
  metric.step = request.step;
  const auto truth = reader.MergedGroundTruth(request.step);
  metric.truth_rectangles = static_cast<int>(truth.size());
  for (const ImageGrasp& g : request.candidates)
    metric.candidate_match.push_back(MatchGrasp(g, truth));
  metric.chosen = request.chosen;
  EvaluateSessionDecisions(reader, metric);
  char text[200];
  std::snprintf(text, sizeof(text),
                "saved %zu rectangle(s) of %s for step %d; rectangle metric: %d of %d annotated "
                "decisions correct",
                request.rectangles.size(), request.annotator.c_str(), request.step,
                metric.session_correct, metric.session_annotated_steps);
  metric.message = text;
  state.annotation_metric = metric;
  state.status = text;
  Log(state, text);
}

void EvaluateSessionDecisions(const SessionReader& reader, AnnotationMetric& metric) {
  metric.session_annotated_steps = 0;
  metric.session_correct = 0;
  for (int step : reader.AnnotatedSteps()) {
    if (!reader.HasStep(step)) continue;
    const std::filesystem::path dir =
        reader
            .steps()[static_cast<size_t>(
                std::lower_bound(reader.steps().begin(), reader.steps().end(), step,
                                 [](const StepEntry& e, int i) { return e.index < i; }) -
                reader.steps().begin())]
            .dir;
    nlohmann::json meta, candidates;
    std::ifstream(dir / "step.json") >> meta;
    std::ifstream(dir / "candidates.json") >> candidates;
    const auto& decision = meta["meta"].value("decision", nlohmann::json::object());
    const int best = decision.value("best", -1);
    if (best < 0 || best >= static_cast<int>(candidates.size())) continue;
    const auto& g = candidates[static_cast<size_t>(best)]["grasp"];
    ImageGrasp grasp;
    grasp.x = g.value("x", 0.0);
    grasp.y = g.value("y", 0.0);
    grasp.width = g.value("width", 0.0);
    grasp.angle = g.value("angle", 0.0);
    grasp.jaw = g.value("jaw", 0.0);
    ++metric.session_annotated_steps;
    if (MatchGrasp(grasp, reader.MergedGroundTruth(step)).correct) ++metric.session_correct;
  }
}

}  // namespace eta::ui
