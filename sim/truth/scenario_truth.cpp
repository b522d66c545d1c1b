#include "sim/truth/scenario_truth.hpp"

#include "engine/eval/rectangle_metric.hpp"

namespace eta::sim {

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const ScenarioTruthSettings& settings) {
  return ScenarioTruthGrasps(scenario, seed, scenario.scene().ObjectPose(scenario.object_id()),
                             settings);
}

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const Eigen::Isometry3d& pose,
                                            const ScenarioTruthSettings& settings) {
  const auto& object = scenario.scene().object(scenario.object_id());
  AntipodalSettings antipodal;
  antipodal.seed = seed;
  // Ground truth may assume slightly more friction than the object has: the physics check, not
  // the cone test, is the arbiter.
  antipodal.friction = 1.2 * object.spec.friction;
  return CheckGraspsInPhysics(SampleAntipodalGrasps(*object.spec.mesh, pose, antipodal),
                              object.spec, pose, scenario.scene().table(), SimRobotSettings{},
                              settings.max_checked, settings.max_kept);
}

bool DecidedGraspMatchesTruth(const std::vector<TruthGrasp>& truth,
                              const std::vector<StepRecord>& steps) {
  for (const StepRecord& step : steps) {
    if (step.kind != StepKind::kView || step.decision.action != ViewAction::kGrasp) continue;
    const CandidateRecord* best = step.decision.best_candidate();
    if (best == nullptr) continue;
    return MatchGrasp(best->grasp,
                      ProjectTruthGrasps(truth, step.frame.intrinsics, step.frame.pose))
        .correct;
  }
  return false;
}

}  // namespace eta::sim
