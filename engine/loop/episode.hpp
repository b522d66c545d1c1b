#pragma once
// One object's ETA pipeline, written once (docs/method.md, "One object"): every host drives this
// unit and none re-implements a stage — the continual runner (benches, `eta run`), the GUI worker
// (one Step per queued command) and `eta explore` (one object).
//
//   Begin   capture I_t1 at the first reachable viewpoint, encode it, retrieve the top pool entry,
//           OPNet's start group when it matched (knowledge only); start the exploration loop
//   Step    one viewpoint (move, capture, detect, segment, constrain, score, decide) or the grasp
//   Finish  adapt GNet on the episode's pseudo-labels (docs/method.md §7), then add (f_I, best
//   group) to the
//           pool and train OPNet (L_know) when a grasp was decided
//
// It reaches the world only through Robot&, so the real robot runs the same unit. Evaluation and
// recording are hooks, never stages: the episode does not know whether anyone scores it.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/adapt/network_memory.hpp"
#include "engine/assess/reachability.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/knowledge_module.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "engine/perception/segmenter.hpp"
#include "engine/robot.hpp"

namespace eta {

// I_t1: the first reachable viewpoint (the encoder's input, a view embodied labels project into).
// The whole first reachable view (frame and viewpoint index; no mask); empty when none is.
std::optional<CapturedView> CaptureFirstFrame(Robot& robot,
                                              const std::vector<Viewpoint>& viewpoints);

struct EpisodeSettings {
  LoopSettings loop;    // the caller picks the strategy (KR to let the retrieval steer the start)
  AdaptSettings adapt;  // adapt.enabled = false: Finish leaves GNet as it is
};

struct EpisodeObject {
  std::string name, category;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // world; the viewpoints look at it
  uint64_t seed = 0;                                 // the loop's and the adaptation's seed
  std::string provenance;                            // of the pool entry it may add
  int knowledge_group = 0;  // the KR start when no knowledge module is given
};

struct EpisodeTimings {
  double first_view_ms = 0;  // the move to t_1 and its capture (knowledge only)
  double encode_ms = 0, retrieve_ms = 0, explore_ms = 0, adapt_ms = 0, knowledge_ms = 0;
};

struct EpisodeResult {
  EpisodeSummary summary;  // steps (views_visited), ee(), decided_grasp, grasp_success ...
  RetrievalResult retrieval;
  NetworkStart start;  // the network the object explored with and adapted from
  AdaptReport adapt;
  ConsolidationReport consolidation;
  bool pool_added = false;
  double l_know = 0.0;  // OPNet's cross-entropy after its update (0 when not trained)
  double l_act = 0.0;   // GNet's Smooth L1 on the pseudo-labels after the update (0 when none)
  double loss_total() const { return l_act + l_know; }  // the paper's L = L_act + L_know
  EpisodeTimings timings;
};

struct EpisodeHooks {
  // After every step (recording).
  std::function<void(const StepRecord&)> on_step;
  // After exploring, before GNet adapts: the frozen network can still be evaluated here.
  std::function<void(const std::vector<StepRecord>& steps)> before_adapt;
  // Replaces the pseudo-labels of the views the method would adapt on (the oracle diagnostic
  // gives each view its ground-truth rectangles, docs/method.md §7); empty = the method's own.
  Relabel relabel;
};

class Episode {
 public:
  // The references (and `knowledge`, which may be null: no retrieval, no pool update) must
  // outlive the episode. `reachability` may be null (the criterion is skipped).
  Episode(Robot& robot, GraspDetector& detector, Segmenter& segmenter,
          std::shared_ptr<const Reachability> reachability, KnowledgeModule* knowledge,
          EpisodeSettings settings, EpisodeHooks hooks = {});

  void Begin(const EpisodeObject& object);
  bool done() const { return loop_.done(); }
  // One loop step; Error(kRuntime) when no object was begun or the episode is over.
  const StepRecord& Step();
  // Adapts GNet now on the pseudo-labels so far, whether or not settings.adapt.enabled (the
  // GUI's "Adapt now"); Finish calls it when adaptation is enabled. `samples`, when given,
  // receives the training samples it built (the memory's buffer takes them).
  AdaptReport Adapt(const std::vector<TrainingSample>& replay = {},
                    std::vector<TrainingSample>* samples = nullptr);
  // Adaptation (when enabled) and the knowledge update; call once the loop is done.
  EpisodeResult Finish(const std::vector<TrainingSample>& replay = {});

  const std::vector<StepRecord>& steps() const { return steps_; }
  const ExplorationLoop& loop() const { return loop_; }
  ExplorationLoop& loop() { return loop_; }
  const RetrievalResult& retrieval() const { return result_.retrieval; }
  const EpisodeSettings& settings() const { return settings_; }
  // Changes take effect at the next Step (the strategy and viewpoints at the next Begin).
  void set_settings(const EpisodeSettings& settings);
  // Where adaptation keeps its knowledge (null: the network simply carries over, as continual).
  // Must outlive the episode; Begin loads the object's start network through it, Finish hands it
  // the object's samples.
  void set_memory(AdaptationMemory* memory) { memory_ = memory; }
  const NetworkStart& start() const { return result_.start; }

 private:
  Robot& robot_;
  GraspDetector& detector_;
  Segmenter& segmenter_;
  KnowledgeModule* knowledge_;
  AdaptationMemory* memory_ = nullptr;
  std::vector<CapturedView> extra_views_;  // I_t1 when it was captured at Begin
  EpisodeSettings settings_;
  EpisodeHooks hooks_;
  ExplorationLoop loop_;
  EpisodeObject object_;
  std::vector<float> embedding_;
  std::vector<StepRecord> steps_;
  EpisodeResult result_;
};

}  // namespace eta
