#pragma once
// Closed, outward-wound primitive shells from which the procedural objects are assembled: surfaces
// of revolution, extruded outlines, swept tubes and superellipsoids. Every function returns a
// closed mesh (edge-manifold after welding by position) with smooth normals inside smooth regions
// and split normals at creases. Units are metres; shapes are built in their own frame and then
// placed with TransformMesh.
#include <Eigen/Core>
#include <vector>

#include "sim/assets/mesh.hpp"

namespace eta::sim {

struct LatheOptions {
  int segments = 32;             // facets around the axis
  float crease_degrees = 35.0f;  // profile corners sharper than this get split (flat) normals
  // A closed loop that never touches the axis (tape roll, torus); otherwise the profile must start
  // and end on the axis (r == 0), and the axis closes it.
  bool closed_profile = false;
  // Radial modulation for flutes: r *= 1 - lobe_depth * (0.5 - 0.5 cos(lobes * angle)).
  int lobes = 0;
  float lobe_depth = 0.0f;
};

// Surface of revolution about +Z of a profile of (r, z) points. Either orientation of the profile
// is accepted (it is made counter-clockwise in the (r, z) half-plane). Throws Error(kInvalid) on a
// profile with fewer than 2 segments, negative radius, or an open profile whose ends are off-axis.
TriangleMesh MakeLathe(const std::vector<Eigen::Vector2f>& profile,
                       const LatheOptions& options = {});

// Solid cylinder of the given radius from z = 0 to z = height.
TriangleMesh MakeCylinder(float radius, float height, int segments = 32);
// Truncated cone (or cone when top_radius == 0) from z = 0 to z = height.
TriangleMesh MakeFrustum(float bottom_radius, float top_radius, float height, int segments = 32);
// Capsule along Z, centred at the origin: a cylinder of `length` with hemispherical ends.
TriangleMesh MakeCapsule(float radius, float length, int segments = 24, int cap_rings = 6);
// Torus in the XY plane, centred at the origin.
TriangleMesh MakeTorus(float major_radius, float minor_radius, int segments = 40,
                       int tube_segments = 16);

// |x/a|^(2/e_h) ... superquadric centred at the origin with semi-axes `radii`. Exponents 1 give an
// ellipsoid; values towards 0 give a box with rounded edges. e_vertical shapes the XZ/YZ sections,
// e_horizontal the XY section.
TriangleMesh MakeSuperellipsoid(const Eigen::Vector3f& radii, float e_vertical, float e_horizontal,
                                int segments = 32, int rings = 16);
TriangleMesh MakeEllipsoid(const Eigen::Vector3f& radii, int segments = 32, int rings = 16);

// Prism: the simple polygon `outline` (x, y; either winding; no self-intersections) swept from
// z = z0 to z = z1, caps triangulated by ear clipping. Corners sharper than crease_degrees get flat
// side normals. Throws Error(kInvalid) for fewer than 3 distinct points or a non-simple outline
// that ear clipping cannot triangulate.
TriangleMesh MakeExtrusion(const std::vector<Eigen::Vector2f>& outline, float z0, float z1,
                           float crease_degrees = 30.0f);

// One cross-section of a swept tube: an ellipse (or superellipse) of half extents `half_width`
// (along the frame normal, perpendicular to the path and to the up hint) and `half_height` (towards
// the up hint) centred on the path.
struct SweepSection {
  Eigen::Vector3f centre;
  float half_width;
  float half_height;
};
struct SweepOptions {
  int segments = 16;                                   // facets around the tube
  bool closed_path = false;                            // a loop (ring); otherwise flat end caps
  Eigen::Vector3f up_hint = Eigen::Vector3f::UnitZ();  // must never be parallel to the path
  float exponent = 2.0f;  // cross-section |u|^p + |v|^p = 1; 2 = ellipse, larger = squarer
};
// Tube swept along the polyline of section centres. Throws Error(kInvalid) for fewer than 2
// sections (3 for a closed path) or a path tangent parallel to the up hint.
TriangleMesh MakeSweep(const std::vector<SweepSection>& sections, const SweepOptions& options = {});

// Outline helpers (counter-clockwise, in the XY plane).
std::vector<Eigen::Vector2f> CircleOutline(float radius, int segments,
                                           const Eigen::Vector2f& centre = Eigen::Vector2f::Zero());
std::vector<Eigen::Vector2f> EllipseOutline(float half_x, float half_y, int segments);
// |x/a|^(2/e) + |y/b|^(2/e) = 1: e = 1 an ellipse, towards 0 a rectangle with rounded corners.
std::vector<Eigen::Vector2f> SuperellipseOutline(float half_x, float half_y, float exponent,
                                                 int segments);
// Axis-aligned rectangle centred at the origin with rounded corners (radius clamped to fit).
std::vector<Eigen::Vector2f> RoundedRectangleOutline(float length, float width, float corner_radius,
                                                     int corner_segments = 4);

// Triangulates a simple polygon (either winding) by ear clipping; returns index triples into the
// cleaned, counter-clockwise outline written to `cleaned` (duplicates and collinear points
// removed).
std::vector<uint32_t> TriangulatePolygon(const std::vector<Eigen::Vector2f>& outline,
                                         std::vector<Eigen::Vector2f>* cleaned);

// Placement helpers.
TriangleMesh Translated(TriangleMesh mesh, const Eigen::Vector3f& offset);
TriangleMesh Transformed(TriangleMesh mesh, const Eigen::Affine3f& transform);

}  // namespace eta::sim
