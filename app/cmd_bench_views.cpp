// eta bench views: the view profile of the revisit sequences (docs/method.md §4, "Which view
// decides"). Every placement of the revisit sequences (each object twice, visit i placed as a run
// with seed s places its object i: ObjectSeed(s, i)) is explored over all V viewpoints with the
// source GNet frozen (what every visit explores with in the episodic mode), and each view's
// decision and best score S are recorded. From that profile the EE of every start strategy
// follows without running it again (random strategies: the expectation over their draws), and so
// does where a revisit's decision sits relative to its first visit's: in the world's azimuth
// sectors or turned with the object. The t1 mask's principal axis (what the knowledge module
// sees) and the object's true yaw (diagnostic only) are recorded per placement.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/method_options.hpp"
#include "app/run_options.hpp"
#include "app/scene_options.hpp"
#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "engine/core/paths.hpp"
#include "engine/experiment/bar_chart.hpp"
#include "engine/experiment/units.hpp"
#include "engine/explore/view_profile.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/object_crop.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/experiment/methods.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/continual_runner.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::app {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

PlacementProfile ProfilePlacement(const sim::ObjectCatalogue& catalogue, sim::MeshLibrary& meshes,
                                  GraspDetector& detector, const LoopSettings& loop,
                                  const std::string& object, uint64_t seed) {
  sim::ScenarioSettings scene_settings;
  scene_settings.domain = sim::Domain::kTarget;
  scene_settings.object = object;
  scene_settings.seed = seed;
  scene_settings.finger_depth_m = loop.assess.embodied.finger_depth_m;
  sim::Scenario scenario(catalogue, meshes, scene_settings);
  InstanceMaskSegmenter segmenter(static_cast<int32_t>(scenario.object_id()));
  auto reachability =
      std::make_shared<IkReachability>(scenario.robot().arm(), scenario.robot().grasp_motion());
  LoopSettings settings = loop;
  settings.strategy = StartStrategy::kSequential;
  settings.execute_grasp = false;
  settings.stop_at_decision = false;
  ExplorationLoop explore(scenario.robot(), detector, segmenter, reachability, settings);
  explore.BeginObject(scenario.object().name, scenario.object().category, scenario.ObjectCentre());
  PlacementProfile profile;
  profile.object = scenario.object().name;
  profile.category = scenario.object().category;
  profile.seed = seed;
  const Eigen::Matrix3d rotation = scenario.scene().ObjectPose(scenario.object_id()).rotation();
  profile.yaw_degrees = std::atan2(rotation(1, 0), rotation(0, 0)) * kRadToDeg;
  profile.decided.assign(explore.viewpoints().size(), false);
  profile.score.assign(explore.viewpoints().size(), 0.0);
  while (!explore.done()) {
    const StepRecord step = explore.Step();
    if (step.kind != StepKind::kView || !step.reachable) continue;
    const size_t v = static_cast<size_t>(step.viewpoint);
    profile.decided[v] = step.decision.action == ViewAction::kGrasp;
    if (const CandidateRecord* best = step.decision.best_candidate())
      profile.score[v] = best->score.score;
    if (step.viewpoint == 0) profile.t1_axis_degrees = MaskGeometry(step.mask).axis_degrees;
  }
  return profile;
}

}  // namespace

int RunBenchViews(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  const std::string which = args.ValueOr("--objects", "validation");
  const auto seeds = ParseSeeds(args.ValueOr("--seed", "0-2"), "--seed");
  const std::string weights =
      args.ValueOr("--weights", DefaultModelPath("ggcnn_source.pt").string());
  const std::string out = args.ValueOr("--out", "");
  const std::string from = args.ValueOr("--from", "");
  const std::string png = args.ValueOr("--png", "");
  const bool json = args.Flag("--json");
  LoopSettings loop;
  ReadLoopOptions(args, loop);
  args.Finish();
  if (which != "validation" && which != "test")
    Fail(ErrorKind::kInvalid, "--objects", "expected validation or test; got '" + which + "'");
  const auto names = which == "validation" ? sim::ValidationSequence(catalogue, 27)
                                           : sim::TargetSequence(catalogue, 27);

  std::vector<RevisitProfile> runs;
  const auto t0 = std::chrono::steady_clock::now();
  if (!from.empty()) {
    runs = LoadViewProfiles(from);  // an earlier --out: analyse again without rendering
  } else {
    auto context = sim::CreateHeadlessContext();
    sim::MeshLibrary meshes;
    GraspDetector detector = GraspDetector::Load(weights);
    for (const uint64_t seed : seeds) {
      RevisitProfile run;
      run.run_seed = seed;
      const size_t n = names.size();
      for (size_t i = 0; i < 2 * n; ++i) {
        run.placements.push_back(ProfilePlacement(catalogue, meshes, detector, loop, names[i % n],
                                                  sim::ObjectSeed(seed, static_cast<int>(i))));
        if (!json)
          std::fprintf(stderr, "seed %llu, %zu/%zu %s\n", static_cast<unsigned long long>(seed),
                       i + 1, 2 * n, names[i % n].c_str());
      }
      runs.push_back(std::move(run));
    }
    if (!out.empty()) SaveViewProfiles(runs, out);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ViewProfileReport report = AnalyseViewProfiles(runs, loop.viewpoints);
  if (!png.empty()) {
    BarChart chart;
    chart.title = "EE per start strategy from the view profile (" + which + " objects, " +
                  std::to_string(runs.size()) + " runs)";
    chart.y_label = "EE = 1 / SG";
    chart.series = {"first visit", "second visit"};
    chart.values.assign(2, {});
    double top = 0.0;
    for (const StrategyEe& e : report.strategies) {
      chart.groups.push_back(e.name);
      chart.values[0].push_back(e.first_ee);
      chart.values[1].push_back(e.second_ee);
      top = std::max({top, e.first_ee, e.second_ee});
    }
    chart.y_max = std::ceil(top * 10.0 + 0.5) / 10.0;
    chart.percent = false;
    chart.size = {1100, 520};
    WriteBarChart(chart, png);
  }
  if (json) {
    std::printf("%s\n", ToJson(report).dump().c_str());
  } else {
    std::printf("%s objects, %zu runs, %.0f s\n\n%s", which.c_str(), runs.size(), seconds,
                FormatViewProfileReport(report).c_str());
  }
  return 0;
}

}  // namespace eta::app
