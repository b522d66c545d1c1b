// The GUI drawn offscreen (EGL, no display): the headless screenshot path researchers use for
// regression tests. Three GUI states (scene view, candidate overlay, annotation) are compared with
// reference screenshots under explicit tolerances and checked for what their regions must hold;
// the annotation path writes a Cornell cpos.txt into a session and reports the rectangle metric.
//
// The recorded session the overlay and annotation states show is built here without a network:
// a real captured view of the knife, a fixed set of grasps put through the real GraspAssessor.
// Refresh the references: ETA_UPDATE_GOLDENS=1 ctest -R WorkbenchScreenshot (then look at them).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <thread>

#include "engine/assess/assessor.hpp"
#include "engine/core/error.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/perception/hull.hpp"
#include "engine/session/session.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/support/golden.hpp"
#include "ui/displayed_view.hpp"
#include "ui/sim_worker.hpp"
#include "ui/workbench.hpp"

namespace eta::ui {
namespace {

namespace fs = std::filesystem;

// Regions of the default layout at 1280x720: controls 0..270, scene 275..845 x 0..491, camera
// column 850..1280, status bar from 696.
const cv::Rect kScene(290, 40, 540, 420);
const cv::Rect kCameraImage(862, 70, 400, 250);

// Screenshots are compared at half size (anti-aliased text and lines move by a pixel between
// drivers); a pixel counts as different beyond 40 levels in a channel, and at most 2 % may.
const testing::GoldenTolerance kTolerance{40, 0.02};

int DistinctColours(const cv::Mat& bgr) {
  std::set<int> colours;
  for (int r = 0; r < bgr.rows; r += 3) {
    for (int c = 0; c < bgr.cols; c += 3) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      colours.insert((p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3));
    }
  }
  return static_cast<int>(colours.size());
}

// Pixels of `bgr` within the HSV box.
int CountHsv(const cv::Mat& bgr, cv::Scalar low, cv::Scalar high) {
  cv::Mat hsv, inside;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, low, high, inside);
  return cv::countNonZero(inside);
}

void ExpectMatchesGolden(const cv::Mat& bgr, const std::string& name) {
  cv::Mat half, rgb;
  cv::resize(bgr, half, cv::Size(bgr.cols / 2, bgr.rows / 2), 0, 0, cv::INTER_AREA);
  cv::cvtColor(half, rgb, cv::COLOR_BGR2RGB);
  const auto result =
      testing::CompareWithGolden(rgb, ETA_GOLDEN_DIR "/" + name + ".png", kTolerance);
  EXPECT_TRUE(result.matched) << result.message;
}

cv::Mat Shoot(const WorkbenchOptions& options, const std::string& name) {
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  const fs::path path = fs::temp_directory_path() / ("eta_gui_" + name + ".png");
  RenderWorkbenchScreenshot(catalogue, options, path.string());
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  fs::remove(path);
  return image;
}

// Rectangles an annotator might draw: the assessor's best candidate, and one across it.
std::vector<GraspRectangle> AnnotationFor(const ViewDecision& decision) {
  const CandidateRecord* best = decision.best_candidate();
  ImageGrasp g = best != nullptr ? best->grasp : decision.candidates.front().grasp;
  ImageGrasp across = g;
  across.angle = WrapGraspAngle(g.angle + 1.2);
  across.x += 25;
  return {ToRectangle(g), ToRectangle(across)};
}

// A one-step session of the knife (target domain, seed 0, view t1) with every candidate scored.
struct RecordedSession {
  fs::path dir;
  ViewDecision decision;
};

