// Issue 20 through the `eta` executable, as a researcher runs it on a folder of meshes as they
// have them: a YCB-style textured.obj with its MTL and PNG, an export with `vn nan nan nan` lines
// and a material library that was not shipped, a truncated neighbour and a CAD part in mm.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/files.hpp"
#include "tests/app/eta_output.hpp"
#include "tests/sim/assets/user_mesh_files.hpp"

namespace eta::app_test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using sim::testing::SphereObj;
using sim::testing::SphereObjOptions;
using sim::testing::WriteTextFile;

class UserMeshFolder : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = FreshTempFolder("eta_user_meshes");
    folder_ = root_ / "ycb";
    // YCB layout, textured: the texture is pure red, nothing like any catalogue colour.
    SphereObjOptions banana;
    banana.mtllib = "material.mtl";
    const fs::path banana_dir = folder_ / "011_banana" / "google_16k";
    WriteTextFile(banana_dir / "textured.obj", SphereObj(banana));
    WriteTextFile(banana_dir / "material.mtl", sim::testing::MaterialMtl("texture_map.png"));
    cv::imwrite((banana_dir / "texture_map.png").string(),
                cv::Mat(64, 64, CV_8UC3, cv::Scalar(10, 10, 230)));  // BGR
    // The mug as redistributed: two `vn nan nan nan` lines, material.mtl named but not shipped.
    SphereObjOptions mug;
    mug.mtllib = "material.mtl";
    mug.nan_normals = {102, 103};
    WriteTextFile(folder_ / "025_mug.obj", SphereObj(mug));
    mug_normal_line_ = sim::testing::SphereNormalLine(mug, 102);
    // An unrelated file cut off in the middle of a face.
    const std::string whole = SphereObj({});
    WriteTextFile(folder_ / "scan_cut.obj",
                  whole.substr(0, whole.find("\nf ", whole.size() / 2) + 6));
    // A CAD part in millimetres.
    WriteTextFile(folder_ / "bracket.stl", sim::testing::BoxStl(60, 40, 25));
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static std::string Folder() { return "--mesh-folder '" + folder_.string() + "'"; }

  static fs::path root_, folder_;
  static size_t mug_normal_line_;
};
fs::path UserMeshFolder::root_, UserMeshFolder::folder_;
size_t UserMeshFolder::mug_normal_line_ = 0;

TEST_F(UserMeshFolder, AssetsListShowsWhatLoadedAndWhatWasSkipped) {
  const EtaOutput run = RunEtaCapturing("assets list " + Folder() + " --json", root_);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const json listing = json::parse(run.out);
  std::vector<std::string> names;
  for (const auto& row : listing.at("loaded")) names.push_back(row.at("name"));
  EXPECT_EQ(names, (std::vector<std::string>{"011_banana", "025_mug", "bracket"}));
  const json& banana = listing.at("loaded").at(0);
  EXPECT_EQ(banana.at("triangles"), 720);
  EXPECT_NEAR(banana.at("dimensions_m").at(2).get<double>(), 0.08, 1e-6);
  EXPECT_EQ(banana.at("texture"), "011_banana/google_16k/texture_map.png");
  EXPECT_EQ(listing.at("loaded").at(1).at("texture"), "");
  ASSERT_EQ(listing.at("skipped").size(), 1u);
  const json& skipped = listing.at("skipped").at(0);
  EXPECT_EQ(skipped.at("file"), "scan_cut.obj");
  EXPECT_EQ(skipped.at("kind"), "parse error");
  EXPECT_EQ(skipped.at("reason").get<std::string>().rfind("line ", 0), 0u) << skipped;

  // Warnings on stderr, one line each, naming the file.
  const std::string mug = (folder_ / "025_mug.obj").string();
  EXPECT_EQ(CountLines(run.err, {"warning: ", mug}), 2u) << run.err;
  EXPECT_EQ(CountLines(run.err, {mug, "2 vertex normals are non-finite or zero",
                                 "the first on line " + std::to_string(mug_normal_line_)}),
            1u)
      << run.err;
  EXPECT_EQ(CountLines(run.err, {mug, "material library 'material.mtl' does not exist"}), 1u)
      << run.err;
  EXPECT_EQ(CountLines(run.err, {"bracket.stl", "larger than 1 m", "--mesh-scale 0.001"}), 1u)
      << run.err;
  EXPECT_EQ(SplitLines(run.err).size(), 3u) << run.err;

  // In the text form, the millimetre part in metres with its scale.
  const EtaOutput scaled =
      RunEtaCapturing("assets list " + Folder() + " --mesh-scale 0.001", root_);
  ASSERT_EQ(scaled.exit_code, 0) << scaled.out << scaled.err;
  EXPECT_EQ(CountLines(scaled.out, {"bracket", "12", "0.060 x 0.040 x 0.025", "bracket.stl"}), 1u)
      << scaled.out;
  EXPECT_EQ(CountLines(scaled.out, {"scan_cut.obj: line "}), 1u) << scaled.out;
  EXPECT_EQ(CountLines(scaled.err, {"bracket.stl"}), 0u) << scaled.err;
}

