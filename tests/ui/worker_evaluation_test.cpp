// What the workbench shows a researcher about scoring, never used by the episode: the object's
// ground truth in the camera view (the T toggle), and per adapted object the network's top-1 on
// its t1 view before and after the adaptation with the source split's accuracy (forgetting).
// Also that the method's loop settings the control panel edits (width rule, peaks, candidates)
// reach the next step.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>

#include "tests/support/golden.hpp"
#include "ui/panels/plots_panel.hpp"
#include "ui/sim_worker.hpp"
#include "ui/workbench.hpp"

namespace eta::ui {
namespace {

namespace fs = std::filesystem;

// The camera column's RGB image in the default 1280x720 layout.
const cv::Rect kCameraImage(862, 70, 400, 250);

void WaitIdle(const SimWorker& worker, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (worker.Busy() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

cv::Mat Shoot(const WorkbenchOptions& options, const std::string& name) {
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  const fs::path path = fs::temp_directory_path() / ("eta_gui_eval_" + name + ".png");
  RenderWorkbenchScreenshot(catalogue, options, path.string());
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  fs::remove(path);
  return image;
}

// Magenta, the truth's colour (hue about 150 of 180 in OpenCV).
int TruthPixels(const cv::Mat& bgr) {
  cv::Mat hsv, inside;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(140, 150, 150), cv::Scalar(160, 255, 255), inside);
  return cv::countNonZero(inside);
}

TEST(WorkerTruth, TheDefaultObjectHasTruthRectanglesInItsView) {
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  WorkerOptions options;
  options.weights = "/nonexistent/weights.pt";  // the truth needs no network
  SimWorker worker(catalogue, sim::ScenarioSettings{}, options);
  WaitIdle(worker, 180);
  const auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  EXPECT_TRUE(snapshot->truth_available) << snapshot->truth_unavailable_reason;
  EXPECT_GT(snapshot->truth_grasps, 0);
  EXPECT_GT(snapshot->truth_rectangles.size(), 0u);
  // No network: no t1 score, nothing adapted.
  EXPECT_FALSE(snapshot->current_effect.t1_scored);
}

TEST(WorkerTruth, EvaluationOffSaysWhyThereIsNone) {
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  WorkerOptions options;
  options.weights = "/nonexistent/weights.pt";
  options.evaluate = false;
  SimWorker worker(catalogue, sim::ScenarioSettings{}, options);
  WaitIdle(worker, 120);
  const auto snapshot = worker.Latest();
  EXPECT_FALSE(snapshot->truth_available);
  EXPECT_TRUE(snapshot->truth_rectangles.empty());
  EXPECT_NE(snapshot->truth_unavailable_reason.find("evaluation off"), std::string::npos);
}

TEST(WorkbenchScreenshot, TruthToggleDrawsTheTruthInTheCameraView) {
  WorkbenchOptions options;
  options.scenario.object = "knife";
  options.weights = "/nonexistent/weights.pt";
  const cv::Mat off = Shoot(options, "truth_off");
  options.show_truth = true;
  const cv::Mat on = Shoot(options, "truth_on");
  ASSERT_EQ(on.size(), off.size());
  const int with = TruthPixels(on(kCameraImage)), without = TruthPixels(off(kCameraImage));
  EXPECT_GT(with, without + 150) << "truth on " << with << " magenta pixels, off " << without;
  cv::Mat difference;
  cv::absdiff(on(kCameraImage), off(kCameraImage), difference);
  cv::cvtColor(difference, difference, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(difference > 40), 150);
}

// One object run to the end with the automatic adaptation, then "Adapt now": the effect on the
// t1 view and on the source split is reported per object, and the plots tab has its row.
TEST(WorkerAdaptation, EachAdaptedObjectReportsItsT1Top1AndTheSourceSplit) {
  const std::string weights = testing::TestGgcnnWeights();
  if (weights.empty()) GTEST_SKIP() << "no GG-CNN weights";
  const fs::path cache =
      fs::temp_directory_path() / ("eta_ui_test_source_samples_" + std::to_string(getpid()));
  WorkerOptions options;
  options.weights = weights;
  options.source_cache = cache;
  options.source_replay_samples = 4;  // small: generated on the first adaptation
  options.source_split_samples = 4;
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  sim::ScenarioSettings scenario;
  scenario.object = "knife";
  scenario.gripper_max_opening_m = 0.140;
  SimWorker worker(catalogue, scenario, options);
  WaitIdle(worker, 180);
  auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  // At setup, before anything moved: the t1 view scored against its truth.
  ASSERT_TRUE(snapshot->current_effect.t1_scored);
  EXPECT_GT(snapshot->current_effect.t1_truth_rectangles, 0);
  EXPECT_EQ(snapshot->current_effect.adaptations, 0);
  EXPECT_TRUE(AdaptationRows(*snapshot).empty());

  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kRun));
  WaitIdle(worker, 600);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  ASSERT_TRUE(snapshot->episode_done);
  ASSERT_EQ(snapshot->objects.size(), 1u);
  const FinishedObject& object = snapshot->objects.front();
  ASSERT_TRUE(object.effect.t1_scored);
  auto rows = AdaptationRows(*snapshot);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows.front().object, "knife");
  ASSERT_EQ(object.adaptations.size(), 1u);
  if (object.adaptations.front().attempted) {
    EXPECT_EQ(object.effect.adaptations, 1);
    EXPECT_TRUE(object.effect.scored_after);
    EXPECT_TRUE(rows.front().note.empty());
    EXPECT_TRUE(std::isfinite(object.effect.source_before));
    EXPECT_TRUE(std::isfinite(object.effect.source_after));
    // Up to 4: a source scene whose object shows no grasp is skipped by the generator.
    EXPECT_GT(object.effect.source_views, 0);
    EXPECT_LE(object.effect.source_views, 4);
    // A kept update moves the weights; a rolled-back one leaves the top-1 where it was.
    if (!object.effect.weights_changed) {
      EXPECT_FALSE(object.effect.moved);
    }
  } else {
    EXPECT_FALSE(rows.front().note.empty());
    EXPECT_FALSE(object.effect.scored_after);
  }

