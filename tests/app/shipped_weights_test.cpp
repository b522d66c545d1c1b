// The shipped source-domain weights on scenes they never saw: the GG-CNN2 file gets the wide,
// oriented shapes that the GG-CNN file's 64 px receptive field cannot see across (a 110 x 65 mm
// plate, a 50 mm cube), as assets/models/README.md reports for the held-out split.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/files.hpp"
#include "engine/core/paths.hpp"
#include "tests/app/eta_command.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;

nlohmann::json Evaluate(const fs::path& data, const fs::path& weights, const fs::path& out) {
  const std::string command = std::string(ETA_BINARY) + " eval --dataset '" + data.string() +
                              "' --weights '" + weights.string() + "' --json > '" + out.string() +
                              "' 2>/dev/null";
  EXPECT_EQ(app_test::Shell(command), 0) << command;
  return nlohmann::json::parse(ReadFile(out));
}

TEST(ShippedWeights, Ggcnn2SourceWeightsGraspWideOrientedShapes) {
  const fs::path root = app_test::FreshTempFolder("eta_shipped_weights");
  const fs::path data = root / "data";
  // Seed 43: neither a training seed (21, 31) nor the held-out one (41).
  std::string log;
  ASSERT_TRUE(
      app_test::GenerateDataset("--count 8 --views-per-scene 2 --seed 43 "
                                "--objects flat_plate,cube_block,wedge,ellipsoid",
                                data, &log))
      << log;
  const auto ggcnn = Evaluate(data, DefaultModelPath("ggcnn_source.pt"), root / "ggcnn.json");
  const auto ggcnn2 = Evaluate(data, DefaultModelPath("ggcnn2_source.pt"), root / "ggcnn2.json");
  const int total = ggcnn2["total"].get<int>();
  ASSERT_GE(total, 10);
  EXPECT_EQ(ggcnn["total"].get<int>(), total);
  // Measured when the file was shipped: GG-CNN2 11 of 14, GG-CNN 5 of 14 (printed, not asserted:
  // a better GG-CNN file is welcome).
  std::printf("GG-CNN2 %d of %d, GG-CNN %d of %d\n", ggcnn2["correct"].get<int>(), total,
              ggcnn["correct"].get<int>(), total);
  EXPECT_GE(ggcnn2["correct"].get<int>(), (7 * total + 9) / 10);
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta
