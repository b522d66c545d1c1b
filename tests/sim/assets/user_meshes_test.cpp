// Meshes as researchers have them (YCB exports by trimesh, mm STL, textured OBJ + MTL + PNG): NaN
// or zero normals are repaired, a missing material is a warning, a texture is read, and a folder
// with one bad file still gives every other object.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/core/files.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/assets/mesh_io.hpp"
#include "sim/assets/primitives.hpp"
#include "tests/sim/assets/test_util.hpp"
#include "tests/sim/assets/user_mesh_files.hpp"

namespace eta::sim {
namespace {

using testing::ExpectError;
using testing::MaterialMtl;
using testing::ScratchDir;
using testing::SphereNormalLine;
using testing::SphereObj;
using testing::SphereObjOptions;
using testing::WriteTextFile;

size_t CountContaining(const std::vector<std::string>& lines, const std::string& needle) {
  size_t count = 0;
  for (const auto& line : lines) count += line.find(needle) != std::string::npos ? 1 : 0;
  return count;
}

// Vertex (ring i, column j) of SphereObj(o) as assimp returns it: unique v/vt/vn triples keep
// their order of first use, so look vertices up by position and texture coordinate instead.
const Eigen::Vector3f* NormalAt(const TriangleMesh& mesh, const Eigen::Vector3f& position,
                                const Eigen::Vector2f& uv) {
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if ((mesh.positions[v] - position).norm() < 1e-6f &&
        (mesh.texcoords.empty() || (mesh.texcoords[v] - uv).norm() < 1e-6f)) {
      return &mesh.normals[v];
    }
  }
  return nullptr;
}

TEST(UserMeshes, NanAndZeroNormalsAreRecomputedFromTheFacesWithOneWarning) {
  ScratchDir dir("user");
  SphereObjOptions o;
  o.nan_normals = {102, 103};  // ring 4, columns 2 and 3 (trimesh writes `vn nan nan nan`)
  o.zero_normals = {130};
  const auto path = dir / "025_mug.obj";
  WriteTextFile(path, SphereObj(o));
  const MeshFileLoad load = LoadMeshFile(path);
  EXPECT_EQ(load.replaced_normals, 3u);
  ASSERT_EQ(load.warnings.size(), 1u);
  const std::string& warning = load.warnings[0];
  EXPECT_NE(warning.find(path.string()), std::string::npos) << warning;
  EXPECT_NE(warning.find("3 vertex normals are non-finite or zero (from 3 `vn` lines"),
            std::string::npos)
      << warning;
  EXPECT_NE(warning.find("the first on line " + std::to_string(SphereNormalLine(o, 102))),
            std::string::npos)
      << warning;

  ASSERT_EQ(load.parts.size(), 1u);
  const TriangleMesh& mesh = load.parts[0].mesh;
  for (const auto& n : mesh.normals) EXPECT_TRUE(IsUsableNormal(n));
  // Collision shapes are built from positions and triangles: the same as the clean file's.
  WriteTextFile(dir / "clean.obj", SphereObj({}));
  const TriangleMesh clean = LoadMesh(dir / "clean.obj");
  EXPECT_EQ(mesh.positions, clean.positions);
  EXPECT_EQ(mesh.indices, clean.indices);
  // Replaced normals point outwards like the sphere's (the faces are a fine sphere); the file's
  // other normals are kept as written.
  const double pi = 3.14159265358979323846;
  for (int number : {102, 103, 130, 50, 201}) {
    const int i = number / (o.segments + 1), j = number % (o.segments + 1);
    const double polar = pi * i / o.rings, azimuth = 2 * pi * j / o.segments;
    const Eigen::Vector3f radial(static_cast<float>(std::sin(polar) * std::cos(azimuth)),
                                 static_cast<float>(std::sin(polar) * std::sin(azimuth)),
                                 static_cast<float>(std::cos(polar)));
    const Eigen::Vector3f* n = NormalAt(mesh, Eigen::Vector3f(0, 0, 0.04f) + 0.04f * radial,
                                        Eigen::Vector2f(static_cast<float>(j) / o.segments,
                                                        1.0f - static_cast<float>(i) / o.rings));
    ASSERT_NE(n, nullptr) << number;
    const bool replaced = number == 102 || number == 103 || number == 130;
    EXPECT_GT(n->normalized().dot(radial), replaced ? 0.995f : 0.999999f) << number;
  }
}

TEST(UserMeshes, AllNormalsUnusableLoadsLikeAFileWithoutNormals) {
  ScratchDir dir("user");
  SphereObjOptions broken;
  for (int v = 0; v < (broken.rings + 1) * (broken.segments + 1); ++v) broken.nan_normals.insert(v);
  SphereObjOptions stripped;
  stripped.normals = false;
  WriteTextFile(dir / "nan.obj", SphereObj(broken));
  WriteTextFile(dir / "stripped.obj", SphereObj(stripped));
  const TriangleMesh a = LoadMesh(dir / "nan.obj");
  const TriangleMesh b = LoadMesh(dir / "stripped.obj");
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.indices, b.indices);
}

