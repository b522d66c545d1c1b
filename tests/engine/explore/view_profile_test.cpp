// The view profile's arithmetic (docs/method.md §4, "Which view decides"): EE of an order, the
// loop's best group, each strategy's expectation, the KR start turned with the object, and the
// profile file's round trip and errors.
#include "engine/explore/view_profile.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/core/error.hpp"

namespace eta {
namespace {

PlacementProfile Placement(const std::string& object, std::vector<int> deciding, double axis,
                           int views = 12) {
  PlacementProfile p;
  p.object = object;
  p.category = "handle";
  p.t1_axis_degrees = axis;
  p.decided.assign(static_cast<size_t>(views), false);
  p.score.assign(static_cast<size_t>(views), 1.0);
  for (int v : deciding) {
    p.decided[static_cast<size_t>(v)] = true;
    p.score[static_cast<size_t>(v)] = 5.0;
  }
  return p;
}

TEST(ViewProfile, EeOfAnOrderIsOneOverTheFirstDecidingPosition) {
  std::vector<bool> decided(12, false);
  EXPECT_EQ(OrderEe({0, 1, 2, 3}, decided), 0.0);
  decided[2] = decided[7] = true;
  EXPECT_DOUBLE_EQ(OrderEe({0, 1, 2, 3}, decided), 1.0 / 3);
  EXPECT_DOUBLE_EQ(OrderEe({7, 2}, decided), 1.0);
}

TEST(ViewProfile, BestGroupIsTheLoopsOverTheViewsUpToTheDecision) {
  PlacementProfile p = Placement("comb", {7}, 0.0);
  p.score[1] = 3.0;  // o1's best before the decision, lower than o3's deciding 5
  EXPECT_EQ(SequentialBestGroup(p, 4, 3), 2);
  p.score[10] = 9.0;  // after the decision: never seen
  EXPECT_EQ(SequentialBestGroup(p, 4, 3), 2);
  const PlacementProfile none = Placement("ball", {}, 0.0);
  EXPECT_EQ(SequentialBestGroup(none, 4, 3), 0);  // all equal: the first group
}

// One object, first visit deciding at t4 (o2) with its axis at 0; the second visit placed turned
// by +45 deg (axis -45) decides only in o3. KR with world groups starts at o2 and walks on to o3;
// turned with the object it starts at o3.
TEST(ViewProfile, StrategiesAndTheTurnedKnowledgeStart) {
  RevisitProfile run;
  run.placements = {Placement("comb", {3}, 0.0), Placement("comb", {6}, -45.0)};
  const ViewProfileReport r = AnalyseViewProfiles({run}, ViewpointSettings{});
  ASSERT_EQ(r.strategies.size(), 7u);
  EXPECT_EQ(r.objects, 1);
  EXPECT_DOUBLE_EQ(r.first_decided, 1.0);
  EXPECT_DOUBLE_EQ(r.strategies[0].first_ee, 1.0 / 4);   // SE: t4 at the fourth step
  EXPECT_DOUBLE_EQ(r.strategies[0].second_ee, 1.0 / 7);  // t7
  EXPECT_DOUBLE_EQ(r.strategies[4].second_ee, 1.0 / 4);  // KR world: t4 t5 t6 t7
  EXPECT_DOUBLE_EQ(r.strategies[5].second_ee, 1.0);      // KR turned: t7 first
  EXPECT_DOUBLE_EQ(r.strategies[6].second_ee, 1.0);      // oracle
  // RV's expectation over its 12 starts: from t7 1, t6 1/2, ..., t1 1/7, t8 1/12, ..., t12 1/8.
  double rv = 0;
  for (int k = 1; k <= 12; ++k) rv += 1.0 / k;
  EXPECT_NEAR(r.strategies[1].second_ee, rv / 12, 1e-12);
  EXPECT_EQ(r.paired, 1);
  EXPECT_DOUBLE_EQ(r.world_group_hit, 0.0);
  EXPECT_DOUBLE_EQ(r.turned_group_hit, 1.0);
  EXPECT_NE(FormatViewProfileReport(r).find("KR turned | 0.250 | 1.000"), std::string::npos)
      << FormatViewProfileReport(r);
}

TEST(ViewProfile, FileRoundTripsAndBadFilesNameTheProblem) {
  const auto dir = std::filesystem::temp_directory_path() / "eta_view_profile_test";
  std::filesystem::create_directories(dir);
  RevisitProfile run;
  run.run_seed = 2;
  run.placements = {Placement("comb", {3}, 12.5), Placement("comb", {}, -3.0)};
  run.placements[0].yaw_degrees = 40.0;
  SaveViewProfiles({run}, dir / "profile.json");
  const auto loaded = LoadViewProfiles(dir / "profile.json");
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_EQ(loaded[0].run_seed, 2u);
  EXPECT_EQ(loaded[0].placements[0].decided, run.placements[0].decided);
  EXPECT_EQ(loaded[0].placements[0].t1_axis_degrees, 12.5);
  EXPECT_EQ(loaded[0].placements[0].yaw_degrees, 40.0);
  { std::ofstream(dir / "other.json") << R"({"format": "eta-bench-unit"})"; }
  try {
    LoadViewProfiles(dir / "other.json");
    ADD_FAILURE() << "a file of another format loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("eta-view-profile"), std::string::npos) << e.what();
  }
  {
    std::ofstream(dir / "odd.json")
        << R"({"format": "eta-view-profile", "runs": [{"run_seed": 0, "placements": [)"
        << R"({"object": "comb", "category": "handle", "seed": 1, "yaw_degrees": 0,)"
        << R"( "t1_axis_degrees": 0, "decided": [true], "score": [5]}]}]})";
  }
  EXPECT_THROW(LoadViewProfiles(dir / "odd.json"), Error);  // one placement: not a revisit
  EXPECT_THROW(LoadViewProfiles(dir / "missing.json"), Error);
  RevisitProfile short_run;
  short_run.placements = {Placement("comb", {1}, 0.0, 6), Placement("comb", {1}, 0.0, 6)};
  EXPECT_THROW(AnalyseViewProfiles({short_run}, ViewpointSettings{}), Error);  // 6 views, not 12
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace eta
