#pragma once
// The worker thread behind the GUI. It owns the simulated scenario, the robot and its own EGL
// context for camera rendering; the UI thread only posts commands and reads the latest published
// snapshot (a copy, swapped under one mutex), so nothing in the UI waits for physics or rendering.
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <vector>

#include "engine/explore/viewpoints.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::ui {

struct WorkbenchSnapshot {
  uint64_t version = 0;
  std::vector<sim::Drawable> drawables;  // scene + robot; meshes are shared and immutable
  std::vector<Viewpoint> viewpoints;
  std::vector<bool> reachable;           // per viewpoint
  int current_view = -1;
  Intrinsics intrinsics;
  cv::Mat rgb;         // CV_8UC3 of the current view
  cv::Mat depth;       // CV_32F metres
  cv::Mat depth_rgb;   // colour-mapped with scale bar
  cv::Mat mask_rgb;    // exact instance mask of the object
  sim::ScenarioSettings scenario;
  std::string category;
  // The exploration loop (when weights are loaded): the last view step's assessment, the visiting
  // order, which viewpoints were visited, and the episode so far.
  bool loop_available = false;
  std::string loop_unavailable_reason;
  bool episode_done = false;
  std::vector<int> order;
  std::vector<int> visited;
  ViewDecision decision;  // candidates with criteria, terms and S; hull and centroid
  bool has_decision = false;
  std::vector<std::string> step_log;
  EpisodeSummary summary;
  double epsilon = 4.0;
  std::string status;  // one line for the status bar
  std::string error;   // last error, if any (bad input never crashes the worker)
};

struct WorkerCommand {
  enum class Kind { kLoadScenario, kMoveToView, kStep, kRunEpisode, kQuit };
  Kind kind = Kind::kQuit;
  sim::ScenarioSettings scenario;  // kLoadScenario
  int view = 0;                    // kMoveToView
};

class SimWorker {
 public:
  // `weights`: GG-CNN weights for the loop; empty or missing: the loop is unavailable (the
  // snapshot says why) and the workbench still shows the scene and views.
  SimWorker(sim::ObjectCatalogue catalogue, const sim::ScenarioSettings& initial,
            std::filesystem::path weights = {}, LoopSettings loop_settings = {});
  ~SimWorker();
  SimWorker(const SimWorker&) = delete;
  SimWorker& operator=(const SimWorker&) = delete;

  void Post(const WorkerCommand& command);
  std::shared_ptr<const WorkbenchSnapshot> Latest() const;
  const sim::ObjectCatalogue& catalogue() const { return catalogue_; }
  // Blocks until a snapshot with version >= `version` exists or `timeout_s` passes.
  bool WaitForVersion(uint64_t version, double timeout_s) const;
  // True while commands are queued or one is being applied.
  bool Busy() const;

 private:
  void Run();
  void Apply(const WorkerCommand& command, WorkbenchSnapshot& state);
  void Publish(const WorkbenchSnapshot& state);

  void BeginEpisode(WorkbenchSnapshot& state);
  void ApplyStep(WorkbenchSnapshot& state);

  const sim::ObjectCatalogue catalogue_;
  const std::filesystem::path weights_;
  LoopSettings loop_settings_;
  sim::MeshLibrary meshes_;
  std::unique_ptr<sim::Scenario> scenario_;
  std::unique_ptr<GraspDetector> detector_;
  std::unique_ptr<Segmenter> segmenter_;
  std::unique_ptr<ExplorationLoop> loop_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::deque<WorkerCommand> queue_;
  bool applying_ = false;
  std::shared_ptr<const WorkbenchSnapshot> latest_;
  uint64_t version_ = 0;
  std::thread thread_;
};

}  // namespace eta::ui
