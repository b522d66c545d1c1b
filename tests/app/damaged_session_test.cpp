// Damaged recordings are data too: a session recorded by `eta explore` (on a user mesh), one
// steps/NNNN/step.json truncated afterwards; `eta session info` names the step and the reason,
// `eta session export-cornell` exports every intact step and fails only when nothing is left.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "engine/core/files.hpp"
#include "tests/app/eta_output.hpp"
#include "tests/sim/assets/user_mesh_files.hpp"

namespace eta::app_test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void Truncate(const fs::path& file) {
  const std::string text = ReadFile(file);
  sim::testing::WriteTextFile(file, text.substr(0, text.size() / 2));
}

TEST(DamagedSession, ExportSkipsTheDamagedStepAndInfoNamesIt) {
  const fs::path root = FreshTempFolder("eta_damaged_session");
  sim::testing::WriteTextFile(root / "meshes" / "025_mug.obj", sim::testing::SphereObj({}));
  const fs::path session = root / "session";
  // epsilon out of reach: the run visits all 12 viewpoints, one step each.
  const EtaOutput explore =
      RunEtaCapturing("explore --mesh-folder '" + (root / "meshes").string() +
                          "' --object 025_mug --epsilon 1000 --no-execute --json --session '" +
                          session.string() + "'",
                      root);
  ASSERT_EQ(explore.exit_code, 0) << explore.out << explore.err;
  ASSERT_TRUE(fs::is_regular_file(session / "steps" / "0011" / "step.json"));
  const fs::path damaged = session / "steps" / "0003" / "step.json";
  Truncate(damaged);

  const EtaOutput info = RunEtaCapturing("session info '" + session.string() + "'", root);
  ASSERT_EQ(info.exit_code, 0) << info.out << info.err;
  EXPECT_EQ(CountLines(info.out, {"damaged", "1 step cannot be read"}), 1u) << info.out;
  EXPECT_EQ(CountLines(info.out, {"step 3: ", damaged.string(), "not valid JSON"}), 1u) << info.out;
  const EtaOutput info_json =
      RunEtaCapturing("session info --json '" + session.string() + "'", root);
  const json summary = json::parse(info_json.out);
  ASSERT_EQ(summary.at("damaged").size(), 1u);
  EXPECT_EQ(summary.at("damaged").at(0).at("step"), 3);
  EXPECT_EQ(summary.at("damaged").at(0).at("kind"), "parse error");

  const fs::path out = root / "cornell";
  const EtaOutput exported = RunEtaCapturing(
      "session export-cornell '" + session.string() + "' --out '" + out.string() + "'", root);
  ASSERT_EQ(exported.exit_code, 0) << exported.out << exported.err;
  EXPECT_EQ(CountLines(exported.err, {"warning: skipped damaged step 3: ", damaged.string()}), 1u)
      << exported.err;
  EXPECT_EQ(CountLines(exported.out, {"exported 11 samples"}), 1u) << exported.out;
  EXPECT_EQ(CountLines(exported.out, {"1 damaged step skipped"}), 1u) << exported.out;
  for (int step = 0; step < 12; ++step) {
    char name[32];
    std::snprintf(name, sizeof(name), "pcd%04dr.png", step);
    EXPECT_EQ(fs::is_regular_file(out / "00" / name), step != 3) << name;
  }
  const json provenance = json::parse(ReadFile(out / "eta_export.json"));
  EXPECT_EQ(provenance.at("samples").size(), 11u);
  EXPECT_EQ(provenance.at("damaged_steps").at(0).at("step"), 3);

  // Every step damaged: nothing to export, a non-zero exit naming the files.
  for (const auto& item : fs::directory_iterator(session / "steps")) {
    if (item.path().filename() != "0003") Truncate(item.path() / "step.json");
  }
  const EtaOutput nothing = RunEtaCapturing(
      "session export-cornell '" + session.string() + "' --out '" + (root / "none").string() + "'",
      root);
  EXPECT_EQ(nothing.exit_code, 1) << nothing.out << nothing.err;
  EXPECT_EQ(CountLines(nothing.err, {"nothing exported", "step 0: ", "step 11: ", "[parse error]"}),
            1u)
      << nothing.err;
  EXPECT_FALSE(fs::exists(root / "none" / "eta_export.json"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta::app_test
