#include "sim/assets/procedural_objects.hpp"

#include <array>
#include <cmath>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "sim/assets/procedural_shapes.hpp"

namespace eta::sim {
namespace fs = std::filesystem;
namespace {

using V3 = Eigen::Vector3f;
using shapes::Parts;
using shapes::Shape;

// One built-in object: catalogue fields and the shape that builds its mesh.
struct Spec {
  const char* name;
  const char* category;
  ObjectSet set;
  double mass;     // kg; 0 = density * enclosed volume
  double density;  // kg/m^3, used when mass == 0
  double friction;
  std::array<double, 3> colour;
  Shape build;
  const char* description;
};

// A target shape with its parameters bound; no parameters: the test object itself.
template <typename Params>
Shape With(Parts (*shape)(const Params&), Params params = {}) {
  return [shape, params] { return shape(params); };
}

// The 54 objects, in catalogue order: targets, then sources. One row each; the shapes live in
// procedural_shapes.cpp.
std::vector<Spec> Specs() {
  using namespace shapes;
  const ObjectSet T = ObjectSet::kTarget, S = ObjectSet::kSource;
  // clang-format off
  return {
    // name, category, set, mass (kg, 0: from density), density (kg/m^3), friction, colour, shape, description
    {"adhesive_tape",    "ring",      T, 0.120, 0,    0.8, {0.80, 0.66, 0.44}, With(AdhesiveTape), "packing-tape roll lying flat: annulus 100 mm x 48 mm, 12 mm wall"},
    {"fuji_apple",       "round",     T, 0.200, 0,    0.6, {0.76, 0.14, 0.12}, With(FujiApple), "Fuji apple, 68 mm, dimpled top and bottom, stem"},
    {"comb",             "handle",    T, 0.015, 0,    0.5, {0.10, 0.10, 0.12}, With(Comb), "180 mm comb lying flat: solid handle, coarse and fine teeth"},
    {"knife",            "handle",    T, 0.080, 0,    0.5, {0.55, 0.56, 0.60}, With(Knife), "table knife 235 mm: rounded handle, 2 mm blade"},
    {"mug",              "container", T, 0.320, 0,    0.7, {0.20, 0.45, 0.70}, With(Mug), "ceramic mug 80 mm x 95 mm, 5 mm wall, C handle"},
    {"bottle",           "cylinder",  T, 0.350, 0,    0.6, {0.55, 0.75, 0.90}, With(Bottle), "500 ml plastic bottle standing: 65 mm x 208 mm with cap"},
    {"banana",           "elongated", T, 0.120, 0,    0.7, {0.95, 0.80, 0.22}, With(Banana), "banana lying on its side, curved 86 degrees, 35 mm thick"},
    {"scissors",         "handle",    T, 0.080, 0,    0.5, {0.15, 0.35, 0.75}, With(Scissors), "office scissors lying flat, slightly open, finger loops"},
    {"spoon",            "handle",    T, 0.045, 0,    0.5, {0.78, 0.78, 0.80}, With(Spoon), "tablespoon face up: oval bowl and a raised handle"},
    {"fork",             "handle",    T, 0.045, 0,    0.5, {0.74, 0.75, 0.78}, With(Fork), "table fork face up: four tines, raised handle"},
    {"toothbrush",       "handle",    T, 0.018, 0,    0.6, {0.25, 0.65, 0.85}, With(Toothbrush), "toothbrush lying on its back, bristles up"},
    {"screwdriver",      "handle",    T, 0.090, 0,    0.7, {0.85, 0.25, 0.15}, With(Screwdriver), "flat screwdriver lying down: fluted 29 mm handle, 6 mm shaft"},
    {"marker",           "elongated", T, 0.016, 0,    0.6, {0.10, 0.25, 0.80}, With(Marker), "whiteboard marker lying down, 21 mm, capped, clip up"},
    {"cup",              "container", T, 0.012, 0,    0.6, {0.95, 0.95, 0.92}, With(Cup), "paper cup standing: 51 mm base, 72 mm rim, 92 mm tall"},
    {"bowl",             "container", T, 0.350, 0,    0.7, {0.92, 0.90, 0.85}, With(Bowl), "cereal bowl 150 mm x 60 mm with a foot ring"},
    {"box",              "box",       T, 0.100, 0,    0.6, {0.80, 0.55, 0.30}, With(CardboardBox), "cardboard tea box 120 x 65 x 50 mm"},
    {"can",              "cylinder",  T, 0.350, 0,    0.5, {0.80, 0.12, 0.14}, With(Can), "330 ml drinks can standing: 66 mm x 122 mm"},
    {"lemon",            "round",     T, 0.110, 0,    0.6, {0.98, 0.88, 0.20}, With(Lemon), "lemon lying down: 85 mm long, 58 mm thick, pointed ends"},
    {"orange",           "round",     T, 0.180, 0,    0.7, {1.00, 0.55, 0.05}, With(Orange), "orange, 69 mm, slightly flattened, navel"},
    {"ball",             "round",     T, 0.058, 0,    0.9, {0.80, 0.92, 0.20}, With(Ball), "tennis ball, 67 mm"},
    {"hairbrush",        "handle",    T, 0.090, 0,    0.7, {0.45, 0.25, 0.55}, With(Hairbrush), "paddle hairbrush lying bristles up, 213 mm"},
    {"spatula",          "handle",    T, 0.070, 0,    0.6, {0.20, 0.20, 0.22}, With(Spatula), "kitchen turner lying down: 103 x 75 mm blade, raised handle"},
    {"wrench",           "handle",    T, 0.100, 0,    0.5, {0.62, 0.64, 0.68}, With(Wrench), "double open-end wrench 158 mm, 6 mm thick"},
    {"remote",           "box",       T, 0.120, 0,    0.8, {0.12, 0.12, 0.14}, With(Remote), "TV remote 170 x 45 x 20 mm with buttons"},
    {"stapler",          "box",       T, 0.250, 0,    0.6, {0.70, 0.12, 0.15}, With(Stapler), "desk stapler 152 x 38 x 50 mm: base, arm, anvil"},
    {"glasses_case",     "box",       T, 0.090, 0,    0.7, {0.10, 0.30, 0.28}, With(GlassesCase), "hard glasses case 161 x 60 x 39 mm with seam and hinge"},
    {"sponge",           "box",       T, 0.015, 0,    1.0, {0.98, 0.85, 0.30}, With(Sponge), "kitchen sponge 95 x 65 x 30 mm with scour pad"},

    {"cube_block",       "box",       S, 0,     600,  0.6, {0.85, 0.35, 0.30}, Block("block", 0.05f, 0.05f, 0.05f), "wooden cube, 50 mm"},
    {"long_block",       "box",       S, 0,     600,  0.6, {0.30, 0.60, 0.85}, Block("block", 0.15f, 0.035f, 0.03f), "block 150 x 35 x 30 mm"},
    {"flat_plate",       "box",       S, 0,     900,  0.5, {0.90, 0.75, 0.30}, Block("plate", 0.11f, 0.065f, 0.012f), "plate 110 x 65 x 12 mm"},
    {"wedge",            "box",       S, 0,     600,  0.6, {0.40, 0.75, 0.40}, Wedge, "right-angled wedge 90 x 45 x 45 mm"},
    {"triangular_prism", "box",       S, 0,     600,  0.6, {0.75, 0.40, 0.75}, TriangularPrism, "isosceles prism lying on its base: 40 mm base, 45 mm tall, 120 mm long"},
    {"hex_prism",        "cylinder",  S, 0,     700,  0.6, {0.55, 0.55, 0.60}, Prism("prism", 0.0289f, 6, 0.035f), "hexagonal prism standing: 50 mm across flats, 35 mm tall"},
    {"l_block",          "box",       S, 0,     600,  0.6, {0.95, 0.55, 0.20}, LBlock, "L-shaped block 90 x 70 mm, 30 mm legs, 30 mm thick"},
    {"t_bar",            "handle",    S, 0,     600,  0.6, {0.35, 0.35, 0.80}, TBar, "T-shaped bar 145 x 80 mm, 25 mm wide, 20 mm thick"},
    {"disc",             "cylinder",  S, 0,     900,  0.6, {0.20, 0.70, 0.70}, Cylinder("disc", 0.0325f, 0.018f, 40), "disc 65 mm x 18 mm"},
    {"puck",             "cylinder",  S, 0,     700,  0.6, {0.70, 0.30, 0.30}, Cylinder("cylinder", 0.0225f, 0.06f, 32), "short cylinder standing 45 mm x 60 mm"},
    {"cone",             "cylinder",  S, 0,     600,  0.6, {0.95, 0.45, 0.10}, Frustum("cone", 0.032f, 0.0f, 0.075f, 36), "cone standing: 64 mm base, 75 mm tall"},
    {"frustum",          "cylinder",  S, 0,     600,  0.6, {0.50, 0.80, 0.30}, Frustum("frustum", 0.034f, 0.021f, 0.05f, 36), "truncated cone: 68 mm base, 42 mm top, 50 mm tall"},
    {"capsule",          "elongated", S, 0,     700,  0.6, {0.85, 0.85, 0.35}, LyingCapsule(0.016f, 0.09f, 24, 6), "capsule lying down: 32 mm x 122 mm"},
    {"rod",              "elongated", S, 0,     700,  0.5, {0.60, 0.40, 0.25}, LyingCylinder("rod", 0.009f, 0.17f, 20), "round rod lying down: 18 mm x 170 mm"},
    {"ellipsoid",        "round",     S, 0,     500,  0.6, {0.30, 0.50, 0.90}, Ellipsoid("ellipsoid", 0.05f, 0.032f, 0.024f, 32, 16), "ellipsoid 100 x 64 x 48 mm"},
    {"dome",             "round",     S, 0,     500,  0.6, {0.90, 0.30, 0.55}, Dome, "hemisphere on its flat face, 64 mm"},
    {"egg",              "round",     S, 0,     1000, 0.6, {0.95, 0.90, 0.80}, Egg, "egg lying down, 58 x 44 mm"},
    {"donut",            "ring",      S, 0,     400,  0.7, {0.85, 0.60, 0.35}, Torus(0.034f, 0.013f, 40, 16), "torus lying flat: 94 mm outside, 26 mm tube"},
    {"washer",           "ring",      S, 0,     900,  0.6, {0.65, 0.65, 0.70}, Ring(0.016f, 0.035f, 0.008f, 48, false), "flat washer 70 mm outside, 32 mm hole, 8 mm thick"},
    {"pipe",             "ring",      S, 0,     1200, 0.5, {0.90, 0.90, 0.90}, Ring(0.016f, 0.020f, 0.10f, 32, true), "pipe section lying down: 40 mm outside, 4 mm wall, 100 mm long"},
    {"tray",             "container", S, 0,     900,  0.6, {0.30, 0.75, 0.60}, Tray, "open tray 110 x 80 x 30 mm, 4 mm walls"},
    {"paddle",           "handle",    S, 0,     600,  0.6, {0.80, 0.70, 0.50}, Paddle, "paddle: 70 mm disc and a 14 mm handle, 10 mm thick"},
    {"mallet",           "handle",    S, 0,     600,  0.6, {0.65, 0.45, 0.30}, Mallet, "mallet lying down: 40 x 90 mm head, 16 mm handle"},
    {"star_prism",       "box",       S, 0,     600,  0.6, {0.95, 0.80, 0.10}, Star(0.045f, 0.019f, 0.02f), "five-pointed star 90 mm across, 20 mm thick"},
    {"horseshoe",        "ring",      S, 0,     700,  0.6, {0.45, 0.45, 0.50}, Horseshoe, "U-shaped arc 80 mm outside, 15 mm band, 15 mm thick"},
    {"pyramid",          "box",       S, 0,     600,  0.6, {0.60, 0.85, 0.85}, Pyramid(0.06f, 0.07f), "square pyramid: 60 mm base, 70 mm tall"},
    {"cross_block",      "box",       S, 0,     600,  0.6, {0.85, 0.20, 0.60}, CrossBlock, "plus-shaped block 80 x 80 mm, 25 mm arms, 25 mm thick"},
  };
  // clang-format on
}

// Nearest double to the decimal with `decimals` places (divides by an exact power of ten).
double Rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  const double r = std::round(value * scale) / scale;
  return r == 0.0 ? 0.0 : r;
}

ProceduralObject Finish(const Spec& spec) {
  ProceduralObject object;
  object.parts = spec.build();
  Eigen::AlignedBox3f box;
  for (const auto& part : object.parts) box.extend(part.mesh.Bounds());
  // Origin at the centre of the bounding box's bottom face.
  const V3 offset(-box.center().x(), -box.center().y(), -box.min().z());
  TriangleMesh all;
  for (auto& part : object.parts) {
    for (auto& p : part.mesh.positions) {
      p += offset;
      for (int k = 0; k < 3; ++k) p[k] = QuantizePosition(p[k]);
    }
    part.mesh.Validate(std::string(spec.name) + "/" + part.name);
    AppendMesh(all, part.mesh);
    object.entry.parts.push_back(part.name);
  }
  ObjectEntry& e = object.entry;
  e.name = spec.name;
  e.category = spec.category;
  e.set = spec.set;
  e.mesh = std::string(spec.name) + ".obj";
  e.friction = spec.friction;
  e.scale = 1.0;
  e.colour = spec.colour;
  e.description = spec.description;
  const V3 extent = all.Bounds().sizes();
  e.dimensions = {Rounded(extent.x(), 5), Rounded(extent.y(), 5), Rounded(extent.z(), 5)};
  e.triangles = all.triangle_count();
  e.mass = spec.mass > 0.0 ? spec.mass : Rounded(spec.density * SignedVolume(all), 4);
  return object;
}

}  // namespace

