// Replays every seed and every regression input under tests/fuzz/<target>/{corpus,regressions}
// through the fuzz entry points in the normal build: a crash libFuzzer once found stays fixed.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/fuzz/entry_points.hpp"

namespace eta::fuzz {
namespace {
namespace fs = std::filesystem;

std::vector<fs::path> Inputs(const std::string& target) {
  std::vector<fs::path> files;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(ETA_FUZZ_DIR) / target / kind;
    if (!fs::is_directory(dir)) continue;
    for (const auto& item : fs::directory_iterator(dir)) {
      if (item.is_regular_file()) files.push_back(item.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

class FuzzRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzRegression, EveryInputReturnsOrThrowsEtaError) {
  const auto files = Inputs(GetParam());
  ASSERT_FALSE(files.empty()) << "no seed corpus for " << GetParam();
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    std::ifstream in(file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    try {
      eta::fuzz::Run(GetParam(), bytes.str());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "escaped as a non-eta::Error exception: " << e.what();
    }
  }
}

std::vector<std::string> TargetNames() {
  std::vector<std::string> names;
  for (const auto& target : Targets()) names.push_back(target.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(AllParsers, FuzzRegression, ::testing::ValuesIn(TargetNames()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace eta::fuzz
