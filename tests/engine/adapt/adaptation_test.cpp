// Test-time adaptation: which candidates become pseudo-labels (single- vs multi-view), the update
// lowers L_act on its own pseudo-labels, and the guard rolls back a non-finite update.
#include "engine/adapt/adaptation.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"

namespace eta {
namespace {

CandidateRecord Candidate(int index, double x, double score, bool kept) {
  CandidateRecord c;
  c.index = index;
  c.grasp = {x, 240.0, 40.0, 0.3, 0.9, 0.0};
  c.score.valid = true;
  c.score.score = score;
  c.kept = kept;
  return c;
}

// A 640x480 view: table at 0.60 m, a 8 x 4 cm block 5 cm tall in the middle.
Frame BlockFrame(double shift_px = 0.0) {
  Frame frame;
  frame.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.60f));
  cv::rectangle(frame.depth, cv::Rect(static_cast<int>(270 + shift_px), 215, 100, 50),
                cv::Scalar(0.55f), cv::FILLED);
  frame.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 100));
  return frame;
}

StepRecord ViewStep(int index, ViewAction action, std::vector<CandidateRecord> candidates) {
  StepRecord step;
  step.index = index;
  step.visit = index;
  step.viewpoint = index;
  step.group = index / 3;
  step.frame = BlockFrame();
  step.decision.action = action;
  step.decision.epsilon = 4.0;
  step.decision.candidates = std::move(candidates);
  return step;
}

TEST(PseudoLabels, AcceptedMeansKeptWithScoreAtLeastEpsilonBestFirst) {
  ViewDecision decision;
  decision.epsilon = 4.0;
  decision.candidates = {Candidate(0, 100, 9.0, false), Candidate(1, 200, 4.0, true),
                         Candidate(2, 300, 3.99, true), Candidate(3, 400, 6.5, true)};
  const auto accepted = AcceptedCandidates(decision);
  ASSERT_EQ(accepted.size(), 2u);
  EXPECT_EQ(accepted[0].x, 400);  // S = 6.5
  EXPECT_EQ(accepted[1].x, 200);  // S = 4.0 exactly passes
  EXPECT_EQ(AcceptedCandidates(decision, 1).size(), 1u);
}

TEST(PseudoLabels, SingleViewUsesOnlyTheFirstViewMultiViewEveryGraspView) {
  std::vector<StepRecord> steps = {
      ViewStep(0, ViewAction::kExplore, {Candidate(0, 320, 3.0, true)}),
      ViewStep(1, ViewAction::kGrasp,
               {Candidate(0, 330, 5.0, true), Candidate(1, 300, 4.5, true)})};
  StepRecord grasp_step;
  grasp_step.kind = StepKind::kGrasp;
  grasp_step.index = 2;
  steps.push_back(grasp_step);

  const auto multi = CollectPseudoLabels(steps, AdaptViews::kMulti);
  ASSERT_EQ(multi.size(), 1u);
  EXPECT_EQ(multi[0].step_index, 1);
  EXPECT_EQ(multi[0].labels.size(), 2u);
  EXPECT_EQ(multi[0].crop_origin, cv::Point(170, 90));
  // The first view decided "explore": nothing reached epsilon there, so no pseudo-labels.
  EXPECT_TRUE(CollectPseudoLabels(steps, AdaptViews::kSingle).empty());

  steps[0] = ViewStep(0, ViewAction::kGrasp, {Candidate(0, 320, 7.0, true)});
  const auto single = CollectPseudoLabels(steps, AdaptViews::kSingle);
  ASSERT_EQ(single.size(), 1u);
  EXPECT_EQ(single[0].step_index, 0);
  EXPECT_EQ(CollectPseudoLabels(steps, AdaptViews::kMulti).size(), 2u);
}

