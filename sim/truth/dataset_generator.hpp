#pragma once
// Renders Cornell-layout grasp datasets from the simulator: pcdNNNNr.png, pcdNNNNd.tiff (float
// metres) and pcdNNNNcpos.txt with ground truth from physics-checked antipodal grasps. The source
// domain is Cornell-like (source objects, plain surface, clean depth, camera roughly top-down); the
// target domain uses the target environment (textured table, noisy depth, the exploration
// viewpoints) for the same-domain setting and the Finetune (GT) reference.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/truth/antipodal.hpp"

namespace eta::sim {

struct DatasetSettings {
  Domain domain = Domain::kSource;
  int count = 100;          // scenes; each gives up to views_per_scene samples
  int views_per_scene = 1;  // camera poses per scene, sharing its physics-checked grasps
  uint64_t seed = 0;
  std::vector<std::string> objects;  // empty: every object of the domain's set
  int max_checked = 12;              // physics checks per sample
  int max_kept = 8;                  // ground-truth grasps per sample
  // > 0: the labels are instead the best this many geometric antipodal grasps (friction cone,
  // duplicates suppressed), not executed in physics: denser training labels, weaker truth.
  int geometric_labels = 0;
  // With geometric_labels > 0: label with the evaluation's annotator-like truth
  // (ScenarioTruthGrasps, kind geometric: horizontal closing, fingers clear of object and table),
  // so that finetune-gt trains on what the benchmarks score against (docs/method.md §8).
  bool annotator_labels = false;
};

struct DatasetReport {
  int written = 0;
  int skipped = 0;  // scenes whose object had no grasp that held (or none visible in a view)
  double mean_rectangles = 0.0;
  std::vector<std::string> objects;
  std::map<std::string, PhysicsCheckTally> checks;  // per object; empty for geometric labels
};

// Needs a current GL context. `progress(done, total)` is called after each sample.
DatasetReport GenerateDataset(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                              const DatasetSettings& settings, const std::filesystem::path& out,
                              const std::function<void(int, int)>& progress = {});

}  // namespace eta::sim