RecordedSession RecordSession(const std::string& name) {
  RecordedSession recorded;
  recorded.dir = fs::temp_directory_path() / ("eta_gui_session_" + name);
  fs::remove_all(recorded.dir);
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  sim::ScenarioSettings settings;
  settings.object = "knife";
  sim::Scenario scenario(catalogue, meshes, settings);
  const auto viewpoints = MakeViewpoints(ViewpointSettings{}, scenario.ObjectCentre());
  EXPECT_TRUE(scenario.robot().MoveCameraTo(viewpoints[0].pose).ok);
  const Frame frame = scenario.robot().camera().Capture();
  cv::Mat mask = frame.instance_ids == static_cast<int>(scenario.object_id());
  const ObjectHull hull = ComputeObjectHull(mask);
  // Grasps along the knife's long axis (from the mask's moments), closing across it at several
  // angles and widths: the ones across the blade pass, the tilted and far ones fail.
  const cv::Moments m = cv::moments(mask, true);
  const double axis = 0.5 * std::atan2(2 * m.mu11, m.mu20 - m.mu02);  // long axis, image frame
  const Eigen::Vector2d along(std::cos(axis), std::sin(axis));
  const Eigen::Vector2d across_dir(-along.y(), along.x());
  const double closing = std::atan2(-across_dir.y(), across_dir.x());
  // Where the hull ends across the axis, at an offset along it (corners must lie off the hull).
  const auto extent = [&](const Eigen::Vector2d& c, double sign) {
    double t = 0.0;
    while (t < 200.0) {
      const Eigen::Vector2d p = c + sign * t * across_dir;
      if (cv::pointPolygonTest(hull.polygon,
                               cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())),
                               false) < 0)
        break;
      t += 0.5;
    }
    return t;
  };
  std::vector<ImageGrasp> grasps;
  const double offsets[] = {-90.0, 90.0, -60.0, 60.0, 0.0, 30.0, -30.0, 75.0, -75.0, 45.0};
  const double tilts[] = {0.0, 0.0, 0.05, -0.05, 0.0, 1.3, 0.9, 0.0, 0.0, 0.0};
  const double margins[] = {10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 70.0, -100.0, 10.0};
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector2d on_axis = hull.centroid + offsets[i] * along;
    const double plus = extent(on_axis, 1.0), minus = extent(on_axis, -1.0);
    const Eigen::Vector2d c = on_axis + 0.5 * (plus - minus) * across_dir;
    ImageGrasp g;
    g.x = c.x();
    g.y = c.y();
    g.angle = WrapGraspAngle(closing + tilts[i]);
    g.width = std::max(4.0, plus + minus + margins[i]);
    g.jaw = 8.0;
    g.quality = 0.9 - 0.05 * i;
    grasps.push_back(g);
  }
  AssessSettings assess;
  assess.embodied.check_reachability = false;
  assess.embodied.gripper_max_opening_m = 0.140;  // Robotiq 2F-140: the knife's hull is wide
  recorded.decision = GraspAssessor(assess).Assess(frame, grasps, mask);
  SessionInfo info;
  info.name = "gui test";
  SessionWriter writer = SessionWriter::Create(recorded.dir, info);
  StepData step;
  step.rgb = frame.rgb;
  step.depth = frame.depth;
  step.mask = mask;
  nlohmann::json decision = ToJson(recorded.decision);
  step.candidates = decision["candidates"];
  decision.erase("candidates");
  step.meta = {{"object", "knife"}, {"viewpoint", 0}, {"kind", "view"}, {"decision", decision}};
  step.summary = {{"kind", "view"},
                  {"object", "knife"},
                  {"viewpoint", 0},
                  {"decision", ToString(recorded.decision.action)}};
  writer.AppendStep(step);
  return recorded;
}

TEST(WorkbenchScreenshot, SceneViewState) {
  WorkbenchOptions options;
  options.scenario.object = "knife";
  options.weights = "/nonexistent/weights.pt";  // the same picture with or without weights
  const cv::Mat image = Shoot(options, "scene");
  ASSERT_EQ(image.cols, 1280);
  ASSERT_EQ(image.rows, 720);
  EXPECT_GT(DistinctColours(image(kScene)), 40);        // table, arm, frusta (empty: 1-3)
  EXPECT_GT(DistinctColours(image(kCameraImage)), 30);  // the view at t1 (empty: 1-3)
  // Frusta in the observation groups' saturated colours.
  EXPECT_GT(CountHsv(image(kScene), {0, 120, 120}, {180, 255, 255}), 100);
  ExpectMatchesGolden(image, "scene_view");
}

