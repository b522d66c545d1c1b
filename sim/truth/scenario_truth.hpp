#pragma once
// Ground truth of a scenario's object as every headless evaluation computes it. Call it before
// anything touches the object (or pass the pose it had). Evaluation only: the method never sees
// it.
//
// What the truth is (docs/method.md §8): what an annotator draws. Antipodal rectangles from the
// object's geometry: the closing line meets opposite faces inside the friction cone, the opening
// is within the gripper's range, the fingers clear the object and the table along the approach;
// dense (dozens per view) and for every object, thin and flat ones included. The physics check
// decides "grasp success" only (of the grasp an episode executes); it never deletes truth. Keeping
// only the candidates that held in Bullet left a comb, scissors, a spoon, a fork and a wrench
// without any truth, so no method could be right on them, and the checks were most of the
// benchmark's time. TruthKind::kChecked keeps that older truth for comparisons.
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "engine/loop/exploration_loop.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/truth/antipodal.hpp"

namespace eta::sim {

enum class TruthKind {
  kGeometric,  // annotator-like: AnnotatorAntipodalSettings, no physics
  kChecked,    // the candidates that held when executed in Bullet
};
std::string_view ToString(TruthKind kind);
// "geometric" | "checked"; throws Error(kInvalid) naming what was expected otherwise.
TruthKind ParseTruthKind(std::string_view text);

// The rectangle metric counts a prediction correct when it matches any ground-truth grasp, so the
// truth should cover the object's graspable places, not a handful of them (Cornell labels every
// good grasp it can).
struct ScenarioTruthSettings {
  int max_checked = 40;  // kChecked: physics checks (best antipodality first)
  // Grasps kept, best antipodality first. 100 covers an object's distinct places and angles after
  // duplicate suppression (8 mm, 15 degrees): a 120 mm box has about 60, a ball about 30.
  int max_kept = 100;
  TruthKind kind = TruthKind::kGeometric;
};
// The settings as a short string, for cache keys and records ("geometric/kept100/v1").
std::string TruthSettingsKey(const ScenarioTruthSettings& settings);

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const ScenarioTruthSettings& settings = {});
// The same for the object at `object_pose` (its pose before the episode touched it): geometric
// truth uses the mesh at that pose, physics checks run in fresh physics copies, so this may be
// called after a grasp moved the object.
std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const Eigen::Isometry3d& object_pose,
                                            const ScenarioTruthSettings& settings = {});

// Truth computed once per key and kept in memory and, when a directory is given, in JSON files
// there (DIR/<object>_<seed>_<hash>.json, with a format version), so that reruns and other methods
// on the same placements skip the work. The key is the object's name, the scenario seed and the
// truth settings, and also what the truth is computed from (the object's mesh and pose, the
// sampler's numbers), so a changed catalogue or placement never returns stale truth. A file that
// does not parse, is of another version or describes another key is recomputed with a warning on
// stderr. Thread-safe.
class TruthCache {
 public:
  static constexpr int kFileVersion = 1;
  explicit TruthCache(std::filesystem::path directory = {});

  std::vector<TruthGrasp> Get(Scenario& scenario, uint64_t seed,
                              const Eigen::Isometry3d& object_pose,
                              const ScenarioTruthSettings& settings = {});
  // How many truths were computed rather than found in memory or a file.
  int computed() const;

 private:
  std::filesystem::path directory_;
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<TruthGrasp>> memory_;
  int computed_ = 0;
};

// Evaluation: whether the episode's decided grasp matches `truth` projected into the view it was
// decided in (the rectangle metric). False when no view decided a grasp.
bool DecidedGraspMatchesTruth(const std::vector<TruthGrasp>& truth,
                              const std::vector<StepRecord>& steps);

}  // namespace eta::sim
