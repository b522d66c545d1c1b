#include "engine/explore/start_strategy.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "engine/core/error.hpp"

namespace eta {
namespace {

bool IsPermutation(const std::vector<int>& order, int count) {
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < count; ++i) {
    if (static_cast<int>(sorted.size()) != count || sorted[i] != i) return false;
  }
  return true;
}

bool CyclicallySequential(const std::vector<int>& order, int count) {
  for (size_t i = 1; i < order.size(); ++i) {
    if (order[i] != (order[i - 1] + 1) % count) return false;
  }
  return true;
}

TEST(StartStrategy, SequentialVisitsT1ToTV) {
  const auto order = VisitOrder(StartStrategy::kSequential, 4, 3, 123);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
}

TEST(StartStrategy, RandomViewpointStartsAnywhereThenWraps) {
  std::set<int> starts;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const auto order = VisitOrder(StartStrategy::kRandomViewpoint, 4, 3, seed);
    ASSERT_TRUE(IsPermutation(order, 12));
    EXPECT_TRUE(CyclicallySequential(order, 12));
    starts.insert(order[0]);
  }
  EXPECT_EQ(starts.size(), 12u);  // every viewpoint is a possible start
}

TEST(StartStrategy, RandomObservationStartsAtAGroupBoundary) {
  std::set<int> starts;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const auto order = VisitOrder(StartStrategy::kRandomObservation, 4, 3, seed);
    ASSERT_TRUE(IsPermutation(order, 12));
    EXPECT_TRUE(CyclicallySequential(order, 12));
    EXPECT_EQ(order[0] % 3, 0);
    starts.insert(order[0]);
  }
  EXPECT_EQ(starts, (std::set<int>{0, 3, 6, 9}));
}

TEST(StartStrategy, SequentialObservationRandomViewpointInsideEachGroup) {
  std::set<int> first_in_group0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const auto order = VisitOrder(StartStrategy::kSequentialObservation, 4, 3, seed);
    ASSERT_TRUE(IsPermutation(order, 12));
    for (int i = 0; i < 12; ++i) EXPECT_EQ(order[i] / 3, i / 3) << "groups in order";
    first_in_group0.insert(order[0]);
  }
  EXPECT_EQ(first_in_group0, (std::set<int>{0, 1, 2}));
}

TEST(StartStrategy, KnowledgeVisitsThePredictedGroupFirst) {
  // Algorithm 1 with f = 3 (1-based): o_3 = t_7, then t_8 .. t_12, then wrap to t_1 .. t_6.
  EXPECT_EQ(VisitOrder(StartStrategy::kKnowledge, 4, 3, 0, 2),
            (std::vector<int>{6, 7, 8, 9, 10, 11, 0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(KnowledgeOrder(4, 3, 2, /*wrap=*/false), (std::vector<int>{6, 7, 8, 9, 10, 11}));
  EXPECT_EQ(KnowledgeOrder(4, 3, 0), VisitOrder(StartStrategy::kSequential, 4, 3, 9));
  EXPECT_THROW(VisitOrder(StartStrategy::kKnowledge, 4, 3, 0, 4), Error);
  EXPECT_THROW(VisitOrder(StartStrategy::kKnowledge, 4, 3, 0, -1), Error);
}

TEST(StartStrategy, DeterministicPerSeedAndSeedsDiffer) {
  for (StartStrategy s : {StartStrategy::kRandomViewpoint, StartStrategy::kRandomObservation,
                          StartStrategy::kSequentialObservation}) {
    std::set<std::vector<int>> distinct;
    for (uint64_t seed = 0; seed < 50; ++seed) {
      EXPECT_EQ(VisitOrder(s, 4, 3, seed), VisitOrder(s, 4, 3, seed));
      distinct.insert(VisitOrder(s, 4, 3, seed));
    }
    EXPECT_GT(distinct.size(), 3u) << ToString(s);
  }
  // Pinned values: the mapping from seed to order must not drift between builds.
  EXPECT_EQ(VisitOrder(StartStrategy::kRandomViewpoint, 4, 3, 42)[0], 9);
  EXPECT_EQ(VisitOrder(StartStrategy::kRandomObservation, 4, 3, 42)[0], 9);
  EXPECT_EQ(VisitOrder(StartStrategy::kSequentialObservation, 4, 3, 42),
            (std::vector<int>{2, 0, 1, 4, 5, 3, 8, 6, 7, 9, 10, 11}));
}

TEST(StartStrategy, NamesAndBadShapes) {
  for (StartStrategy s : {StartStrategy::kSequential, StartStrategy::kRandomViewpoint,
                          StartStrategy::kRandomObservation, StartStrategy::kSequentialObservation,
                          StartStrategy::kKnowledge}) {
    EXPECT_EQ(ParseStartStrategy(ToString(s)), s);
  }
  EXPECT_EQ(ParseStartStrategy("knowledge"), StartStrategy::kKnowledge);
  EXPECT_EQ(ParseStartStrategy("so"), StartStrategy::kSequentialObservation);
  EXPECT_THROW(ParseStartStrategy("XX"), Error);
  EXPECT_THROW(VisitOrder(StartStrategy::kSequential, 0, 3, 1), Error);
  EXPECT_THROW(VisitOrder(StartStrategy::kRandomViewpoint, 4, 0, 1), Error);
  EXPECT_EQ(VisitOrder(StartStrategy::kRandomViewpoint, 1, 1, 5), std::vector<int>{0});
}

}  // namespace
}  // namespace eta
