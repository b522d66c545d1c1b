// Ground truth as the evaluation computes it: annotator-like geometric truth for every target
// object at its benchmark placement, deterministic, the physics-checked kind kept, and the cache.
#include "sim/truth/scenario_truth.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "engine/core/error.hpp"
#include "engine/explore/viewpoints.hpp"
#include "sim/scenario/continual_runner.hpp"

namespace eta::sim {
namespace {

namespace fs = std::filesystem;

struct Library {
  ObjectCatalogue catalogue = ObjectCatalogue::Load(DefaultCataloguePath());
  MeshLibrary meshes;
};

// Object `index` of a continual run with seed 0, placed as ContinualRunner::RunObject places it.
ScenarioSettings RunnerPlacement(const std::string& object, int index) {
  const ContinualSettings run;
  ScenarioSettings s;
  s.domain = run.domain;
  s.object = object;
  s.seed = ObjectSeed(run.seed, index);
  s.position_jitter_m = run.position_jitter_m;
  s.gripper_max_opening_m = run.gripper_max_opening_m;
  return s;
}

ScenarioTruthSettings RunnerTruthSettings() { return ContinualSettings{}.truth; }

void ExpectSameGrasps(const std::vector<TruthGrasp>& a, const std::vector<TruthGrasp>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].centre, b[i].centre) << i;
    EXPECT_EQ(a[i].closing_axis, b[i].closing_axis) << i;
    EXPECT_EQ(a[i].approach, b[i].approach) << i;
    EXPECT_EQ(a[i].width_m, b[i].width_m) << i;
    EXPECT_EQ(a[i].quality, b[i].quality) << i;
    EXPECT_EQ(a[i].checked, b[i].checked) << i;
    EXPECT_EQ(a[i].held, b[i].held) << i;
  }
}