std::vector<ProceduralObject> BuildProceduralObjects() {
  std::vector<ProceduralObject> objects;
  for (const Spec& spec : Specs()) objects.push_back(Finish(spec));
  return objects;
}

AssetGenerationReport GenerateObjectAssets(const fs::path& out_dir) {
  AssetGenerationReport report;
  const std::vector<ProceduralObject> objects = BuildProceduralObjects();
  std::vector<ObjectEntry> entries;
  for (const auto& object : objects) {
    const fs::path file = out_dir / object.entry.mesh;
    const std::string text = FormatObj(
        object.parts,
        {"ETA Workbench procedural object '" + object.entry.name + "' (" + object.entry.category +
             ", " + std::string(ToString(object.entry.set)) + " set)",
         object.entry.description,
         "metres, Z up, origin at the centre of the bounding box's bottom face",
         "generated by `eta assets generate`; edit sim/assets/procedural_objects.cpp, not this "
         "file"});
    WriteFileAtomic(file, text);
    report.bytes += text.size();
    report.triangles += object.entry.triangles;
    ObjectEntry entry = object.entry;
    entry.mesh_path = fs::absolute(file);
    entries.push_back(std::move(entry));
    switch (object.entry.set) {
      case ObjectSet::kTarget:
        ++report.targets;
        break;
      case ObjectSet::kSource:
        ++report.sources;
        break;
      case ObjectSet::kValidation:
        ++report.validation;
        break;
    }
  }
  const ObjectCatalogue catalogue(std::move(entries), out_dir / "catalogue.json");
  report.catalogue = out_dir / "catalogue.json";
  const std::string json = catalogue.ToJson(fs::absolute(out_dir));
  WriteFileAtomic(report.catalogue, json);
  report.bytes += json.size();
  report.objects = objects.size();
  return report;
}

}  // namespace eta::sim
