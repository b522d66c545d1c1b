// eta bench explore: median latency of one exploration step, by stage (render/capture, detect,
// segment, hull + score), excluding physics settling and arm motion.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "app/commands.hpp"
#include "app/method_options.hpp"
#include "app/scene_options.hpp"
#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/gl/context.hpp"

namespace eta::app {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int RunBenchExplore(Args& args) {
  const bool json = args.Flag("--json");
  const int episodes = args.Int("--episodes", 2);
  const std::string weights = args.ValueOr("--weights", "");
  LoopSettings loop_options;
  ReadLoopOptions(args, loop_options);  // --candidates, --peak-spacing, --width-rule, ...
  const auto catalogue = LoadCatalogue(args);
  auto settings = ReadScenarioSettings(args, catalogue);
  settings.finger_depth_m = loop_options.assess.embodied.finger_depth_m;
  args.Finish();
  if (episodes < 1) Fail(ErrorKind::kInvalid, "--episodes", "must be >= 1");
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  // Random weights time the same network as trained ones (the cost does not depend on values).
  GraspDetector detector = weights.empty()
                               ? GraspDetector(GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 1))
                               : GraspDetector::Load(weights);
  std::vector<double> capture, detect, segment, assess, total;
  for (int e = 0; e < episodes; ++e) {
    settings.seed = static_cast<uint64_t>(e);
    sim::Scenario scenario(catalogue, meshes, settings);
    InstanceMaskSegmenter segmenter(static_cast<int32_t>(scenario.object_id()));
    LoopSettings loop_settings = loop_options;
    loop_settings.execute_grasp = false;
    loop_settings.assess.quality.epsilon = 1e9;  // visit all 12 views
    ExplorationLoop loop(
        scenario.robot(), detector, segmenter,
        std::make_shared<IkReachability>(scenario.robot().arm(), scenario.robot().grasp_motion()),
        loop_settings);
    loop.BeginObject(scenario.object().name, scenario.object().category, scenario.ObjectCentre());
    while (!loop.done()) {
      const StepRecord step = loop.Step();
      if (step.kind != StepKind::kView || !step.reachable) continue;
      capture.push_back(step.timings.capture_ms);
      detect.push_back(step.timings.detect_ms);
      segment.push_back(step.timings.segment_ms);
      assess.push_back(step.timings.assess_ms);
      total.push_back(step.timings.perception_ms());
    }
  }
  if (json) {
    std::printf(
        "{\"steps\": %zu, \"render_ms\": %.3f, \"detect_ms\": %.3f, \"segment_ms\": %.3f, "
        "\"hull_score_ms\": %.3f, \"step_ms\": %.3f}\n",
        total.size(), Median(capture), Median(detect), Median(segment), Median(assess),
        Median(total));
  } else {
    std::printf("%zu view steps on %s (%d episodes), medians:\n", total.size(),
                settings.object.c_str(), episodes);
    std::printf(
        "  render + read-back + depth noise  %7.2f ms\n  detect (GG-CNN)                   %7.2f "
        "ms\n"
        "  segment                           %7.2f ms\n  hull + constraints + score        %7.2f "
        "ms\n"
        "  step (sum, no physics, no motion) %7.2f ms\n",
        Median(capture), Median(detect), Median(segment), Median(assess), Median(total));
  }
  return 0;
}

}  // namespace eta::app
