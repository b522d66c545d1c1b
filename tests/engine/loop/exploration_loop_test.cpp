// The loop's state machine on the simulated robot: view steps in the strategy's order, a grasp step
// right after a grasp decision, an episode that ends, determinism per seed.
#include "engine/loop/exploration_loop.hpp"

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "engine/assess/reachability.hpp"
#include "engine/core/error.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/support/golden.hpp"

namespace eta {
namespace {

struct Rig {
  std::unique_ptr<sim::GlContext> context = sim::CreateHeadlessContext();
  sim::ObjectCatalogue catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  sim::MeshLibrary meshes;
  std::unique_ptr<sim::Scenario> scenario;
  std::unique_ptr<GraspDetector> detector;
  std::unique_ptr<InstanceMaskSegmenter> segmenter;

  // Trained weights (the shipped source GNet, else the shared Cornell reference) give real
  // candidates; random weights otherwise.
  explicit Rig(const std::string& object, uint64_t seed = 0, bool trained = false) {
    sim::ScenarioSettings settings;
    settings.object = object;
    settings.seed = seed;
    scenario = std::make_unique<sim::Scenario>(catalogue, meshes, settings);
    const std::string weights = trained ? testing::TestGgcnnWeights() : std::string();
    if (!weights.empty()) {
      detector = std::make_unique<GraspDetector>(GraspDetector::Load(weights));
    } else {
      detector =
          std::make_unique<GraspDetector>(GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7));
    }
    segmenter =
        std::make_unique<InstanceMaskSegmenter>(static_cast<int32_t>(scenario->object_id()));
  }
  ExplorationLoop MakeLoop(const LoopSettings& settings) {
    return ExplorationLoop(
        scenario->robot(), *detector, *segmenter,
        std::make_shared<IkReachability>(scenario->robot().arm(), scenario->robot().grasp_motion()),
        settings);
  }
};

TEST(ExplorationLoop, VisitsEveryViewInOrderWhenNothingPasses) {
  Rig rig("comb");
  LoopSettings settings;
  settings.strategy = StartStrategy::kRandomViewpoint;
  settings.seed = 3;
  settings.assess.quality.epsilon = 1e9;  // nothing can pass
  ExplorationLoop loop = rig.MakeLoop(settings);
  loop.BeginObject("comb", "handle", rig.scenario->ObjectCentre());
  std::vector<int> visited;
  while (!loop.done()) {
    const StepRecord step = loop.Step();
    ASSERT_EQ(step.kind, StepKind::kView);
    EXPECT_EQ(step.decision.action, ViewAction::kExplore);
    EXPECT_GE(step.timings.capture_ms, 0.0);
    EXPECT_FALSE(step.frame.rgb.empty());
    EXPECT_EQ(step.mask.type(), CV_8UC1);
    visited.push_back(step.viewpoint);
  }
  EXPECT_EQ(visited, loop.order());
  EXPECT_EQ(visited.size(), 12u);
  EXPECT_EQ(loop.summary().views_visited, 12);
  EXPECT_FALSE(loop.summary().decided_grasp);
  EXPECT_EQ(loop.summary().ee(), 0.0);
  EXPECT_THROW(loop.Step(), Error);  // the episode is over
}

TEST(ExplorationLoop, GraspDecisionIsFollowedByExactlyOneGraspStep) {
  Rig rig("knife", 0, /*trained=*/true);
  LoopSettings settings;
  settings.assess.quality.epsilon = 0.0;  // any kept candidate triggers the grasp
  settings.assess.embodied.width_min_fraction = 0.0;
  settings.assess.embodied.width_max_fraction = 1.0;
  settings.assess.quality.min_width_px = 0.5;
  ExplorationLoop loop = rig.MakeLoop(settings);
  loop.BeginObject("knife", "handle", rig.scenario->ObjectCentre());
  std::vector<StepRecord> steps;
  while (!loop.done()) steps.push_back(loop.Step());
  const EpisodeSummary& summary = loop.summary();
  if (!summary.decided_grasp) GTEST_SKIP() << "random weights gave no candidate on the mask";
  ASSERT_GE(steps.size(), 2u);
  EXPECT_EQ(steps.back().kind, StepKind::kGrasp);
  ASSERT_TRUE(steps.back().outcome.has_value());
  EXPECT_EQ(steps[steps.size() - 2].decision.action, ViewAction::kGrasp);
  EXPECT_EQ(summary.views_visited, static_cast<int>(steps.size()) - 1);
  EXPECT_DOUBLE_EQ(summary.ee(), 1.0 / summary.views_visited);
  EXPECT_EQ(summary.grasp_success, steps.back().outcome->success);
}

// The view profile's loop (stop_at_decision off): every view is visited and recorded after the
// decision, nothing is executed, and the summary keeps SG and the decision as they were.
TEST(ExplorationLoop, VisitsOnAfterTheDecisionWhenAskedAndKeepsTheSummary) {
  Rig rig("knife", 0, /*trained=*/true);
  LoopSettings settings;
  settings.assess.quality.epsilon = 0.0;
  settings.assess.embodied.width_min_fraction = 0.0;
  settings.assess.embodied.width_max_fraction = 1.0;
  settings.assess.quality.min_width_px = 0.5;
  settings.stop_at_decision = false;
  ExplorationLoop loop = rig.MakeLoop(settings);
  loop.BeginObject("knife", "handle", rig.scenario->ObjectCentre());
  std::vector<StepRecord> steps;
  while (!loop.done()) steps.push_back(loop.Step());
  ASSERT_EQ(steps.size(), 12u);
  int first_decided = -1;
  for (const StepRecord& step : steps) {
    EXPECT_EQ(step.kind, StepKind::kView);
    if (first_decided < 0 && step.decision.action == ViewAction::kGrasp) first_decided = step.visit;
  }
  const EpisodeSummary& summary = loop.summary();
  if (first_decided < 0) GTEST_SKIP() << "no view decided";
  EXPECT_TRUE(summary.decided_grasp);
  EXPECT_EQ(summary.views_visited, first_decided + 1);
  EXPECT_EQ(summary.grasp_step, first_decided);
  EXPECT_FALSE(summary.grasp_attempted);
  EXPECT_EQ(LoopSettingsFromJson(ToJson(settings)).stop_at_decision, false);
}

// In the target domain a viewpoint's picture, depth noise included, is the same whichever order
// the views are visited in (docs/method.md §8): strategies compared on a placement are paired.
TEST(ExplorationLoop, AViewsPictureDoesNotDependOnTheVisitingOrder) {
  LoopSettings settings;
  settings.assess.quality.epsilon = 1e9;  // visit all
  std::map<int, cv::Mat> sequential;
  {
    Rig rig("comb", 4);
    ExplorationLoop loop = rig.MakeLoop(settings);
    loop.BeginObject("comb", "handle", rig.scenario->ObjectCentre());
    while (!loop.done()) {
      const StepRecord step = loop.Step();
      sequential[step.viewpoint] = step.frame.depth.clone();
    }
  }
  settings.strategy = StartStrategy::kRandomViewpoint;
  settings.seed = 11;
  Rig rig("comb", 4);
  ExplorationLoop loop = rig.MakeLoop(settings);
  loop.BeginObject("comb", "handle", rig.scenario->ObjectCentre());
  ASSERT_NE(loop.order().front(), 0);
  while (!loop.done()) {
    const StepRecord step = loop.Step();
    ASSERT_EQ(sequential.count(step.viewpoint), 1u);
    EXPECT_EQ(cv::norm(step.frame.depth, sequential[step.viewpoint], cv::NORM_INF), 0.0)
        << "t" << step.viewpoint + 1;
  }
}

TEST(ExplorationLoop, SameSeedSameEpisode) {
  const auto run = [] {
    Rig rig("knife", 5);
    LoopSettings settings;
    settings.strategy = StartStrategy::kSequentialObservation;
    settings.seed = 5;
    settings.execute_grasp = false;
    ExplorationLoop loop = rig.MakeLoop(settings);
    loop.BeginObject("knife", "handle", rig.scenario->ObjectCentre());
    std::vector<std::string> trace;
    while (!loop.done()) {
      const StepRecord step = loop.Step();
      trace.push_back(ToJson(step.decision).dump() + std::to_string(step.viewpoint));
    }
    return trace;
  };
  EXPECT_EQ(run(), run());
}

TEST(ExplorationLoop, OneFullEpisodePerStrategy) {
  Rig rig("comb");
  for (const StartStrategy strategy :
       {StartStrategy::kSequential, StartStrategy::kRandomViewpoint,
        StartStrategy::kRandomObservation, StartStrategy::kSequentialObservation,
        StartStrategy::kKnowledge}) {
    LoopSettings settings;
    settings.strategy = strategy;
    settings.seed = 11;
    settings.execute_grasp = false;
    settings.assess.quality.epsilon = 1e9;
    ExplorationLoop loop = rig.MakeLoop(settings);
    loop.BeginObject("comb", "handle", rig.scenario->ObjectCentre(), /*knowledge_group=*/2);
    std::vector<int> visited;
    while (!loop.done()) visited.push_back(loop.Step().viewpoint);
    EXPECT_EQ(visited, VisitOrder(strategy, 4, 3, 11 * 1000003ull,
                                  strategy == StartStrategy::kKnowledge ? 2 : 0))
        << ToString(strategy);
    if (strategy == StartStrategy::kKnowledge) {
      EXPECT_EQ(visited.front(), 6);  // o3's first view
    }
    EXPECT_EQ(loop.summary().views_visited, 12) << ToString(strategy);
  }
}

TEST(ExplorationLoop, StepWithoutObjectIsAnError) {
  Rig rig("comb");
  ExplorationLoop loop = rig.MakeLoop(LoopSettings{});
  EXPECT_THROW(loop.Step(), Error);
}

TEST(ExplorationLoop, SettingsRoundTripThroughJson) {
  LoopSettings settings;
  settings.strategy = StartStrategy::kKnowledge;
  settings.candidates_per_view = 7;
  settings.assess.quality.epsilon = 3.0;
  const LoopSettings back = LoopSettingsFromJson(ToJson(settings));
  EXPECT_EQ(back.strategy, StartStrategy::kKnowledge);
  EXPECT_EQ(back.candidates_per_view, 7);
  EXPECT_EQ(back.assess.quality.epsilon, 3.0);
  EXPECT_THROW(LoopSettingsFromJson(nlohmann::json{{"candidates_per_view", 0}}), Error);
  EXPECT_THROW(LoopSettingsFromJson(nlohmann::json{{"strategy", 3}}), Error);
}

}  // namespace
}  // namespace eta
