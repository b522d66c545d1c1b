#pragma once
// The continual ETA runner: a sequence of simulated objects, one after another, with the networks
// carried over from object to object (docs/method.md). `eta run`, `eta bench adapt` and the
// experiment tables all drive this one class, so every figure comes from the same code path.
//
// Per object (index i, scenario seed ObjectSeed(seed, i)) it sets up the object in the domain
// (sim::Scenario) and runs one engine Episode on the scenario's robot (knowledge -> exploration
// with GNet frozen -> adaptation -> pool and OPNet update; the KR start when knowledge is on). Its
// hooks record the steps into a session. For evaluation only (the episode never reads it), the
// object's ground truth is computed and its evaluation views captured before anything moves
// (sim/scenario/evaluation.hpp); GNet's top-1 on them is scored before the episode and right after
// its adaptation (correct_before / correct_after), and the executed grasp against the truth of
// its view (rect_correct). With knowledge and adaptation disabled the same runner is the
// no-adaptation baseline; with `oracle` the views it adapts on carry their ground truth as labels
// (a diagnostic, docs/method.md §7).
//
// Deterministic for a seed (same settings + seed -> same results). The caller must hold a current
// GL context (sim::CreateHeadlessContext) on the calling thread for the runner's lifetime.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/knowledge_module.hpp"
#include "engine/loop/episode.hpp"
#include "engine/loop/step_recorder.hpp"
#include "engine/session/session.hpp"
#include "sim/scenario/evaluation.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/truth/scenario_truth.hpp"

namespace eta::sim {

struct ContinualSettings {
  Domain domain = Domain::kTarget;
  uint64_t seed = 0;
  LoopSettings loop;          // strategy is replaced by KR when use_knowledge
  bool use_knowledge = true;  // retrieval + OPNet + pool updates
  double novelty_threshold = kDefaultNoveltyThreshold;
  UndecidedStart undecided_start = UndecidedStart::kFirstGroup;
  OpNetSettings opnet;
  AdaptSettings adapt;   // adapt.enabled = false: GNet stays as given
  bool evaluate = true;  // ground truth and evaluation views (evaluation only)
  EvalViews eval_views = EvalViews::kFirst;
  ScenarioTruthSettings truth;
  bool oracle = false;  // adapt on each used view's ground-truth rectangles (diagnostic)
  // Keep every object's t1 evaluation view for ScoreEarlierObjects (about 2 MB an object).
  bool keep_evaluations = false;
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

// One object's episode in a continual run.
struct ObjectEpisode {
  int index = 0;
  std::string object, category;
  uint64_t seed = 0;
  EpisodeSummary summary;           // steps (views_visited), ee(), decided_grasp, grasp_success ...
  bool rect_correct = false;        // the executed grasp vs ground truth in its view
  bool first_view_correct = false;  // GNet's top-1 on the first visited view (before adapting)
  int truth_grasps = 0;
  int truth_rectangles_t1 = 0;  // truth rectangles in the first evaluation view
  NetworkScore before, after;   // GNet on the evaluation views before the episode / after adapting
  bool top1_changed = false;
  int pseudo_labels = 0, pseudo_labels_correct = 0;  // the adaptation's labels against the truth
  RetrievalResult retrieval;
  NetworkStart start;  // the network the object explored with and adapted from
  AdaptReport adapt;
  ConsolidationReport consolidation;
  bool pool_added = false;
  double l_know = 0.0;  // OPNet's cross-entropy after its update (0 when not trained)
  double l_act = 0.0;   // GNet's Smooth L1 on the pseudo-labels after the update (0 when none)
  double loss_total() const { return l_act + l_know; }  // the paper's L = L_act + L_know
  ObjectTimings timings;
};

nlohmann::json ToJson(const ObjectEpisode& result);

class ContinualRunner {
 public:
  // `encoder` may be empty when settings.use_knowledge is false.
  ContinualRunner(const ObjectCatalogue& catalogue, MeshLibrary& meshes, GraspDetector detector,
                  std::optional<ImageEncoder> encoder, ContinualSettings settings);
  ~ContinualRunner();

  // Records every step, the pool, OPNet and each adapted GNet into `session` (must outlive use).
  void AttachSession(SessionWriter* session);
  // Ground truth from (and into) `cache` instead of computing it per object (must outlive use).
  void SetTruthCache(TruthCache* cache) { truth_cache_ = cache; }
  // Starts from an earlier knowledge pool (knowledge must be on): its embeddings must have the
  // encoder's size and its stored GNets must fit the detector's network (errors name both).
  // Returns the pool's load note (an older format), empty when none.
  std::string LoadPool(const std::filesystem::path& file);
  // Source samples mixed into adaptation steps when settings.adapt.replay_samples > 0.
  void SetReplaySamples(std::vector<TrainingSample> samples);

  ObjectEpisode RunObject(const std::string& object);
  std::vector<ObjectEpisode> Run(const std::vector<std::string>& objects,
                                 const std::function<void(const ObjectEpisode&)>& on_object = {});

  GraspDetector& detector() { return detector_; }
  const KnowledgePool& pool() const { return knowledge_ ? knowledge_->pool() : no_pool_; }
  OpNet* opnet() { return knowledge_ ? &knowledge_->opnet() : nullptr; }
  ImageEncoder* encoder() { return knowledge_ ? &knowledge_->encoder() : nullptr; }
  const std::vector<ObjectEpisode>& results() const { return results_; }
  // Where adaptation keeps its knowledge (null when adaptation is disabled).
  AdaptationMemory* memory() { return memory_.get(); }
  // Forgetting: the network the next object would start from (no pool match: the base in the pool
  // and consolidate modes, the source in episodic, the last in continual) on every earlier
  // object's t1 evaluation view (needs evaluate and keep_evaluations); per object, in run order.
  // The detector keeps that network afterwards.
  std::vector<NetworkScore> ScoreEarlierObjects();
  // Called with each object's scenario after its episode, before the next object (the demo
  // renders its pictures there); the scenario is gone afterwards. `truth` is the object's ground
  // truth at its pose before the episode (a grasp may have moved the object since).
  using AfterObject =
      std::function<void(Scenario&, const ObjectEpisode&, const std::vector<StepRecord>&,
                         const Evaluation&, const std::vector<TruthGrasp>& truth)>;
  void SetAfterObject(AfterObject after_object) { after_object_ = std::move(after_object); }
  const ContinualSettings& settings() const { return settings_; }

 private:
  const ObjectCatalogue& catalogue_;
  MeshLibrary& meshes_;
  GraspDetector detector_;
  ContinualSettings settings_;
  std::unique_ptr<KnowledgeModule> knowledge_;  // null: knowledge disabled
  std::unique_ptr<AdaptationMemory> memory_;    // null: adaptation disabled
  std::vector<Evaluation> evaluations_;         // per object, for ScoreEarlierObjects
  const KnowledgePool no_pool_{1};
  std::vector<TrainingSample> replay_;
  SessionWriter* session_ = nullptr;
  TruthCache* truth_cache_ = nullptr;
  std::optional<StepRecorder> recorder_;
  std::vector<ObjectEpisode> results_;
  AfterObject after_object_;
};

}  // namespace eta::sim
