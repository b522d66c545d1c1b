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

// Target objects (household test set); dimensions as in their descriptions.
Parts AdhesiveTape();
Parts FujiApple();
Parts Comb();
Parts Knife();
Parts Mug();
Parts Bottle();
Parts Banana();
Parts Scissors();
Parts Spoon();
Parts Fork();
Parts Toothbrush();
Parts Screwdriver();
Parts Marker();
Parts Cup();
Parts Bowl();
Parts CardboardBox();
Parts Can();
Parts Lemon();
Parts Orange();
Parts Ball();
Parts Hairbrush();
Parts Spatula();
Parts Wrench();
Parts Remote();
Parts Stapler();
Parts GlassesCase();
Parts Sponge();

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
