// `eta eval --by-object` on a folder from `eta dataset generate`: per-object scores from its
// samples.csv, and a clear error when the index is missing or names other samples.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/files.hpp"
#include "tests/app/eta_command.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;

using app_test::FreshTempFolder;
using app_test::GenerateDataset;
using app_test::Shell;

TEST(EvalCommand, ByObjectSplitsTheScoreWithTheGeneratorsIndex) {
  const fs::path root = FreshTempFolder("eta_eval_by_object");
  const fs::path data = root / "data";
  std::string log;
  ASSERT_TRUE(GenerateDataset(
      "--count 4 --views-per-scene 2 --seed 3 --objects cube_block,long_block", data, &log))
      << log;
  ASSERT_TRUE(fs::is_regular_file(data / "samples.csv"));
  ASSERT_TRUE(fs::is_regular_file(data / "checks.json"));

  // The ground truth itself as predictions: every object 100 %, totals adding up.
  const fs::path out = root / "eval.json";
  ASSERT_EQ(Shell(std::string(ETA_BINARY) + " eval --dataset '" + data.string() +
                  "' --oracle rectangles --by-object --json > '" + out.string() + "'"),
            0);
  const auto report = nlohmann::json::parse(ReadFile(out));
  ASSERT_TRUE(report.contains("by_object"));
  int total = 0;
  for (const auto& [name, score] : report["by_object"].items()) {
    EXPECT_TRUE(name == "cube_block" || name == "long_block") << name;
    EXPECT_EQ(score["correct"], score["total"]) << name;
    total += score["total"].get<int>();
  }
  EXPECT_EQ(total, report["total"].get<int>());

  // An index naming other samples is refused with the file's name, not silently miscounted.
  WriteFileAtomic(data / "samples.csv", "sample,scene,object,view,rectangles\npcd9999,0,x,0,1\n");
  const fs::path error = root / "error.log";
  EXPECT_NE(Shell(std::string(ETA_BINARY) + " eval --dataset '" + data.string() +
                  "' --oracle rectangles --by-object > /dev/null 2> '" + error.string() + "'"),
            0);
  EXPECT_NE(ReadFile(error).find("samples.csv"), std::string::npos) << ReadFile(error);
  EXPECT_NE(ReadFile(error).find("is not listed"), std::string::npos) << ReadFile(error);

  // No index at all: the error says which command writes one.
  fs::remove(data / "samples.csv");
  EXPECT_NE(Shell(std::string(ETA_BINARY) + " eval --dataset '" + data.string() +
                  "' --oracle rectangles --by-object > /dev/null 2> '" + error.string() + "'"),
            0);
  EXPECT_NE(ReadFile(error).find("eta dataset generate"), std::string::npos) << ReadFile(error);
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta
