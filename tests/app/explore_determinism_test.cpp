// `eta explore` with the same seed twice gives the same session, byte for byte, except the wall
// clock: timestamps (created_at, updated_at, recorded_at) and measured stage timings (timings_ms).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/files.hpp"
#include "engine/core/paths.hpp"
#include "tests/support/golden.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;

void StripClock(nlohmann::json& json) {
  if (json.is_object()) {
    for (const char* key : {"created_at", "updated_at", "recorded_at", "timings_ms"}) {
      json.erase(key);
    }
    for (auto& [key, value] : json.items()) StripClock(value);
  } else if (json.is_array()) {
    for (auto& value : json) StripClock(value);
  }
}

std::set<std::string> Files(const fs::path& dir) {
  std::set<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files.insert(fs::relative(entry.path(), dir).string());
  }
  return files;
}

TEST(ExploreCommand, SameSeedGivesTheSameSessionExceptTheClock) {
  const std::string weights = testing::TestGgcnnWeights();
  if (weights.empty()) GTEST_SKIP() << "no GG-CNN weights (assets/models or ETA_SHARED_DIR)";
  const fs::path root = fs::temp_directory_path() / ("eta_determinism_" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  for (const char* run : {"a", "b"}) {
    const std::string command = std::string(ETA_BINARY) +
                                " explore --object comb --strategy RV --seed 7 --weights '" +
                                weights + "' --session '" + (root / run).string() + "' --json > '" +
                                (root / run).string() + ".out' 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }
  const auto files = Files(root / "a");
  ASSERT_EQ(files, Files(root / "b"));
  int steps = 0;
  for (const auto& file : files) {
    if (file == ".writer.lock") continue;  // holds the writer's PID
    const std::string a = ReadFile(root / "a" / file), b = ReadFile(root / "b" / file);
    if (fs::path(file).extension() == ".json") {
      auto ja = nlohmann::json::parse(a), jb = nlohmann::json::parse(b);
      StripClock(ja);
      StripClock(jb);
      EXPECT_EQ(ja, jb) << file;
      steps += fs::path(file).filename() == "step.json" ? 1 : 0;
    } else {
      EXPECT_TRUE(a == b) << file << " differs";
    }
  }
  EXPECT_GE(steps, 1);
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta
