// The Cornell-layout dataset generator: physics-checked labels (at most max_kept per sample) and
// the dense geometric labels used for pretraining (more rectangles, the same scenes, seeded).
#include "sim/truth/dataset_generator.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/dataset/rectangles.hpp"
#include "sim/gl/context.hpp"

namespace eta::sim {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

DatasetSettings SmallSet() {
  DatasetSettings settings;
  settings.count = 3;
  settings.views_per_scene = 2;
  settings.seed = 4;
  settings.objects = {"cube_block", "long_block"};
  return settings;
}

TEST(DatasetGenerator, GeometricLabelsAreDenserThanCheckedOnesAndSeeded) {
  auto context = CreateHeadlessContext();
  const auto catalogue = ObjectCatalogue::Load(DefaultCataloguePath());
  MeshLibrary meshes;
  const fs::path root = fs::path(::testing::TempDir()) / "eta_dataset_generator";
  fs::remove_all(root);

  DatasetSettings checked = SmallSet();
  const DatasetReport checked_report =
      GenerateDataset(catalogue, meshes, checked, root / "checked");
  ASSERT_GT(checked_report.written, 0);
  for (int i = 0; i < checked_report.written; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "pcd%04d", i);
    EXPECT_TRUE(fs::exists(root / "checked" / (std::string(stem) + "d.tiff")));
    EXPECT_TRUE(fs::exists(root / "checked" / (std::string(stem) + "r.png")));
    const auto rectangles =
        ReadCornellRectangles(root / "checked" / (std::string(stem) + "cpos.txt"));
    EXPECT_GE(rectangles.size(), 1u);
    EXPECT_LE(rectangles.size(), static_cast<size_t>(checked.max_kept));
  }
  // samples.csv names the scene, object and view of every sample, in order.
  std::istringstream index(ReadAll(root / "checked" / "samples.csv"));
  std::string line;
  std::getline(index, line);
  EXPECT_EQ(line, "sample,scene,object,view,rectangles");
  int rows = 0;
  while (std::getline(index, line)) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "pcd%04d,", rows);
    EXPECT_EQ(line.rfind(stem, 0), 0u) << line;
    EXPECT_TRUE(line.find(",cube_block,") != std::string::npos ||
                line.find(",long_block,") != std::string::npos)
        << line;
    ++rows;
  }
  EXPECT_EQ(rows, checked_report.written);
  // The physics checks are tallied per object: every kept grasp is one that held.
  int held = 0;
  for (const auto& [name, tally] : checked_report.checks) {
    EXPECT_TRUE(name == "cube_block" || name == "long_block") << name;
    EXPECT_LE(tally.held, tally.checked);
    held += tally.held;
  }
  EXPECT_GT(held, 0);

  DatasetSettings geometric = SmallSet();
  geometric.geometric_labels = 40;
  const DatasetReport geometric_report =
      GenerateDataset(catalogue, meshes, geometric, root / "geometric");
  ASSERT_GT(geometric_report.written, 0);
  std::printf("rectangles per sample: %.1f checked, %.1f geometric\n",
              checked_report.mean_rectangles, geometric_report.mean_rectangles);
  EXPECT_GT(geometric_report.mean_rectangles, 2.0 * checked_report.mean_rectangles)
      << checked_report.mean_rectangles << " checked vs " << geometric_report.mean_rectangles;
  for (int i = 0; i < geometric_report.written; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "pcd%04d", i);
    EXPECT_LE(ReadCornellRectangles(root / "geometric" / (std::string(stem) + "cpos.txt")).size(),
              40u);
  }

  // Same settings, same files.
  const DatasetReport again = GenerateDataset(catalogue, meshes, geometric, root / "again");
  ASSERT_EQ(again.written, geometric_report.written);
  for (int i = 0; i < again.written; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "pcd%04dcpos.txt", i);
    EXPECT_EQ(ReadAll(root / "again" / stem), ReadAll(root / "geometric" / stem)) << stem;
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta::sim
