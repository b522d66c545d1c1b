#include "engine/gnet/training.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"
#include "tests/engine/gnet/test_support.hpp"

namespace eta {
namespace {

// A small Cornell-layout folder: boxes on a table with one grasp across each.
void WriteSyntheticCornell(const std::filesystem::path& folder, int count) {
  std::filesystem::create_directories(folder / "01");
  for (int i = 0; i < count; ++i) {
    cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0.75));
    const double x = 260 + 25 * i, y = 200 + 10 * i, angle = -0.6 + 0.3 * i;
    const GraspRectangle body = ToRectangle({x, y, 36, angle, 1, 70});
    std::vector<cv::Point> polygon;
    for (const auto& c : body.corners) polygon.emplace_back(cvRound(c.x()), cvRound(c.y()));
    cv::fillConvexPoly(depth, polygon, cv::Scalar(0.68));
    char name[32];
    std::snprintf(name, sizeof(name), "pcd%04d", 100 + i);
    WriteDepthTiff(folder / "01" / (std::string(name) + "d.tiff"), depth);
    WriteCornellRectangles(folder / "01" / (std::string(name) + "cpos.txt"),
                           {ToRectangle({x, y, 50, angle, 1, 20})});
  }
}

TEST(Training, RunsSeededEpochsWithValidation) {
  test::TempDir dir("gnet_training");
  WriteSyntheticCornell(dir.path(), 5);
  const GraspDataset dataset = GraspDataset::Open(dir.path());
  PretrainSettings settings;
  settings.epochs = 2;
  settings.batches_per_epoch = 2;
  settings.batch_size = 2;
  settings.seed = 4;
  int batches_seen = 0;
  const PretrainResult a = PretrainGnet(dataset, settings, [&](const TrainingProgress& p) {
    ++batches_seen;
    EXPECT_EQ(p.batches, 2);
  });
  EXPECT_EQ(batches_seen, 4);
  ASSERT_EQ(a.epochs.size(), 2u);
  EXPECT_EQ(a.epochs[0].validation_total, 1);  // floor(0.9 * 5) = 4 train, 1 validation
  EXPECT_GT(a.epochs[0].mean_loss, 0.0);
  EXPECT_GE(a.best_epoch, 1);
  EXPECT_NE(a.network.info().training_data.find("cornell"), std::string::npos);
  const PretrainResult b = PretrainGnet(dataset, settings);
  const StateDict wa = a.network.ExportStateDict(), wb = b.network.ExportStateDict();
  for (size_t i = 0; i < wa.tensors.size(); ++i)
    EXPECT_EQ(wa.tensors[i].values, wb.tensors[i].values);

  GraspNetwork network = a.network.Clone();
  const EvaluationReport report = EvaluateGnet(network, dataset, 0, dataset.size(), 3);
  EXPECT_EQ(report.total, 5);
  EXPECT_EQ(report.samples.size(), 5u);
  EXPECT_GE(report.accuracy, 0.0);
  EXPECT_LE(report.accuracy, 1.0);
  test::ExpectError([&] { EvaluateGnet(network, dataset, 3, 9); }, ErrorKind::kInvalid,
                    {"out of bounds"});
}

TEST(Training, StartsFromGivenWeightsOfTheSameArchitecture) {
  test::TempDir dir("gnet_init");
  WriteSyntheticCornell(dir.path(), 3);
  const GraspDataset dataset = GraspDataset::Open(dir.path());
  const std::filesystem::path init = dir.path() / "init.pt";
  GraspNetwork::Create(GnetArchitecture::kGgcnn2, 1, 5).Save(init);
  PretrainSettings settings;
  settings.initial_weights = init;
  test::ExpectError([&] { PretrainGnet(dataset, settings); }, ErrorKind::kInvalid,
                    {"init.pt", "ggcnn2", "expected ggcnn"});
  // With the matching architecture, one step moves the loaded weights (and only those are used).
  settings.architecture = GnetArchitecture::kGgcnn2;
  settings.epochs = 1;
  settings.batches_per_epoch = 1;
  settings.batch_size = 1;
  settings.checkpoint_path = dir.path() / "best.pt";
  const PretrainResult result = PretrainGnet(dataset, settings);
  const StateDict start = GraspNetwork::Load(init).ExportStateDict();
  const StateDict trained = result.network.ExportStateDict();
  ASSERT_EQ(start.tensors.size(), trained.tensors.size());
  double moved = 0.0, largest = 0.0;
  for (size_t i = 0; i < start.tensors.size(); ++i) {
    for (size_t k = 0; k < start.tensors[i].values.size(); ++k) {
      const double d = std::abs(start.tensors[i].values[k] - trained.tensors[i].values[k]);
      moved = std::max(moved, d);
      largest = std::max(largest, static_cast<double>(std::abs(start.tensors[i].values[k])));
    }
  }
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, 0.01 * largest + 2e-3);  // one Adam step of lr 1e-3 from the given weights
  EXPECT_TRUE(std::filesystem::exists(settings.checkpoint_path));
  EXPECT_NE(result.network.info().training_data.find("initialised from init.pt"),
            std::string::npos);
}

// The labels, the window / crop coordinates, the angle and length conventions, the post-processing
// and the metric must agree: the ground truth itself scores 100 %, both as rectangles turned into
// grasps and as target maps run through the peak detector (a break in any of them shows here).
TEST(Training, GroundTruthOracleScoresEverySample) {
  test::TempDir dir("gnet_oracle");
  WriteSyntheticCornell(dir.path(), 6);
  const GraspDataset dataset = GraspDataset::Open(dir.path());
  for (const OracleSource source : {OracleSource::kRectangles, OracleSource::kTargetMaps}) {
    const EvaluationReport report = EvaluateOracle(dataset, 0, dataset.size(), source);
    EXPECT_EQ(report.total, 6) << ToString(source);
    EXPECT_EQ(report.correct, 6) << ToString(source);
    for (const auto& s : report.samples) {
      ASSERT_FALSE(s.grasps.empty()) << s.name;
      EXPECT_GT(s.max_quality, 0.9) << s.name;
      EXPECT_GT(s.best_iou, 0.5) << s.name;
    }
  }
  // A stricter peak threshold than any target reaches leaves no grasps: the check can fail.
  PeakSettings impossible;
  impossible.threshold_abs = 1.5;
  EXPECT_EQ(
      EvaluateOracle(dataset, 0, dataset.size(), OracleSource::kTargetMaps, 1, impossible).correct,
      0);
  EXPECT_EQ(ParseOracleSource("targets"), OracleSource::kTargetMaps);
  test::ExpectError([] { ParseOracleSource("network"); }, ErrorKind::kInvalid, {"network"});
}

}  // namespace
}  // namespace eta
