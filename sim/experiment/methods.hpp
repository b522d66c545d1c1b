#pragma once
// How each row of the paper's tables is measured in the simulator (docs/method.md §8). Every
// method sees the same object sequence with the same placements for a seed: object i of a unit
// with seed s is placed with scenario seed sim::ObjectSeed(s, i) (the continual runner's). Each
// row is scored on the same evaluation views by its own network's top-1 (sim/scenario/
// evaluation.hpp): the pretrained one (baseline), the fine-tuned one (finetune-gt), ETA's right
// after each object's adaptation. The geometric ground truth is for evaluation only; only
// finetune-gt trains on ground truth, on other placements of the target environment. Physics
// runs only for the grasps a method executes. The app only parses flags: RunUnit is the protocol.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/dataset/dataset.hpp"
#include "engine/experiment/experiment.hpp"
#include "engine/explore/start_strategy.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/encoder.hpp"
#include "engine/knowledge/knowledge_module.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/scenario/evaluation.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/truth/scenario_truth.hpp"

namespace eta::sim {

struct BenchEnvironment {
  const ObjectCatalogue* catalogue = nullptr;
  MeshLibrary* meshes = nullptr;
  std::filesystem::path out;                  // the run's folder
  std::filesystem::path cache;                // finetune-gt and source samples; empty: out/cache
  std::filesystem::path source_weights;       // cross-domain: pretrained on the source domain
  std::filesystem::path same_domain_weights;  // same-domain: target environment, source objects
  LoopSettings loop;                          // the paper's defaults unless the run changes them
  EvalViews eval_views = EvalViews::kFirst;
  ScenarioTruthSettings truth;
  TruthCache* truth_cache = nullptr;  // shared by every unit of a run (may be null)
  AdaptSettings adapt;                // ETA's test-time adaptation (views and seed set per unit)
  UndecidedStart undecided_start = UndecidedStart::kFirstGroup;  // KR on a never-decided entry
  int finetune_views_per_object = 4;  // Finetune (GT): annotated views per target object
  // Finetune (GT) trains in rounds of `finetune_round_steps` Adam steps (batch 8) and keeps the
  // weights of the round with the best top-1 accuracy on held-out placements of the same objects,
  // stopping after `finetune_patience` rounds without a gain or at `finetune_max_steps`.
  int finetune_round_steps = 100;
  int finetune_patience = 2;
  int finetune_max_steps = 1000;
  double finetune_learning_rate = 1e-4;
  int source_replay_samples = 64;  // source-domain samples the adaptation may replay
  int source_split_samples = 32;   // held-out source views scored for forgetting
  // Finetune (GT) labels: > 0 = the best this many antipodal grasps on the mesh per view (dense,
  // like the shipped weights' training data); 0 = only the physics-checked grasps (sparse).
  int finetune_geometric_labels = 80;
  std::filesystem::path encoder_weights;  // ETA's knowledge module (ResNet encoder)
  bool progress = true;
};

// The first N target objects in catalogue order (the paper's 27 by default); Error(kInvalid) when
// the catalogue holds fewer.
std::vector<std::string> TargetSequence(const ObjectCatalogue& catalogue, int count);
// Validation objects: the first N of the validation set (household objects of the test objects'
// kinds, never the test objects themselves), placed in the target environment (docs/method.md §8).
// Error(kInvalid) when the catalogue holds fewer.
std::vector<std::string> ValidationSequence(const ObjectCatalogue& catalogue, int count);

// The pretrained weights a setting starts from; Error(kNotFound) naming the command that makes
// them when the file is missing.
std::filesystem::path PretrainedWeights(const BenchEnvironment& env, DomainSetting setting);

// GNet weights from a file; Error(kNotFound) with a hint when it is missing.
GraspDetector LoadDetectorOrFail(const std::filesystem::path& weights);
// The knowledge encoder when `use_knowledge`, else nothing; Error(kNotFound) naming the file.
std::optional<ImageEncoder> LoadEncoderFor(bool use_knowledge, const std::filesystem::path& path);

// GG-CNN as published: the network's top-1 on the evaluation views, no exploration, no embodied
// filtering, no adaptation; robot level: the top-1 of t1 is executed in Bullet.
ObjectOutcome FirstViewOutcome(const BenchEnvironment& env, const std::string& object,
                               uint64_t scenario_seed, GraspDetector& detector);

// Fine-tunes a copy of `detector` on ground-truth rectangles of the target environment (the
// unit's objects at placements no test uses) until held-out placements stop improving; cached
// per setting in the cache folder with its learning curve (finetune-gt_*.curve.json).
GraspDetector FinetuneOnGroundTruth(const BenchEnvironment& env, const BenchUnit& unit,
                                    const GraspDetector& detector);

// Source-domain samples (Cornell-like scenes with geometric labels), generated once into the
// cache: the first source_replay_samples are replayed by the adaptation, the rest are the
// held-out split that measures forgetting.
struct SourceSamples {
  std::vector<TrainingSample> replay;
  std::vector<DatasetSample> split;  // depth, rgb and truth rectangles of each held-out view
};
SourceSamples LoadSourceSamples(const BenchEnvironment& env, int channels);
// The same for hosts outside a benchmark run (eta run, bench adapt, the demo, the workbench):
// `replay` + `split` samples generated once into `folder`.
SourceSamples LoadSourceSamples(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                                const std::filesystem::path& folder, int channels,
                                int replay = BenchEnvironment{}.source_replay_samples,
                                int split = BenchEnvironment{}.source_split_samples,
                                bool progress = false);
// Top-1 accuracy of `detector` on the held-out source split.
double SourceSplitAccuracy(GraspDetector& detector, const SourceSamples& samples);

// One configuration of the adaptation sweep, "trainable/lr/steps/replay/labels/guard/negatives"
// (e.g. "decoder/1e-3/10/2/10/0.1/off-object"; guard < 0 = none) or "none" (no adaptation).
// Error(kInvalid) naming the field that does not parse.
AdaptSettings ParseAdaptConfiguration(const std::string& text, const AdaptSettings& base);

struct EtaRun {
  Method method = Method::kEtaMulti;
  StartStrategy strategy = StartStrategy::kKnowledge;
  LoopSettings loop;
  AdaptSettings adapt;
  UndecidedStart undecided_start = UndecidedStart::kFirstGroup;
  bool measure_forgetting = false;
};
// ETA continual over `objects` with sim::ContinualRunner: knowledge retrieval (the KR start)
// unless the strategy names another start, exploration, execution, adaptation (single- or
// multi-view; the oracle's labels for kEtaOracle) and pool/OPNet updates after each object.
UnitResult EtaOutcomes(const BenchEnvironment& env, DomainSetting setting, uint64_t seed,
                       const std::vector<std::string>& objects, const EtaRun& run);

// One unit of an experiment, whatever its kind and method (the protocol of every table).
UnitResult RunUnit(const BenchEnvironment& env, const BenchUnit& unit, int number, int total);

// Every unit in a folder must come from the same settings: the first run records them in
// DIR/config.json, later runs (resumes, shards, sweeps) must match it (Error(kInvalid)).
void CheckRunConfig(const BenchEnvironment& env);

}  // namespace eta::sim
