// The continual runner: per-object records, knowledge and adaptation carried across objects,
// the no-adaptation baseline leaving GNet untouched, and determinism for a seed.
#include "sim/scenario/continual_runner.hpp"

#include <gtest/gtest.h>

#include "engine/core/error.hpp"
#include "sim/gl/context.hpp"
#include "tests/support/golden.hpp"

namespace eta {
namespace {

struct Rig {
  std::unique_ptr<sim::GlContext> context = sim::CreateHeadlessContext();
  sim::ObjectCatalogue catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  sim::MeshLibrary meshes;
};

GraspDetector Detector() {
  // The Cornell reference weights give real candidates when the shared folder exists.
  const std::string shared = testing::SharedDir();
  if (!shared.empty()) {
    return GraspDetector::Load(shared +
                               "/reference/ggcnn-cornell/ggcnn_epoch_23_cornell_statedict.pt");
  }
  return GraspDetector(GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7));
}

ImageEncoder TinyEncoder() {
  EncoderConfig config;
  config.base_width = 8;
  config.input_size = 64;
  return ImageEncoder::Create(config, 1);
}

sim::ContinualSettings Settings() {
  sim::ContinualSettings s;
  s.seed = 4;
  s.evaluate = false;
  s.loop.assess.quality.epsilon = 2.0;  // more grasp decisions, so the pool and GNet change
  s.adapt.steps = 3;
  return s;
}

nlohmann::json WithoutTimings(nlohmann::json j) {
  j.erase("timings_ms");
  j["adapt"].erase("ms");
  return j;
}

TEST(ContinualRunner, CarriesKnowledgeAndAdaptationAcrossObjects) {
  Rig rig;
  sim::ContinualRunner runner(rig.catalogue, rig.meshes, Detector(), TinyEncoder(), Settings());
  const StateDict initial = runner.detector().network().ExportStateDict();
  const auto results = runner.Run({"box", "box", "can"});
  ASSERT_EQ(results.size(), 3u);
  size_t added = 0;
  bool changed = false;
  for (const auto& r : results) {
    EXPECT_EQ(r.object, r.index == 2 ? "can" : "box");
    EXPECT_EQ(r.seed, sim::ObjectSeed(4, r.index));
    EXPECT_TRUE(r.retrieval.queried);
    EXPECT_GE(r.summary.views_visited, 1);
    // A hit only ever comes from an entry added by an earlier object.
    if (r.retrieval.matched) {
      EXPECT_LT(r.retrieval.entry, static_cast<int>(added));
    } else {
      EXPECT_EQ(r.retrieval.predicted_group, 0);
    }
    // Every explored object gets an entry, decided or not (docs/method.md §3).
    EXPECT_TRUE(r.pool_added);
    added += r.pool_added;
    EXPECT_TRUE(std::isfinite(r.l_know));
    EXPECT_DOUBLE_EQ(r.loss_total(), r.l_act + r.l_know);
    changed = changed || (r.adapt.attempted && !r.adapt.rolled_back);
  }
  EXPECT_EQ(runner.pool().size(), added);
  for (size_t k = 0; k < runner.pool().size(); ++k) {
    EXPECT_EQ(runner.pool().decided(k), results[k].summary.decided_grasp);
    EXPECT_EQ(runner.pool().thumbnail(k).type(), CV_8UC3);  // the encoder's view, for the panel
    EXPECT_EQ(runner.pool().thumbnail(k).rows, kThumbnailHeight);
  }
  EXPECT_EQ(results[0].retrieval.entry, -1);  // empty pool: new object
  const StateDict final_state = runner.detector().network().ExportStateDict();
  EXPECT_EQ(
      final_state.Find("pos_output.weight")->values != initial.Find("pos_output.weight")->values,
      changed);
}

TEST(ContinualRunner, BaselineLeavesGnetUntouched) {
  Rig rig;
  sim::ContinualSettings s = Settings();
  s.use_knowledge = false;
  s.adapt.enabled = false;
  sim::ContinualRunner runner(rig.catalogue, rig.meshes, Detector(), std::nullopt, s);
  const StateDict initial = runner.detector().network().ExportStateDict();
  const auto r = runner.RunObject("box");
  EXPECT_FALSE(r.retrieval.queried);
  EXPECT_FALSE(r.adapt.attempted);
  EXPECT_EQ(runner.pool().size(), 0u);
  EXPECT_EQ(runner.detector().network().ExportStateDict().Find("pos_output.weight")->values,
            initial.Find("pos_output.weight")->values);
}

TEST(ContinualRunner, SameSeedSameResults) {
  auto run = [] {
    Rig rig;
    sim::ContinualRunner runner(rig.catalogue, rig.meshes, Detector(), TinyEncoder(), Settings());
    std::vector<std::string> out;
    for (const auto& r : runner.Run({"can", "box"}))
      out.push_back(WithoutTimings(sim::ToJson(r)).dump());
    return out;
  };
  EXPECT_EQ(run(), run());
}

TEST(ContinualRunner, ScoresTheNetworkOnItsEvaluationViewsBeforeAndAfterAdapting) {
  Rig rig;
  sim::ContinualSettings s = Settings();
  s.use_knowledge = false;
  s.evaluate = true;
  s.adapt.enabled = false;
  sim::ContinualRunner frozen(rig.catalogue, rig.meshes, Detector(), std::nullopt, s);
  const auto r = frozen.RunObject("box");
  ASSERT_EQ(r.before.views, 1);  // t1
  EXPECT_GE(r.truth_rectangles_t1, 10);
  EXPECT_EQ(r.after.correct, r.before.correct);  // nothing adapted: the same top-1
  EXPECT_FALSE(r.top1_changed);
  s.eval_views = sim::EvalViews::kAll;
  sim::ContinualRunner all(rig.catalogue, rig.meshes, Detector(), std::nullopt, s);
  EXPECT_GT(all.RunObject("box").before.views, 6);  // every reachable viewpoint
}

TEST(ContinualRunner, OracleAdaptsOnTheTruthOfTheViewsTheMethodWouldUse) {
  Rig rig;
  sim::ContinualSettings s = Settings();
  s.use_knowledge = false;
  s.evaluate = true;
  s.oracle = true;
  sim::ContinualRunner runner(rig.catalogue, rig.meshes, Detector(), std::nullopt, s);
  for (const char* object : {"box", "can"}) {
    const auto r = runner.RunObject(object);
    SCOPED_TRACE(object);
    if (!r.summary.decided_grasp) continue;  // no view the method would adapt on
    EXPECT_TRUE(r.adapt.attempted) << r.adapt.note;
    // Truth rectangles, not the accepted candidates (at most 10 per view).
    EXPECT_GT(r.adapt.labels, 10);
  }
  s.evaluate = false;
  EXPECT_THROW(
      sim::ContinualRunner(rig.catalogue, rig.meshes, Detector(), std::nullopt, s).RunObject("box"),
      Error);
}

}  // namespace
}  // namespace eta
