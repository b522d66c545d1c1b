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

using V2 = Eigen::Vector2f;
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

// The 81 objects, in catalogue order: targets, sources, then validation objects (appended, so the
// first 54 keep their indices and bytes). One row each; the shapes live in procedural_shapes.cpp.
std::vector<Spec> Specs() {
  using namespace shapes;
  const ObjectSet T = ObjectSet::kTarget, S = ObjectSet::kSource, V = ObjectSet::kValidation;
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

    // Validation: one per target, the same kind of thing in another size, proportion and colour.
    {"masking_tape",         "ring",      V, 0.090, 0, 0.8, {0.93, 0.87, 0.68}, With(AdhesiveTape, {.mid_radius = 0.0435f, .wall = 0.010f, .width = 0.036f}), "masking-tape roll lying flat: annulus 97 mm x 36 mm, 10 mm wall"},
    {"gala_apple",           "round",     V, 0.160, 0, 0.6, {0.86, 0.38, 0.20}, With(FujiApple, {.radius = 0.0295f, .half_height = 0.0300f, .shoulder = 0.09f, .top_dimple = 0.008f, .bottom_dimple = 0.006f, .stem_length = 0.011f, .stem_tilt_degrees = -10.0f}), "Gala apple, 59 mm, more conical, shallow dimples, short stem"},
    {"pocket_comb",          "handle",    V, 0.010, 0, 0.5, {0.55, 0.35, 0.20}, With(Comb, {.length_scale = 0.75f, .handle_end = -0.045f, .coarse_end = -0.020f, .tip = -0.010f, .top = 0.011f, .handle_bottom = -0.008f, .thickness = 0.004f}), "135 mm pocket comb lying flat: short handle, a few coarse teeth, then fine teeth"},
    {"butter_knife",         "handle",    V, 0.060, 0, 0.5, {0.70, 0.70, 0.72}, With(Knife, {.handle_radii = V3(0.046f, 0.0115f, 0.0085f), .handle_centre_x = -0.054f, .blade_scale = V2(0.82f, 1.25f)}), "butter knife 198 mm: rounded handle, broad 2 mm blade with a round tip"},
    {"espresso_cup",         "container", V, 0.150, 0, 0.7, {0.95, 0.93, 0.88}, With(Mug, {.body_scale = V2(0.8f, 0.75f), .handle_rx = 0.016f, .handle_rz = 0.017f, .handle_z = 0.038f, .handle_half_width = 0.0035f, .handle_half_height = 0.0050f}), "espresso cup 64 mm x 71 mm, 4 mm wall, small C handle"},
    {"water_bottle",         "cylinder",  V, 0.450, 0, 0.6, {0.45, 0.70, 0.55}, With(Bottle, {.scale = V2(0.88f, 1.12f), .cap_ridges = 32}), "slim water bottle standing: 57 mm x 233 mm with a ridged cap"},
    {"plantain",             "elongated", V, 0.220, 0, 0.7, {0.55, 0.62, 0.20}, With(Banana, {.bend_radius = 0.17f, .arc_degrees = 72.0f, .radius = 0.0205f, .tip_radius = 0.006f, .squareness = 3.2f}), "plantain lying on its side, curved 72 degrees, 41 mm thick, squarer section"},
    {"kitchen_scissors",     "handle",    V, 0.120, 0, 0.5, {0.10, 0.10, 0.10}, With(Scissors, {.blade_scale = 1.2f, .loop_centre = V2(-0.054f, -0.028f), .loop_radii = V2(0.023f, 0.015f), .open_degrees = 5.0f}), "kitchen scissors 204 mm lying flat, open 5 degrees: long blades, large loops"},
    {"teaspoon",             "handle",    V, 0.025, 0, 0.5, {0.80, 0.76, 0.62}, With(Spoon, {.bowl_radius = 0.0165f, .bowl_depth = 0.0075f, .wall = 0.0018f, .bowl_oval = V2(1.22f, 0.84f), .handle_scale = V3(0.76f, 0.85f, 0.8f)}), "teaspoon face up: 40 x 28 mm bowl, 146 mm long"},
    {"dessert_fork",         "handle",    V, 0.035, 0, 0.5, {0.66, 0.68, 0.72}, With(Fork, {.head_scale = V2(0.85f, 0.88f), .handle_scale = V3(0.85f, 0.9f, 0.9f)}), "dessert fork face up: four tines, 162 mm, raised handle"},
    {"kids_toothbrush",      "handle",    V, 0.020, 0, 0.6, {0.95, 0.45, 0.60}, With(Toothbrush, {.length_scale = 0.78f, .handle_section = V2(1.3f, 1.3f), .head_scale = V2(0.8f, 0.95f)}), "child's toothbrush lying on its back: 146 mm, chunky handle, small head"},
    {"phillips_screwdriver", "handle",    V, 0.085, 0, 0.7, {0.95, 0.75, 0.10}, With(Screwdriver, {.grip_scale = V2(0.9f, 0.92f), .grip_flutes = 8, .shaft_radius = 0.0028f, .shaft_length = 0.125f, .cross_tip = true}), "Phillips screwdriver lying down: 8-flute 26 mm handle, 5.6 mm shaft, cross tip"},
    {"highlighter",          "elongated", V, 0.014, 0, 0.6, {0.95, 0.92, 0.15}, With(Marker, {.scale = V3(1.1f, 1.3f, 0.85f)}), "highlighter lying down: 115 mm, oval 23 x 27 mm cap, clip up"},
    {"tumbler",              "container", V, 0.045, 0, 0.6, {0.60, 0.80, 0.85}, With(Cup, {.base_scale = 1.12f, .rim_scale = 0.97f, .height_scale = 1.12f}), "plastic tumbler standing: 56 mm base, 70 mm rim, 103 mm tall"},
    {"salad_bowl",           "container", V, 0.400, 0, 0.7, {0.55, 0.75, 0.45}, With(Bowl, {.scale = V2(1.2f, 1.15f)}), "salad bowl 180 mm x 70 mm with a foot ring"},
    {"cereal_box",           "box",       V, 0.045, 0, 0.6, {0.90, 0.75, 0.15}, With(CardboardBox, {.size = V3(0.150f, 0.055f, 0.062f)}), "single-serve cereal box 150 x 55 x 62 mm"},
    {"soup_can",             "cylinder",  V, 0.430, 0, 0.5, {0.85, 0.80, 0.70}, With(Can, {.scale = V2(1.04f, 0.83f)}), "soup can standing: 69 mm x 101 mm, ring-pull lid"},
    {"lime",                 "round",     V, 0.070, 0, 0.6, {0.40, 0.75, 0.20}, With(Lemon, {.half_length = 0.0310f, .tip = 0.0018f, .radius = 0.0255f, .fullness = 0.45f, .tip_radius = 0.0030f}), "lime lying down: 66 mm long, 51 mm thick, fuller than a lemon"},
    {"clementine",           "round",     V, 0.080, 0, 0.7, {1.00, 0.45, 0.05}, With(Orange, {.radius = 0.0290f, .half_height = 0.0255f, .navel = 0.0020f}), "clementine, 58 mm, flattened, navel"},
    {"baseball",             "round",     V, 0.145, 0, 0.8, {0.95, 0.94, 0.90}, With(Ball, {.radius = 0.0365f}), "baseball, 73 mm"},
    {"travel_hairbrush",     "handle",    V, 0.060, 0, 0.7, {0.15, 0.55, 0.50}, With(Hairbrush, {.head_scale = V2(0.82f, 0.85f), .handle_scale = V2(0.8f, 1.1f)}), "travel paddle hairbrush lying bristles up, 172 mm, smaller head"},
    {"pancake_turner",       "handle",    V, 0.060, 0, 0.6, {0.75, 0.20, 0.15}, With(Spatula, {.blade_scale = V2(1.12f, 1.1f), .handle_scale = V3(0.8f, 1.0f, 1.0f)}), "pancake turner lying down: 115 x 82 mm blade, shorter raised handle"},
    {"small_wrench",         "handle",    V, 0.050, 0, 0.5, {0.70, 0.68, 0.62}, With(Wrench, {.half_shaft = 0.0055f, .head_offset = 0.050f, .right = {0.0105f, 0.008f, 0.0095f}, .left = {0.0115f, 0.010f, 0.011f}, .thickness = 0.005f}), "small double open-end wrench 120 mm, 5 mm thick"},
    {"ac_remote",            "box",       V, 0.110, 0, 0.8, {0.90, 0.90, 0.88}, With(Remote, {.half_extents = V3(0.070f, 0.026f, 0.0115f), .roundness = V2(0.4f, 0.3f), .button_rows = 4, .button_pitch = V2(0.015f, 0.013f), .button_radius = 0.0042f, .first_row_x = -0.040f, .big_button_x = 0.045f, .button_z = 0.0205f}), "air-conditioner remote 140 x 52 x 25 mm, four rows of buttons"},
    {"mini_stapler",         "box",       V, 0.100, 0, 0.6, {0.15, 0.35, 0.75}, With(Stapler, {.scale = V3(0.75f, 0.85f, 0.8f)}), "mini stapler 114 x 32 x 40 mm: base, arm, anvil"},
    {"pencil_case",          "box",       V, 0.080, 0, 0.7, {0.55, 0.20, 0.45}, With(GlassesCase, {.scale = V3(1.2f, 0.9f, 0.95f), .roundness = V2(0.35f, 0.3f), .hinge = false}), "zip pencil case 193 x 54 x 37 mm, the seam all round"},
    {"bath_sponge",          "box",       V, 0.025, 0, 1.0, {0.55, 0.80, 0.95}, With(Sponge, {.half_extents = V3(0.058f, 0.032f, 0.0175f), .roundness = 0.45f, .pad = 0.0f}), "bath sponge 116 x 64 x 35 mm, rounded, no scour pad"},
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