TEST(WorkbenchScreenshot, CandidateOverlayState) {
  const RecordedSession session = RecordSession("overlay");
  ASSERT_GT(session.decision.candidates.size(), 0u);
  WorkbenchOptions options;
  options.scenario.object = "knife";
  options.weights = "/nonexistent/weights.pt";
  options.session = session.dir;
  options.session_step = 0;
  options.bottom_tab = "sessions";
  const cv::Mat image = Shoot(options, "overlay");
  const cv::Mat camera = image(kCameraImage);
  // Candidate rectangles: saturated red (dropped), green (kept) or yellow (best) strokes.
  EXPECT_GT(CountHsv(camera, {0, 150, 150}, {180, 255, 255}), 150);
  ExpectMatchesGolden(image, "candidate_overlay");
  fs::remove_all(session.dir);
}

TEST(WorkbenchScreenshot, AnnotationState) {
  const RecordedSession session = RecordSession("annotation");
  {
    SessionWriter writer = SessionWriter::Resume(session.dir);
    writer.AddAnnotation(0, "alice", AnnotationFor(session.decision));
    writer.AddAnnotation(0, "bob", {AnnotationFor(session.decision)[1]});
  }
  WorkbenchOptions options;
  options.scenario.object = "knife";
  options.weights = "/nonexistent/weights.pt";
  options.session = session.dir;
  options.session_step = 0;
  options.camera_tab = "annotate";
  options.annotator = "alice";
  const cv::Mat image = Shoot(options, "annotation");
  const cv::Mat camera = image(cv::Rect(862, 90, 410, 300));
  // alice's (editable) rectangles in light blue, bob's (another set) in violet.
  EXPECT_GT(CountHsv(camera, {95, 120, 150}, {110, 255, 255}), 60);
  EXPECT_GT(CountHsv(camera, {125, 80, 150}, {145, 255, 255}), 30);
  ExpectMatchesGolden(image, "annotation");
  fs::remove_all(session.dir);
}

