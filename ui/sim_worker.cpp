#include "ui/sim_worker.hpp"

#include <chrono>

#include "engine/core/error.hpp"
#include "sim/gl/context.hpp"
#include "engine/assess/reachability.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/render/visualize.hpp"

namespace eta::ui {

SimWorker::SimWorker(sim::ObjectCatalogue catalogue, const sim::ScenarioSettings& initial,
                     std::filesystem::path weights, LoopSettings loop_settings)
    : catalogue_(std::move(catalogue)),
      weights_(std::move(weights)),
      loop_settings_(std::move(loop_settings)) {
  latest_ = std::make_shared<WorkbenchSnapshot>();
  WorkerCommand load;
  load.kind = WorkerCommand::Kind::kLoadScenario;
  load.scenario = initial;
  queue_.push_back(load);
  WorkerCommand move;
  move.kind = WorkerCommand::Kind::kMoveToView;
  move.view = 0;
  queue_.push_back(move);
  thread_ = std::thread([this] { Run(); });
}

SimWorker::~SimWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.clear();
    queue_.push_back(WorkerCommand{WorkerCommand::Kind::kQuit, {}, 0});
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SimWorker::Post(const WorkerCommand& command) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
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
  return applying_ || !queue_.empty();
}

void SimWorker::Publish(const WorkbenchSnapshot& state) {
  auto copy = std::make_shared<WorkbenchSnapshot>(state);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    copy->version = ++version_;
    latest_ = std::move(copy);
  }
  changed_.notify_all();
}

void SimWorker::Run() {
  WorkbenchSnapshot state;
  std::unique_ptr<sim::GlContext> context;
  try {
    context = sim::CreateHeadlessContext();
  } catch (const Error& e) {
    state.error = e.what();
    state.status = "no OpenGL context for the camera: " + state.error;
    Publish(state);
  }
  while (true) {
    WorkerCommand command;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty(); });
      command = queue_.front();
      queue_.pop_front();
      applying_ = true;
    }
    if (command.kind == WorkerCommand::Kind::kQuit) break;
    if (context) {
      try {
        state.error.clear();
        Apply(command, state);
      } catch (const std::exception& e) {
        // Bad input (a broken mesh, an unreachable view) is reported, never fatal.
        state.error = e.what();
        state.status = "error: " + state.error;
      }
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      applying_ = false;
    }
    Publish(state);
  }
  // Camera renderers die with the scenario, while the context is still current.
  scenario_.reset();
}

void SimWorker::Apply(const WorkerCommand& command, WorkbenchSnapshot& state) {
  switch (command.kind) {
    case WorkerCommand::Kind::kLoadScenario: {
      scenario_.reset();
      scenario_ = std::make_unique<sim::Scenario>(catalogue_, meshes_, command.scenario);
      state = WorkbenchSnapshot{};
      state.scenario = command.scenario;
      state.category = scenario_->object().category;
      state.viewpoints = MakeViewpoints(ViewpointSettings{}, scenario_->ObjectCentre());
      for (const auto& v : state.viewpoints) {
        state.reachable.push_back(scenario_->robot().CameraPoseReachable(v.pose));
      }
      state.intrinsics = scenario_->robot().camera().intrinsics();
      BeginEpisode(state);
      state.status = "loaded " + command.scenario.object + " (" + state.category + "), " +
                     std::string(sim::ToString(command.scenario.domain)) + " domain, seed " +
                     std::to_string(command.scenario.seed);
      break;
    }
    case WorkerCommand::Kind::kMoveToView: {
      if (!scenario_) Fail(ErrorKind::kRuntime, "workbench", "no scenario loaded");
      if (command.view < 0 || command.view >= static_cast<int>(state.viewpoints.size())) {
        Fail(ErrorKind::kInvalid, "workbench", "no viewpoint " + std::to_string(command.view));
      }
      const MotionResult moved =
          scenario_->robot().MoveCameraTo(state.viewpoints[command.view].pose);
      if (!moved.ok) Fail(ErrorKind::kInvalid, "viewpoint " + std::to_string(command.view), moved.message);
      const Frame frame = scenario_->robot().camera().Capture();
      state.current_view = command.view;
      state.rgb = frame.rgb;
      state.depth = frame.depth;
      state.depth_rgb = sim::ColouriseDepth(frame.depth);
      state.mask_rgb =
          sim::MaskToRgb(frame.instance_ids == static_cast<int>(scenario_->object_id()));
      state.status = "view t" + std::to_string(command.view + 1) + " (o" +
                     std::to_string(state.viewpoints[command.view].group + 1) + ")";
      break;
    }
    case WorkerCommand::Kind::kStep:
      ApplyStep(state);
      break;
    case WorkerCommand::Kind::kRunEpisode:
      while (loop_ && !loop_->done()) ApplyStep(state);
      break;
    case WorkerCommand::Kind::kQuit:
      break;
  }
  if (scenario_) state.drawables = scenario_->Drawables();
}

