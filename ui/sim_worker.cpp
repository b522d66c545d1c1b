#include "ui/sim_worker.hpp"

#include <chrono>

#include "engine/core/error.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/visualize.hpp"

namespace eta::ui {

SimWorker::SimWorker(sim::ObjectCatalogue catalogue, const sim::ScenarioSettings& initial)
    : catalogue_(std::move(catalogue)) {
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
    case WorkerCommand::Kind::kQuit:
      break;
  }
  if (scenario_) state.drawables = scenario_->Drawables();
}

}  // namespace eta::ui
