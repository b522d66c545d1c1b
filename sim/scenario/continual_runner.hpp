#pragma once
// The continual ETA runner: a sequence of simulated objects, one after another, with the networks
// carried over from object to object (SPEC sections 3, 7 and 8). `eta run`, `eta bench adapt` and
// the experiment tables all drive this one class, so every figure comes from the same code path.
//
// Per object (index i, scenario seed ObjectSeed(seed, i)):
//   1. set up the object in the domain (sim::Scenario);
//   2. knowledge (when enabled): move to t_1, capture I_t1, f_I = encoder(I_t1), retrieve the top
//      pool entry; similarity >= threshold -> OPNet(top entry's embedding) -> predicted group k,
//      else k = 0 (new object); the loop uses the KR strategy with k;
//   3. explore with GNet frozen (ExplorationLoop), execute the grasp in physics;
//   4. evaluation only: antipodal ground truth checked in physics and projected into the grasp
//      view and the first view (rect_correct, first_view_correct). Nothing below reads it;
//   5. adapt GNet on the episode's pseudo-labels (single- or multi-view; rollback guard);
//   6. when a grasp was decided: append (f_I, best group) to the pool and train OPNet (L_know).
// With knowledge and adaptation disabled the same runner is the no-adaptation baseline.
//
// Deterministic for a seed (same settings + seed -> same results). The caller must hold a current
// GL context (sim::CreateHeadlessContext) on the calling thread for the runner's lifetime.
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/knowledge_module.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "engine/session/session.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/truth/scenario_truth.hpp"

namespace eta::sim {

struct ContinualSettings {
  Domain domain = Domain::kTarget;
  uint64_t seed = 0;
  LoopSettings loop;          // strategy is replaced by KR when use_knowledge
  bool use_knowledge = true;  // retrieval + OPNet + pool updates
  double novelty_threshold = kDefaultNoveltyThreshold;
  OpNetSettings opnet;
  AdaptSettings adapt;   // adapt.enabled = false: GNet stays as given
  bool evaluate = true;  // ground truth for rect_correct (evaluation only)
  int truth_max_checked = ScenarioTruthSettings{}.max_checked;  // physics checks per object
  int truth_max_kept = ScenarioTruthSettings{}.max_kept;
  double position_jitter_m = 0.02;
  double gripper_max_opening_m = 0.085;
};

nlohmann::json ToJson(const ContinualSettings& settings);

// The scenario seed of the object at position `index` of a run seeded `seed`.
uint64_t ObjectSeed(uint64_t seed, int index);

struct ObjectTimings {
  double scene_ms = 0, encode_ms = 0, retrieve_ms = 0, explore_ms = 0, truth_ms = 0, adapt_ms = 0,
         knowledge_ms = 0, total_ms = 0;
};

struct ObjectResult {
  int index = 0;
  std::string object, category;
  uint64_t seed = 0;
  EpisodeSummary summary;           // steps (views_visited), ee(), decided_grasp, grasp_success ...
  bool rect_correct = false;        // the executed grasp vs ground truth in its view
  bool first_view_correct = false;  // GNet's top-1 on the first visited view (before adapting)
  int truth_grasps = 0;
  RetrievalResult retrieval;
  AdaptReport adapt;
  bool pool_added = false;
  double l_know = 0.0;  // OPNet's cross-entropy after its update (0 when not trained)
  double l_act = 0.0;   // GNet's Smooth L1 on the pseudo-labels after the update (0 when none)
  double loss_total() const { return l_act + l_know; }  // the paper's L = L_act + L_know
  ObjectTimings timings;
};

nlohmann::json ToJson(const ObjectResult& result);

// The RGB image of the first reachable viewpoint (I_t1, the encoder's input); empty when none is.
cv::Mat CaptureFirstView(Robot& robot, const std::vector<Viewpoint>& viewpoints);

class ContinualRunner {
 public:
  // `encoder` may be empty when settings.use_knowledge is false.
  ContinualRunner(const ObjectCatalogue& catalogue, MeshLibrary& meshes, GraspDetector detector,
                  std::optional<ImageEncoder> encoder, ContinualSettings settings);
  ~ContinualRunner();

  // Records every step, the pool, OPNet and each adapted GNet into `session` (must outlive use).
  void AttachSession(SessionWriter* session);
  // Source samples mixed into adaptation steps when settings.adapt.replay_samples > 0.
  void SetReplaySamples(std::vector<TrainingSample> samples);

  ObjectResult RunObject(const std::string& object);
  std::vector<ObjectResult> Run(const std::vector<std::string>& objects,
                                const std::function<void(const ObjectResult&)>& on_object = {});

  GraspDetector& detector() { return detector_; }
  const KnowledgePool& pool() const { return knowledge_ ? knowledge_->pool() : no_pool_; }
  OpNet* opnet() { return knowledge_ ? &knowledge_->opnet() : nullptr; }
  ImageEncoder* encoder() { return knowledge_ ? &knowledge_->encoder() : nullptr; }
  const std::vector<ObjectResult>& results() const { return results_; }
  const ContinualSettings& settings() const { return settings_; }

 private:
  const ObjectCatalogue& catalogue_;
  MeshLibrary& meshes_;
  GraspDetector detector_;
  ContinualSettings settings_;
  std::unique_ptr<KnowledgeModule> knowledge_;  // null: knowledge disabled
  const KnowledgePool no_pool_{1};
  std::vector<TrainingSample> replay_;
  SessionWriter* session_ = nullptr;
  std::vector<ObjectResult> results_;
};

}  // namespace eta::sim
