// Knowledge encoder: torchvision names and shapes, checkpoint round trip, torchvision-format
// state dicts (fc ignored, width inferred), clear errors, and contrastive training that separates
// two labels.
#include "engine/knowledge/encoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"
#include "engine/knowledge/encoder_training.hpp"

namespace eta {
namespace {

EncoderConfig Tiny() {
  EncoderConfig c;
  c.base_width = 8;
  c.input_size = 64;
  return c;
}

cv::Mat Scene(bool circle, int variant) {
  cv::Mat image(240, 320, CV_8UC3, cv::Scalar(200, 190, 180));
  const cv::Point centre(160 + (variant % 5) * 3 - 6, 120 + (variant % 3) * 3 - 3);
  const int size = 30 + (variant % 4) * 4;
  if (circle) {
    cv::circle(image, centre, size, cv::Scalar(40, 60, 200), cv::FILLED);
  } else {
    cv::rectangle(image, cv::Rect(centre.x - size, centre.y - size / 3, 2 * size, 2 * size / 3),
                  cv::Scalar(200, 60, 40), cv::FILLED);
  }
  return image;
}

std::filesystem::path TempFile(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("eta_encoder_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(ImageEncoder, TorchvisionNamesAndEmbeddingSize) {
  ImageEncoder encoder = ImageEncoder::Create(Tiny(), 1);
  EXPECT_EQ(encoder.embedding_dim(), 64);
  const StateDict state = encoder.ExportStateDict();
  ASSERT_NE(state.Find("conv1.weight"), nullptr);
  EXPECT_EQ(state.Find("conv1.weight")->ShapeString(), "[8, 3, 7, 7]");
  ASSERT_NE(state.Find("layer2.0.downsample.0.weight"), nullptr);
  ASSERT_NE(state.Find("layer4.1.bn2.running_var"), nullptr);
  EXPECT_EQ(state.Find("layer4.1.conv2.weight")->ShapeString(), "[64, 64, 3, 3]");
  const auto f = encoder.Encode(Scene(true, 0));
  ASSERT_EQ(f.size(), 64u);
  for (float v : f) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(encoder.Encode(Scene(true, 0)), f);  // deterministic in eval mode
}

TEST(ImageEncoder, CheckpointRoundTripGivesIdenticalEmbeddings) {
  ImageEncoder encoder = ImageEncoder::Create(Tiny(), 2);
  encoder.mutable_info().training = "unit test";
  const auto path = TempFile("ckpt.pt");
  encoder.Save(path);
  ImageEncoder loaded = ImageEncoder::Load(path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.info().origin, "eta checkpoint");
  EXPECT_EQ(loaded.info().config.input_size, 64);
  EXPECT_EQ(loaded.info().training, "unit test");
  EXPECT_EQ(loaded.Encode(Scene(false, 1)), encoder.Encode(Scene(false, 1)));
}

TEST(ImageEncoder, LoadsATorchvisionStyleStateDict) {
  ImageEncoder source = ImageEncoder::Create(Tiny(), 3);
  StateDict state = source.ExportStateDict();
  state.tensors.push_back({"fc.weight", {1000, 64}, std::vector<float>(64000, 0.01f)});
  state.tensors.push_back({"fc.bias", {1000}, std::vector<float>(1000, 0.0f)});
  const auto path = TempFile("torchvision.pt");
  WriteStateDictArchive(path, state);  // no eta metadata: as torch.save(model.state_dict()) writes
  EncoderConfig fallback;
  fallback.input_size = 64;
  ImageEncoder loaded = ImageEncoder::Load(path, fallback);
  EXPECT_EQ(loaded.info().origin, "torchvision state dict");
  EXPECT_EQ(loaded.info().config.base_width, 8);
  EXPECT_EQ(loaded.info().config.depth, 18);
  EXPECT_EQ(loaded.Encode(Scene(true, 2)), source.Encode(Scene(true, 2)));

  // A mis-shaped entry is named.
  for (auto& t : state.tensors) {
    if (t.name == "layer3.0.conv1.weight") {
      t.shape = {32, 16, 3, 1};
      t.values.resize(32 * 16 * 3);
    }
  }
  WriteStateDictArchive(path, state);
  try {
    ImageEncoder::Load(path, fallback);
    ADD_FAILURE();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kInvalid);
    EXPECT_NE(std::string(error.what()).find("layer3.0.conv1.weight"), std::string::npos)
        << error.what();
  }
  std::filesystem::remove(path);
}

TEST(ImageEncoder, ContrastiveTrainingSeparatesTwoLabels) {
  ImageEncoder encoder = ImageEncoder::Create(Tiny(), 4);
  std::vector<cv::Mat> crops;
  std::vector<int> labels;
  for (int i = 0; i < 12; ++i) {
    for (int label = 0; label < 2; ++label) {
      crops.push_back(encoder.CropForInput(Scene(label == 1, i)));
      labels.push_back(label);
    }
  }
  EncoderTrainingSettings settings;
  settings.steps = 25;
  settings.views_per_label = 6;
  const auto losses = TrainEncoderContrastive(encoder, crops, labels, settings);
  ASSERT_EQ(losses.size(), 25u);
  EXPECT_LT(losses.back(), losses.front());
  const auto f = EncodeCrops(encoder, crops);
  double same = 0, other = 0;
  int n_same = 0, n_other = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    for (size_t j = i + 1; j < f.size(); ++j) {
      const double s = CosineSimilarity(f[i], f[j]);
      if (labels[i] == labels[j])
        same += s, ++n_same;
      else
        other += s, ++n_other;
    }
  }
  EXPECT_GT(same / n_same, other / n_other + 0.05);
}

TEST(ImageEncoder, RejectsBadInput) {
  ImageEncoder encoder = ImageEncoder::Create(Tiny(), 5);
  EXPECT_THROW(encoder.Encode(cv::Mat(100, 100, CV_8UC1)), Error);
  EXPECT_THROW(encoder.Encode(cv::Mat()), Error);
  EncoderConfig bad = Tiny();
  bad.depth = 50;
  EXPECT_THROW(ImageEncoder::Create(bad, 0), Error);
  EXPECT_THROW(ImageEncoder::Load(TempFile("absent.pt")), Error);
}

}  // namespace
}  // namespace eta

