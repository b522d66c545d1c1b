#include "sim/assets/procedural_objects.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "engine/core/files.hpp"
#include "tests/sim/assets/test_util.hpp"

namespace eta::sim {
namespace {

namespace fs = std::filesystem;
using eta::sim::testing::IsClosedOutwardShell;
using eta::sim::testing::ScratchDir;

std::map<std::string, std::string> FilesIn(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& item : fs::directory_iterator(dir)) {
    if (item.is_regular_file()) files[item.path().filename().string()] = ReadFile(item.path());
  }
  return files;
}

// The committed catalogue: what every other component loads.
const ObjectCatalogue& Committed() {
  static const ObjectCatalogue catalogue = ObjectCatalogue::Load(DefaultCataloguePath());
  return catalogue;
}

// Narrowest horizontal antipodal chord: a ray through the object at some height whose entry and
// exit faces both face within 30 degrees of the ray, i.e. a place two parallel fingers closing
// horizontally would squeeze. Returns the width, or +inf when there is none in [min_width, max].
float NarrowestGraspableChord(const TriangleMesh& mesh, float min_width, float max_width) {
  const Eigen::AlignedBox3f box = mesh.Bounds();
  const float height = box.sizes().z();
  const Eigen::Vector2f centre = box.center().head<2>();
  const float reach = 0.5f * box.sizes().head<2>().norm() + 0.01f;
  const float cos_limit = std::cos(30.0f * std::numbers::pi_v<float> / 180.0f);
  float best = std::numeric_limits<float>::infinity();
  for (float fraction : {0.2f, 0.35f, 0.5f, 0.65f, 0.8f}) {
    const float z = box.min().z() + fraction * height;
    for (int a = 0; a < 12; ++a) {
      const float angle = std::numbers::pi_v<float> * a / 12;
      const Eigen::Vector3f dir(std::cos(angle), std::sin(angle), 0.0f);
      const Eigen::Vector3f side(-dir.y(), dir.x(), 0.0f);
      for (int o = -20; o <= 20; ++o) {
        const Eigen::Vector3f origin =
            Eigen::Vector3f(centre.x(), centre.y(), z) - reach * dir + (reach * o / 20.0f) * side;
        struct Hit {
          float t;
          Eigen::Vector3f normal;
        };
        std::vector<Hit> hits;
        for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
          const Eigen::Vector3f& p0 = mesh.positions[mesh.indices[i]];
          const Eigen::Vector3f e1 = mesh.positions[mesh.indices[i + 1]] - p0;
          const Eigen::Vector3f e2 = mesh.positions[mesh.indices[i + 2]] - p0;
          const Eigen::Vector3f p = dir.cross(e2);
          const float det = e1.dot(p);
          if (std::abs(det) < 1e-14f) continue;
          const Eigen::Vector3f s = origin - p0;
          const float u = s.dot(p) / det;
          if (u < 0.0f || u > 1.0f) continue;
          const Eigen::Vector3f q = s.cross(e1);
          const float v = dir.dot(q) / det;
          if (v < 0.0f || u + v > 1.0f) continue;
          hits.push_back({e2.dot(q) / det, e1.cross(e2).normalized()});
        }
        std::sort(hits.begin(), hits.end(), [](const Hit& l, const Hit& r) { return l.t < r.t; });
        // Depth counting over overlapping closed parts gives the material intervals.
        int depth = 0;
        const Hit* entry = nullptr;
        for (const Hit& hit : hits) {
          const bool entering = hit.normal.dot(dir) < 0.0f;
          if (entering) {
            if (depth++ == 0) entry = &hit;
          } else if (depth > 0 && --depth == 0 && entry) {
            const float width = hit.t - entry->t;
            if (width >= min_width && width <= max_width && -entry->normal.dot(dir) > cos_limit &&
                hit.normal.dot(dir) > cos_limit) {
              best = std::min(best, width);
            }
          }
        }
      }
    }
  }
  return best;
}

TEST(ProceduralObjects, GenerationIsByteIdentical) {
  ScratchDir first("gen_a"), second("gen_b");
  const AssetGenerationReport a = GenerateObjectAssets(first.path());
  const AssetGenerationReport b = GenerateObjectAssets(second.path());
  EXPECT_EQ(a.bytes, b.bytes);
  EXPECT_EQ(a.targets, 27u);
  EXPECT_EQ(a.sources, 27u);
  EXPECT_EQ(a.validation, 27u);
  EXPECT_EQ(a.objects, 81u);
  const auto files_a = FilesIn(first.path()), files_b = FilesIn(second.path());
  ASSERT_EQ(files_a.size(), a.objects + 1);  // meshes + catalogue.json
  ASSERT_EQ(files_a.size(), files_b.size());
  for (const auto& [name, bytes] : files_a) {
    ASSERT_TRUE(files_b.count(name)) << name;
    EXPECT_TRUE(bytes == files_b.at(name)) << name << " differs between two runs";
  }
  // Generating over an existing folder rewrites the same bytes.
  GenerateObjectAssets(first.path());
  EXPECT_TRUE(FilesIn(first.path()) == files_a);
}

