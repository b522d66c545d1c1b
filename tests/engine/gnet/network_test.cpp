#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/gnet/processing.hpp"
#include "engine/gnet/torch_network.hpp"
#include "tests/engine/gnet/test_support.hpp"

namespace eta {
namespace {

using test::ExpectError;

TEST(Network, ParameterCounts) {
  EXPECT_EQ(GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 0).ParameterCount(), 62420);
  EXPECT_EQ(GraspNetwork::Create(GnetArchitecture::kGgcnn, 4, 0).ParameterCount(),
            62420 + 3 * 32 * 81);
  // GG-CNN2: 16*121+16 + 3*(16*16*25+16) + (16*32*25+32) + (32*32*25+32) + (32*16*9+16)
  //          + (16*16*9+16) + 4*(16+1).
  EXPECT_EQ(GraspNetwork::Create(GnetArchitecture::kGgcnn2, 1, 0).ParameterCount(), 66676);
}

TEST(Network, ReferenceParameterNames) {
  std::vector<std::string> names;
  for (const auto& t :
       GraspNetwork::Create(GnetArchitecture::kGgcnn2, 1, 0).ExportStateDict().tensors) {
    names.push_back(t.name);
  }
  const std::vector<std::string> expected = {
      "features.0.weight",  "features.0.bias",  "features.2.weight",   "features.2.bias",
      "features.5.weight",  "features.5.bias",  "features.7.weight",   "features.7.bias",
      "features.10.weight", "features.10.bias", "features.12.weight",  "features.12.bias",
      "features.15.weight", "features.15.bias", "features.18.weight",  "features.18.bias",
      "pos_output.weight",  "pos_output.bias",  "cos_output.weight",   "cos_output.bias",
      "sin_output.weight",  "sin_output.bias",  "width_output.weight", "width_output.bias"};
  EXPECT_EQ(names, expected);
}

TEST(SubPixel, EqualsStockTransposedConvolution) {
  torch::manual_seed(3);
  struct Case {
    int64_t in, out, k, s, p, op, size;
  };
  // The three GG-CNN decoder layers, plus odd shapes.
  for (const Case c :
       {Case{8, 8, 3, 2, 1, 1, 25}, Case{8, 16, 5, 2, 2, 1, 50}, Case{16, 32, 9, 3, 3, 1, 100},
        Case{3, 5, 4, 2, 1, 0, 7}, Case{2, 3, 7, 3, 0, 2, 9}}) {
    for (bool relu : {false, true}) {
      const torch::Tensor x = torch::randn({2, c.in, c.size, c.size}, torch::requires_grad());
      const torch::Tensor w = torch::randn({c.in, c.out, c.k, c.k}, torch::requires_grad());
      const torch::Tensor b = torch::randn({c.out}, torch::requires_grad());
      torch::Tensor expected = torch::conv_transpose2d(x, w, b, c.s, c.p, c.op);
      if (relu) expected = torch::relu(expected);
      const torch::Tensor actual =
          torchnet::TransposedConvAsSubPixel(x, w, b, c.s, c.p, c.op, relu);
      ASSERT_EQ(actual.sizes(), expected.sizes());
      const double scale = expected.abs().max().item<double>();
      EXPECT_LT((actual - expected).abs().max().item<double>(), 1e-6 * scale) << c.k << "/" << c.s;
      // Gradients agree too (training uses this path): input, weights, bias.
      const torch::Tensor g = torch::randn_like(expected);
      const auto ge = torch::autograd::grad({(expected * g).sum()}, {x, w, b});
      const auto ga = torch::autograd::grad({(actual * g).sum()}, {x, w, b});
      for (size_t i = 0; i < 3; ++i) {
        EXPECT_LT((ge[i] - ga[i]).abs().max().item<double>(),
                  1e-5 * ge[i].abs().max().item<double>())
            << c.k << "/" << c.s << " relu " << relu << " grad " << i;
      }
    }
  }
}

TEST(SubPixel, FusedInferenceHeadsEqualShuffleThenConvolution) {
  torch::manual_seed(4);
  torch::NoGradGuard no_grad;
  const torch::Tensor y = torch::randn({2, 32 * 9, 102, 102});
  for (int64_t heads : {4, 3}) {  // 4: the AVX2 kernel (when available); 3: the portable one
    const torch::Tensor w = torch::randn({heads, 32, 2, 2}), b = torch::randn({heads});
    const torch::Tensor expected =
        torch::conv2d(torchnet::PixelShuffleCrop(y, 3, 3, 301, 301, true), w, b);
    const torch::Tensor actual = torchnet::ShuffleReluHeads(y, 3, 3, 301, 301, w, b);
    ASSERT_EQ(actual.sizes(), expected.sizes());
    EXPECT_LT((actual - expected).abs().max().item<double>(),
              1e-5 * expected.abs().max().item<double>())
        << heads;
  }
}

TEST(Network, InferenceAndTrainingPathsAgree) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 3);
  const torch::Tensor x = torch::randn({2, 1, 300, 300});
  torch::Tensor inference;
  {
    torch::NoGradGuard no_grad;
    inference = network.impl().module->Forward(x);
  }
  const torch::Tensor training = network.impl().module->Forward(x);
  ASSERT_TRUE(training.requires_grad());
  EXPECT_LT((training.detach() - inference).abs().max().item<double>(), 1e-5);
}