#include "engine/knowledge/knowledge_module.hpp"

namespace eta {
namespace {

// An earlier pool replaces the module's and trains OPNet; one of another embedding size or with
// best groups this run does not have is refused, naming the sizes or the entry.
TEST(KnowledgeModule, AdoptsAnEarlierPoolAndRefusesOneThatDoesNotFit) {
  ImageEncoder encoder = ImageEncoder::Create(Tiny(), 6);
  const int dim = encoder.embedding_dim();
  KnowledgeModule module(std::move(encoder), ViewpointSettings{}, 0.95, OpNetSettings{}, 1);
  KnowledgePool earlier(dim);
  for (int k = 0; k < 3; ++k) {
    KnowledgeEntry e;
    e.embedding.assign(static_cast<size_t>(dim), 0.1f);
    e.embedding[static_cast<size_t>(k)] = 1.0f;
    e.best_group = k;
    e.object = "object_" + std::to_string(k);
    earlier.Add(e);
  }
  module.Adopt(earlier, "earlier.etapool");
  ASSERT_EQ(module.pool().size(), 3u);
  EXPECT_EQ(module.pool().object(2), "object_2");

  try {
    module.Adopt(KnowledgePool(dim + 1), "wide.etapool");
    ADD_FAILURE() << "a pool of another embedding size was adopted";
  } catch (const Error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find(std::to_string(dim + 1) + "-value"), std::string::npos) << what;
    EXPECT_NE(what.find("produces " + std::to_string(dim)), std::string::npos) << what;
  }
  KnowledgeEntry far;
  far.embedding.assign(static_cast<size_t>(dim), 1.0f);
  far.best_group = 5;
  far.object = "mug";
  KnowledgePool six_groups(dim);
  six_groups.Add(far);
  try {
    module.Adopt(six_groups, "six.etapool");
    ADD_FAILURE() << "a best group beyond the run's 4 observation groups was adopted";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("entry 0 ('mug') has best group o6"),
              std::string::npos)
        << error.what();
  }
  EXPECT_EQ(module.pool().size(), 3u);  // a refused pool leaves the adopted one in place
}