  // "Adapt now" on the finished object: one more adaptation, the effect follows it.
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kAdaptNow));
  WaitIdle(worker, 300);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  const FinishedObject& again = snapshot->objects.front();
  ASSERT_EQ(again.adaptations.size(), 2u);
  const int attempted =
      (again.adaptations[0].attempted ? 1 : 0) + (again.adaptations[1].attempted ? 1 : 0);
  EXPECT_EQ(again.effect.adaptations, attempted);
  EXPECT_EQ(again.effect.scored_after, attempted > 0);
  // Before stays the network at setup, whatever happened since.
  EXPECT_EQ(again.effect.correct_before, object.effect.correct_before);
  EXPECT_EQ(again.effect.top1_before.x, object.effect.top1_before.x);
  fs::remove_all(cache);
}

TEST(WorkerSettings, WidthRuleAndCandidatesReachTheNextStep) {
  const std::string weights = testing::TestGgcnnWeights();
  if (weights.empty()) GTEST_SKIP() << "no GG-CNN weights";
  WorkerOptions options;
  options.weights = weights;
  options.evaluate = false;
  options.auto_adapt = false;
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  SimWorker worker(catalogue, sim::ScenarioSettings{}, options);
  WaitIdle(worker, 120);
  auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->loop_available) << snapshot->loop_unavailable_reason;
  EXPECT_EQ(snapshot->settings.candidates_per_view, 200);
  EXPECT_EQ(snapshot->settings.assess.embodied.width_rule, WidthRule::kGgcnn);
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  WaitIdle(worker, 120);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->has_decision) << snapshot->error;
  ASSERT_FALSE(snapshot->decision.candidates.empty());
  // Every local maximum, far more than the old slider's 30.
  EXPECT_GT(snapshot->decision.candidates.size(), 30u);
  for (const CandidateRecord& c : snapshot->decision.candidates) {
    if (c.width.verdict == Verdict::kSkipped || !c.camera_grasp) continue;
    EXPECT_EQ(c.width.detail.rfind("ggcnn", 0), 0u) << c.width.detail;
  }

  LoopSettings settings = snapshot->settings;
  settings.assess.embodied.width_rule = WidthRule::kOpening;
  settings.candidates_per_view = 7;
  settings.candidate_spacing_px = 10;
  settings.candidate_threshold = 0.1;
  WorkerCommand set = WorkerCommand::Of(WorkerCommand::Kind::kSetSettings);
  set.settings = settings;
  worker.Post(set);
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  WaitIdle(worker, 120);
  snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  EXPECT_EQ(snapshot->settings.assess.embodied.width_rule, WidthRule::kOpening);
  ASSERT_TRUE(snapshot->has_decision);
  EXPECT_LE(snapshot->decision.candidates.size(), 7u);
  for (const CandidateRecord& c : snapshot->decision.candidates) {
    if (!c.camera_grasp) continue;
    EXPECT_EQ(c.width.detail.rfind("opening", 0), 0u) << c.width.detail;
  }
  // Out of range is refused, not applied.
  settings.candidates_per_view = 0;
  set.settings = settings;
  worker.Post(set);
  WaitIdle(worker, 60);
  snapshot = worker.Latest();
  EXPECT_NE(snapshot->error.find("candidates_per_view"), std::string::npos) << snapshot->error;
  EXPECT_EQ(snapshot->settings.candidates_per_view, 7);
}

}  // namespace
}  // namespace eta::ui