TEST(ScenarioTruth, KindNamesRoundTripAndBadNamesSayWhatWasExpected) {
  for (TruthKind kind : {TruthKind::kGeometric, TruthKind::kChecked}) {
    EXPECT_EQ(ParseTruthKind(ToString(kind)), kind);
  }
  try {
    ParseTruthKind("physics");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_NE(std::string(e.what()).find("\"geometric\" or \"checked\""), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("physics"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ScenarioTruthSettings{}.kind, TruthKind::kGeometric);
  EXPECT_NE(TruthSettingsKey({}), TruthSettingsKey({40, 100, TruthKind::kChecked}));
}

// Every object of `set` at its benchmark placement: it comes to rest in its catalogue pose (no
// tip-over) and stays there, and its first view has truth rectangles.
void ExpectRestingWithTruthInTheFirstView(ObjectSet set) {
  Library library;
  const auto objects = library.catalogue.InSet(set);
  ASSERT_EQ(objects.size(), 27u);
  const ContinualSettings run;
  std::printf("%-20s %6s %6s %6s %8s\n", "object", "tilt", "truth", "t1", "ms");
  double total_ms = 0.0;
  for (int i = 0; i < 27; ++i) {
    const std::string& name = objects[static_cast<size_t>(i)].name;
    Scenario scenario(library.catalogue, library.meshes, RunnerPlacement(name, i));
    const Eigen::Isometry3d pose = scenario.scene().ObjectPose(scenario.object_id());
    const double tilt_deg = std::acos(std::clamp(pose.linear()(2, 2), -1.0, 1.0)) * 180.0 / M_PI;
    // A fluted or round grip may roll onto a flat (the test screwdriver: 23 degrees); more is a
    // tip-over.
    EXPECT_LT(tilt_deg, 30.0) << name << " did not rest in its catalogue pose";
    EXPECT_NEAR(scenario.scene().ObjectBounds(scenario.object_id()).min().z(), 0.0, 0.004) << name;
    const auto start = std::chrono::steady_clock::now();
    const auto truth =
        ScenarioTruthGrasps(scenario, scenario.settings().seed, pose, RunnerTruthSettings());
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    total_ms += ms;
    const auto viewpoints = MakeViewpoints(run.loop.viewpoints, scenario.ObjectCentre());
    ASSERT_FALSE(viewpoints.empty());
    ASSERT_TRUE(scenario.robot().MoveCameraTo(viewpoints.front().pose).ok) << name;
    const auto& camera = scenario.robot().sim_camera();
    const auto rectangles = ProjectTruthGrasps(truth, camera.intrinsics(), camera.pose());
    std::printf("%-20s %6.1f %6zu %6zu %8.1f\n", name.c_str(), tilt_deg, truth.size(),
                rectangles.size(), ms);
    EXPECT_GE(rectangles.size(), 10u) << name;
    // At rest, not rocking: more physics leaves it where the truth was computed.
    scenario.scene().Settle();
    const Eigen::Isometry3d after = scenario.scene().ObjectPose(scenario.object_id());
    EXPECT_LT((after.translation() - pose.translation()).norm(), 0.002) << name;
    const double turned_deg =
        Eigen::Quaterniond(after.linear()).angularDistance(Eigen::Quaterniond(pose.linear())) *
        180.0 / M_PI;
    EXPECT_LT(turned_deg, 2.0) << name;
    for (const auto& g : truth) {
      EXPECT_FALSE(g.checked) << name;  // geometric: no physics
      EXPECT_NEAR(g.closing_axis.z(), 0.0, 1e-12) << name;
      EXPECT_LE(g.width_m, run.gripper_max_opening_m - 0.010 + 1e-6) << name;
    }
  }
  std::printf("mean %.1f ms per object placement\n", total_ms / 27);
}

TEST(ScenarioTruth, EveryTargetObjectHasTruthInItsFirstView) {
  ExpectRestingWithTruthInTheFirstView(ObjectSet::kTarget);
}

// The validation objects stand in for the test objects when defaults are chosen: they must be as
// usable in the simulation.
TEST(ScenarioTruth, EveryValidationObjectRestsAndHasTruthInItsFirstView) {
  ExpectRestingWithTruthInTheFirstView(ObjectSet::kValidation);
}

TEST(ScenarioTruth, GeometricTruthIsTheSameForTheSameSeed) {
  Library library;
  const auto compute = [&](uint64_t seed) {
    ScenarioSettings settings = RunnerPlacement("scissors", 7);
    settings.seed = seed;
    Scenario scenario(library.catalogue, library.meshes, settings);
    return ScenarioTruthGrasps(scenario, seed);
  };
  const auto a = compute(ObjectSeed(0, 7));
  ASSERT_GE(a.size(), 10u);
  ExpectSameGrasps(a, compute(ObjectSeed(0, 7)));
  // Another seed places the scissors elsewhere: other truth.
  const auto other = compute(ObjectSeed(0, 8));
  ASSERT_FALSE(other.empty());
  EXPECT_NE(a.front().centre, other.front().centre);
}

TEST(ScenarioTruth, CheckedKindKeepsOnlyGraspsThatHeld) {
  Library library;
  Scenario scenario(library.catalogue, library.meshes, RunnerPlacement("box", 15));
  ScenarioTruthSettings settings;
  settings.kind = TruthKind::kChecked;
  settings.max_checked = 6;
  const auto truth = ScenarioTruthGrasps(scenario, scenario.settings().seed, settings);
  ASSERT_FALSE(truth.empty());
  EXPECT_LE(truth.size(), 6u);
  for (const auto& g : truth) {
    EXPECT_TRUE(g.checked);
    EXPECT_TRUE(g.held);
  }
}

class TruthCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ =
        fs::temp_directory_path() /
        ("eta_truth_cache_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  // The one file the cache wrote.
  fs::path OnlyFile() const {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(directory_)) files.push_back(entry.path());
    EXPECT_EQ(files.size(), 1u);
    return files.empty() ? fs::path() : files.front();
  }
  fs::path directory_;
  Library library_;
};

TEST_F(TruthCacheTest, ReturnsTheSameGraspsFromMemoryAndFromItsFile) {
  Scenario scenario(library_.catalogue, library_.meshes, RunnerPlacement("comb", 2));
  const uint64_t seed = scenario.settings().seed;
  const Eigen::Isometry3d pose = scenario.scene().ObjectPose(scenario.object_id());
  const auto direct = ScenarioTruthGrasps(scenario, seed, pose);
  ASSERT_FALSE(direct.empty());
  TruthCache cache(directory_);
  ExpectSameGrasps(cache.Get(scenario, seed, pose), direct);
  ExpectSameGrasps(cache.Get(scenario, seed, pose), direct);  // memory
  EXPECT_EQ(cache.computed(), 1);
  TruthCache reopened(directory_);
  ExpectSameGrasps(reopened.Get(scenario, seed, pose), direct);  // file
  EXPECT_EQ(reopened.computed(), 0);
  EXPECT_EQ(OnlyFile().extension(), ".json");
  // Other settings or another pose are other keys.
  ScenarioTruthSettings fewer;
  fewer.max_kept = 5;
  EXPECT_EQ(reopened.Get(scenario, seed, pose, fewer).size(), 5u);
  Eigen::Isometry3d moved = pose;
  moved.translation().x() += 0.01;
  const auto shifted = reopened.Get(scenario, seed, moved);
  ASSERT_FALSE(shifted.empty());
  EXPECT_NE(shifted.front().centre, direct.front().centre);
  EXPECT_EQ(reopened.computed(), 2);
}

TEST_F(TruthCacheTest, CorruptOrOldFilesAreRecomputedWithAWarning) {
  Scenario scenario(library_.catalogue, library_.meshes, RunnerPlacement("wrench", 22));
  const uint64_t seed = scenario.settings().seed;
  const Eigen::Isometry3d pose = scenario.scene().ObjectPose(scenario.object_id());
  const auto direct = TruthCache(directory_).Get(scenario, seed, pose);
  const fs::path file = OnlyFile();
  const auto rewrite = [&](const std::string& text) { std::ofstream(file) << text; };
  for (const std::string& bad :
       {std::string("{\"version\": 1, \"key\": "), std::string("{\"version\": 0}"),
        std::string("[1, 2, 3]"), std::string()}) {
    rewrite(bad);
    TruthCache cache(directory_);
    ::testing::internal::CaptureStderr();
    const auto recomputed = cache.Get(scenario, seed, pose);
    const std::string warning = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(warning.find("recomputing"), std::string::npos) << "file: " << bad;
    EXPECT_NE(warning.find(file.string()), std::string::npos) << warning;
    EXPECT_EQ(cache.computed(), 1);
    ExpectSameGrasps(recomputed, direct);
  }
  // The recomputed file is good again.
  TruthCache again(directory_);
  ExpectSameGrasps(again.Get(scenario, seed, pose), direct);
  EXPECT_EQ(again.computed(), 0);
}

}  // namespace
}  // namespace eta::sim