// The start group lives in the object's frame (docs/method.md §4): the object seen again turned
// by 45 deg starts one group on from where its first visit's grasp was, and OPNet's own output
// is that group before the turn.
TEST(KnowledgeModule, TheStartGroupTurnsWithTheObject) {
  KnowledgeModule module(ImageEncoder::Create(Tiny(), 7), ViewpointSettings{}, 0.5, OpNetSettings{},
                         1);
  const cv::Mat rgb = Scene(false, 0);
  cv::Mat mask;
  cv::inRange(rgb, cv::Scalar(190, 50, 30), cv::Scalar(210, 70, 50), mask);
  std::vector<float> embedding;
  const RetrievalResult first = module.Retrieve(rgb, mask, embedding);
  ASSERT_FALSE(first.matched);  // empty pool
  ASSERT_NEAR(first.t1_axis_degrees, 0.0, 1.0);
  KnowledgeEntry entry;
  entry.embedding = embedding;
  entry.best_group = 1;
  entry.object = "box";
  entry.t1_axis_degrees = first.t1_axis_degrees;
  module.Learn(entry);
  EXPECT_EQ(module.pool().t1_axis_degrees(0), first.t1_axis_degrees);
  // The same scene turned on screen by 45 deg anticlockwise: the image axis at -45 deg, i.e. the
  // object turned by +45 deg about +z.
  const cv::Mat turn = cv::getRotationMatrix2D(cv::Point2f(160, 120), 45.0, 1.0);
  cv::Mat turned_rgb, turned_mask;
  cv::warpAffine(rgb, turned_rgb, turn, rgb.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::warpAffine(mask, turned_mask, turn, mask.size(), cv::INTER_NEAREST);
  const RetrievalResult again = module.Retrieve(turned_rgb, turned_mask, embedding);
  ASSERT_TRUE(again.matched) << again.similarity;
  EXPECT_NEAR(again.t1_axis_degrees, -45.0, 2.0);
  EXPECT_EQ(again.object_frame_group, 1);
  EXPECT_EQ(again.predicted_group, 2);
  // Without a mask there is no axis: the groups stay in the world frame.
  const RetrievalResult unmasked = module.Retrieve(rgb, cv::Mat(), embedding);
  EXPECT_TRUE(std::isnan(unmasked.t1_axis_degrees));
  if (unmasked.matched) EXPECT_EQ(unmasked.predicted_group, unmasked.object_frame_group);
}

// A recognised entry whose object never decided: OPNet's group (opnet) or o1 (o1), by setting.
TEST(KnowledgeModule, AnEntryThatNeverDecidedStartsWhereTheSettingSays) {
  KnowledgeModule module(ImageEncoder::Create(Tiny(), 8), ViewpointSettings{}, 0.5, OpNetSettings{},
                         1);
  const cv::Mat rgb = Scene(false, 1);
  cv::Mat mask;
  cv::inRange(rgb, cv::Scalar(190, 50, 30), cv::Scalar(210, 70, 50), mask);
  std::vector<float> embedding;
  const RetrievalResult first = module.Retrieve(rgb, mask, embedding);
  KnowledgeEntry decided;
  decided.embedding = embedding;
  decided.best_group = 2;
  decided.object = "box";
  decided.t1_axis_degrees = first.t1_axis_degrees;
  module.Learn(decided);  // OPNet learns o3 for this look
  KnowledgeEntry undecided = decided;
  undecided.decided = false;
  undecided.object = "box again";
  module.Learn(undecided);
  KnowledgePool only_undecided(module.pool().dim());
  only_undecided.Add(module.pool().entry(1));
  module.Adopt(only_undecided, "test");  // OPNet keeps what it learnt; the pool is the undecided
  module.set_undecided_start(UndecidedStart::kOpNet);
  const RetrievalResult opnet = module.Retrieve(rgb, mask, embedding);
  ASSERT_TRUE(opnet.matched);
  EXPECT_EQ(opnet.predicted_group, 2);
  module.set_undecided_start(UndecidedStart::kFirstGroup);
  const RetrievalResult o1 = module.Retrieve(rgb, mask, embedding);
  ASSERT_TRUE(o1.matched);
  EXPECT_EQ(o1.predicted_group, 0);
  EXPECT_EQ(o1.object_frame_group, opnet.object_frame_group);  // OPNet still reported
  EXPECT_EQ(ParseUndecidedStart("o1", "flag"), UndecidedStart::kFirstGroup);
  EXPECT_EQ(ToString(UndecidedStart::kOpNet), "opnet");
  EXPECT_THROW(ParseUndecidedStart("first", "--undecided-start"), Error);
}

}  // namespace
}  // namespace eta