TEST_F(UserMeshFolder, EveryIntactObjectLoadsAndTheBrokenOneFailsWithItsParseError) {
  for (const auto& [object, scale] : {std::pair{"025_mug", "1"}, std::pair{"bracket", "0.001"}}) {
    const fs::path mask = root_ / (std::string(object) + "_mask.png");
    const EtaOutput run =
        RunEtaCapturing("screenshot " + Folder() + " --mesh-scale " + scale + " --object " +
                            object + " --what mask --out '" + mask.string() + "'",
                        root_);
    ASSERT_EQ(run.exit_code, 0) << object << "\n" << run.out << run.err;
    EXPECT_GT(cv::countNonZero(cv::imread(mask.string(), cv::IMREAD_GRAYSCALE)), 200) << object;
    EXPECT_EQ(CountLines(run.err, {"warning: skipped ", "scan_cut.obj: line "}), 1u) << run.err;
  }
  const EtaOutput broken = RunEtaCapturing(
      "screenshot " + Folder() + " --object scan_cut --out '" + (root_ / "cut.png").string() + "'",
      root_);
  EXPECT_EQ(broken.exit_code, 1) << broken.out << broken.err;
  EXPECT_EQ(CountLines(broken.err, {"eta screenshot: ", "scan_cut.obj: line ", "[parse error]"}),
            1u)
      << broken.err;
}

TEST_F(UserMeshFolder, MtlTextureIsUsedForTheRgbAndAMissingOneGivesTheCatalogueColour) {
  auto object_colour = [&](const std::string& tag) {
    const fs::path rgb = root_ / (tag + "_rgb.png"), mask = root_ / (tag + "_mask.png");
    for (const auto& [what, file] : {std::pair{"rgb", rgb}, std::pair{"mask", mask}}) {
      const EtaOutput run = RunEtaCapturing("screenshot " + Folder() +
                                                " --object 011_banana --domain source --what " +
                                                what + " --out '" + file.string() + "'",
                                            root_);
      EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
    }
    const cv::Mat image = cv::imread(rgb.string()), object = cv::imread(mask.string(), 0) > 0;
    EXPECT_GT(cv::countNonZero(object), 500);
    return cv::mean(image, object);  // BGR
  };
  const cv::Scalar textured = object_colour("textured");
  EXPECT_GT(textured[2], 120.0);  // red, as the texture
  EXPECT_LT(textured[1], 40.0);
  EXPECT_LT(textured[0], 40.0);

  const fs::path texture = folder_ / "011_banana" / "google_16k" / "texture_map.png";
  fs::rename(texture, root_ / "texture_map.png");
  const EtaOutput listed = RunEtaCapturing("assets list " + Folder(), root_);
  EXPECT_EQ(CountLines(listed.err, {"textured.obj", "texture 'texture_map.png' does not exist",
                                    "catalogue colour"}),
            1u)
      << listed.err;
  const cv::Scalar plain = object_colour("untextured");
  fs::rename(root_ / "texture_map.png", texture);
  EXPECT_LT(plain[2] - plain[1], 100.0) << "not the texture's red any more";
  EXPECT_GT(cv::norm(textured - plain), 60.0);
}

TEST_F(UserMeshFolder, MeshScaleIsCheckedAndBelongsToMeshFolders) {
  for (const std::string bad : {"0", "-1", "abc", "inf"}) {
    const EtaOutput run =
        RunEtaCapturing("assets list " + Folder() + " --mesh-scale " + bad, root_);
    EXPECT_EQ(run.exit_code, 1) << bad;
    EXPECT_EQ(CountLines(run.err, {"--mesh-scale", "metres per mesh unit", "'" + bad + "'"}), 1u)
        << run.err;
  }
  const EtaOutput without = RunEtaCapturing(
      "screenshot --mesh-scale 0.001 --out '" + (root_ / "x.png").string() + "'", root_);
  EXPECT_EQ(without.exit_code, 1);
  EXPECT_EQ(CountLines(without.err, {"--mesh-scale", "applies to --mesh-folder"}), 1u)
      << without.err;
}

}  // namespace
}  // namespace eta::app_test
