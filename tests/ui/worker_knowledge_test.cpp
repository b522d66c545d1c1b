// The GUI worker runs the whole method, not only the exploration loop: every object's first view
// is encoded and retrieved, a grasped object enters the knowledge pool, GNet adapts after each
// object (or on "Adapt now"), and the results the plots draw come back in the snapshot.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "engine/core/paths.hpp"
#include "tests/support/golden.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {
namespace {

void WaitIdle(const SimWorker& worker, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (worker.Busy() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

WorkerOptions MethodOptions() {
  WorkerOptions options;
  options.weights = testing::TestGgcnnWeights();
  options.encoder = DefaultModelPath("encoder_instance_w16.pt");
  options.loop_settings.strategy = StartStrategy::kKnowledge;
  options.evaluate = false;  // physics-checked ground truth is covered elsewhere; keep this fast
  return options;
}

TEST(WorkerKnowledge, EveryObjectIsRetrievedAndAdaptedAndReported) {
  const WorkerOptions options = MethodOptions();
  if (options.weights.empty()) GTEST_SKIP() << "no GG-CNN weights";
  if (!std::filesystem::exists(options.encoder)) GTEST_SKIP() << "no shipped encoder";
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  sim::ScenarioSettings scenario;
  scenario.object = "knife";
  SimWorker worker(catalogue, scenario, options);
  WaitIdle(worker, 120);
  auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  ASSERT_TRUE(snapshot->knowledge_available) << snapshot->knowledge_unavailable_reason;
  EXPECT_TRUE(snapshot->retrieval.queried);
  EXPECT_EQ(snapshot->retrieval.entry, -1);  // the pool starts empty: a new object
  EXPECT_GT(snapshot->retrieval.encode_ms, 0.0);

  // Two objects, each run to the end; the worker adapts after each one on its own.
  for (const char* object : {"knife", "comb"}) {
    WorkerCommand load = WorkerCommand::Of(WorkerCommand::Kind::kLoadScenario);
    load.scenario = scenario;
    load.scenario.object = object;
    worker.Post(load);
    worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kRun));
    WaitIdle(worker, 300);
    snapshot = worker.Latest();
    ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
    ASSERT_TRUE(snapshot->episode_done);
  }
  ASSERT_EQ(snapshot->objects.size(), 2u);
  size_t decided = 0;
  for (const FinishedObject& o : snapshot->objects) {
    decided += o.decided_grasp ? 1 : 0;
    // One automatic adaptation per object: attempted exactly when the episode had pseudo-labels.
    ASSERT_EQ(o.adaptations.size(), 1u) << o.object;
    const AdaptReport& a = o.adaptations.front();
    if (a.attempted) {
      EXPECT_GT(a.labels, 0);
      EXPECT_EQ(a.step_losses.size(), static_cast<size_t>(a.steps));
      EXPECT_TRUE(std::isfinite(a.loss_before));
    } else {
      EXPECT_FALSE(a.note.empty());
    }
  }
  // Only grasped objects enter the pool; the second object was compared with the first's entry
  // when there was one.
  EXPECT_EQ(snapshot->pool_entries, decided);
  EXPECT_EQ(std::isfinite(snapshot->objects[1].retrieval_similarity),
            snapshot->objects[0].decided_grasp);

  // Adapt now on the finished episode: one more report, counted once more when it adapted.
  const int before = snapshot->adaptations_total;
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kAdaptNow));
  WaitIdle(worker, 60);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  ASSERT_TRUE(snapshot->last_adaptation.has_value());
  EXPECT_EQ(snapshot->objects.back().adaptations.size(), 2u);
  EXPECT_EQ(snapshot->adaptations_total, before + (snapshot->last_adaptation->attempted ? 1 : 0));
}

TEST(WorkerKnowledge, MissingEncoderTurnsKnowledgeOffNotTheLoop) {
  WorkerOptions options = MethodOptions();
  if (options.weights.empty()) GTEST_SKIP() << "no GG-CNN weights";
  options.encoder = "/nonexistent/encoder.pt";
  options.auto_adapt = false;
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  sim::ScenarioSettings scenario;
  scenario.object = "knife";
  SimWorker worker(catalogue, scenario, options);
  WaitIdle(worker, 120);
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  WaitIdle(worker, 60);
  const auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  EXPECT_TRUE(snapshot->loop_available);
  EXPECT_FALSE(snapshot->knowledge_available);
  EXPECT_NE(snapshot->knowledge_unavailable_reason.find("/nonexistent/encoder.pt"),
            std::string::npos);
  EXPECT_FALSE(snapshot->retrieval.queried);
  EXPECT_EQ(snapshot->step_scores.size(), 1u);
}

}  // namespace
}  // namespace eta::ui