void SimWorker::BeginEpisode(WorkbenchSnapshot& state) {
  loop_.reset();
  state.loop_available = false;
  if (weights_.empty() || !std::filesystem::exists(weights_)) {
    state.loop_unavailable_reason =
        weights_.empty() ? "no GG-CNN weights given (start with --weights FILE)"
                         : "weights not found: " + weights_.string();
    return;
  }
  if (!detector_) detector_ = std::make_unique<GraspDetector>(GraspDetector::Load(weights_));
  segmenter_ = std::make_unique<InstanceMaskSegmenter>(static_cast<int32_t>(scenario_->object_id()));
  LoopSettings settings = loop_settings_;
  settings.seed = state.scenario.seed;
  settings.assess.embodied.gripper_max_opening_m = scenario_->robot().max_opening_m();
  loop_ = std::make_unique<ExplorationLoop>(scenario_->robot(), *detector_, *segmenter_,
                                            std::make_shared<IkReachability>(scenario_->robot().arm()),
                                            settings);
  loop_->BeginObject(scenario_->object().name, scenario_->object().category,
                     scenario_->ObjectCentre());
  state.loop_available = true;
  state.episode_done = false;
  state.order = loop_->order();
  state.visited.clear();
  state.step_log.clear();
  state.has_decision = false;
  state.epsilon = settings.assess.quality.epsilon;
}

void SimWorker::ApplyStep(WorkbenchSnapshot& state) {
  if (!loop_) {
    Fail(ErrorKind::kRuntime, "workbench",
         "the loop is unavailable: " + state.loop_unavailable_reason);
  }
  if (loop_->done()) Fail(ErrorKind::kRuntime, "workbench", "episode finished; load the scenario again");
  const StepRecord step = loop_->Step();
  state.step_log.push_back("step " + std::to_string(step.index) + ": " + step.message);
  if (step.kind == StepKind::kView && step.reachable) {
    state.current_view = step.viewpoint;
    state.visited.push_back(step.viewpoint);
    state.rgb = step.frame.rgb;
    state.depth = step.frame.depth;
    state.depth_rgb = sim::ColouriseDepth(step.frame.depth);
    state.mask_rgb = sim::MaskToRgb(step.mask);
    state.decision = step.decision;
    state.has_decision = true;
  }
  state.summary = loop_->summary();
  state.episode_done = loop_->done();
  state.status = step.message;
  if (state.episode_done) {
    char text[200];
    std::snprintf(text, sizeof(text), "episode done: SG = %d, EE = %.3f, grasp %s", state.summary.views_visited,
                  state.summary.ee(),
                  state.summary.grasp_attempted ? (state.summary.grasp_success ? "succeeded" : "failed")
                                                : "not attempted");
    state.step_log.push_back(text);
    state.status = text;
  }
}

}  // namespace eta::ui