std::vector<cv::Mat> RandomInput(int channels, int seed) {
  cv::RNG rng(seed);
  std::vector<cv::Mat> planes;
  for (int c = 0; c < channels; ++c) {
    cv::Mat plane(300, 300, CV_32FC1);
    rng.fill(plane, cv::RNG::UNIFORM, -0.3, 0.3);
    cv::GaussianBlur(plane, plane, cv::Size(0, 0), 5.0);
    planes.push_back(plane * 5.0);
  }
  return planes;
}

double MaxDifference(const GnetRawMaps& a, const GnetRawMaps& b) {
  double d = 0;
  d = std::max(d, cv::norm(a.quality, b.quality, cv::NORM_INF));
  d = std::max(d, cv::norm(a.cos2, b.cos2, cv::NORM_INF));
  d = std::max(d, cv::norm(a.sin2, b.sin2, cv::NORM_INF));
  d = std::max(d, cv::norm(a.width, b.width, cv::NORM_INF));
  return d;
}

TEST(Network, FastForwardEqualsStockLayers) {
  for (auto architecture : {GnetArchitecture::kGgcnn, GnetArchitecture::kGgcnn2}) {
    for (int channels : {1, 4}) {
      GraspNetwork network = GraspNetwork::Create(architecture, channels, 11);
      const auto input = RandomInput(channels, 5);
      const GnetRawMaps fast = network.Forward(input);
      const GnetRawMaps stock = network.ForwardReference(input);
      ASSERT_EQ(fast.quality.size(), cv::Size(300, 300));
      EXPECT_LT(MaxDifference(fast, stock), 1e-5) << ToString(architecture) << " " << channels;
      EXPECT_GT(cv::norm(fast.quality, cv::NORM_INF), 1e-3);  // not trivially zero
    }
  }
  const auto weights = test::ReferenceWeights();
  if (!weights) GTEST_SKIP() << "reference data (ETA_SHARED_DIR) not available";
  GraspNetwork reference = GraspNetwork::Load(*weights);
  const auto input = RandomInput(1, 8);
  EXPECT_LT(MaxDifference(reference.Forward(input), reference.ForwardReference(input)), 1e-5);
}

