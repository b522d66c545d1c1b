// Where adaptation keeps its knowledge: each mode starts an object from the network it names
// (source, consolidated base, a pool entry's GNet, the last one), consolidation moves the base
// only in the modes that consolidate, and a stored GNet of another network is refused by name.
#include "engine/adapt/network_memory.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"

namespace eta {
namespace {

std::vector<float> Flat(const GraspNetwork& network) {
  std::vector<float> all;
  for (const auto& t : network.ExportStateDict().tensors)
    all.insert(all.end(), t.values.begin(), t.values.end());
  return all;
}

// Nudges every parameter: "what the last object's adaptation left".
void Perturb(GraspNetwork& network, float delta) {
  StateDict state = network.ExportStateDict();
  for (auto& t : state.tensors)
    for (float& v : t.values) v += delta;
  network.ImportStateDict(state, "test");
}

std::vector<TrainingSample> Samples() {
  cv::Mat depth(300, 300, CV_32FC1, cv::Scalar(0.6f));
  cv::rectangle(depth, cv::Rect(120, 130, 60, 40), cv::Scalar(0.55f), cv::FILLED);
  ImageGrasp label{150.0, 150.0, 40.0, 0.3, 1.0, 0.0};
  return {MakeTrainingSample(depth, cv::Point(0, 0), cv::Mat(), 1, {label})};
}

AdaptSettings Mode(AdaptMode mode) {
  AdaptSettings s;
  s.mode = mode;
  s.trainable = TrainableSet::kHeads;
  s.consolidate_steps = 3;
  s.learning_rate = 1e-2;
  return s;
}

TEST(AdaptationMemory, EpisodicStartsEveryObjectFromTheSource) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  const std::vector<float> source = Flat(network);
  AdaptationMemory memory(network, Mode(AdaptMode::kEpisodic));
  Perturb(network, 0.01f);
  const NetworkStart start = memory.Start(network);
  EXPECT_EQ(start.kind, NetworkStart::Kind::kSource);
  EXPECT_EQ(Flat(network), source);
  EXPECT_FALSE(memory.Remember(Samples(), {}, 1).ran);  // nothing consolidates
  EXPECT_EQ(memory.buffered_views(), 0u);
}

TEST(AdaptationMemory, ContinualCarriesTheLastNetworkOver) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  AdaptationMemory memory(network, Mode(AdaptMode::kContinual));
  EXPECT_EQ(memory.Start(network).kind, NetworkStart::Kind::kSource);
  Perturb(network, 0.01f);
  const std::vector<float> last = Flat(network);
  EXPECT_EQ(memory.Start(network).kind, NetworkStart::Kind::kLast);
  EXPECT_EQ(Flat(network), last);
}

TEST(AdaptationMemory, ConsolidateTrainsTheBaseAndStartsFromIt) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  const std::vector<float> source = Flat(network);
  AdaptationMemory memory(network, Mode(AdaptMode::kConsolidate));
  EXPECT_EQ(memory.Start(network).kind, NetworkStart::Kind::kSource);
  Perturb(network, 0.05f);  // the object's own adaptation
  const ConsolidationReport report = memory.Remember(Samples(), {}, 3);
  EXPECT_TRUE(report.ran);
  EXPECT_EQ(report.steps, 3);
  EXPECT_EQ(report.buffer_views, 1);
  const std::vector<float> base = Flat(memory.base());
  EXPECT_NE(base, source);  // the base learnt from the buffer ...
  const NetworkStart start = memory.Start(network);
  EXPECT_EQ(start.kind, NetworkStart::Kind::kBase);
  EXPECT_EQ(start.base_objects, 1);
  EXPECT_EQ(Flat(network), base);  // ... and the next object starts from it, not the last
  EXPECT_EQ(start.Describe(), "base (1 objects)");
  memory.ResetToSource(network);
  EXPECT_EQ(Flat(network), source);
  EXPECT_EQ(Flat(memory.base()), source);
  EXPECT_EQ(memory.buffered_views(), 0u);
}

TEST(AdaptationMemory, TheBufferKeepsTheLastViewsOnly) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  AdaptSettings settings = Mode(AdaptMode::kConsolidate);
  settings.buffer_views = 2;
  settings.consolidate_steps = 1;
  AdaptationMemory memory(network, settings);
  for (int i = 0; i < 3; ++i) memory.Remember(Samples(), {}, static_cast<uint64_t>(i));
  EXPECT_EQ(memory.buffered_views(), 2u);
  EXPECT_EQ(memory.base_objects(), 3);
}

TEST(AdaptationMemory, PoolStartsARecognisedObjectFromItsEntrysGnet) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  const std::vector<float> source = Flat(network);
  AdaptationMemory memory(network, Mode(AdaptMode::kPool));
  GraspNetwork adapted = network.Clone();
  Perturb(adapted, 0.02f);
  const StateDict stored = adapted.ExportStateDict();
  const NetworkStart start = memory.Start(network, &stored, 4, "comb");
  EXPECT_EQ(start.kind, NetworkStart::Kind::kPoolEntry);
  EXPECT_EQ(start.Describe(), "pool entry 4 (comb)");
  EXPECT_EQ(Flat(network), Flat(adapted));
  // No match: the base (still the source here).
  EXPECT_EQ(memory.Start(network).kind, NetworkStart::Kind::kSource);
  EXPECT_EQ(Flat(network), source);
  // A stored GNet of the 4-channel network does not fit a depth-only one.
  const StateDict other = GraspNetwork::Create(GnetArchitecture::kGgcnn, 4, 1).ExportStateDict();
  try {
    memory.Start(network, &other, 2, "spoon");
    ADD_FAILURE() << "a 4-channel GNet was loaded into a depth-only network";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("entry 2 ('spoon')"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace eta

namespace eta {
namespace {

// Adam moves a parameter by about the learning rate per step at most: a consolidation of k steps
// at rate r leaves every parameter within a few k * r of the source.
TEST(AdaptationMemory, ConsolidationMovesTheBaseByItsStepsOnly) {
  GraspNetwork network = GraspNetwork::Create(GnetArchitecture::kGgcnn, 1, 7);
  const std::vector<float> source = Flat(network);
  AdaptSettings settings = Mode(AdaptMode::kConsolidate);
  settings.trainable = TrainableSet::kDecoder;
  settings.consolidate_steps = 10;
  settings.consolidate_learning_rate = 1e-4;
  AdaptationMemory memory(network, settings);
  memory.Remember(Samples(), {}, 1);
  const std::vector<float> base = Flat(memory.base());
  float drift = 0;
  for (size_t i = 0; i < base.size(); ++i) drift = std::max(drift, std::abs(base[i] - source[i]));
  EXPECT_GT(drift, 0.0f);
  EXPECT_LT(drift, 10 * 1e-4 * 3);
}

}  // namespace
}  // namespace eta
