#pragma once
// How each row of the paper's tables is measured in the simulator (SPEC section 8). Every method
// sees the same object sequence with the same placements for a seed: object i of a unit with seed
// s is placed with scenario seed sim::ObjectSeed(s, i) (the continual runner's). Ground truth (antipodal grasps
// checked in physics) is computed for the evaluation only; only the Finetune (GT) row trains on
// ground truth, and it does so on other placements (another seed) of the target environment.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/experiment/experiment.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::app {

struct BenchEnvironment {
  const sim::ObjectCatalogue* catalogue = nullptr;
  sim::MeshLibrary* meshes = nullptr;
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
std::vector<std::string> TargetSequence(const sim::ObjectCatalogue& catalogue, int count);

// The pretrained weights a setting starts from; Error(kNotFound) naming the command that makes
// them when the file is missing.
std::filesystem::path PretrainedWeights(const BenchEnvironment& env, const std::string& setting);

// GG-CNN as published: the top-1 grasp of the first view (t1), no exploration, no embodied
// filtering, no adaptation; evaluated by the rectangle metric and executed in Bullet.
ObjectOutcome FirstViewOutcome(const BenchEnvironment& env, const std::string& object,
                               uint64_t scenario_seed, GraspDetector& detector);

// Fine-tunes a copy of `detector` on ground-truth rectangles of the target environment (target
// objects at placements no test uses), cached under out/cache. Returns the fine-tuned detector.
GraspDetector FinetuneOnGroundTruth(const BenchEnvironment& env, const BenchUnit& unit,
                                    const GraspDetector& detector);

// ETA (SPEC sections 3-7) continual over `objects` with sim::ContinualRunner: knowledge retrieval
// (KR start) unless `strategy` names another start, exploration, execution, adaptation (single-
// or multi-view) and pool/OPNet updates after each object. `epsilon` < 0 keeps the default.
std::vector<ObjectOutcome> EtaOutcomes(const BenchEnvironment& env, const std::string& setting,
                                       uint64_t seed, const std::vector<std::string>& objects,
                                       const std::string& views, const std::string& strategy,
                                       double epsilon);

}  // namespace eta::app