TEST(WorkbenchAnnotation, SavingWritesCposAndTheMetricFollows) {
  const RecordedSession session = RecordSession("metric");
  const CandidateRecord* best = session.decision.best_candidate();
  std::string reasons;
  for (const auto& c : session.decision.candidates) reasons += c.drop_reason + "; ";
  ASSERT_NE(best, nullptr) << "the fixed grasps should leave one kept candidate: " << reasons;
  const auto catalogue = sim::ObjectCatalogue::Load(sim::DefaultCataloguePath());
  sim::ScenarioSettings scenario;
  scenario.object = "knife";
  SimWorker worker(catalogue, scenario, WorkerOptions{});
  WorkerCommand save = WorkerCommand::Of(WorkerCommand::Kind::kSaveAnnotation);
  save.annotation.session = session.dir;
  save.annotation.step = 0;
  save.annotation.annotator = "alice";
  save.annotation.rectangles = AnnotationFor(session.decision);
  RectangleVotes votes;
  votes.annotator = "alice";
  votes.rectangle = 1;  // the rectangle across the best one: rejected by two of three voters
  votes.accept = {"v1"};
  votes.reject = {"v2", "v3"};
  RectangleVotes accepted;
  accepted.annotator = "alice";
  accepted.rectangle = 0;
  accepted.accept = {"v1", "v2"};
  save.annotation.votes = {accepted, votes};
  for (const auto& c : session.decision.candidates) save.annotation.candidates.push_back(c.grasp);
  save.annotation.chosen = session.decision.best;
  worker.Post(save);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (worker.Busy() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto snapshot = worker.Latest();
  ASSERT_TRUE(snapshot->error.empty()) << snapshot->error;
  ASSERT_TRUE(snapshot->annotation_metric.has_value());
  const AnnotationMetric& metric = *snapshot->annotation_metric;
  EXPECT_EQ(metric.truth_rectangles, 1);  // the rejected one is not ground truth
  ASSERT_EQ(metric.candidate_match.size(), session.decision.candidates.size());
  EXPECT_TRUE(metric.candidate_match[static_cast<size_t>(session.decision.best)].correct);
  EXPECT_EQ(metric.session_annotated_steps, 1);
  EXPECT_EQ(metric.session_correct, 1);
  // On disk: alice's Cornell file with both rectangles, the votes.
  const SessionReader reader = SessionReader::Open(session.dir);
  EXPECT_TRUE(fs::exists(session.dir / "annotations" / "0000_alice_cpos.txt"));
  EXPECT_EQ(reader.LoadAnnotations(0).at("alice").size(), 2u);
  EXPECT_EQ(reader.LoadVotes(0).size(), 2u);
  fs::remove_all(session.dir);
}

TEST(WorkbenchSession, RecordedDecisionReadsBackAsTheLoopWroteIt) {
  const RecordedSession session = RecordSession("roundtrip");
  const SessionReader reader = SessionReader::Open(session.dir);
  const DisplayedView view = LoadSessionView(reader, 0);
  ASSERT_TRUE(view.has_decision);
  EXPECT_EQ(view.session_step, 0);
  EXPECT_EQ(view.rgb.size(), cv::Size(640, 480));
  ASSERT_EQ(view.decision.candidates.size(), session.decision.candidates.size());
  EXPECT_EQ(view.decision.best, session.decision.best);
  EXPECT_EQ(view.decision.hull.polygon.size(), session.decision.hull.polygon.size());
  for (size_t i = 0; i < view.decision.candidates.size(); ++i) {
    const auto& a = view.decision.candidates[i];
    const auto& b = session.decision.candidates[i];
    EXPECT_EQ(a.kept, b.kept);
    EXPECT_EQ(a.drop_reason, b.drop_reason);
    EXPECT_EQ(a.depth.verdict, b.depth.verdict);
    EXPECT_EQ(a.score.valid, b.score.valid);
    if (b.score.valid) {
      EXPECT_NEAR(a.score.score, b.score.score, 1e-9);
    }
    EXPECT_NEAR(a.rectangle.corners[2].x(), b.rectangle.corners[2].x(), 1e-9);
  }
  fs::remove_all(session.dir);
}

TEST(WorkbenchScreenshot, LiveLoopDrawsCandidatesAfterSteps) {
  const std::string weights = testing::TestGgcnnWeights();
  if (weights.empty()) GTEST_SKIP() << "no GG-CNN weights (assets/models or ETA_SHARED_DIR)";
  WorkbenchOptions options;
  options.scenario.object = "knife";
  options.weights = weights;
  options.screenshot_steps = 2;
  const cv::Mat image = Shoot(options, "live");
  EXPECT_GT(CountHsv(image(kCameraImage), {0, 150, 150}, {180, 255, 255}), 50);
}

TEST(WorkbenchScreenshot, MissingWeightsLeaveTheLoopUnavailableNotBroken) {
  WorkbenchOptions options;
  options.weights = "/nonexistent/weights.pt";
  options.screenshot_steps = 1;  // a step request without a loop is reported, not fatal
  EXPECT_NO_THROW(Shoot(options, "noweights"));
}

TEST(WorkbenchScreenshot, MissingSessionStepIsAnError) {
  const RecordedSession session = RecordSession("missing");
  WorkbenchOptions options;
  options.session = session.dir;
  options.session_step = 5;
  EXPECT_THROW(Shoot(options, "missing"), Error);
  fs::remove_all(session.dir);
}

}  // namespace
}  // namespace eta::ui
