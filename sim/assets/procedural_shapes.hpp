#pragma once
// The shapes of the built-in objects, apart from the table in procedural_objects.cpp that names
// them. Each returns the object's closed parts, metres, Z up, resting in its natural pose (the
// table's Finish() moves the origin to the centre of the bounding box's bottom face). Internal to
// sim/assets.
#include <functional>
#include <vector>

#include "sim/assets/mesh_io.hpp"

namespace eta::sim::shapes {

using Parts = std::vector<MeshPart>;
// A shape with its dimensions bound, as a table row holds it.
using Shape = std::function<Parts()>;

// Target objects (household test set), and the validation objects: other instances of the same
// kinds of thing, built by the same shape with other parameters. Every parameter's default is the
// test object (dimensions as in its description); lengths in metres, "scale" fields are factors.
using V2f = Eigen::Vector2f;
using V3f = Eigen::Vector3f;

struct TapeShape {
  float mid_radius = 0.044f;  // the wall's centre line
  float wall = 0.012f;
  float width = 0.048f;
};
struct AppleShape {
  float radius = 0.0335f;  // at the equator
  float half_height = 0.0315f;
  float shoulder = 0.05f;  // how much broader the top half is
  float top_dimple = 0.010f;
  float bottom_dimple = 0.005f;
  float stem_length = 0.014f;
  float stem_tilt_degrees = 15.0f;
};
struct CombShape {
  float length_scale = 1.0f;   // the ends; the teeth keep their pitch
  float handle_end = -0.036f;  // x where the teeth start
  float coarse_end = 0.025f;   // x where the coarse teeth give way to fine ones
  float coarse_pitch = 0.0034f, coarse_width = 0.0016f;
  float fine_pitch = 0.0021f, fine_width = 0.0011f;
  float tip = -0.014f, root = 0.003f, top = 0.014f;  // y of the teeth's tips and roots, the spine
  float handle_bottom = -0.011f;
  float thickness = 0.005f;
};
struct KnifeShape {
  V3f handle_radii{0.0525f, 0.0105f, 0.0085f};
  float handle_centre_x = -0.0625f;
  V2f blade_scale{1.0f, 1.0f};    // the blade outline's length and width
  V2f blade_z{0.0075f, 0.0095f};  // bottom and top of the blade, about the handle's middle
};
struct MugShape {
  V2f body_scale{1.0f, 1.0f};                    // the profile's radius and height
  float handle_rx = 0.026f, handle_rz = 0.028f;  // semi-axes of the handle's arc
  float handle_z = 0.050f;
  float handle_arc_degrees = 200.0f;
  float handle_half_width = 0.0045f, handle_half_height = 0.0060f;
};
struct BottleShape {
  V2f scale{1.0f, 1.0f};  // radius and height, body and cap alike
  int cap_ridges = 24;
};
struct BananaShape {
  float bend_radius = 0.13f;
  float arc_degrees = 86.0f;
  float radius = 0.0175f;  // the thickest section
  float tip_radius = 0.0045f;
  float squareness = 2.6f;  // section exponent: 2 round, larger squarer
};
struct ScissorsShape {
  float blade_scale = 1.0f;  // blade length
  V2f loop_centre{-0.050f, -0.026f};
  V2f loop_radii{0.020f, 0.013f};
  float open_degrees = 3.0f;  // each half's turn away from closed
};
struct SpoonShape {
  float bowl_radius = 0.021f, bowl_depth = 0.010f, wall = 0.0022f;
  V2f bowl_oval{1.19f, 0.857f};        // the round shell stretched to an oval: length, width
  V3f handle_scale{1.0f, 1.0f, 1.0f};  // the handle's length, width and rise
};
struct ForkShape {
  V2f head_scale{1.0f, 1.0f};          // the tines' outline: length, width
  V3f handle_scale{1.0f, 1.0f, 1.0f};  // the handle's length, width and rise
};
struct ToothbrushShape {
  float length_scale = 1.0f;       // handle length; head and bristles move with it
  V2f handle_section{1.0f, 1.0f};  // handle width and height
  V2f head_scale{1.0f, 1.0f};      // head and bristle block: length, width
};
struct ScrewdriverShape {
  V2f grip_scale{1.0f, 1.0f};  // grip radius and length
  int grip_flutes = 6;
  float shaft_radius = 0.003f;
  float shaft_length = 0.106f;
  bool cross_tip = false;  // Phillips instead of a flat blade
};
struct MarkerShape {
  V3f scale{1.0f, 1.0f, 1.0f};  // standing, before it is laid down: x (towards the clip), y, length
};
struct CupShape {
  float base_scale = 1.0f, rim_scale = 1.0f, height_scale = 1.0f;
};
struct BowlShape {
  V2f scale{1.0f, 1.0f};  // the profile's radius and height
};
struct BoxShape {
  V3f size{0.120f, 0.065f, 0.050f};
};
struct CanShape {
  V2f scale{1.0f, 1.0f};  // the profile's radius and height; the tab keeps its size
};
struct LemonShape {
  float half_length = 0.0400f;  // the body's, without the pointed ends
  float tip = 0.0025f;          // how far each pointed end stands out
  float radius = 0.029f;
  float fullness = 0.6f;  // profile exponent: smaller is fuller towards the ends
  float tip_radius = 0.0028f;
};
struct OrangeShape {
  float radius = 0.0345f;
  float half_height = 0.0330f;
  float navel = 0.0015f;
};
struct BallShape {
  float radius = 0.0335f;
};
struct HairbrushShape {
  V2f head_scale{1.0f, 1.0f};    // the oval head and its bristle field: length, width
  V2f handle_scale{1.0f, 1.0f};  // handle length and width
};
struct SpatulaShape {
  V2f blade_scale{1.0f, 1.0f};         // the blade outline's length and width
  V3f handle_scale{1.0f, 1.0f, 1.0f};  // the handle's length, width and rise
};
struct WrenchHeadShape {
  float radius, jaw_width, jaw_depth;
};
struct WrenchShape {
  float half_shaft = 0.0065f;
  float head_offset = 0.065f;  // each head's centre from the middle
  WrenchHeadShape right{0.0125f, 0.010f, 0.012f};
  WrenchHeadShape left{0.0140f, 0.013f, 0.0135f};
  float thickness = 0.006f;
};
struct RemoteShape {
  V3f half_extents{0.085f, 0.0225f, 0.009f};
  V2f roundness{0.35f, 0.25f};  // superellipsoid exponents: vertical, horizontal
  int button_rows = 5;          // three buttons each
  V2f button_pitch{0.014f, 0.0115f};
  float button_radius = 0.0036f;
  float first_row_x = -0.045f, big_button_x = 0.060f;
  float button_z = 0.0155f;  // bottom of the buttons, sunk into the body
};
struct StaplerShape {
  V3f scale{1.0f, 1.0f, 1.0f};
};
struct CaseShape {
  V3f scale{1.0f, 1.0f, 1.0f};
  V2f roundness{0.55f, 0.45f};  // superellipsoid exponents: vertical, horizontal
  bool hinge = true;            // false: a zip case, the seam all round
};
struct SpongeShape {
  V3f half_extents{0.0475f, 0.0325f, 0.0120f};  // the foam's
  float roundness = 0.2f;
  float pad = 0.0035f;  // half thickness of the scour pad on top; 0: none
};

Parts AdhesiveTape(const TapeShape& shape = {});
Parts FujiApple(const AppleShape& shape = {});
Parts Comb(const CombShape& shape = {});
Parts Knife(const KnifeShape& shape = {});
Parts Mug(const MugShape& shape = {});
Parts Bottle(const BottleShape& shape = {});
Parts Banana(const BananaShape& shape = {});
Parts Scissors(const ScissorsShape& shape = {});
Parts Spoon(const SpoonShape& shape = {});
Parts Fork(const ForkShape& shape = {});
Parts Toothbrush(const ToothbrushShape& shape = {});
Parts Screwdriver(const ScrewdriverShape& shape = {});
Parts Marker(const MarkerShape& shape = {});
Parts Cup(const CupShape& shape = {});
Parts Bowl(const BowlShape& shape = {});
Parts CardboardBox(const BoxShape& shape = {});
Parts Can(const CanShape& shape = {});
Parts Lemon(const LemonShape& shape = {});
Parts Orange(const OrangeShape& shape = {});
Parts Ball(const BallShape& shape = {});
Parts Hairbrush(const HairbrushShape& shape = {});
Parts Spatula(const SpatulaShape& shape = {});
Parts Wrench(const WrenchShape& shape = {});
Parts Remote(const RemoteShape& shape = {});
Parts Stapler(const StaplerShape& shape = {});
Parts GlassesCase(const CaseShape& shape = {});
Parts Sponge(const SpongeShape& shape = {});

// Source objects (Cornell-like), parametric: one part named `part`, lengths in metres.
Shape Block(const char* part, float x, float y, float z);  // box standing on z = 0
Shape Prism(const char* part, float circumradius, int sides, float height);  // regular, standing
Shape Cylinder(const char* part, float radius, float height, int segments);  // standing
Shape Frustum(const char* part, float bottom_radius, float top_radius, float height,
              int segments);  // standing; top radius 0 is a cone
Shape LyingCylinder(const char* part, float radius, float length, int segments);  // axis along x
Shape LyingCapsule(float radius, float length, int segments, int cap_rings);      // axis along x
Shape Ellipsoid(const char* part, float rx, float ry, float rz, int segments, int rings);
Shape Torus(float major_radius, float minor_radius, int segments, int tube_segments);  // flat
// An annulus standing (washer), or lying with its axis along x (pipe).
Shape Ring(float inner, float outer, float height, int segments, bool lying);
Shape Star(float outer, float inner, float thickness);  // five points, lying flat
Shape Pyramid(float base, float height);                // square base

// Source objects drawn from outlines or several parts.
Parts Wedge();
Parts TriangularPrism();
Parts LBlock();
Parts TBar();
Parts CrossBlock();
Parts Horseshoe();
Parts Tray();
Parts Paddle();
Parts Mallet();
Parts Egg();
Parts Dome();

}  // namespace eta::sim::shapes