std::vector<TrainingSample> BlockSamples() {
  PseudoLabelView view;
  const Frame frame = BlockFrame();
  view.depth = frame.depth;
  view.rgb = frame.rgb;
  view.crop_origin = cv::Point(170, 90);
  view.labels = {{320.0, 240.0, 45.0, 1.5707963, 1.0, 0.0},
                 {300.0, 240.0, 45.0, 1.5707963, 1.0, 0.0}};
  return MakePseudoLabelSamples({view}, 1);
}

TEST(AdaptGnet, LowersLactOnItsPseudoLabels) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 11);
  AdaptSettings settings;
  settings.steps = 8;
  settings.learning_rate = 1e-3;
  settings.trainable = TrainableSet::kAll;
  const AdaptReport report = AdaptGnet(network, BlockSamples(), {}, settings);
  ASSERT_TRUE(report.attempted);
  EXPECT_FALSE(report.rolled_back) << report.note;
  EXPECT_EQ(report.steps, 8);
  EXPECT_EQ(report.step_losses.size(), 8u);
  EXPECT_LT(report.loss_after, report.loss_before);
  // Only the heads: the rest of the network keeps its weights.
  GraspNetwork heads = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 11);
  settings.trainable = TrainableSet::kHeads;
  const StateDict before = heads.ExportStateDict();
  const AdaptReport heads_report = AdaptGnet(heads, BlockSamples(), {}, settings);
  EXPECT_LT(heads_report.loss_after, heads_report.loss_before);
  const StateDict after = heads.ExportStateDict();
  EXPECT_EQ(after.Find("conv1.weight")->values, before.Find("conv1.weight")->values);
  EXPECT_NE(after.Find("pos_output.weight")->values, before.Find("pos_output.weight")->values);
}

TEST(AdaptGnet, RollsBackANonFiniteUpdate) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 12);
  const StateDict before = network.ExportStateDict();
  AdaptSettings settings;
  settings.steps = 3;
  settings.learning_rate = 1e35;  // injected divergence: the weights overflow to inf / NaN
  const AdaptReport report = AdaptGnet(network, BlockSamples(), {}, settings);
  ASSERT_TRUE(report.attempted);
  EXPECT_TRUE(report.rolled_back);
  EXPECT_FALSE(std::isfinite(report.loss_after)) << report.loss_after;
  EXPECT_FALSE(report.note.empty());
  const StateDict after = network.ExportStateDict();
  for (const auto& t : before.tensors) EXPECT_EQ(after.Find(t.name)->values, t.values) << t.name;
}

TEST(AdaptGnet, NothingToDoWithoutLabelsOrWhenDisabled) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 13);
  EXPECT_FALSE(AdaptGnet(network, {}, {}, AdaptSettings{}).attempted);
  AdaptSettings off;
  off.enabled = false;
  EXPECT_FALSE(AdaptGnet(network, BlockSamples(), {}, off).attempted);
}

TEST(AdaptGnet, ReplaySamplesJoinEveryStep) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 14);
  AdaptSettings settings;
  settings.steps = 2;
  settings.replay_samples = 2;
  const AdaptReport report = AdaptGnet(network, BlockSamples(), BlockSamples(), settings);
  EXPECT_EQ(report.replay, 2);
  EXPECT_EQ(report.steps, 2);
}

PseudoLabelView BlockView() {
  PseudoLabelView view;
  const Frame frame = BlockFrame();
  view.depth = frame.depth;
  view.rgb = frame.rgb;
  view.crop_origin = cv::Point(170, 90);
  view.labels = {{320.0, 240.0, 45.0, 1.5707963, 1.0, 0.0}};
  view.mask = cv::Mat::zeros(480, 640, CV_8UC1);
  view.mask(cv::Rect(270, 215, 100, 50)).setTo(255);  // the block
  return view;
}

