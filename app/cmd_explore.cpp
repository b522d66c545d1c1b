// eta explore: one object end to end — the exploration loop over the viewpoints, the grasp in
// physics, the rectangle metric against the simulator's ground truth — with a per-step table.
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/commands.hpp"
#include "app/method_options.hpp"
#include "app/robot_binding.hpp"
#include "app/scene_options.hpp"
#include "engine/adapt/adaptation.hpp"
#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "engine/core/paths.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/loop/episode.hpp"
#include "engine/loop/step_recorder.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "engine/session/session.hpp"
#include "sim/gl/context.hpp"
#include "sim/truth/scenario_truth.hpp"

namespace eta::app {
namespace {

std::filesystem::path DefaultWeights() { return DefaultModelPath("ggcnn_source.pt"); }

}  // namespace

int RunExplore(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  auto scenario_settings = ReadScenarioSettings(args, catalogue);
  LoopSettings settings;
  settings.strategy = ParseStartStrategy(args.ValueOr("--strategy", "SE"));
  ReadLoopOptions(args, settings);
  scenario_settings.finger_depth_m = settings.assess.embodied.finger_depth_m;
  settings.seed = scenario_settings.seed;
  const int knowledge_group = args.Int("--knowledge-group", 0);
  const std::filesystem::path weights = args.ValueOr("--weights", DefaultWeights().string());
  const bool json = args.Flag("--json");
  const bool no_execute = args.Flag("--no-execute");
  const auto session_dir = args.Value("--session");
  const bool resume = args.Flag("--resume");
  const RobotBindingOptions robot_options = ReadRobotBindingOptions(args);
  const bool adapt = args.Flag("--adapt");
  AdaptSettings adapt_settings;
  ReadAdaptOptions(args, adapt_settings);
  adapt_settings.seed = scenario_settings.seed;
  args.Finish();
  settings.execute_grasp = !no_execute;
  settings.assess.Validate();
  if (resume && !session_dir)
    Fail(ErrorKind::kInvalid, "--resume", "needs --session DIR (the session to continue)");
  if (!std::filesystem::exists(weights)) {
    Fail(ErrorKind::kNotFound, weights.string(),
         "GG-CNN weights not found; pass --weights FILE (a project checkpoint or a PyTorch "
         "state dict such as the Cornell reference weights)");
  }
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  sim::Scenario scenario(catalogue, meshes, scenario_settings);
  GraspDetector detector = GraspDetector::Load(weights);
  InstanceMaskSegmenter segmenter(static_cast<int32_t>(scenario.object_id()));
  auto reachability =
      std::make_shared<IkReachability>(scenario.robot().arm(), scenario.robot().grasp_motion());
  // --robot sim|ros: the loop below is the same for both (app/robot_binding.hpp).
  RobotBinding backend = MakeRobotBinding(robot_options, scenario, reachability);
  EpisodeSettings episode_settings{settings, adapt_settings};
  episode_settings.adapt.enabled = adapt;
  Episode episode(*backend.robot, detector, backend.segmenter ? *backend.segmenter : segmenter,
                  backend.reachability, /*knowledge=*/nullptr, episode_settings);
  EpisodeObject object;
  object.name = scenario.object().name;
  object.category = scenario.object().category;
  object.target = backend.target.value_or(scenario.ObjectCentre());
  object.seed = scenario_settings.seed;
  object.knowledge_group = knowledge_group;
  episode.Begin(object);
  const LoopSettings& loop_settings = episode.loop().settings();

  // Ground truth before anything touches the object: the annotator-like geometric antipodal
  // rectangles (docs/method.md §8).
  const auto truth = !backend.simulated()
                         ? std::vector<sim::TruthGrasp>{}  // a real cell has no simulator truth
                         : sim::ScenarioTruthGrasps(scenario, scenario_settings.seed);

  if (!json) {
    std::printf(
        "object %s (%s), %s domain, strategy %s, epsilon %.2f, seed %llu, %zu ground-truth "
        "grasps\n",
        scenario.object().name.c_str(), scenario.object().category.c_str(),
        std::string(sim::ToString(scenario_settings.domain)).c_str(),
        std::string(ToString(loop_settings.strategy)).c_str(), loop_settings.assess.quality.epsilon,
        static_cast<unsigned long long>(loop_settings.seed), truth.size());
    std::printf("%4s %5s %4s %5s %6s %5s %8s  %s\n", "step", "view", "obs", "cands", "kept",
                "best S", "ms", "decision");
  }
  // Every step goes to the session as it happens (crash-safe: a kill loses at most that step).
  std::optional<SessionWriter> session;
  if (session_dir) {
    SessionInfo info;
    info.settings = ToJson(loop_settings);
    info.seed = scenario_settings.seed;
    info.name = "explore " + scenario.object().name;
    info.models = {{"gnet", weights.filename().string()}};
    session.emplace(resume ? SessionWriter::Resume(*session_dir)
                           : SessionWriter::Create(*session_dir, info));
  }
  // --resume: the loop is deterministic for a seed, so the steps already on disk are run again
  // (not rewritten) to bring robot and loop to where the run stopped, each checked against disk.
  std::optional<StepRecorder> recorder;
  if (session) recorder.emplace(*session, resume);

  std::vector<double> perception_ms;
  while (!episode.done()) {
    const StepRecord& step = episode.Step();
    if (recorder) recorder->Record(step, scenario.object().name, 0);
    if (step.kind == StepKind::kView && step.reachable) {
      perception_ms.push_back(step.timings.perception_ms());
      int kept = 0;
      std::map<std::string, int> drops;  // why candidates were dropped, for the table
      for (const auto& c : step.decision.candidates) {
        kept += c.kept ? 1 : 0;
        if (!c.kept) ++drops[c.drop_reason.substr(0, c.drop_reason.find(':'))];
      }
      std::string why;
      for (const auto& [reason, count] : drops)
        why += (why.empty() ? "" : ", ") + std::to_string(count) + " " + reason;
      if (!json) {
        std::printf("%4d    t%-2d  o%-2d %5zu %6d %6.2f %8.1f  %-8s %s\n", step.index,
                    step.viewpoint + 1, step.group + 1, step.decision.candidates.size(), kept,
                    std::isfinite(step.decision.best_score) ? step.decision.best_score : 0.0,
                    step.timings.perception_ms(), ToString(step.decision.action),
                    why.empty() ? "" : ("dropped: " + why).c_str());
      }
    } else if (!json) {
      std::printf("%4d    t%-2d  o%-2d %s\n", step.index, step.viewpoint + 1, step.group + 1,
                  step.message.c_str());
    }
  }
  const bool rect_correct = sim::DecidedGraspMatchesTruth(truth, episode.steps());
  // After the object, GNet (frozen while exploring) is fine-tuned on the accepted candidates
  // when --adapt is given.
  const EpisodeResult finished = episode.Finish();
  const EpisodeSummary& summary = finished.summary;
  nlohmann::json result = ToJson(summary);
  result["rect_correct"] = rect_correct;
  result["ground_truth_grasps"] = truth.size();
  if (adapt) {
    const AdaptReport& report = finished.adapt;
    result["adapt"] = ToJson(report);
    result["adapt_settings"] = ToJson(adapt_settings);
    if (session && report.attempted && !report.rolled_back) {
      session->WriteAuxFile("models/gnet_adapted_" + scenario.object().name + ".pt",
                            GnetCheckpointBytes(detector.network()));
      result["adapted_weights"] = "models/gnet_adapted_" + scenario.object().name + ".pt";
    }
    if (!json) {
      if (report.attempted) {
        std::printf(
            "adapted (%s-view): %d views, %d pseudo-labels, %d steps, L_act %.5f -> %.5f, %.0f "
            "ms%s\n",
            ToString(adapt_settings.views), report.views, report.labels, report.steps,
            report.loss_before, report.loss_after, report.ms,
            report.rolled_back ? (", rolled back: " + report.note).c_str() : "");
      } else {
        std::printf("not adapted: %s\n", report.note.c_str());
      }
    }
  }
  if (session) session->SetObjects(nlohmann::json::array({result}));
  if (!json) {
    std::printf(
        "SG = %d, EE = %.3f, decided grasp: %s, physical success: %s, rectangle metric: %s\n",
        summary.views_visited, summary.ee(), summary.decided_grasp ? "yes" : "no",
        summary.grasp_success ? "yes" : "no", rect_correct ? "correct" : "wrong");
  }
  std::printf("%s\n", result.dump().c_str());
  return 0;
}

}  // namespace eta::app
