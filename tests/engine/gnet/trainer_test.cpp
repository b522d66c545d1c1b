#include "engine/gnet/trainer.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/gnet/processing.hpp"
#include "tests/engine/gnet/test_support.hpp"

namespace eta {
namespace {

// A depth crop with a box "object" and its grasp's target maps.
TrainingSample Synthetic(int x, int y, double angle) {
  cv::Mat depth(300, 300, CV_32FC1, cv::Scalar(0.7));
  const GraspRectangle grasp = ToRectangle({double(x), double(y), 60, angle, 1, 30});
  const GraspRectangle body = ToRectangle({double(x), double(y), 40, angle, 1, 80});
  std::vector<cv::Point> polygon;
  for (const auto& c : body.corners) polygon.emplace_back(cvRound(c.x()), cvRound(c.y()));
  cv::fillConvexPoly(depth, polygon, cv::Scalar(0.62));
  TrainingSample sample;
  sample.input = {NormaliseDepth(depth)};
  sample.targets = DrawTargetMaps({grasp}, cv::Size(300, 300));
  return sample;
}

std::vector<const TrainingSample*> Pointers(const std::vector<TrainingSample>& samples) {
  std::vector<const TrainingSample*> out;
  for (const auto& s : samples) out.push_back(&s);
  return out;
}

TEST(Trainer, TinyRunLowersTheLoss) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  const std::vector<TrainingSample> samples = {Synthetic(150, 150, 0.3), Synthetic(100, 200, -1.0),
                                               Synthetic(200, 90, 1.2), Synthetic(120, 110, 0.0)};
  GnetTrainer trainer(network, {.learning_rate = 1e-3, .batch_size = 4, .seed = 3});
  const double before = trainer.Evaluate(Pointers(samples)).total;
  const std::vector<double> losses = trainer.Fit(samples, 30);
  const double after = trainer.Evaluate(Pointers(samples)).total;
  ASSERT_EQ(losses.size(), 30u);
  EXPECT_NEAR(losses.front(), before, 1e-5);  // Step reports the loss before its update
  EXPECT_LT(after, 0.5 * before) << "before " << before << " after " << after;
  EXPECT_LT(losses.back(), losses.front());
}

TEST(Trainer, FrozenParametersStayFixed) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  const StateDict before = network.ExportStateDict();
  const std::vector<TrainingSample> samples = {Synthetic(150, 150, 0.3)};
  {
    GnetTrainer trainer(network, {.trainable = TrainableSet::kHeads});
    EXPECT_EQ(trainer.TrainableParameterCount(), 4 * (32 * 4 + 1));
    trainer.Fit(samples, 3);
  }
  const StateDict after = network.ExportStateDict();
  for (size_t i = 0; i < before.tensors.size(); ++i) {
    const bool head = before.tensors[i].name.find("_output.") != std::string::npos;
    EXPECT_EQ(before.tensors[i].values == after.tensors[i].values, !head) << before.tensors[i].name;
  }
  GnetTrainer decoder(network, {.trainable = TrainableSet::kDecoder});
  EXPECT_EQ(decoder.TrainableParameterCount(), 584 + 3216 + 41504 + 516);
  GnetTrainer custom(network, {.trainable_prefixes = {"conv1."}});
  EXPECT_EQ(custom.TrainableParameterCount(), 2624);
  test::ExpectError([&] { GnetTrainer(network, {.trainable_prefixes = {"nope."}}); },
                    ErrorKind::kInvalid, {"no parameter"});
}

TEST(Trainer, BiasesOnlyTrainsEveryBiasAndNothingElse) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  int64_t biases = 0;
  for (const auto& t : network.ExportStateDict().tensors) {
    if (t.name.size() > 5 && t.name.compare(t.name.size() - 5, 5, ".bias") == 0)
      biases += static_cast<int64_t>(t.values.size());
  }
  GnetTrainer trainer(network, {.trainable = TrainableSet::kBiases});
  EXPECT_GT(biases, 0);
  EXPECT_EQ(static_cast<int64_t>(trainer.TrainableParameterCount()), biases);
  EXPECT_EQ(ParseTrainableSet("biases"), TrainableSet::kBiases);
}