TEST(Network, LoadsReferenceStateDict) {
  const auto weights = test::ReferenceWeights();
  if (!weights) GTEST_SKIP() << "reference data (ETA_SHARED_DIR) not available";
  const GraspNetwork network = GraspNetwork::Load(*weights);
  EXPECT_EQ(network.info().architecture, GnetArchitecture::kGgcnn);
  EXPECT_EQ(network.info().input_channels, 1);
  EXPECT_EQ(network.info().origin, "pytorch state dict");
  EXPECT_EQ(network.ParameterCount(), 62420);
}

TEST(Network, CheckpointRoundTripKeepsWeightsAndMetadata) {
  test::TempDir dir("checkpoint");
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn2, 4, 21);
  network.mutable_info().training_data = "synthetic source domain";
  network.mutable_info().epochs = 3;
  network.Save(dir.path() / "net.pt");
  GraspNetwork loaded = GraspNetwork::Load(dir.path() / "net.pt");
  EXPECT_EQ(loaded.info().architecture, GnetArchitecture::kGgcnn2);
  EXPECT_EQ(loaded.info().input_channels, 4);
  EXPECT_EQ(loaded.info().seed, 21u);
  EXPECT_EQ(loaded.info().epochs, 3);
  EXPECT_EQ(loaded.info().training_data, "synthetic source domain");
  EXPECT_EQ(loaded.info().origin, "eta checkpoint");
  const auto input = RandomInput(4, 2);
  EXPECT_EQ(MaxDifference(network.Forward(input), loaded.Forward(input)), 0.0);
  // Our checkpoint is also a plain state dict: the reference loader path reads it.
  const StateDictArchive archive = ReadStateDictArchive(dir.path() / "net.pt");
  EXPECT_EQ(archive.state.tensors.size(), 24u);
  EXPECT_TRUE(archive.extra_records.count("eta_metadata.json"));
}

TEST(Network, SeededCreationAndIndependentClones) {
  const StateDict a = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 5).ExportStateDict();
  const StateDict b = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 5).ExportStateDict();
  const StateDict c = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 6).ExportStateDict();
  EXPECT_EQ(a.tensors[0].values, b.tensors[0].values);
  EXPECT_EQ(a.tensors[11].values, b.tensors[11].values);  // biases too
  EXPECT_NE(a.tensors[0].values, c.tensors[0].values);
  // Xavier-uniform bound for conv1: sqrt(6 / (fan_in + fan_out)) = sqrt(6 / (81 + 32*81)).
  const float bound = std::sqrt(6.0f / (81.0f + 32.0f * 81.0f));
  for (float v : a.tensors[0].values) EXPECT_LE(std::abs(v), bound);

  GraspNetwork original = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 5);
  GraspNetwork copy = original.Clone();
  StateDict zeroed = copy.ExportStateDict();
  for (auto& t : zeroed.tensors) std::fill(t.values.begin(), t.values.end(), 0.0f);
  copy.ImportStateDict(zeroed, "test");
  EXPECT_EQ(original.ExportStateDict().tensors[0].values, a.tensors[0].values);
}

TEST(Network, RejectsMalformedInput) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 0);
  ExpectError([&] { network.Forward(RandomInput(4, 1)); }, ErrorKind::kInvalid,
              {"1 input channel", "got 4"});
  ExpectError([&] { network.Forward({cv::Mat(200, 300, CV_32FC1, cv::Scalar(0))}); },
              ErrorKind::kInvalid, {"300x300"});
  cv::Mat nan(300, 300, CV_32FC1, cv::Scalar(0));
  nan.at<float>(3, 3) = std::nanf("");
  ExpectError([&] { network.Forward({nan}); }, ErrorKind::kInvalid, {"NaN"});
  ExpectError([] { GraspNetwork::Create(GnetArchitecture::kGgcnn, 3, 0); }, ErrorKind::kInvalid,
              {"input channels"});
  ExpectError([] { ParseGnetArchitecture("resnet"); }, ErrorKind::kInvalid, {"resnet"});
}

}  // namespace
}  // namespace eta
