#include "sim/truth/scenario_truth.hpp"

#include <algorithm>

#include "engine/core/error.hpp"
#include "engine/eval/rectangle_metric.hpp"

namespace eta::sim {
namespace {

// Bumped whenever what a kind computes changes (AnnotatorAntipodalSettings' numbers are in the
// cache key anyway; this is for changes of the code).
constexpr int kTruthAlgorithmVersion = 1;

// The sampler's settings for a kind and an object.
AntipodalSettings SamplerSettings(Scenario& scenario, uint64_t seed, TruthKind kind) {
  const ObjectSpec& spec = scenario.scene().object(scenario.object_id()).spec;
  if (kind == TruthKind::kGeometric) {
    // The cone of the pair the simulated gripper squeezes (its finger friction times the
    // object's), the opening of the gripper in use less the 10 mm ToWorldGrasp opens beyond the
    // contacts.
    AntipodalSettings s = AnnotatorAntipodalSettings(
        SimRobotSettings{}.gripper.finger_friction * spec.friction, seed);
    s.max_width_m = scenario.robot().max_opening_m() - 0.010;
    return s;
  }
  AntipodalSettings s;
  s.seed = seed;
  // Ground truth may assume slightly more friction than the object has: the physics check, not
  // the cone test, is the arbiter.
  s.friction = 1.2 * spec.friction;
  return s;
}

}  // namespace

std::string_view ToString(TruthKind kind) {
  switch (kind) {
    case TruthKind::kGeometric:
      return "geometric";
    case TruthKind::kChecked:
      return "checked";
  }
  return "geometric";
}

TruthKind ParseTruthKind(std::string_view text) {
  if (text == "geometric") return TruthKind::kGeometric;
  if (text == "checked") return TruthKind::kChecked;
  Fail(ErrorKind::kInvalid, "truth kind",
       "expected \"geometric\" or \"checked\", got \"" + std::string(text) + "\"");
}

std::string TruthSettingsKey(const ScenarioTruthSettings& s) {
  std::string key = std::string(ToString(s.kind)) + "/kept" + std::to_string(s.max_kept);
  if (s.kind == TruthKind::kChecked) key += "/checked" + std::to_string(s.max_checked);
  return key + "/v" + std::to_string(kTruthAlgorithmVersion);
}

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const ScenarioTruthSettings& settings) {
  return ScenarioTruthGrasps(scenario, seed, scenario.scene().ObjectPose(scenario.object_id()),
                             settings);
}

std::vector<TruthGrasp> ScenarioTruthGrasps(Scenario& scenario, uint64_t seed,
                                            const Eigen::Isometry3d& pose,
                                            const ScenarioTruthSettings& settings) {
  const auto& object = scenario.scene().object(scenario.object_id());
  const AntipodalSettings sampler = SamplerSettings(scenario, seed, settings.kind);
  auto candidates = SampleAntipodalGrasps(*object.spec.mesh, pose, sampler);
  if (settings.kind == TruthKind::kGeometric) {
    if (candidates.size() > static_cast<size_t>(std::max(0, settings.max_kept))) {
      candidates.resize(static_cast<size_t>(std::max(0, settings.max_kept)));
    }
    return candidates;
  }
  return CheckGraspsInPhysics(candidates, object.spec, pose, scenario.scene().table(),
                              SimRobotSettings{}, settings.max_checked, settings.max_kept);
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