TEST(ProceduralObjects, CommittedAssetsMatchTheGenerator) {
  ScratchDir fresh("gen_fresh");
  GenerateObjectAssets(fresh.path());
  for (const auto& [name, bytes] : FilesIn(fresh.path())) {
    const fs::path committed = DefaultObjectsDir() / name;
    ASSERT_TRUE(fs::exists(committed)) << committed << " missing: run `eta assets generate`";
    EXPECT_TRUE(ReadFile(committed) == bytes)
        << committed << " is stale: run `eta assets generate`";
  }
}

TEST(ProceduralObjects, CatalogueHasThePaperObjectsAndEnoughSources) {
  const ObjectCatalogue& catalogue = Committed();
  EXPECT_GE(catalogue.InSet(ObjectSet::kTarget).size(), 27u);
  EXPECT_GE(catalogue.InSet(ObjectSet::kSource).size(), 20u);
  EXPECT_EQ(catalogue.InSet(ObjectSet::kValidation).size(), 27u);
  for (const char* name :
       {"adhesive_tape", "fuji_apple",   "comb",      "knife",   "mug",        "bottle",
        "banana",        "scissors",     "spoon",     "fork",    "toothbrush", "screwdriver",
        "marker",        "cup",          "bowl",      "box",     "can",        "lemon",
        "orange",        "ball",         "hairbrush", "spatula", "wrench",     "remote",
        "stapler",       "glasses_case", "sponge"}) {
    const ObjectEntry* entry = catalogue.TryFind(name);
    ASSERT_NE(entry, nullptr) << name;
    EXPECT_EQ(entry->set, ObjectSet::kTarget) << name;
  }
  // Knowledge retrieval relies on this: after the comb, the knife is a known kind of object.
  EXPECT_EQ(catalogue.Find("comb").category, "handle");
  EXPECT_EQ(catalogue.Find("knife").category, catalogue.Find("comb").category);
  EXPECT_EQ(catalogue.Find("adhesive_tape").category, "ring");
  EXPECT_EQ(catalogue.Find("fuji_apple").category, "round");
  // Every category the targets use also appears among the sources, except none is "other".
  std::set<std::string> target_categories, source_categories;
  for (const auto& e : catalogue.InSet(ObjectSet::kTarget)) target_categories.insert(e.category);
  for (const auto& e : catalogue.InSet(ObjectSet::kSource)) source_categories.insert(e.category);
  EXPECT_EQ(target_categories, source_categories);
  EXPECT_FALSE(target_categories.count("other"));
  EXPECT_GE(target_categories.size(), 6u);
}

TEST(ProceduralObjects, ValidationSetMirrorsTheTargets) {
  const ObjectCatalogue& catalogue = Committed();
  const auto targets = catalogue.InSet(ObjectSet::kTarget);
  const auto validation = catalogue.InSet(ObjectSet::kValidation);
  ASSERT_EQ(targets.size(), 27u);
  ASSERT_EQ(validation.size(), 27u);
  EXPECT_EQ(catalogue.size(), 81u);
  // Catalogue order: targets, sources, then validation, so the first 54 keep their indices.
  EXPECT_EQ(catalogue.entries()[54].name, validation.front().name);
  std::map<std::string, int> target_mix, validation_mix;
  for (const auto& e : targets) ++target_mix[e.category];
  for (const auto& e : validation) ++validation_mix[e.category];
  EXPECT_EQ(validation_mix, target_mix);
  const std::map<std::string, int> expected = {{"ring", 1},      {"round", 4},    {"handle", 10},
                                               {"container", 3}, {"cylinder", 2}, {"elongated", 2},
                                               {"box", 5}};
  EXPECT_EQ(target_mix, expected);
  std::set<std::string> target_names;
  for (const auto& e : targets) target_names.insert(e.name);
  // Row i of the validation set is another instance of target i: the same category, each axis
  // within 0.7..1.4 of it, and not the same size (some axis at least 8 % off).
  for (size_t i = 0; i < validation.size(); ++i) {
    const ObjectEntry &v = validation[i], &t = targets[i];
    SCOPED_TRACE(v.name + " (for " + t.name + ")");
    EXPECT_FALSE(target_names.count(v.name)) << "a test object's name";
    EXPECT_EQ(v.category, t.category);
    EXPECT_NE(v.colour, t.colour);
    double most_different = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double ratio = v.dimensions[k] / t.dimensions[k];
      EXPECT_GE(ratio, 0.7) << "axis " << k;
      EXPECT_LE(ratio, 1.4) << "axis " << k;
      most_different = std::max(most_different, std::abs(ratio - 1.0));
    }
    EXPECT_GE(most_different, 0.08);
    // Not a copy of the test mesh either.
    EXPECT_NE(ReadFile(v.mesh_path), ReadFile(t.mesh_path));
  }
}

