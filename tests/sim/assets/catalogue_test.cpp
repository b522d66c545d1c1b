#include "sim/assets/catalogue.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/files.hpp"
#include "sim/assets/primitives.hpp"
#include "tests/sim/assets/test_util.hpp"

namespace eta::sim {
namespace {

using eta::sim::testing::ExpectError;
using eta::sim::testing::ScratchDir;
using nlohmann::json;

// A small valid catalogue with real mesh files, written into `dir`.
json WriteSmallCatalogue(const ScratchDir& dir) {
  WriteObj(dir / "block.obj",
           Translated(MakeBox(Eigen::Vector3f(0.02f, 0.02f, 0.02f)), Eigen::Vector3f(0, 0, 0.02f)));
  WriteObj(dir / "puck.obj", MakeCylinder(0.03f, 0.02f, 24));
  WriteObj(dir / "mug.obj", MakeCylinder(0.04f, 0.09f, 24));
  json catalogue = {{"format_version", 1}, {"objects", json::array()}};
  const char* names[3] = {"block", "puck", "mug"};
  const char* categories[3] = {"box", "cylinder", "container"};
  for (int i = 0; i < 3; ++i) {
    catalogue["objects"].push_back({{"name", names[i]},
                                    {"category", categories[i]},
                                    {"set", i == 2 ? "target" : "source"},
                                    {"mesh", std::string(names[i]) + ".obj"},
                                    {"mass", 0.1 + i},
                                    {"friction", 0.6},
                                    {"scale", 1.0},
                                    {"colour", {0.5, 0.25, 1.0}}});
  }
  return catalogue;
}

void WriteJson(const std::filesystem::path& path, const json& value) {
  std::ofstream(path) << value.dump(2);
}

TEST(Catalogue, LoadsFindsAndFilters) {
  ScratchDir dir("cat");
  WriteJson(dir / "catalogue.json", WriteSmallCatalogue(dir));
  const ObjectCatalogue catalogue = ObjectCatalogue::Load(dir / "catalogue.json");
  ASSERT_EQ(catalogue.size(), 3u);
  const ObjectEntry& mug = catalogue.Find("mug");
  EXPECT_EQ(mug.category, "container");
  EXPECT_EQ(mug.set, ObjectSet::kTarget);
  EXPECT_DOUBLE_EQ(mug.mass, 2.1);
  EXPECT_EQ(mug.mesh_path, (dir / "mug.obj").lexically_normal());
  EXPECT_EQ(catalogue.InSet(ObjectSet::kSource).size(), 2u);
  EXPECT_EQ(catalogue.InSet(ObjectSet::kTarget).size(), 1u);
  EXPECT_EQ(catalogue.InCategory("cylinder").size(), 1u);
  EXPECT_EQ(catalogue.Names(), (std::vector<std::string>{"block", "puck", "mug"}));
  EXPECT_EQ(catalogue.TryFind("bowl"), nullptr);
  ExpectError(ErrorKind::kNotFound, [&] { catalogue.Find("mugg"); }, {"mugg", "close names: mug"});
}

TEST(Catalogue, ValidationSetLoadsAndRoundTrips) {
  ScratchDir dir("cat");
  json catalogue = WriteSmallCatalogue(dir);
  catalogue["objects"][1]["set"] = "validation";
  WriteJson(dir / "catalogue.json", catalogue);
  const ObjectCatalogue loaded = ObjectCatalogue::Load(dir / "catalogue.json");
  EXPECT_EQ(loaded.Find("puck").set, ObjectSet::kValidation);
  ASSERT_EQ(loaded.InSet(ObjectSet::kValidation).size(), 1u);
  EXPECT_EQ(loaded.InSet(ObjectSet::kSource).size(), 1u);
  loaded.Save(dir / "copy.json");
  EXPECT_EQ(ObjectCatalogue::Load(dir / "copy.json").Find("puck").set, ObjectSet::kValidation);
  // A catalogue written before the validation set existed (source and target only) still loads.
  WriteJson(dir / "old.json", WriteSmallCatalogue(dir));
  EXPECT_TRUE(ObjectCatalogue::Load(dir / "old.json").InSet(ObjectSet::kValidation).empty());
}

TEST(Catalogue, SaveThenLoadRoundTrips) {
  ScratchDir dir("cat");
  WriteJson(dir / "catalogue.json", WriteSmallCatalogue(dir));
  const ObjectCatalogue original = ObjectCatalogue::Load(dir / "catalogue.json");
  original.Save(dir / "copy.json");
  const ObjectCatalogue copy = ObjectCatalogue::Load(dir / "copy.json");
  ASSERT_EQ(copy.size(), original.size());
  for (size_t i = 0; i < copy.size(); ++i) {
    const ObjectEntry &a = original.entries()[i], &b = copy.entries()[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.category, b.category);
    EXPECT_EQ(a.set, b.set);
    EXPECT_EQ(a.mesh, b.mesh);
    EXPECT_EQ(a.mesh_path, b.mesh_path);
    EXPECT_DOUBLE_EQ(a.mass, b.mass);
    EXPECT_EQ(a.colour, b.colour);
  }
  // Saving is deterministic: the same catalogue gives the same bytes.
  copy.Save(dir / "copy2.json");
  EXPECT_EQ(ReadFile(dir / "copy.json"), ReadFile(dir / "copy2.json"));
}

TEST(Catalogue, EmptyNewerAndMalformedCatalogues) {
  ScratchDir dir("cat");
  json catalogue = WriteSmallCatalogue(dir);
  const auto path = dir / "catalogue.json";

  json empty = catalogue;
  empty["objects"] = json::array();
  WriteJson(path, empty);
  ExpectError(ErrorKind::kInvalid, [&] { ObjectCatalogue::Load(path); },
              {"catalogue.json", "catalogue has no objects"});

  json newer = catalogue;
  newer["format_version"] = kCatalogueFormatVersion + 1;
  WriteJson(path, newer);
  ExpectError(ErrorKind::kUnsupported, [&] { ObjectCatalogue::Load(path); },
              {"catalogue.json", "newer"});

  json no_version = catalogue;
  no_version.erase("format_version");
  WriteJson(path, no_version);
  ExpectError(ErrorKind::kParse, [&] { ObjectCatalogue::Load(path); }, {"format_version"});

  std::ofstream(path) << "{\"format_version\": 1, \"objects\": [";
  ExpectError(ErrorKind::kParse, [&] { ObjectCatalogue::Load(path); },
              {"catalogue.json", "not valid JSON"});

  ExpectError(ErrorKind::kNotFound, [&] { ObjectCatalogue::Load(dir / "absent.json"); },
              {"absent.json"});
}

TEST(Catalogue, MissingOrMistypedFieldNamesTheObjectAndField) {
  ScratchDir dir("cat");
  const json catalogue = WriteSmallCatalogue(dir);
  const auto path = dir / "catalogue.json";
  for (const char* field :
       {"name", "category", "set", "mesh", "mass", "friction", "scale", "colour"}) {
    json broken = catalogue;
    broken["objects"][1].erase(field);
    WriteJson(path, broken);
    ExpectError(ErrorKind::kParse, [&] { ObjectCatalogue::Load(path); },
                {"catalogue.json", "objects[1]", std::string("missing field '") + field + "'"});
  }
  json mistyped = catalogue;
  mistyped["objects"][2]["mass"] = "heavy";
  WriteJson(path, mistyped);
  ExpectError(ErrorKind::kParse, [&] { ObjectCatalogue::Load(path); },
              {"objects[2] ('mug')", "'mass' must be a number"});
  mistyped = catalogue;
  mistyped["objects"][0]["colour"] = {0.1, 0.2};
  WriteJson(path, mistyped);
  ExpectError(ErrorKind::kParse, [&] { ObjectCatalogue::Load(path); }, {"objects[0]", "colour"});
}

TEST(Catalogue, OutOfRangeValuesAndDuplicates) {
  ScratchDir dir("cat");
  const json catalogue = WriteSmallCatalogue(dir);
  const auto path = dir / "catalogue.json";
  struct Case {
    const char* field;
    json value;
    const char* needle;
  };
  const Case cases[] = {{"mass", -1.0, "mass"},           {"friction", 20.0, "friction"},
                        {"scale", 0.0, "scale"},          {"colour", {0.5, 2.0, 0.1}, "colour"},
                        {"category", "gadget", "handle"}, {"set", "test", "source"},
                        {"name", "bad name!", "name"}};
  for (const Case& c : cases) {
    json broken = catalogue;
    broken["objects"][1][c.field] = c.value;
    WriteJson(path, broken);
    ExpectError(ErrorKind::kInvalid, [&] { ObjectCatalogue::Load(path); },
                {"objects[1]", c.needle});
  }
  json duplicate = catalogue;
  duplicate["objects"][2]["name"] = "block";
  WriteJson(path, duplicate);
  ExpectError(ErrorKind::kInvalid, [&] { ObjectCatalogue::Load(path); }, {"duplicate", "block"});
}

TEST(Catalogue, MissingMeshFileIsNotFound) {
  ScratchDir dir("cat");
  json catalogue = WriteSmallCatalogue(dir);
  catalogue["objects"][1]["mesh"] = "meshes/gone.obj";
  WriteJson(dir / "catalogue.json", catalogue);
  ExpectError(ErrorKind::kNotFound, [&] { ObjectCatalogue::Load(dir / "catalogue.json"); },
              {"objects[1] ('puck')", "gone.obj", "does not exist"});
}

TEST(Catalogue, FromMeshFolderReadsUserMeshesLikeYcb) {
  ScratchDir dir("cat");
  // YCB layout: <id>_<name>/google_16k/textured.obj, plus loose files.
  std::filesystem::create_directories(dir / "003_cracker_box/google_16k");
  WriteObj(
      dir / "003_cracker_box/google_16k/textured.obj",
      Translated(MakeBox(Eigen::Vector3f(0.08f, 0.03f, 0.105f)), Eigen::Vector3f(0, 0, 0.105f)));
  WriteObj(dir / "ring.obj", MakeTorus(0.03f, 0.01f, 32, 12));
  std::ofstream(dir / "notes.txt") << "not a mesh";
  MeshFolderDefaults defaults;
  defaults.category = "other";
  defaults.set = ObjectSet::kTarget;
  defaults.density = 500.0;
  const ObjectCatalogue catalogue = ObjectCatalogue::FromMeshFolder(dir.path(), defaults);
  ASSERT_EQ(catalogue.size(), 2u);
  const ObjectEntry& box = catalogue.Find("003_cracker_box");
  EXPECT_EQ(box.category, "other");
  EXPECT_NEAR(box.dimensions[0], 0.16, 1e-5);
  EXPECT_NEAR(box.dimensions[2], 0.21, 1e-5);
  EXPECT_EQ(box.triangles, 12u);
  EXPECT_NEAR(box.mass, 500.0 * 0.16 * 0.06 * 0.21, 1e-3);
  EXPECT_EQ(box.mesh, "003_cracker_box/google_16k/textured.obj");
  const ObjectEntry& ring = catalogue.Find("ring");
  EXPECT_GT(ring.mass, 0.0);
  EXPECT_NE(ring.colour, box.colour);
  // Saved next to the meshes, it loads back with the same resolved files.
  catalogue.Save(dir / "catalogue.json");
  const ObjectCatalogue loaded = ObjectCatalogue::Load(dir / "catalogue.json");
  EXPECT_EQ(loaded.Find("003_cracker_box").mesh_path, box.mesh_path);
  EXPECT_EQ(loaded.Find("ring").triangles, ring.triangles);
}

TEST(Catalogue, FromMeshFolderErrors) {
  ScratchDir dir("cat");
  ExpectError(ErrorKind::kNotFound, [&] { ObjectCatalogue::FromMeshFolder(dir / "absent"); },
              {"absent"});
  ExpectError(ErrorKind::kNotFound, [&] { ObjectCatalogue::FromMeshFolder(dir.path()); },
              {"no mesh files"});
  std::ofstream(dir / "broken.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
  ExpectError(ErrorKind::kParse, [&] { ObjectCatalogue::FromMeshFolder(dir.path()); },
              {"broken.obj"});
  MeshFolderDefaults bad;
  bad.category = "tools";
  ExpectError(ErrorKind::kInvalid, [&] { ObjectCatalogue::FromMeshFolder(dir.path(), bad); },
              {"tools"});
}

TEST(Catalogue, CategoryVocabularyIsFixed) {
  const std::vector<std::string> expected = {"handle", "round",     "box",       "cylinder",
                                             "ring",   "container", "elongated", "other"};
  EXPECT_EQ(ObjectCategories(), expected);
  EXPECT_TRUE(IsKnownCategory("handle"));
  EXPECT_FALSE(IsKnownCategory("Handle"));
  EXPECT_EQ(ParseObjectSet("source", "x"), ObjectSet::kSource);
  EXPECT_EQ(ToString(ObjectSet::kTarget), "target");
  for (ObjectSet set : {ObjectSet::kSource, ObjectSet::kTarget, ObjectSet::kValidation}) {
    EXPECT_EQ(ParseObjectSet(ToString(set), "x"), set);
  }
  EXPECT_EQ(ToString(ObjectSet::kValidation), "validation");
  ExpectError(ErrorKind::kInvalid, [] { ParseObjectSet("train", "where"); },
              {"where", "train", "validation"});
  ExpectError(ErrorKind::kInvalid, [] { ObjectCatalogue(std::vector<ObjectEntry>{}); },
              {"no objects"});
}

}  // namespace
}  // namespace eta::sim