TEST(PseudoLabels, OffObjectNegativesLeaveTheUnlabelledObjectOut) {
  const PseudoLabelView view = BlockView();
  const TrainingSample off = MakePseudoLabelSamples({view}, 1, PseudoNegatives::kOffObject)[0];
  ASSERT_FALSE(off.loss_weight.empty());
  // Crop pixel (x, y) = full image (x + 170, y + 90).
  EXPECT_EQ(off.loss_weight.at<float>(10, 10), 1.0f);                   // table: "no grasp" here
  EXPECT_EQ(off.loss_weight.at<float>(215 - 90 + 5, 360 - 170), 0.0f);  // block, off the label
  EXPECT_EQ(off.loss_weight.at<float>(240 - 90, 320 - 170), 1.0f);      // the label's centre
  const TrainingSample everywhere =
      MakePseudoLabelSamples({view}, 1, PseudoNegatives::kEverywhere)[0];
  EXPECT_TRUE(everywhere.loss_weight.empty());
  EXPECT_EQ(ParsePseudoNegatives("off-object"), PseudoNegatives::kOffObject);
  EXPECT_THROW(ParsePseudoNegatives("table"), Error);
}

TEST(AdaptOnEpisode, RelabelReplacesTheLabelsOfTheViewsItWouldUse) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 15);
  const std::vector<StepRecord> steps = {ViewStep(
      0, ViewAction::kGrasp, {Candidate(0, 330, 5.0, true), Candidate(1, 300, 4.5, true)})};
  AdaptSettings settings;
  settings.steps = 1;
  int views_seen = 0;
  const AdaptReport relabelled =
      AdaptOnEpisode(network, steps, {}, settings, [&](std::vector<PseudoLabelView>& views) {
        views_seen = static_cast<int>(views.size());
        for (auto& v : views) v.labels = {v.labels.front(), v.labels.front(), v.labels.front()};
      });
  EXPECT_EQ(views_seen, 1);
  EXPECT_TRUE(relabelled.attempted);
  EXPECT_EQ(relabelled.labels, 3);
  // A view left without labels (no truth in it) drops out: nothing to adapt on.
  const AdaptReport emptied =
      AdaptOnEpisode(network, steps, {}, settings, [](std::vector<PseudoLabelView>& views) {
        for (auto& v : views) v.labels.clear();
      });
  EXPECT_FALSE(emptied.attempted);
}

TEST(AdaptGnet, SourceGuardRollsBackWhenTheSourceLossRises) {
  // "Source" samples that say "grasp everywhere", which the network first learns: fitting the
  // pseudo-labels (grasp only on the labels) then raises their loss, and the guard restores the
  // weights.
  std::vector<TrainingSample> source = BlockSamples();
  source[0].targets.quality.setTo(1.0f);
  auto network_knowing_the_source = [&] {
    GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 16);
    GnetTrainer(network, {.learning_rate = 3e-3}).Fit({source[0]}, 15);
    return network;
  };
  AdaptSettings settings;
  settings.steps = 5;
  settings.learning_rate = 3e-3;
  settings.trainable = TrainableSet::kAll;
  settings.replay_samples = 0;  // the guard reads the source samples, the update does not
  settings.source_guard_tolerance = 0.0;
  GraspNetwork network = network_knowing_the_source();
  const StateDict before = network.ExportStateDict();
  const AdaptReport report = AdaptGnet(network, BlockSamples(), source, settings);
  ASSERT_TRUE(report.attempted);
  EXPECT_GT(report.source_loss_after, report.source_loss_before);
  EXPECT_TRUE(report.rolled_back) << report.note;
  EXPECT_NE(report.note.find("source"), std::string::npos) << report.note;
  EXPECT_EQ(network.ExportStateDict().Find("conv1.weight")->values,
            before.Find("conv1.weight")->values);
  // Without the guard the same update is kept.
  settings.source_guard_tolerance = -1.0;
  GraspNetwork unguarded = network_knowing_the_source();
  EXPECT_FALSE(AdaptGnet(unguarded, BlockSamples(), source, settings).rolled_back);
}

}  // namespace
}  // namespace eta
