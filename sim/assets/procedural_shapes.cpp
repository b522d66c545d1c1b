// The shapes of the built-in objects; the table that names them, with their set, category,
// mass and colour, is in procedural_objects.cpp. Dimensions are metres.
#include "sim/assets/procedural_shapes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "sim/assets/primitives.hpp"

namespace eta::sim::shapes {
namespace {

using V2 = Eigen::Vector2f;
using V3 = Eigen::Vector3f;
constexpr float kPi = std::numbers::pi_v<float>;

float Radians(float degrees) { return degrees * kPi / 180.0f; }

Eigen::Affine3f Rotation(float degrees, const V3& axis) {
  return Eigen::Affine3f(Eigen::AngleAxisf(Radians(degrees), axis.normalized()));
}

TriangleMesh Box(const V3& size, const V3& centre) {
  return Translated(MakeBox(0.5f * size), centre);
}

// A mesh built around +Z, laid down so that its axis runs along +X.
TriangleMesh AxisAlongX(TriangleMesh mesh) {
  return Transformed(std::move(mesh), Rotation(90.0f, V3::UnitY()));
}

// Outline drawn in the (x, z) side view, extruded across y in [-half_width, half_width].
TriangleMesh ExtrudeSideView(const std::vector<V2>& outline_xz, float half_width,
                             float crease_degrees = 30.0f) {
  Eigen::Affine3f swap = Eigen::Affine3f::Identity();
  swap.linear() << 1, 0, 0, 0, 0, 1, 0, 1, 0;  // (u, v, w) -> (u, w, v); a mirror, rewound
  return Transformed(MakeExtrusion(outline_xz, -half_width, half_width, crease_degrees), swap);
}

// Outline drawn in the (y, z) end view, extruded along x in [x0, x1].
TriangleMesh ExtrudeEndView(const std::vector<V2>& outline_yz, float x0, float x1) {
  Eigen::Affine3f cycle = Eigen::Affine3f::Identity();
  cycle.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // (u, v, w) -> (w, u, v)
  return Transformed(MakeExtrusion(outline_yz, x0, x1), cycle);
}

std::vector<V2> Translated2D(std::vector<V2> points, const V2& offset) {
  for (auto& p : points) p += offset;
  return points;
}

// Appends an arc of (r, z) or (x, y) points around `centre`, angles in degrees, both ends included.
void AppendArc(std::vector<V2>& points, const V2& centre, float radius, float from_degrees,
               float to_degrees, int steps) {
  for (int i = 0; i <= steps; ++i) {
    const float a = Radians(from_degrees + (to_degrees - from_degrees) * i / steps);
    points.emplace_back(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a));
  }
}

LatheOptions Lathe(int segments, float crease_degrees = 35.0f) {
  LatheOptions options;
  options.segments = segments;
  options.crease_degrees = crease_degrees;
  return options;
}

// Outline of an open-ended wrench head facing +x: arc from the shaft's lower edge round to its
// upper edge, with the jaw cut into the far side and a rounded throat.
std::vector<V2> WrenchHead(float centre_x, float radius, float shaft_half_width, float jaw_width,
                           float jaw_depth) {
  std::vector<V2> points;
  const float join = 180.0f - std::asin(shaft_half_width / radius) * 180.0f / kPi;
  const float jaw = std::asin(0.5f * jaw_width / radius) * 180.0f / kPi;
  AppendArc(points, V2(centre_x, 0.0f), radius, -join, -jaw, 12);
  const float throat_x = centre_x + radius - jaw_depth + 0.5f * jaw_width;
  AppendArc(points, V2(throat_x, 0.0f), 0.5f * jaw_width, -90.0f, -270.0f, 6);
  AppendArc(points, V2(centre_x, 0.0f), radius, jaw, join, 12);
  return points;
}

// Scales about the origin; identity factors return the mesh untouched (the test objects' bytes
// must not change).
TriangleMesh Scaled(TriangleMesh mesh, const V3& factors) {
  if (factors == V3::Ones()) return mesh;
  Eigen::Affine3f scale = Eigen::Affine3f::Identity();
  scale.linear() = factors.asDiagonal();
  return Transformed(std::move(mesh), scale);
}

std::vector<V2> Scaled2D(std::vector<V2> points, const V2& factors) {
  for (auto& p : points) p = p.cwiseProduct(factors);  // x 1.0f is exact
  return points;
}

// Sweep of a handle given as rows of {x, half width, half height, z}, stretched by `scale`
// (length, width, rise).
TriangleMesh HandleSweep(const std::vector<std::array<float, 4>>& rows, const V3& scale,
                         float exponent) {
  std::vector<SweepSection> path;
  for (const auto& s : rows) {
    path.push_back({V3(s[0] * scale.x(), 0.0f, s[3] * scale.z()), s[1] * scale.y(), s[2]});
  }
  SweepOptions options;
  options.segments = 14;
  options.exponent = exponent;
  return MakeSweep(path, options);
}

Parts Single(const char* name, TriangleMesh mesh) { return {{name, std::move(mesh)}}; }

Parts PyramidParts(float base, float height) {
  // Flat-shaded faces, so corners keep crisp normals (a 4-sided lathe would smooth them).
  const float h = 0.5f * base;
  const V3 apex(0.0f, 0.0f, height);
  const V3 corners[4] = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  TriangleMesh mesh;
  auto face = [&mesh](const V3& a, const V3& b, const V3& c) {
    TriangleMesh tri;
    tri.positions = {a, b, c};
    tri.indices = {0, 1, 2};
    tri.ComputeNormals();
    AppendMesh(mesh, tri);
  };
  for (int i = 0; i < 4; ++i) face(corners[i], corners[(i + 1) % 4], apex);
  TriangleMesh bottom;
  bottom.positions = {corners[0], corners[1], corners[2], corners[3]};
  bottom.indices = {0, 2, 1, 0, 3, 2};
  bottom.normals.assign(4, -V3::UnitZ());
  AppendMesh(mesh, bottom);
  return {{"pyramid", mesh}};
}

Parts StarParts(float outer, float inner, float thickness) {
  std::vector<V2> outline;
  for (int i = 0; i < 10; ++i) {
    const float a = Radians(90.0f + 36.0f * i);
    const float r = i % 2 == 0 ? outer : inner;
    outline.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return {{"star", MakeExtrusion(outline, 0.0f, thickness)}};
}

Parts RingParts(float inner, float outer, float height, int segments, bool lying) {
  LatheOptions options = Lathe(segments);
  options.closed_profile = true;
  const std::vector<V2> profile = {{inner, 0.0f}, {outer, 0.0f}, {outer, height}, {inner, height}};
  TriangleMesh ring = MakeLathe(profile, options);
  return {{"ring", lying ? AxisAlongX(ring) : ring}};
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Target objects (household test set).

Parts AdhesiveTape(const TapeShape& s) {
  // Tape roll lying flat: an annulus with rounded edges.
  std::vector<V2> profile = Translated2D(RoundedRectangleOutline(s.wall, s.width, 0.0015f, 3),
                                         V2(s.mid_radius, 0.5f * s.width));
  LatheOptions options = Lathe(48);
  options.closed_profile = true;
  return {{"roll", MakeLathe(profile, options)}};
}

Parts FujiApple(const AppleShape& s) {
  std::vector<V2> profile;
  const int n = 20;
  for (int i = 0; i <= n; ++i) {
    const float t = kPi * i / n;  // 0 = bottom pole, pi = top pole
    const float from_top = kPi - t;
    const float r = s.radius * std::sin(t) * (1.0f - s.shoulder * std::cos(t));  // shoulders
    const float z = -s.half_height * std::cos(t) -
                    s.top_dimple * std::exp(-std::pow(from_top / 0.4f, 2.0f)) +
                    s.bottom_dimple * std::exp(-std::pow(t / 0.35f, 2.0f));
    profile.emplace_back(i == 0 || i == n ? 0.0f : r, z);
  }
  TriangleMesh fruit = MakeLathe(profile, Lathe(32, 60.0f));
  const float top = profile.back().y();
  TriangleMesh stem = Transformed(
      MakeCylinder(0.0015f, s.stem_length, 8),
      Eigen::Translation3f(0.0f, 0.0f, top - 0.003f) * Rotation(s.stem_tilt_degrees, V3::UnitY()));
  return {{"fruit", fruit}, {"stem", stem}};
}

Parts Comb(const CombShape& s) {
  // A comb lying flat: a solid handle, coarse teeth, then fine teeth.
  std::vector<V2> outline;
  const float tip = s.tip, root = s.root, top = s.top, ls = s.length_scale;
  outline.emplace_back(-0.088f * ls, s.handle_bottom);
  outline.emplace_back(s.handle_end, s.handle_bottom);
  float x = s.handle_end;
  auto teeth = [&](float end, float pitch, float width) {
    while (x + width <= end + 1e-6f) {
      outline.emplace_back(x, tip + 0.0005f);
      outline.emplace_back(x + 0.0002f, tip);
      outline.emplace_back(x + width - 0.0002f, tip);
      outline.emplace_back(x + width, tip + 0.0005f);
      outline.emplace_back(x + width, root);
      x += pitch;
      if (x + width <= end + 1e-6f) outline.emplace_back(x, root);
    }
  };
  teeth(s.coarse_end, s.coarse_pitch, s.coarse_width);
  x += 0.0004f;
  outline.emplace_back(x, root);
  teeth(0.088f * ls, s.fine_pitch, s.fine_width);
  outline.emplace_back(0.090f * ls, root);
  outline.emplace_back(0.090f * ls, top - 0.002f);
  outline.emplace_back(0.088f * ls, top);
  outline.emplace_back(-0.086f * ls, top);
  outline.emplace_back(-0.090f * ls, top - 0.004f);
  outline.emplace_back(-0.090f * ls, s.handle_bottom + 0.002f);
  return {{"comb", MakeExtrusion(outline, 0.0f, s.thickness)}};
}

Parts Knife(const KnifeShape& s) {
  TriangleMesh handle = Translated(MakeSuperellipsoid(s.handle_radii, 0.5f, 0.3f, 32, 12),
                                   V3(s.handle_centre_x, 0.0f, s.handle_radii.z()));
  const std::vector<V2> blade_outline = {
      {-0.015f, -0.0105f}, {0.020f, -0.0110f}, {0.060f, -0.0092f},
      {0.090f, -0.0055f},  {0.110f, -0.0010f}, {0.120f, 0.0060f},
      {0.100f, 0.0085f},   {0.040f, 0.0090f},  {-0.015f, 0.0090f}};
  TriangleMesh blade =
      MakeExtrusion(Scaled2D(blade_outline, s.blade_scale), s.blade_z.x(), s.blade_z.y());
  return {{"handle", handle}, {"blade", blade}};
}

Parts Mug(const MugShape& s) {
  const std::vector<V2> profile = {{0.0f, 0.0f},       {0.036f, 0.0f},     {0.0385f, 0.001f},
                                   {0.040f, 0.004f},   {0.040f, 0.092f},   {0.0396f, 0.0938f},
                                   {0.0385f, 0.0949f}, {0.0375f, 0.0951f}, {0.0362f, 0.0946f},
                                   {0.0353f, 0.0935f}, {0.035f, 0.092f},   {0.035f, 0.010f},
                                   {0.0335f, 0.0072f}, {0.031f, 0.006f},   {0.0f, 0.006f}};
  TriangleMesh body = MakeLathe(Scaled2D(profile, s.body_scale), Lathe(40));
  std::vector<SweepSection> handle_path;
  const float wall_x = 0.040f * s.body_scale.x();  // the outer wall, where the handle is buried
  for (int i = 0; i <= 16; ++i) {
    const float a = Radians(0.5f * s.handle_arc_degrees - s.handle_arc_degrees * i / 16);
    handle_path.push_back(
        {V3(wall_x + s.handle_rx * std::cos(a), 0.0f, s.handle_z + s.handle_rz * std::sin(a)),
         s.handle_half_width, s.handle_half_height});
  }
  SweepOptions options;
  options.segments = 12;
  options.up_hint = V3::UnitY();
  return {{"body", body}, {"handle", MakeSweep(handle_path, options)}};
}

Parts Bottle(const BottleShape& s) {
  const std::vector<V2> body_profile = {
      {0.0f, 0.0f},      {0.029f, 0.0f},    {0.0318f, 0.002f}, {0.0325f, 0.005f}, {0.0325f, 0.060f},
      {0.0312f, 0.068f}, {0.0305f, 0.075f}, {0.0312f, 0.082f}, {0.0325f, 0.090f}, {0.0325f, 0.135f},
      {0.0312f, 0.146f}, {0.0280f, 0.157f}, {0.0230f, 0.167f}, {0.0180f, 0.174f}, {0.0145f, 0.179f},
      {0.0135f, 0.182f}, {0.0135f, 0.185f}, {0.0158f, 0.186f}, {0.0158f, 0.188f}, {0.0135f, 0.189f},
      {0.0135f, 0.193f}, {0.0f, 0.193f}};
  const std::vector<V2> cap_profile = {
      {0.0f, 0.1895f}, {0.0150f, 0.1895f}, {0.0150f, 0.2060f}, {0.0142f, 0.2078f}, {0.0f, 0.2080f}};
  LatheOptions cap_options = Lathe(32);
  cap_options.lobes = s.cap_ridges;  // grip ridges
  cap_options.lobe_depth = 0.04f;
  return {{"body", MakeLathe(Scaled2D(body_profile, s.scale), Lathe(40, 30.0f))},
          {"cap", MakeLathe(Scaled2D(cap_profile, s.scale), cap_options)}};
}

Parts Banana(const BananaShape& s) {
  std::vector<SweepSection> path;
  const int n = 24;
  const float curvature_radius = s.bend_radius, arc = Radians(s.arc_degrees);
  for (int i = 0; i <= n; ++i) {
    const float t = static_cast<float>(i) / n;
    const float a = -0.5f * arc + arc * t;
    const float body = std::pow(std::sin(kPi * std::clamp((t - 0.06f) / 0.92f, 0.0f, 1.0f)), 0.6f);
    const float r = std::max(s.tip_radius, s.radius * body);
    path.push_back(
        {V3(curvature_radius * std::sin(a), curvature_radius * (1.0f - std::cos(a)), s.radius), r,
         r});
  }
  SweepOptions options;
  options.segments = 14;
  options.exponent = s.squareness;  // the ridged, slightly square section of a banana
  return {{"fruit", MakeSweep(path, options)}};
}

Parts Scissors(const ScissorsShape& s) {
  // One half in its own frame: pivot at the origin, blade along +x, shank towards the -y loop.
  const V2 loop_centre = s.loop_centre;
  const float loop_a = s.loop_radii.x(), loop_b = s.loop_radii.y();
  auto on_loop = [&](float degrees) {
    return V2(loop_centre.x() + loop_a * std::cos(Radians(degrees)),
              loop_centre.y() + loop_b * std::sin(Radians(degrees)));
  };
  std::vector<V2> half_outline = {{0.105f, 0.0010f},   {0.080f, 0.0045f},  {0.040f, 0.0065f},
                                  {0.005f, 0.0070f},   {-0.010f, 0.0040f}, {-0.024f, -0.0080f},
                                  on_loop(50.0f),      on_loop(20.0f),     {-0.018f, -0.0125f},
                                  {-0.006f, -0.0060f}, {0.000f, -0.0045f}, {0.040f, -0.0030f},
                                  {0.080f, -0.0015f}};
  for (auto& p : half_outline) {
    if (p.x() > 0.0f) p.x() *= s.blade_scale;  // the blade, beyond the pivot
  }
  std::vector<SweepSection> loop_path;
  for (int i = 0; i < 28; ++i) {
    const float a = 360.0f * i / 28;
    loop_path.push_back({V3(on_loop(a).x(), on_loop(a).y(), 0.0045f), 0.0040f, 0.0035f});
  }
  SweepOptions loop_options;
  loop_options.segments = 10;
  loop_options.closed_path = true;
  const TriangleMesh blade = MakeExtrusion(half_outline, 0.0030f, 0.0050f);
  const TriangleMesh loop = MakeSweep(loop_path, loop_options);
  Eigen::Affine3f mirror = Eigen::Affine3f::Identity();
  mirror.linear() = Eigen::Vector3f(1.0f, -1.0f, 1.0f).asDiagonal();
  const Eigen::Affine3f upper = Rotation(s.open_degrees, V3::UnitZ());
  const Eigen::Affine3f lower =
      Eigen::Translation3f(0.0f, 0.0f, 0.0015f) * Rotation(-s.open_degrees, V3::UnitZ()) * mirror;
  return {{"blade_a", Transformed(blade, upper)},
          {"loop_a", Transformed(loop, upper)},
          {"blade_b", Transformed(blade, lower)},
          {"loop_b", Transformed(loop, lower)},
          {"pivot", Translated(MakeCylinder(0.0035f, 0.0060f, 12), V3(0.0f, 0.0f, 0.0015f))}};
}

Parts Spoon(const SpoonShape& s) {
  // Oval bowl: a thin lathe shell stretched to an oval; the handle rises from it and comes down.
  std::vector<V2> shell;
  const float radius = s.bowl_radius, depth = s.bowl_depth, wall = s.wall;
  for (int i = 0; i <= 7; ++i) {
    const float t = 0.5f * kPi * i / 7;
    shell.emplace_back(radius * std::sin(t), depth * (1.0f - std::cos(t)));
  }
  shell.emplace_back(radius - 0.0006f, depth + 0.0006f);
  for (int i = 7; i >= 0; --i) {
    const float t = 0.5f * kPi * i / 7;
    shell.emplace_back((radius - wall) * std::sin(t), wall + (depth - wall) * (1.0f - std::cos(t)));
  }
  shell.front().x() = 0.0f;
  shell.back().x() = 0.0f;
  Eigen::Affine3f oval = Eigen::Affine3f::Identity();
  oval.linear() = V3(s.bowl_oval.x(), s.bowl_oval.y(), 1.0f).asDiagonal();
  TriangleMesh bowl = Transformed(MakeLathe(shell, Lathe(32, 50.0f)), oval);
  const std::vector<std::array<float, 4>> handle = {
      // x, half width, half height, z
      {0.0205f, 0.0032f, 0.0016f, 0.0090f}, {0.030f, 0.0030f, 0.0016f, 0.0112f},
      {0.045f, 0.0034f, 0.0016f, 0.0125f},  {0.065f, 0.0042f, 0.0016f, 0.0118f},
      {0.090f, 0.0052f, 0.0016f, 0.0095f},  {0.115f, 0.0060f, 0.0016f, 0.0070f},
      {0.140f, 0.0066f, 0.0016f, 0.0050f},  {0.158f, 0.0062f, 0.0016f, 0.0040f},
      {0.166f, 0.0040f, 0.0016f, 0.0037f}};
  return {{"bowl", bowl}, {"handle", HandleSweep(handle, s.handle_scale, 3.0f)}};
}

Parts Fork(const ForkShape& s) {
  const std::vector<V2> head_outline = {
      {0.000f, -0.0040f}, {0.012f, -0.0070f}, {0.025f, -0.0123f}, {0.063f, -0.0123f},
      {0.065f, -0.0100f}, {0.065f, -0.0078f}, {0.032f, -0.0078f}, {0.032f, -0.0056f},
      {0.065f, -0.0056f}, {0.065f, -0.0011f}, {0.032f, -0.0011f}, {0.032f, 0.0011f},
      {0.065f, 0.0011f},  {0.065f, 0.0056f},  {0.032f, 0.0056f},  {0.032f, 0.0078f},
      {0.065f, 0.0078f},  {0.065f, 0.0100f},  {0.063f, 0.0123f},  {0.025f, 0.0123f},
      {0.012f, 0.0070f},  {0.000f, 0.0040f}};
  const std::vector<std::array<float, 4>> handle = {
      // x, half width, half height, z
      {0.004f, 0.0036f, 0.0017f, 0.0017f},  {-0.010f, 0.0034f, 0.0017f, 0.0040f},
      {-0.030f, 0.0038f, 0.0017f, 0.0070f}, {-0.055f, 0.0048f, 0.0017f, 0.0072f},
      {-0.080f, 0.0056f, 0.0017f, 0.0062f}, {-0.105f, 0.0063f, 0.0017f, 0.0050f},
      {-0.118f, 0.0060f, 0.0017f, 0.0045f}, {-0.125f, 0.0040f, 0.0017f, 0.0043f}};
  return {{"head", MakeExtrusion(Scaled2D(head_outline, s.head_scale), 0.0f, 0.0025f)},
          {"handle", HandleSweep(handle, s.handle_scale, 3.0f)}};
}

Parts Toothbrush(const ToothbrushShape& s) {
  const std::vector<std::array<float, 4>> handle = {
      // x, half width, half height, z
      {0.000f, 0.0055f, 0.0045f, 0.0060f}, {0.010f, 0.0068f, 0.0058f, 0.0062f},
      {0.040f, 0.0070f, 0.0062f, 0.0063f}, {0.080f, 0.0062f, 0.0055f, 0.0062f},
      {0.110f, 0.0048f, 0.0042f, 0.0058f}, {0.130f, 0.0032f, 0.0028f, 0.0050f},
      {0.145f, 0.0028f, 0.0024f, 0.0046f}, {0.160f, 0.0034f, 0.0024f, 0.0045f}};
  std::vector<SweepSection> path;
  for (const auto& r : handle) {
    path.push_back({V3(r[0] * s.length_scale, 0.0f, r[3]), r[1] * s.handle_section.x(),
                    r[2] * s.handle_section.y()});
  }
  SweepOptions options;
  options.segments = 14;
  options.exponent = 2.4f;
  const V2& head_scale = s.head_scale;
  TriangleMesh head =
      Translated(MakeSuperellipsoid(V3(0.015f * head_scale.x(), 0.006f * head_scale.y(), 0.0026f),
                                    0.4f, 0.35f, 20, 8),
                 V3(0.171f * s.length_scale, 0.0f, 0.0046f));
  TriangleMesh bristles = Box(V3(0.026f * head_scale.x(), 0.0105f * head_scale.y(), 0.0105f),
                              V3(0.1715f * s.length_scale, 0.0f, 0.0117f));
  return {{"handle", MakeSweep(path, options)}, {"head", head}, {"bristles", bristles}};
}

Parts Screwdriver(const ScrewdriverShape& s) {
  const std::vector<V2> grip = {
      {0.0f, 0.0f},      {0.011f, 0.0f},    {0.0135f, 0.003f}, {0.0145f, 0.008f}, {0.0145f, 0.070f},
      {0.0137f, 0.080f}, {0.0110f, 0.089f}, {0.0088f, 0.097f}, {0.0078f, 0.104f}, {0.0f, 0.104f}};
  LatheOptions grip_options = Lathe(48, 40.0f);
  grip_options.lobes = s.grip_flutes;
  grip_options.lobe_depth = 0.12f;
  TriangleMesh handle = MakeLathe(Scaled2D(grip, s.grip_scale), grip_options);
  const float shaft_start = 0.100f * s.grip_scale.y();  // buried in the grip
  TriangleMesh shaft =
      Translated(MakeCylinder(s.shaft_radius, s.shaft_length, 12), V3(0.0f, 0.0f, shaft_start));
  const float tip_z = shaft_start + s.shaft_length + 0.0005f;
  TriangleMesh tip = Box(V3(0.0058f, 0.0012f, 0.009f), V3(0.0f, 0.0f, tip_z));
  if (s.cross_tip) {
    tip = Box(V3(0.0050f, 0.0014f, 0.008f), V3(0.0f, 0.0f, tip_z));
    AppendMesh(tip, Box(V3(0.0014f, 0.0050f, 0.008f), V3(0.0f, 0.0f, tip_z)));
  }
  return {{"handle", AxisAlongX(handle)}, {"shaft", AxisAlongX(shaft)}, {"tip", AxisAlongX(tip)}};
}

Parts Marker(const MarkerShape& s) {
  const std::vector<V2> body = {
      {0.0f, 0.0f}, {0.0085f, 0.0f}, {0.0095f, 0.0015f}, {0.0095f, 0.0950f}, {0.0f, 0.0950f}};
  const std::vector<V2> cap = {{0.0f, 0.085f},     {0.0105f, 0.085f},  {0.0105f, 0.128f},
                               {0.0098f, 0.1320f}, {0.0085f, 0.1350f}, {0.0f, 0.1350f}};
  // The clip sits at local -x, which the lay-down rotation turns to the top.
  TriangleMesh clip = Box(V3(0.0030f, 0.0050f, 0.030f), V3(-0.0112f, 0.0f, 0.113f));
  return {{"barrel", AxisAlongX(Scaled(MakeLathe(body, Lathe(24)), s.scale))},
          {"cap", AxisAlongX(Scaled(MakeLathe(cap, Lathe(24)), s.scale))},
          {"clip", AxisAlongX(Scaled(clip, s.scale))}};
}

Parts Cup(const CupShape& s) {
  std::vector<V2> profile = {{0.0f, 0.0f},       {0.0250f, 0.0f},    {0.0256f, 0.0008f},
                             {0.0355f, 0.0890f}, {0.0362f, 0.0900f}, {0.0362f, 0.0912f},
                             {0.0352f, 0.0921f}, {0.0338f, 0.0918f}, {0.0330f, 0.0905f},
                             {0.0330f, 0.0890f}, {0.0231f, 0.0035f}, {0.0f, 0.0035f}};
  for (auto& p : profile) {  // every point is at the base or at the rim
    p.x() *= p.y() < 0.045f ? s.base_scale : s.rim_scale;
    p.y() *= s.height_scale;
  }
  return {{"cup", MakeLathe(profile, Lathe(40, 40.0f))}};
}

Parts Bowl(const BowlShape& s) {
  std::vector<V2> profile = {{0.0f, 0.003f}, {0.029f, 0.003f}, {0.030f, 0.0f}, {0.035f, 0.0f}};
  for (int i = 0; i <= 10; ++i) {  // outer wall, from the foot up to the rim
    const float z = 0.006f + 0.052f * i / 10;
    profile.emplace_back(
        0.037f + 0.038f * std::sqrt(std::max(0.0f, 1.0f - std::pow((0.058f - z) / 0.052f, 2.0f))),
        z);
  }
  profile.emplace_back(0.0748f, 0.0596f);
  profile.emplace_back(0.0735f, 0.0606f);
  profile.emplace_back(0.0718f, 0.0604f);
  profile.emplace_back(0.0705f, 0.0592f);
  for (int i = 10; i >= 0; --i) {  // inner wall, from the rim down to the centre
    const float z = 0.009f + 0.049f * i / 10;
    const float r =
        0.070f * std::pow(std::max(0.0f, 1.0f - std::pow((0.058f - z) / 0.049f, 2.0f)), 0.35f);
    profile.emplace_back(i == 0 ? 0.0f : r, z);
  }
  return {{"bowl", MakeLathe(Scaled2D(profile, s.scale), Lathe(48, 40.0f))}};
}

Parts CardboardBox(const BoxShape& s) {
  return {{"box", Box(s.size, V3(0.0f, 0.0f, 0.5f * s.size.z()))}};
}

Parts Can(const CanShape& s) {
  const std::vector<V2> profile = {{0.0f, 0.0045f},    {0.018f, 0.0035f},  {0.0255f, 0.0015f},
                                   {0.0275f, 0.0f},    {0.0295f, 0.0f},    {0.0315f, 0.003f},
                                   {0.0330f, 0.011f},  {0.0330f, 0.111f},  {0.0308f, 0.1175f},
                                   {0.0308f, 0.1212f}, {0.0302f, 0.1220f}, {0.0294f, 0.1218f},
                                   {0.0290f, 0.1190f}, {0.0280f, 0.1184f}, {0.0f, 0.1184f}};
  TriangleMesh tab =
      Box(V3(0.020f, 0.011f, 0.0012f), V3(0.008f * s.scale.x(), 0.0f, 0.1188f * s.scale.y()));
  return {{"can", MakeLathe(Scaled2D(profile, s.scale), Lathe(40, 30.0f))}, {"tab", tab}};
}

Parts Lemon(const LemonShape& s) {
  const float end = s.half_length + s.tip, span = s.half_length + 0.0002f;
  std::vector<V2> profile = {{0.0f, -end}};
  const int n = 18;
  for (int i = 0; i <= n; ++i) {
    const float z = -s.half_length * std::cos(kPi * i / n);
    profile.emplace_back(
        std::max(s.tip_radius,
                 s.radius * std::pow(std::max(0.0f, 1.0f - (z / span) * (z / span)), s.fullness)),
        z);
  }
  profile.emplace_back(0.0f, end);
  return {{"fruit", AxisAlongX(MakeLathe(profile, Lathe(32, 70.0f)))}};
}

Parts Orange(const OrangeShape& s) {
  std::vector<V2> profile;
  const int n = 18;
  for (int i = 0; i <= n; ++i) {
    const float t = kPi * i / n;
    const float z =
        -s.half_height * std::cos(t) - s.navel * std::exp(-std::pow((kPi - t) / 0.3f, 2.0f));
    profile.emplace_back(i == 0 || i == n ? 0.0f : s.radius * std::sin(t), z);
  }
  return {{"fruit", MakeLathe(profile, Lathe(32, 70.0f))}};
}

Parts Ball(const BallShape& s) {
  return {{"ball", MakeEllipsoid(V3(s.radius, s.radius, s.radius), 32, 16)}};
}

Parts Hairbrush(const HairbrushShape& s) {
  const float hx = s.head_scale.x(), hy = s.head_scale.y();
  Parts parts;
  parts.push_back(
      {"head", MakeExtrusion(EllipseOutline(0.048f * hx, 0.034f * hy, 36), 0.0f, 0.012f)});
  parts.push_back(
      {"cushion", MakeExtrusion(EllipseOutline(0.043f * hx, 0.029f * hy, 36), 0.011f, 0.016f)});
  TriangleMesh bristles;
  for (int row = -3; row <= 3; ++row) {
    for (int col = -5; col <= 5; ++col) {
      const float x = 0.0072f * col + (row % 2 == 0 ? 0.0f : 0.0036f), y = 0.0070f * row;
      if (std::pow(x / (0.039f * hx), 2.0f) + std::pow(y / (0.025f * hy), 2.0f) > 1.0f) continue;
      AppendMesh(bristles, Translated(MakeCylinder(0.0011f, 0.0145f, 6), V3(x, y, 0.0150f)));
    }
  }
  parts.push_back({"bristles", bristles});
  const std::vector<std::array<float, 3>> handle = {
      // x, half width, z
      {-0.040f, 0.0090f, 0.0070f}, {-0.055f, 0.0080f, 0.0072f}, {-0.080f, 0.0095f, 0.0074f},
      {-0.120f, 0.0120f, 0.0075f}, {-0.150f, 0.0135f, 0.0075f}, {-0.162f, 0.0120f, 0.0075f},
      {-0.166f, 0.0080f, 0.0075f}};
  std::vector<SweepSection> path;
  for (const auto& r : handle) {
    path.push_back({V3(r[0] * s.handle_scale.x(), 0.0f, r[2]), r[1] * s.handle_scale.y(), 0.0070f});
  }
  SweepOptions options;
  options.segments = 16;
  options.exponent = 3.0f;
  parts.push_back({"handle", MakeSweep(path, options)});
  return parts;
}

Parts Spatula(const SpatulaShape& s) {
  const std::vector<V2> blade_outline = {{0.000f, -0.0210f}, {0.082f, -0.0355f}, {0.092f, -0.0372f},
                                         {0.099f, -0.0340f}, {0.102f, -0.0200f}, {0.103f, 0.0000f},
                                         {0.102f, 0.0200f},  {0.099f, 0.0340f},  {0.092f, 0.0372f},
                                         {0.082f, 0.0355f},  {0.000f, 0.0210f}};
  const std::vector<std::array<float, 4>> handle = {
      // x, half width, half height, z
      {0.006f, 0.0075f, 0.0012f, 0.0013f},  {-0.012f, 0.0055f, 0.0025f, 0.0040f},
      {-0.030f, 0.0050f, 0.0032f, 0.0085f}, {-0.050f, 0.0070f, 0.0050f, 0.0120f},
      {-0.090f, 0.0095f, 0.0062f, 0.0115f}, {-0.140f, 0.0110f, 0.0068f, 0.0100f},
      {-0.170f, 0.0112f, 0.0068f, 0.0092f}, {-0.178f, 0.0080f, 0.0055f, 0.0090f}};
  return {{"blade", MakeExtrusion(Scaled2D(blade_outline, s.blade_scale), 0.0f, 0.0025f)},
          {"handle", HandleSweep(handle, s.handle_scale, 2.5f)}};
}

Parts Wrench(const WrenchShape& s) {
  // Right head (lower shaft edge -> round the +x end -> upper edge), then the left head mirrored
  // and walked backwards (upper edge -> round the -x end -> lower edge); the straight shaft edges
  // are the closing segments between the two heads.
  const float half_shaft = s.half_shaft, centre = s.head_offset;
  std::vector<V2> outline =
      WrenchHead(centre, s.right.radius, half_shaft, s.right.jaw_width, s.right.jaw_depth);
  std::vector<V2> left =
      WrenchHead(centre, s.left.radius, half_shaft, s.left.jaw_width, s.left.jaw_depth);
  for (auto& p : left) p.x() = -p.x();
  outline.insert(outline.end(), left.rbegin(), left.rend());
  return {{"wrench", MakeExtrusion(outline, 0.0f, s.thickness)}};
}

Parts Remote(const RemoteShape& s) {
  Parts parts;
  parts.push_back({"body", Translated(MakeSuperellipsoid(s.half_extents, s.roundness.x(),
                                                         s.roundness.y(), 40, 14),
                                      V3(0.0f, 0.0f, s.half_extents.z()))});
  TriangleMesh buttons;
  for (int row = 0; row < s.button_rows; ++row) {
    for (int col = -1; col <= 1; ++col) {
      AppendMesh(buttons, Translated(MakeCylinder(s.button_radius, 0.0045f, 10),
                                     V3(s.first_row_x + s.button_pitch.x() * row,
                                        s.button_pitch.y() * col, s.button_z)));
    }
  }
  AppendMesh(buttons,
             Translated(MakeCylinder(0.0050f, 0.0045f, 12), V3(s.big_button_x, 0.0f, s.button_z)));
  parts.push_back({"buttons", buttons});
  return parts;
}

Parts Stapler(const StaplerShape& s) {
  const std::vector<V2> arm_side = {{-0.075f, 0.0050f}, {-0.052f, 0.0050f},  {-0.045f, 0.0220f},
                                    {0.060f, 0.0200f},  {0.070f, 0.0150f},   {0.076f, 0.0180f},
                                    {0.0755f, 0.0300f}, {0.0620f, 0.0400f},  {0.000f, 0.0465f},
                                    {-0.060f, 0.0495f}, {-0.0725f, 0.0460f}, {-0.0760f, 0.0380f}};
  const TriangleMesh base =
      MakeExtrusion(RoundedRectangleOutline(0.152f, 0.038f, 0.008f, 4), 0.0f, 0.008f);
  return {{"base", Scaled(base, s.scale)},
          {"arm", Scaled(ExtrudeSideView(arm_side, 0.0165f), s.scale)},
          {"anvil", Scaled(Box(V3(0.030f, 0.020f, 0.0025f), V3(0.058f, 0.0f, 0.0080f)), s.scale)}};
}

Parts GlassesCase(const CaseShape& s) {
  const V3& k = s.scale;
  const float vertical = s.roundness.x(), horizontal = s.roundness.y();
  TriangleMesh shell =
      Translated(MakeSuperellipsoid(V3(0.080f * k.x(), 0.0295f * k.y(), 0.0195f * k.z()), vertical,
                                    horizontal, 40, 16),
                 V3(0.0f, 0.0f, 0.0195f * k.z()));
  // The lid's seam: a 2 mm band standing 0.4 mm proud of the shell's widest section.
  TriangleMesh seam =
      MakeExtrusion(SuperellipseOutline(0.0804f * k.x(), 0.0299f * k.y(), horizontal, 48),
                    0.0185f * k.z(), 0.0205f * k.z());
  if (!s.hinge) return {{"shell", shell}, {"seam", seam}};
  TriangleMesh hinge =
      Transformed(MakeCylinder(0.0024f, 0.050f * k.x(), 10),
                  Eigen::Translation3f(-0.025f * k.x(), -0.0290f * k.y(), 0.0195f * k.z()) *
                      Rotation(90.0f, V3::UnitY()));
  return {{"shell", shell}, {"seam", seam}, {"hinge", hinge}};
}

Parts Sponge(const SpongeShape& s) {
  const V3& foam = s.half_extents;
  Parts parts = {{"foam", Translated(MakeSuperellipsoid(foam, s.roundness, s.roundness, 32, 10),
                                     V3(0.0f, 0.0f, foam.z()))}};
  if (s.pad > 0.0f) {  // sunk 1 mm into the foam
    parts.push_back({"scour_pad", Translated(MakeSuperellipsoid(V3(foam.x(), foam.y(), s.pad),
                                                                s.roundness, s.roundness, 32, 8),
                                             V3(0.0f, 0.0f, 2.0f * foam.z() + s.pad - 0.001f))});
  }
  return parts;
}

// ------------------------------------------------------------------------------------------------
// Source objects (Cornell-like pre-training set): blocks, prisms, discs, cones, capsules, rings.

Shape Block(const char* part, float x, float y, float z) {
  return [=] { return Single(part, Box(V3(x, y, z), V3(0, 0, 0.5f * z))); };
}

Shape Prism(const char* part, float circumradius, int sides, float height) {
  return
      [=] { return Single(part, MakeExtrusion(CircleOutline(circumradius, sides), 0.0f, height)); };
}

Shape Cylinder(const char* part, float radius, float height, int segments) {
  return [=] { return Single(part, MakeCylinder(radius, height, segments)); };
}

Shape Frustum(const char* part, float bottom_radius, float top_radius, float height, int segments) {
  return [=] { return Single(part, MakeFrustum(bottom_radius, top_radius, height, segments)); };
}

Shape LyingCylinder(const char* part, float radius, float length, int segments) {
  return [=] { return Single(part, AxisAlongX(MakeCylinder(radius, length, segments))); };
}

Shape LyingCapsule(float radius, float length, int segments, int cap_rings) {
  return [=] {
    return Single("capsule", AxisAlongX(MakeCapsule(radius, length, segments, cap_rings)));
  };
}

Shape Ellipsoid(const char* part, float rx, float ry, float rz, int segments, int rings) {
  return [=] { return Single(part, MakeEllipsoid(V3(rx, ry, rz), segments, rings)); };
}

Shape Torus(float major_radius, float minor_radius, int segments, int tube_segments) {
  return [=] {
    return Single("torus", MakeTorus(major_radius, minor_radius, segments, tube_segments));
  };
}

Shape Ring(float inner, float outer, float height, int segments, bool lying) {
  return [=] { return RingParts(inner, outer, height, segments, lying); };
}

Shape Star(float outer, float inner, float thickness) {
  return [=] { return StarParts(outer, inner, thickness); };
}

Shape Pyramid(float base, float height) {
  return [=] { return PyramidParts(base, height); };
}

Parts Wedge() {
  return Single("wedge",
                ExtrudeSideView({{-0.045f, 0.0f}, {0.045f, 0.0f}, {-0.045f, 0.045f}}, 0.0225f));
}

Parts TriangularPrism() {
  return Single("prism",
                ExtrudeEndView({{-0.02f, 0.0f}, {0.02f, 0.0f}, {0.0f, 0.045f}}, -0.06f, 0.06f));
}

Parts LBlock() {
  return Single("block", MakeExtrusion({{-0.045f, -0.035f},
                                        {0.045f, -0.035f},
                                        {0.045f, -0.005f},
                                        {-0.015f, -0.005f},
                                        {-0.015f, 0.035f},
                                        {-0.045f, 0.035f}},
                                       0.0f, 0.03f));
}

Parts TBar() {
  return Single("bar", MakeExtrusion({{-0.0725f, -0.0125f},
                                      {0.0475f, -0.0125f},
                                      {0.0475f, -0.040f},
                                      {0.0725f, -0.040f},
                                      {0.0725f, 0.040f},
                                      {0.0475f, 0.040f},
                                      {0.0475f, 0.0125f},
                                      {-0.0725f, 0.0125f}},
                                     0.0f, 0.02f));
}

Parts CrossBlock() {
  return Single("block", MakeExtrusion({{-0.0125f, -0.04f},
                                        {0.0125f, -0.04f},
                                        {0.0125f, -0.0125f},
                                        {0.04f, -0.0125f},
                                        {0.04f, 0.0125f},
                                        {0.0125f, 0.0125f},
                                        {0.0125f, 0.04f},
                                        {-0.0125f, 0.04f},
                                        {-0.0125f, 0.0125f},
                                        {-0.04f, 0.0125f},
                                        {-0.04f, -0.0125f},
                                        {-0.0125f, -0.0125f}},
                                       0.0f, 0.025f));
}

Parts Horseshoe() {
  std::vector<V2> outline;
  AppendArc(outline, V2::Zero(), 0.040f, -125.0f, 125.0f, 28);
  AppendArc(outline, V2::Zero(), 0.025f, 125.0f, -125.0f, 20);
  return {{"horseshoe", MakeExtrusion(outline, 0.0f, 0.015f)}};
}

Parts Tray() {
  const float length = 0.110f, width = 0.080f, height = 0.030f, wall = 0.004f;
  return {
      {"floor", Box(V3(length - 0.002f, width - 0.002f, 0.0040f), V3(0.0f, 0.0f, 0.0025f))},
      {"wall_front", Box(V3(length, wall, height), V3(0.0f, 0.5f * (width - wall), 0.5f * height))},
      {"wall_back", Box(V3(length, wall, height), V3(0.0f, -0.5f * (width - wall), 0.5f * height))},
      // Side walls sit 0.5 mm inside the others' faces: no coincident, z-fighting faces.
      {"wall_left", Box(V3(wall, width - 0.001f, height - 0.001f),
                        V3(-0.5f * (length - wall) + 0.0005f, 0.0f, 0.5f * height))},
      {"wall_right", Box(V3(wall, width - 0.001f, height - 0.001f),
                         V3(0.5f * (length - wall) - 0.0005f, 0.0f, 0.5f * height))}};
}

Parts Paddle() {
  return {{"disc", Translated(MakeCylinder(0.035f, 0.010f, 40), V3(0.050f, 0.0f, 0.0f))},
          {"handle", Box(V3(0.100f, 0.014f, 0.009f), V3(-0.020f, 0.0f, 0.005f))}};
}

Parts Mallet() {
  TriangleMesh head =
      Transformed(MakeCylinder(0.020f, 0.090f, 32),
                  Eigen::Translation3f(0.080f, 0.045f, 0.020f) * Rotation(90.0f, V3::UnitX()));
  TriangleMesh handle =
      Translated(AxisAlongX(MakeCylinder(0.008f, 0.165f, 16)), V3(-0.080f, 0.0f, 0.020f));
  return {{"head", head}, {"handle", handle}};
}

Parts Egg() {
  std::vector<V2> profile;
  const int n = 18;
  for (int i = 0; i <= n; ++i) {
    const float t = kPi * i / n;
    profile.emplace_back(
        i == 0 || i == n ? 0.0f : 0.022f * std::sin(t) * (1.0f + 0.10f * std::cos(t)),
        -0.029f * std::cos(t));
  }
  return {{"egg", AxisAlongX(MakeLathe(profile, Lathe(28, 70.0f)))}};
}

Parts Dome() {
  std::vector<V2> profile = {{0.0f, 0.0f}};
  AppendArc(profile, V2::Zero(), 0.032f, 0.0f, 90.0f, 10);
  profile.back() = V2(0.0f, 0.032f);
  return {{"dome", MakeLathe(profile, Lathe(32))}};
}

}  // namespace eta::sim::shapes