TEST(Trainer, PixelWeightsScaleTheLossAndZeroRemovesAPixel) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  GnetTrainer trainer(network, {});
  TrainingSample sample = Synthetic(150, 150, 0.3);
  const double plain = trainer.Evaluate({&sample}).total;
  sample.loss_weight = cv::Mat::ones(300, 300, CV_32FC1);
  EXPECT_NEAR(trainer.Evaluate({&sample}).total, plain, 1e-6);  // all ones = Eq. 1
  sample.loss_weight = cv::Mat::zeros(300, 300, CV_32FC1);
  EXPECT_EQ(trainer.Evaluate({&sample}).total, 0.0);
  sample.loss_weight = cv::Mat::ones(300, 300, CV_32FC1);
  sample.loss_weight(cv::Rect(0, 0, 150, 300)).setTo(0.0f);  // the left half out
  const double half = trainer.Evaluate({&sample}).total;
  EXPECT_GT(half, 0.0);
  EXPECT_LT(half, plain);
  sample.loss_weight = cv::Mat::ones(10, 10, CV_32FC1);
  test::ExpectError([&] { trainer.Evaluate({&sample}); }, ErrorKind::kInvalid, {"loss weight"});
}

TEST(Trainer, SameSeedSameWeights) {
  const std::vector<TrainingSample> samples = {Synthetic(150, 150, 0.3), Synthetic(100, 200, -1.0),
                                               Synthetic(200, 90, 1.2)};
  auto run = [&] {
    GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 5);
    GnetTrainer trainer(network, {.batch_size = 2, .seed = 9});
    trainer.Fit(samples, 3);
    return network.ExportStateDict();
  };
  const StateDict a = run(), b = run();
  for (size_t i = 0; i < a.tensors.size(); ++i) EXPECT_EQ(a.tensors[i].values, b.tensors[i].values);
}

TEST(Trainer, AdaptationSampleFromAFrameAndPseudoLabels) {
  cv::Mat frame(480, 640, CV_32FC1, cv::Scalar(0.75));
  const ImageGrasp label{320, 250, 60, 0.4, 1.0, 0};
  const GraspRectangle body = ToRectangle({320, 250, 40, 0.4, 1, 90});
  std::vector<cv::Point> polygon;
  for (const auto& c : body.corners) polygon.emplace_back(cvRound(c.x()), cvRound(c.y()));
  cv::fillConvexPoly(frame, polygon, cv::Scalar(0.69));
  frame.at<float>(200, 300) = 0.0f;  // a hole: inpainted like at inference
  const cv::Point origin(170, 90);
  const TrainingSample sample = MakeTrainingSample(frame, origin, cv::Mat(), 1, {label});
  ASSERT_EQ(sample.input.size(), 1u);
  const cv::Point in_crop(320 - 170, 250 - 90);
  EXPECT_EQ(sample.targets.quality.at<float>(in_crop), 1.0f);
  EXPECT_NEAR(sample.targets.width.at<float>(in_crop), 60.0 / 150.0, 1e-6);
  EXPECT_NEAR(sample.targets.cos2.at<float>(in_crop), std::cos(0.8), 1e-6);

  // A few Adam steps on the pseudo-label raise the predicted quality there.
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 2);
  const float before = network.Forward(sample.input).quality.at<float>(in_crop);
  GnetTrainer trainer(network, {.learning_rate = 1e-3, .batch_size = 1});
  const std::vector<double> losses = trainer.Fit({sample}, 25);
  const float after = network.Forward(sample.input).quality.at<float>(in_crop);
  EXPECT_GT(after, before + 0.05f) << before << " -> " << after;
  EXPECT_LT(losses.back(), 0.5 * losses.front());
}

TEST(Trainer, RejectsMalformedSamples) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 1);
  GnetTrainer trainer(network, {});
  TrainingSample bad = Synthetic(150, 150, 0.0);
  bad.input.push_back(bad.input[0]);  // two channels for a depth network
  test::ExpectError([&] { trainer.Step({&bad}); }, ErrorKind::kInvalid, {"2 planes", "expected 1"});
  TrainingSample small = Synthetic(150, 150, 0.0);
  small.targets.width = cv::Mat(10, 10, CV_32FC1, cv::Scalar(0));
  test::ExpectError([&] { trainer.Step({&small}); }, ErrorKind::kInvalid, {"300x300"});
  test::ExpectError([&] { trainer.Step({}); }, ErrorKind::kInvalid, {"empty batch"});
}

}  // namespace
}  // namespace eta