TEST(ProceduralObjects, EveryObjectLoadsAsClosedOutwardParts) {
  for (const ObjectEntry& e : Committed().entries()) {
    SCOPED_TRACE(e.name);
    const std::vector<MeshPart> parts = LoadMeshParts(e.mesh_path);
    ASSERT_EQ(parts.size(), e.parts.size());
    TriangleMesh merged;
    for (size_t i = 0; i < parts.size(); ++i) {
      EXPECT_EQ(parts[i].name, e.parts[i]);
      EXPECT_TRUE(IsClosedOutwardShell(parts[i].mesh)) << "part " << parts[i].name;
      AppendMesh(merged, parts[i].mesh);
    }
    const TriangleMesh loaded = LoadMesh(e.mesh_path);
    EXPECT_EQ(loaded.triangle_count(), e.triangles);
    EXPECT_EQ(merged.triangle_count(), e.triangles);
    EXPECT_GT(SignedVolume(loaded), 0.0);
    // Frame: origin at the centre of the bounding box's bottom face; dimensions as catalogued.
    const Eigen::AlignedBox3f box = loaded.Bounds();
    EXPECT_NEAR(box.min().z(), 0.0f, 1e-5f);
    EXPECT_NEAR(box.center().x(), 0.0f, 1e-5f);
    EXPECT_NEAR(box.center().y(), 0.0f, 1e-5f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(box.sizes()[k], e.dimensions[k], 2e-5);
    EXPECT_GE(box.sizes().maxCoeff(), 0.01f);
    EXPECT_LE(box.sizes().maxCoeff(), 0.30f);
    EXPECT_GE(box.sizes().minCoeff(), 0.004f);
  }
}

TEST(ProceduralObjects, EveryObjectFitsTheGripperSomewhere) {
  // Robotiq 2F-85 opens to 85 mm; leave room for approach: a part no wider than 70 mm.
  for (const ObjectEntry& e : Committed().entries()) {
    const float width = NarrowestGraspableChord(LoadMesh(e.mesh_path), 0.002f, 0.070f);
    EXPECT_LE(width, 0.070f) << e.name << " has no antipodal horizontal chord of 2..70 mm";
  }
}

TEST(ProceduralObjects, PhysicalPropertiesAreRealisticAndMeshesSmall) {
  size_t bytes = 0;
  for (const ObjectEntry& e : Committed().entries()) {
    SCOPED_TRACE(e.name);
    EXPECT_GE(e.mass, 0.005);
    EXPECT_LE(e.mass, 1.0);
    EXPECT_GE(e.friction, 0.3);
    EXPECT_LE(e.friction, 1.2);
    EXPECT_EQ(e.scale, 1.0);
    EXPECT_LE(e.triangles, 5000u);
    EXPECT_GE(e.triangles, 6u);
    EXPECT_FALSE(e.description.empty());
    bytes += fs::file_size(e.mesh_path);
  }
  EXPECT_LT(bytes, 4u << 20) << "committed meshes (three sets of 27) should stay under 4 MB";
}

TEST(ProceduralObjects, InMemoryObjectsMatchTheCatalogueOrder) {
  const std::vector<ProceduralObject> objects = BuildProceduralObjects();
  ASSERT_EQ(objects.size(), Committed().size());
  for (size_t i = 0; i < objects.size(); ++i) {
    EXPECT_EQ(objects[i].entry.name, Committed().entries()[i].name);
    for (const auto& part : objects[i].parts) {
      EXPECT_TRUE(IsClosedOutwardShell(part.mesh)) << objects[i].entry.name << "/" << part.name;
    }
  }
}

}  // namespace
}  // namespace eta::sim
