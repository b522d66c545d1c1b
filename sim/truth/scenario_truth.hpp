#pragma once
// Ground truth of a scenario's object as every headless evaluation computes it: antipodal grasps
// on the mesh at its current pose, each executed in a fresh physics copy, the ones that held.
// Call it before anything touches the object. Evaluation only: the method never sees it.
#include <cstdint>
#include <vector>

#include "engine/loop/exploration_loop.hpp"
#include "sim/scenario/scenario.hpp"
#include "sim/truth/antipodal.hpp"

namespace eta::sim {

// The rectangle metric counts a prediction correct when it matches any ground-truth grasp, so the
// truth should cover the object's graspable places, not a handful of them (Cornell labels every
// good grasp it can): up to 40 candidates (best antipodality first) are executed, all that hold
// are kept.
struct ScenarioTruthSettings {
  int max_checked = 40;  // physics checks
  int max_kept = 40;     // grasps kept
};

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const ScenarioTruthSettings& settings = {});
// The same for the object at `object_pose` (its pose before the episode touched it): the checks
// run in fresh physics copies, so this may be called after a grasp moved the object.
std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const Eigen::Isometry3d& object_pose,
                                            const ScenarioTruthSettings& settings = {});

// Evaluation: whether the episode's decided grasp matches `truth` projected into the view it was
// decided in (the rectangle metric). False when no view decided a grasp.
bool DecidedGraspMatchesTruth(const std::vector<TruthGrasp>& truth,
                              const std::vector<StepRecord>& steps);

}  // namespace eta::sim
