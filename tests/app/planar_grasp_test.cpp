// Planar grasp execution (docs/method.md §1) through `eta run` on a folder of the user's own
// meshes, as a researcher would try it: a thin bar lying flat, a flat plate and a small box, in
// millimetres. Every decided grasp whose rectangle is correct must lift its object, and the same
// seed must give the same outcomes.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/app/eta_command.hpp"
#include "tests/app/eta_output.hpp"
#include "tests/sim/assets/user_mesh_files.hpp"
#include "tests/support/golden.hpp"

namespace eta::app_test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json LastJsonLine(const std::string& out) {
  std::istringstream lines(out);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.front() == '{') last = line;
  }
  return json::parse(last);
}

TEST(PlanarGrasp, CorrectRectanglesOnUserMeshesLiftTheirObject) {
  const std::string weights = eta::testing::TestGgcnnWeights();
  if (weights.empty()) GTEST_SKIP() << "no GG-CNN weights (assets/models or ETA_SHARED_DIR)";
  const fs::path root = FreshTempFolder("eta_planar_grasp");
  const fs::path folder = root / "meshes";
  sim::testing::WriteTextFile(folder / "thin_bar.stl", sim::testing::BoxStl(180, 20, 5));
  sim::testing::WriteTextFile(folder / "flat_plate.stl", sim::testing::BoxStl(140, 35, 8));
  sim::testing::WriteTextFile(folder / "small_box.stl", sim::testing::BoxStl(45, 30, 30));
  const std::string command = "run --mesh-folder '" + folder.string() +
                              "' --mesh-scale 0.001 --objects thin_bar,flat_plate,small_box "
                              "--seed 0 --no-knowledge --no-adapt --json --weights '" +
                              weights + "'";
  const EtaOutput first = RunEtaCapturing(command, root);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const json summary = LastJsonLine(first.out);
  int correct = 0;
  for (const auto& o : summary.at("per_object")) {
    const std::string object = o.at("object");
    const std::string result = o.at("episode").at("grasp_result");
    std::printf("%s: decided %d, rectangle %s, %s\n", object.c_str(),
                o.at("decided_grasp").get<bool>(),
                o.at("rect_correct").get<bool>() ? "correct" : "wrong", result.c_str());
    if (!o.at("rect_correct").get<bool>()) continue;
    ++correct;
    EXPECT_EQ(result, "lifted") << object << ": " << o.at("episode").at("outcome");
  }
  // At seed 0 the bar and the box decide with correct rectangles: the check above is not vacuous.
  EXPECT_GE(correct, 2);
  // The same seed, the same outcomes.
  const EtaOutput second = RunEtaCapturing(command, root);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  const json again = LastJsonLine(second.out);
  ASSERT_EQ(again.at("per_object").size(), summary.at("per_object").size());
  for (size_t i = 0; i < again.at("per_object").size(); ++i) {
    const auto& a = summary.at("per_object")[i];
    const auto& b = again.at("per_object")[i];
    EXPECT_EQ(a.at("episode").at("grasp_result"), b.at("episode").at("grasp_result"));
    EXPECT_EQ(a.at("rect_correct"), b.at("rect_correct"));
    EXPECT_EQ(a.at("episode").at("grasp_score"), b.at("episode").at("grasp_score"));
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta::app_test
