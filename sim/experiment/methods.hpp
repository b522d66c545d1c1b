#pragma once
// How each row of the paper's tables is measured in the simulator (docs/method.md, "Evaluation").
// Every method sees the same object sequence with the same placements for a seed: object i of a
// unit with seed s is placed with scenario seed sim::ObjectSeed(s, i) (the continual runner's).
// Ground truth (antipodal grasps checked in physics) is computed for the evaluation only; only
// the Finetune (GT) row trains on ground truth, and it does so on other placements (another seed)
// of the target environment. The app only parses flags and prints: RunUnit is the whole protocol.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/experiment/experiment.hpp"
#include "engine/explore/start_strategy.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/encoder.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::sim {

struct BenchEnvironment {
  const ObjectCatalogue* catalogue = nullptr;
  MeshLibrary* meshes = nullptr;
  std::filesystem::path out;                  // the run's folder (caches go to out/cache)
  std::filesystem::path source_weights;       // cross-domain: pretrained on the source domain
  std::filesystem::path same_domain_weights;  // same-domain: target environment, source objects
  LoopSettings loop;                          // the paper's defaults unless the run changes them
  int finetune_views_per_object = 4;          // Finetune (GT): annotated views per target object
  int finetune_steps = 200;                   // Finetune (GT): Adam steps, batch 8
  double finetune_learning_rate = 1e-4;
  // Finetune (GT) labels: > 0 = the best this many antipodal grasps on the mesh per view (dense,
  // like the shipped weights' training data); 0 = only the physics-checked grasps (sparse).
  int finetune_geometric_labels = 80;
  std::filesystem::path encoder_weights;  // ETA's knowledge module (ResNet encoder)
  bool progress = true;
};

// The first N target objects in catalogue order (the paper's 27 by default); Error(kInvalid) when
// the catalogue holds fewer.
std::vector<std::string> TargetSequence(const ObjectCatalogue& catalogue, int count);

// The pretrained weights a setting starts from; Error(kNotFound) naming the command that makes
// them when the file is missing.
std::filesystem::path PretrainedWeights(const BenchEnvironment& env, DomainSetting setting);

// GNet weights from a file; Error(kNotFound) with a hint when it is missing.
GraspDetector LoadDetectorOrFail(const std::filesystem::path& weights);
// The knowledge encoder when `use_knowledge`, else nothing; Error(kNotFound) naming the file.
std::optional<ImageEncoder> LoadEncoderFor(bool use_knowledge, const std::filesystem::path& path);

// GG-CNN as published: the top-1 grasp of the first view (t1), no exploration, no embodied
// filtering, no adaptation; evaluated by the rectangle metric and executed in Bullet.
ObjectOutcome FirstViewOutcome(const BenchEnvironment& env, const std::string& object,
                               uint64_t scenario_seed, GraspDetector& detector);

// Fine-tunes a copy of `detector` on ground-truth rectangles of the target environment (target
// objects at placements no test uses), cached under out/cache. Returns the fine-tuned detector.
GraspDetector FinetuneOnGroundTruth(const BenchEnvironment& env, const BenchUnit& unit,
                                    const GraspDetector& detector);

// ETA continual over `objects` with sim::ContinualRunner: knowledge retrieval (the KR start)
// unless `strategy` names another start, exploration, execution, adaptation (single- or
// multi-view) and pool/OPNet updates after each object. `epsilon` < 0 keeps the default.
std::vector<ObjectOutcome> EtaOutcomes(const BenchEnvironment& env, DomainSetting setting,
                                       uint64_t seed, const std::vector<std::string>& objects,
                                       AdaptViews views, StartStrategy strategy, double epsilon);

// One unit of an experiment, whatever its kind and method (the protocol of every table).
UnitResult RunUnit(const BenchEnvironment& env, const BenchUnit& unit, int number, int total);

// Every unit in a folder must come from the same settings: the first run records them in
// DIR/config.json, later runs (resumes, shards, sweeps) must match it (Error(kInvalid)).
void CheckRunConfig(const BenchEnvironment& env);

}  // namespace eta::sim
