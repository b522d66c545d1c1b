// OPNet: two FC layers + ReLU learn a separable embedding -> observation-group mapping with
// cross-entropy, and keep it through save/load.
#include "engine/knowledge/opnet.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "engine/core/error.hpp"

namespace eta {
namespace {

struct Toy {
  std::vector<std::vector<float>> x;
  std::vector<int> y;
};

// Four clusters on the positive orthant (like pooled ReLU features), one per group.
Toy MakeToy(int per_group, uint64_t seed) {
  constexpr int kDim = 16;
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.08f);
  Toy toy;
  for (int g = 0; g < 4; ++g) {
    for (int i = 0; i < per_group; ++i) {
      std::vector<float> v(kDim, 0.2f);
      for (int d = 0; d < 4; ++d) v[static_cast<size_t>(4 * g + d)] = 1.0f;
      for (auto& value : v) value = std::max(0.0f, value + noise(rng));
      toy.x.push_back(v);
      toy.y.push_back(g);
    }
  }
  return toy;
}

TEST(OpNet, LearnsASeparableToyMapping) {
  const Toy train = MakeToy(6, 1), test = MakeToy(10, 2);
  OpNetSettings settings;
  settings.seed = 3;
  OpNet net(16, settings);
  const double before = net.Loss(train.x, train.y);
  const double after = net.Train(train.x, train.y);
  EXPECT_LT(after, before);
  EXPECT_LT(after, 0.1);
  int correct = 0;
  for (size_t i = 0; i < test.x.size(); ++i) {
    const OpNetPrediction p = net.Predict(test.x[i]);
    correct += p.group == test.y[i];
    ASSERT_EQ(p.probabilities.size(), 4u);
  }
  EXPECT_EQ(correct, static_cast<int>(test.x.size()));

  const auto path = std::filesystem::temp_directory_path() /
                    ("eta_opnet_test_" + std::to_string(::getpid()) + ".pt");
  net.Save(path);
  OpNet other(16, OpNetSettings{});
  other.Load(path);
  std::filesystem::remove(path);
  for (size_t i = 0; i < test.x.size(); ++i) {
    EXPECT_EQ(other.Predict(test.x[i]).probabilities, net.Predict(test.x[i]).probabilities);
  }
}

TEST(OpNet, SameSeedSameWeights) {
  const Toy toy = MakeToy(3, 4);
  OpNetSettings settings;
  settings.seed = 9;
  settings.steps = 10;
  OpNet a(16, settings), b(16, settings);
  EXPECT_EQ(a.Train(toy.x, toy.y), b.Train(toy.x, toy.y));
}

TEST(OpNet, RejectsBadLabelsAndSizes) {
  OpNet net(4);
  EXPECT_THROW(net.Train({{1, 0, 0, 0}}, {4}), Error);
  EXPECT_THROW(net.Train({{1, 0, 0}}, {0}), Error);
  EXPECT_THROW(net.Predict({1, 0}), Error);
  EXPECT_EQ(net.Train({}, {}), 0.0);
}

}  // namespace
}  // namespace eta