TEST(UserMeshes, RecomputeNormalsGivesFlatFacesTheirFaceNormalAndKeepsTheRest) {
  TriangleMesh box = MakeBox(Eigen::Vector3f(0.02f, 0.03f, 0.04f));
  const TriangleMesh original = box;
  std::vector<bool> replace(box.positions.size(), false);
  for (size_t v : {0u, 5u, 13u, 22u}) {
    replace[v] = true;
    box.normals[v] = Eigen::Vector3f::Constant(std::nanf(""));
  }
  RecomputeNormals(box, replace);
  for (size_t v = 0; v < box.positions.size(); ++v) {
    EXPECT_TRUE((box.normals[v] - original.normals[v]).norm() < 1e-6f) << v;  // 90-degree edges
  }
  ExpectError(ErrorKind::kInvalid, [&] { RecomputeNormals(box, {true}); }, {"one flag per vertex"});
}

TEST(UserMeshes, MissingMaterialLibraryIsAWarningAndTheMeshIsUntextured) {
  ScratchDir dir("user");
  SphereObjOptions o;
  o.mtllib = "material.mtl";  // named, not shipped
  WriteTextFile(dir / "textured.obj", SphereObj(o));
  const MeshFileLoad load = LoadMeshFile(dir / "textured.obj");
  ASSERT_EQ(load.warnings.size(), 1u);
  EXPECT_NE(load.warnings[0].find("line 2: material library 'material.mtl' does not exist"),
            std::string::npos)
      << load.warnings[0];
  EXPECT_TRUE(load.texture.empty());
  EXPECT_FALSE(load.parts.at(0).mesh.textured());
}

TEST(UserMeshes, MtlDiffuseTextureIsReadWithTheTextureCoordinates) {
  ScratchDir dir("user");
  SphereObjOptions o;
  o.mtllib = "material.mtl";
  const auto folder = dir / "013_apple" / "google_16k";
  WriteTextFile(folder / "textured.obj", SphereObj(o));
  WriteTextFile(folder / "material.mtl", MaterialMtl("texture_map.png"));
  cv::Mat bgr(8, 16, CV_8UC3, cv::Scalar(0, 0, 255));  // red, top half
  bgr.rowRange(4, 8).setTo(cv::Scalar(255, 0, 0));     // blue, bottom half
  ASSERT_TRUE(cv::imwrite((folder / "texture_map.png").string(), bgr));

  const MeshFileLoad load = LoadMeshFile(folder / "textured.obj");
  EXPECT_TRUE(load.warnings.empty()) << load.warnings.front();
  EXPECT_EQ(load.texture, (folder / "texture_map.png").lexically_normal());
  const TriangleMesh mesh = LoadMesh(folder / "textured.obj");
  ASSERT_TRUE(mesh.textured());
  EXPECT_EQ(mesh.texture->width, 16);
  EXPECT_EQ(mesh.texture->height, 8);
  EXPECT_EQ(mesh.texcoords.size(), mesh.positions.size());
  const uint8_t* top_left = mesh.texture->rgb.data();
  EXPECT_EQ(top_left[0], 255);  // RGB order, row 0 = the image's top
  EXPECT_EQ(top_left[2], 0);
  const uint8_t* bottom_left = mesh.texture->rgb.data() + 7 * 16 * 3;
  EXPECT_EQ(bottom_left[2], 255);
  // The north pole row has v = 1 (the image's top), as written.
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if (mesh.positions[v].z() > 0.0799f) {
      EXPECT_FLOAT_EQ(mesh.texcoords[v].y(), 1.0f);
    }
  }

  // Listing a folder looks for the texture without decoding it.
  MeshLoadOptions no_pixels;
  no_pixels.decode_textures = false;
  const MeshFileLoad listed = LoadMeshFile(folder / "textured.obj", no_pixels);
  EXPECT_EQ(listed.texture, load.texture);
  EXPECT_FALSE(listed.parts.at(0).mesh.textured());
}

TEST(UserMeshes, MissingOrCorruptTextureIsAWarning) {
  ScratchDir dir("user");
  SphereObjOptions o;
  o.mtllib = "material.mtl";
  WriteTextFile(dir / "a.obj", SphereObj(o));
  WriteTextFile(dir / "material.mtl", MaterialMtl("gone.png"));
  MeshFileLoad load = LoadMeshFile(dir / "a.obj");
  ASSERT_EQ(load.warnings.size(), 1u);
  EXPECT_NE(load.warnings[0].find("texture 'gone.png' does not exist"), std::string::npos)
      << load.warnings[0];
  EXPECT_FALSE(load.parts.at(0).mesh.textured());

  WriteTextFile(dir / "material.mtl", MaterialMtl("cut.png"));
  cv::Mat image(32, 32, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<uchar> png;
  cv::imencode(".png", image, png);
  WriteTextFile(dir / "cut.png", std::string(png.begin(), png.begin() + png.size() / 2));
  load = LoadMeshFile(dir / "a.obj");
  ASSERT_EQ(load.warnings.size(), 1u);
  EXPECT_NE(load.warnings[0].find("cut.png"), std::string::npos) << load.warnings[0];
  EXPECT_NE(load.warnings[0].find("cannot decode"), std::string::npos) << load.warnings[0];
  EXPECT_FALSE(load.parts.at(0).mesh.textured());
}

TEST(UserMeshes, MeshOperationsKeepOrDropTheTextureConsistently) {
  auto texture = std::make_shared<MeshTexture>();
  texture->width = texture->height = 1;
  texture->rgb = {1, 2, 3};
  TriangleMesh textured = MakeBox(Eigen::Vector3f::Constant(0.01f));
  textured.texture = texture;
  textured.texcoords.assign(textured.positions.size(), Eigen::Vector2f(0.5f, 0.5f));
  textured.texcoords[0] = Eigen::Vector2f(0.0f, 1.0f);
  EXPECT_NO_THROW(textured.Validate("textured"));

  TriangleMesh merged;
  AppendMesh(merged, textured);
  AppendMesh(merged, textured);  // the same image: kept
  EXPECT_EQ(merged.texture, texture);
  EXPECT_EQ(merged.texcoords.size(), merged.positions.size());
  AppendMesh(merged, MakeBox(Eigen::Vector3f::Constant(0.01f)));  // an untextured part: dropped
  EXPECT_FALSE(merged.textured());
  EXPECT_TRUE(merged.texcoords.empty());
  EXPECT_NO_THROW(merged.Validate("merged"));

  const TriangleMesh creased = WithCreaseNormals(textured);
  ASSERT_TRUE(creased.textured());
  EXPECT_EQ(creased.texcoords.size(), creased.positions.size());
  EXPECT_EQ(creased.positions.size(), textured.positions.size());  // the odd (u, v) is not welded

  TriangleMesh bad = textured;
  bad.texcoords.pop_back();
  ExpectError(ErrorKind::kInvalid, [&] { bad.Validate("bad"); }, {"texture coordinate count"});
  bad.texture.reset();
  ExpectError(ErrorKind::kInvalid, [&] { bad.Validate("bad"); }, {"without a texture"});
}

TEST(UserMeshes, FolderSkipsAFileThatCannotBeParsedAndAskingForItGivesItsError) {
  ScratchDir dir("user");
  WriteTextFile(dir / "011_banana.obj", SphereObj({}));
  SphereObjOptions mug;
  mug.nan_normals = {100, 101};
  mug.mtllib = "material.mtl";
  WriteTextFile(dir / "025_mug.obj", SphereObj(mug));
  const std::string full = SphereObj({});
  const size_t cut = full.find("\nf ", full.size() / 2) + 6;  // in the middle of a face
  WriteTextFile(dir / "030_fork.obj", full.substr(0, cut));
  const MeshFolderScan scan = ScanMeshFolder(dir.path());
  ASSERT_EQ(scan.loaded.size(), 2u);
  EXPECT_EQ(scan.loaded[0].entry.name, "011_banana");
  EXPECT_EQ(scan.loaded[1].entry.name, "025_mug");
  ASSERT_EQ(scan.skipped.size(), 1u);
  EXPECT_EQ(scan.skipped[0].object, "030_fork");
  EXPECT_EQ(scan.skipped[0].kind, ErrorKind::kParse);
  EXPECT_NE(scan.skipped[0].message.find("030_fork.obj: line "), std::string::npos)
      << scan.skipped[0].message;
  EXPECT_EQ(CountContaining(scan.warnings, "025_mug.obj"), 2u);  // normals + material, once each
  EXPECT_EQ(CountContaining(scan.warnings, "non-finite or zero"), 1u);

  const ObjectCatalogue catalogue = ObjectCatalogue::FromMeshFolder(scan);
  EXPECT_EQ(catalogue.size(), 2u);
  EXPECT_EQ(catalogue.Find("011_banana").triangles, 720u);
  ExpectError(ErrorKind::kParse, [&] { catalogue.Find("030_fork"); }, {"030_fork.obj: line "});
  ExpectError(ErrorKind::kNotFound, [&] { catalogue.Find("spoon"); },
              {"no object named 'spoon'", "1 mesh files of the folder could not be loaded"});

  // Nothing loads: the files' errors, all of them.
  ScratchDir bad("user_bad");
  WriteTextFile(bad / "a.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  WriteTextFile(bad / "b.stl", "");
  ExpectError(ErrorKind::kParse, [&] { ObjectCatalogue::FromMeshFolder(bad.path()); },
              {"none of the 2 mesh files could be loaded", "a.obj: line 3", "b.stl"});
}

TEST(UserMeshes, MillimetreStlGetsAUnitsWarningAndLoadsInMetresWithItsScale) {
  ScratchDir dir("user");
  WriteTextFile(dir / "bracket.stl", testing::BoxStl(60, 40, 25));  // millimetres
  const MeshFolderScan as_metres = ScanMeshFolder(dir.path());
  ASSERT_EQ(as_metres.warnings.size(), 1u);
  EXPECT_NE(as_metres.warnings[0].find("bracket.stl: bounding box 60 x 40 x 25 m"),
            std::string::npos)
      << as_metres.warnings[0];
  EXPECT_NE(as_metres.warnings[0].find("if the file is in millimetres, pass --mesh-scale 0.001"),
            std::string::npos)
      << as_metres.warnings[0];

  MeshFolderDefaults millimetres;
  millimetres.scale = 0.001;
  const MeshFolderScan scan = ScanMeshFolder(dir.path(), millimetres);
  EXPECT_TRUE(scan.warnings.empty()) << scan.warnings.front();
  const ObjectEntry& entry = scan.loaded.at(0).entry;
  EXPECT_NEAR(entry.dimensions[0], 0.060, 1e-6);
  EXPECT_NEAR(entry.dimensions[2], 0.025, 1e-6);
  EXPECT_EQ(entry.scale, 0.001);

  WriteTextFile(dir / "bracket.stl", testing::BoxStl(0.002, 0.001, 0.001));  // 2 mm
  const MeshFolderScan tiny = ScanMeshFolder(dir.path());
  ASSERT_EQ(tiny.warnings.size(), 1u);
  EXPECT_NE(tiny.warnings[0].find("smaller than 5 mm"), std::string::npos) << tiny.warnings[0];
  EXPECT_NE(tiny.warnings[0].find("--mesh-scale 100"), std::string::npos) << tiny.warnings[0];
}

}  // namespace
}  // namespace eta::sim
