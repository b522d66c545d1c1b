#include "sim/assets/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "engine/core/error.hpp"

namespace eta::sim {
namespace {

constexpr double kPi = std::numbers::pi;

double SignedArea(const std::vector<Eigen::Vector2f>& polygon) {
  double twice_area = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d a = polygon[i].cast<double>();
    const Eigen::Vector2d b = polygon[(i + 1) % polygon.size()].cast<double>();
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice_area;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double TurnDegrees(const Eigen::Vector2f& from, const Eigen::Vector2f& to) {
  const Eigen::Vector2d a = from.cast<double>().normalized(), b = to.cast<double>().normalized();
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / kPi;
}

// Removes consecutive duplicates (and a closing duplicate) from a polyline.
std::vector<Eigen::Vector2f> WithoutDuplicates(const std::vector<Eigen::Vector2f>& points,
                                               bool cyclic) {
  std::vector<Eigen::Vector2f> out;
  for (const auto& p : points) {
    if (out.empty() || (p - out.back()).norm() > 1e-7f) out.push_back(p);
  }
  if (cyclic) {
    while (out.size() > 1 && (out.front() - out.back()).norm() <= 1e-7f) out.pop_back();
  }
  return out;
}

// Splits a polyline of `count` points into runs of consecutive points between creases. For cyclic
// polylines without any crease, returns one run flagged as wrapping around.
struct Run {
  std::vector<size_t> points;
  bool wraps = false;
};
std::vector<Run> SplitAtCreases(size_t count, bool cyclic, const std::vector<bool>& crease) {
  std::vector<Run> runs;
  if (!cyclic) {
    Run run;
    run.points.push_back(0);
    for (size_t i = 1; i < count; ++i) {
      run.points.push_back(i);
      if (i + 1 < count && crease[i]) {
        runs.push_back(run);
        run.points = {i};
      }
    }
    runs.push_back(run);
    return runs;
  }
  const auto first = std::find(crease.begin(), crease.end(), true);
  if (first == crease.end()) {
    Run run;
    for (size_t i = 0; i < count; ++i) run.points.push_back(i);
    run.wraps = true;
    runs.push_back(run);
    return runs;
  }
  const size_t start = static_cast<size_t>(first - crease.begin());
  Run run;
  run.points.push_back(start);
  for (size_t step = 1; step <= count; ++step) {
    const size_t i = (start + step) % count;
    run.points.push_back(i);
    if (crease[i]) {
      runs.push_back(run);
      run.points = {i};
    }
  }
  return runs;
}

void AddTriangle(TriangleMesh& mesh, uint32_t a, uint32_t b, uint32_t c) {
  if (a == b || b == c || a == c) return;
  mesh.indices.insert(mesh.indices.end(), {a, b, c});
}

uint32_t AddVertex(TriangleMesh& mesh, const Eigen::Vector3f& p) {
  mesh.positions.push_back(p);
  return static_cast<uint32_t>(mesh.positions.size() - 1);
}

// Point inside or on triangle abc (counter-clockwise).
bool InTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                const Eigen::Vector2d& c) {
  return Cross(b - a, p - a) >= 0.0 && Cross(c - b, p - b) >= 0.0 && Cross(a - c, p - c) >= 0.0;
}

}  // namespace

TriangleMesh MakeLathe(const std::vector<Eigen::Vector2f>& input, const LatheOptions& options) {
  const bool closed = options.closed_profile;
  if (options.segments < 3) Fail(ErrorKind::kInvalid, "MakeLathe", "needs at least 3 segments");
  std::vector<Eigen::Vector2f> profile = WithoutDuplicates(input, closed);
  if (profile.size() < 3) {
    Fail(ErrorKind::kInvalid, "MakeLathe",
         "profile needs at least 3 distinct points, got " + std::to_string(profile.size()));
  }
  for (size_t i = 0; i < profile.size(); ++i) {
    const bool end = !closed && (i == 0 || i + 1 == profile.size());
    if (end) {
      if (std::abs(profile[i].x()) > 1e-7f) {
        Fail(ErrorKind::kInvalid, "MakeLathe",
             "an open profile must start and end on the axis (r = 0), point " + std::to_string(i) +
                 " has r = " + std::to_string(profile[i].x()));
      }
      profile[i].x() = 0.0f;
    } else if (!(profile[i].x() > 1e-7f) || !profile[i].allFinite()) {
      Fail(ErrorKind::kInvalid, "MakeLathe",
           "profile point " + std::to_string(i) + " must have a positive, finite radius");
    }
  }
  // Counter-clockwise in the (r, z) half-plane means outward faces (the axis closes open profiles).
  if (SignedArea(profile) < 0.0) std::reverse(profile.begin(), profile.end());

  const size_t n = profile.size();
  const size_t segment_count = closed ? n : n - 1;
  auto direction = [&](size_t segment) -> Eigen::Vector2f {
    return profile[(segment + 1) % n] - profile[segment];
  };
  std::vector<bool> crease(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (!closed && (i == 0 || i + 1 == n)) continue;
    const size_t before = (i + segment_count - 1) % segment_count;
    crease[i] = TurnDegrees(direction(before), direction(i)) > options.crease_degrees;
  }

  const int segments = options.segments;
  auto ring_point = [&](const Eigen::Vector2f& q, int k) -> Eigen::Vector3f {
    const double angle = 2.0 * kPi * k / segments;
    double radius = q.x();
    if (options.lobes > 0) {
      radius *= 1.0 - options.lobe_depth * (0.5 - 0.5 * std::cos(options.lobes * angle));
    }
    return Eigen::Vector3f(static_cast<float>(radius * std::cos(angle)),
                           static_cast<float>(radius * std::sin(angle)), q.y());
  };

  // At a pole the surface is smooth (sphere, flat disc) when the profile leaves the axis at a
  // shallow angle: one shared vertex. A steep departure is an apex (cone tip): one vertex per
  // facet, so each facet keeps its own normal instead of a smeared average.
  auto is_apex = [&](size_t index) {
    const Eigen::Vector2f neighbour = profile[index == 0 ? 1 : index - 1];
    const Eigen::Vector2f d = neighbour - profile[index];
    return std::atan2(std::abs(d.y()), std::abs(d.x())) * 180.0 / kPi > options.crease_degrees;
  };
  TriangleMesh mesh;
  for (const Run& run : SplitAtCreases(n, closed, crease)) {
    TriangleMesh band;
    struct Ring {
      std::vector<uint32_t> vertices;
      bool pole = false;  // one shared vertex
      bool apex = false;  // one vertex per facet, all at the same point
    };
    std::vector<Ring> rings;
    for (size_t index : run.points) {
      const Eigen::Vector2f& q = profile[index];
      Ring ring;
      if (q.x() == 0.0f && !is_apex(index)) {
        ring.pole = true;
        ring.vertices.push_back(AddVertex(band, Eigen::Vector3f(0.0f, 0.0f, q.y())));
      } else {
        ring.apex = q.x() == 0.0f;
        for (int k = 0; k < segments; ++k)
          ring.vertices.push_back(AddVertex(band, ring_point(q, k)));
      }
      rings.push_back(std::move(ring));
    }
    const size_t strips = run.wraps ? rings.size() : rings.size() - 1;
    for (size_t j = 0; j < strips; ++j) {
      const Ring& lower = rings[j];
      const Ring& upper = rings[(j + 1) % rings.size()];
      for (int k = 0; k < segments; ++k) {
        const int k1 = (k + 1) % segments;
        const uint32_t a0 = lower.pole ? lower.vertices[0] : lower.vertices[k];
        const uint32_t a1 = lower.pole ? lower.vertices[0] : lower.vertices[k1];
        const uint32_t b0 = upper.pole ? upper.vertices[0] : upper.vertices[k];
        const uint32_t b1 = upper.pole ? upper.vertices[0] : upper.vertices[k1];
        if (!lower.apex) AddTriangle(band, a0, a1, b1);
        if (!upper.apex) AddTriangle(band, a0, b1, b0);
        if (lower.apex && upper.apex) {
          Fail(ErrorKind::kInvalid, "MakeLathe", "profile runs along the axis");
        }
      }
    }
    band.ComputeNormals();
    AppendMesh(mesh, band);
  }
  return mesh;
}

TriangleMesh MakeCylinder(float radius, float height, int segments) {
  LatheOptions options;
  options.segments = segments;
  return MakeLathe({{0.0f, 0.0f}, {radius, 0.0f}, {radius, height}, {0.0f, height}}, options);
}

TriangleMesh MakeFrustum(float bottom_radius, float top_radius, float height, int segments) {
  LatheOptions options;
  options.segments = segments;
  if (top_radius <= 0.0f)
    return MakeLathe({{0.0f, 0.0f}, {bottom_radius, 0.0f}, {0.0f, height}}, options);
  return MakeLathe({{0.0f, 0.0f}, {bottom_radius, 0.0f}, {top_radius, height}, {0.0f, height}},
                   options);
}

TriangleMesh MakeCapsule(float radius, float length, int segments, int cap_rings) {
  std::vector<Eigen::Vector2f> profile;
  for (int i = 0; i <= cap_rings; ++i) {
    const double a = -kPi / 2 + (kPi / 2) * i / cap_rings;
    profile.emplace_back(i == 0 ? 0.0f : static_cast<float>(radius * std::cos(a)),
                         static_cast<float>(-length / 2 + radius * std::sin(a)));
  }
  for (int i = 0; i <= cap_rings; ++i) {
    const double a = (kPi / 2) * i / cap_rings;
    profile.emplace_back(i == cap_rings ? 0.0f : static_cast<float>(radius * std::cos(a)),
                         static_cast<float>(length / 2 + radius * std::sin(a)));
  }
  LatheOptions options;
  options.segments = segments;
  return MakeLathe(profile, options);
}

TriangleMesh MakeTorus(float major_radius, float minor_radius, int segments, int tube_segments) {
  std::vector<Eigen::Vector2f> profile;
  for (int i = 0; i < tube_segments; ++i) {
    const double a = 2.0 * kPi * i / tube_segments;
    profile.emplace_back(static_cast<float>(major_radius + minor_radius * std::cos(a)),
                         static_cast<float>(minor_radius * std::sin(a)));
  }
  LatheOptions options;
  options.segments = segments;
  options.closed_profile = true;
  options.crease_degrees = 180.0f;
  return MakeLathe(profile, options);
}

TriangleMesh MakeSuperellipsoid(const Eigen::Vector3f& radii, float e_vertical, float e_horizontal,
                                int segments, int rings) {
  if (segments < 3 || rings < 2) {
    Fail(ErrorKind::kInvalid, "MakeSuperellipsoid", "needs at least 3 segments and 2 rings");
  }
  auto signed_power = [](double value, double exponent) {
    return std::copysign(std::pow(std::abs(value), exponent), value);
  };
  TriangleMesh mesh;
  const uint32_t bottom = AddVertex(mesh, Eigen::Vector3f(0.0f, 0.0f, -radii.z()));
  std::vector<std::vector<uint32_t>> grid;
  for (int j = 1; j < rings; ++j) {
    const double eta = -kPi / 2 + kPi * j / rings;
    const double c = signed_power(std::cos(eta), e_vertical);
    const double z = signed_power(std::sin(eta), e_vertical);
    std::vector<uint32_t> ring;
    for (int k = 0; k < segments; ++k) {
      const double omega = 2.0 * kPi * k / segments;
      ring.push_back(AddVertex(
          mesh, Eigen::Vector3f(
                    static_cast<float>(radii.x() * c * signed_power(std::cos(omega), e_horizontal)),
                    static_cast<float>(radii.y() * c * signed_power(std::sin(omega), e_horizontal)),
                    static_cast<float>(radii.z() * z))));
    }
    grid.push_back(std::move(ring));
  }
  const uint32_t top = AddVertex(mesh, Eigen::Vector3f(0.0f, 0.0f, radii.z()));
  for (int k = 0; k < segments; ++k) {
    const int k1 = (k + 1) % segments;
    AddTriangle(mesh, bottom, grid.front()[k1], grid.front()[k]);
    for (size_t j = 0; j + 1 < grid.size(); ++j) {
      // Quads of flat, boxy superellipsoids are far from planar: pick the diagonal whose two
      // triangles both face outward (judged against the shape's outward direction at the quad).
      const uint32_t a = grid[j][k], b = grid[j][k1], c = grid[j + 1][k1], d = grid[j + 1][k];
      const Eigen::Vector3f centre =
          0.25f * (mesh.positions[a] + mesh.positions[b] + mesh.positions[c] + mesh.positions[d]);
      const Eigen::Vector3f outward = centre.cwiseQuotient(radii.cwiseProduct(radii));
      auto facing = [&](uint32_t p, uint32_t q, uint32_t r) {
        const Eigen::Vector3f n =
            (mesh.positions[q] - mesh.positions[p]).cross(mesh.positions[r] - mesh.positions[p]);
        return n.normalized().dot(outward.normalized());
      };
      if (std::min(facing(a, b, c), facing(a, c, d)) >=
          std::min(facing(a, b, d), facing(b, c, d))) {
        AddTriangle(mesh, a, b, c);
        AddTriangle(mesh, a, c, d);
      } else {
        AddTriangle(mesh, a, b, d);
        AddTriangle(mesh, b, c, d);
      }
    }
    AddTriangle(mesh, grid.back()[k], grid.back()[k1], top);
  }
  // Boxy exponents can leave an under-sampled, effectively sharp rim: normals with creases keep
  // every vertex normal on the side of its faces.
  return WithCreaseNormals(mesh, 60.0f);
}

TriangleMesh MakeEllipsoid(const Eigen::Vector3f& radii, int segments, int rings) {
  return MakeSuperellipsoid(radii, 1.0f, 1.0f, segments, rings);
}

std::vector<uint32_t> TriangulatePolygon(const std::vector<Eigen::Vector2f>& outline,
                                         std::vector<Eigen::Vector2f>* cleaned_out) {
  std::vector<Eigen::Vector2f> polygon = WithoutDuplicates(outline, true);
  // Drop collinear points (and zero-width spikes): they would give zero-area cap triangles.
  for (bool changed = true; changed && polygon.size() >= 3;) {
    changed = false;
    for (size_t i = 0; i < polygon.size() && polygon.size() >= 3; ++i) {
      const Eigen::Vector2d prev =
          polygon[(i + polygon.size() - 1) % polygon.size()].cast<double>();
      const Eigen::Vector2d here = polygon[i].cast<double>();
      const Eigen::Vector2d next = polygon[(i + 1) % polygon.size()].cast<double>();
      const Eigen::Vector2d e1 = here - prev, e2 = next - here;
      if (std::abs(Cross(e1, e2)) <= 1e-7 * e1.norm() * e2.norm()) {
        polygon.erase(polygon.begin() + static_cast<long>(i));
        changed = true;
      }
    }
  }
  if (polygon.size() < 3) {
    Fail(ErrorKind::kInvalid, "TriangulatePolygon", "outline has fewer than 3 distinct corners");
  }
  if (SignedArea(polygon) < 0.0) std::reverse(polygon.begin(), polygon.end());
  // Ear clipping happily "triangulates" a bow tie; refuse crossing edges up front.
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d a = polygon[i].cast<double>(),
                          b = polygon[(i + 1) % polygon.size()].cast<double>();
    for (size_t j = i + 2; j < polygon.size(); ++j) {
      if (i == 0 && j + 1 == polygon.size()) continue;  // neighbours through the closing edge
      const Eigen::Vector2d c = polygon[j].cast<double>(),
                            d = polygon[(j + 1) % polygon.size()].cast<double>();
      const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
      const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
      if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) &&
          ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
        Fail(ErrorKind::kInvalid, "TriangulatePolygon",
             "outline is not a simple polygon (edges " + std::to_string(i) + " and " +
                 std::to_string(j) + " cross)");
      }
    }
  }

  std::vector<Eigen::Vector2d> p;
  for (const auto& q : polygon) p.push_back(q.cast<double>());
  std::vector<uint32_t> remaining(p.size());
  for (size_t i = 0; i < p.size(); ++i) remaining[i] = static_cast<uint32_t>(i);
  std::vector<uint32_t> triangles;
  while (remaining.size() > 3) {
    bool clipped = false;
    for (size_t i = 0; i < remaining.size(); ++i) {
      const size_t m = remaining.size();
      const uint32_t a = remaining[(i + m - 1) % m], b = remaining[i], c = remaining[(i + 1) % m];
      if (Cross(p[b] - p[a], p[c] - p[b]) <= 0.0) continue;  // reflex or flat corner
      bool blocked = false;
      for (uint32_t other : remaining) {
        if (other == a || other == b || other == c) continue;
        if (p[other] == p[a] || p[other] == p[b] || p[other] == p[c]) continue;
        if (InTriangle(p[other], p[a], p[b], p[c])) {
          blocked = true;
          break;
        }
      }
      if (blocked) continue;
      triangles.insert(triangles.end(), {a, b, c});
      remaining.erase(remaining.begin() + static_cast<long>(i));
      clipped = true;
      break;
    }
    if (!clipped) {
      Fail(ErrorKind::kInvalid, "TriangulatePolygon",
           "outline is not a simple polygon (no ear left with " + std::to_string(remaining.size()) +
               " corners)");
    }
  }
  triangles.insert(triangles.end(), remaining.begin(), remaining.end());
  if (cleaned_out) *cleaned_out = std::move(polygon);
  return triangles;
}

TriangleMesh MakeExtrusion(const std::vector<Eigen::Vector2f>& outline, float z0, float z1,
                           float crease_degrees) {
  if (!(z1 != z0) || !std::isfinite(z0) || !std::isfinite(z1)) {
    Fail(ErrorKind::kInvalid, "MakeExtrusion", "needs two different, finite heights");
  }
  if (z1 < z0) std::swap(z0, z1);
  std::vector<Eigen::Vector2f> ring;
  const std::vector<uint32_t> cap = TriangulatePolygon(outline, &ring);
  const size_t n = ring.size();

  TriangleMesh mesh;
  TriangleMesh top, bottom;
  for (const auto& q : ring) {
    AddVertex(top, Eigen::Vector3f(q.x(), q.y(), z1));
    AddVertex(bottom, Eigen::Vector3f(q.x(), q.y(), z0));
  }
  for (size_t t = 0; t < cap.size(); t += 3) {
    AddTriangle(top, cap[t], cap[t + 1], cap[t + 2]);
    AddTriangle(bottom, cap[t], cap[t + 2], cap[t + 1]);
  }
  top.normals.assign(n, Eigen::Vector3f::UnitZ());
  bottom.normals.assign(n, -Eigen::Vector3f::UnitZ());
  AppendMesh(mesh, top);
  AppendMesh(mesh, bottom);

  std::vector<bool> crease(n);
  for (size_t i = 0; i < n; ++i) {
    crease[i] =
        TurnDegrees(ring[i] - ring[(i + n - 1) % n], ring[(i + 1) % n] - ring[i]) > crease_degrees;
  }
  for (const Run& run : SplitAtCreases(n, true, crease)) {
    TriangleMesh side;
    for (size_t index : run.points) {
      AddVertex(side, Eigen::Vector3f(ring[index].x(), ring[index].y(), z0));
      AddVertex(side, Eigen::Vector3f(ring[index].x(), ring[index].y(), z1));
    }
    const uint32_t count = static_cast<uint32_t>(run.points.size());
    const uint32_t strips = run.wraps ? count : count - 1;
    for (uint32_t j = 0; j < strips; ++j) {
      const uint32_t j1 = (j + 1) % count;
      const uint32_t b0 = 2 * j, t0 = 2 * j + 1, b1 = 2 * j1, t1 = 2 * j1 + 1;
      AddTriangle(side, b0, b1, t1);
      AddTriangle(side, b0, t1, t0);
    }
    side.ComputeNormals();
    AppendMesh(mesh, side);
  }
  return mesh;
}

TriangleMesh MakeSweep(const std::vector<SweepSection>& sections, const SweepOptions& options) {
  const bool closed = options.closed_path;
  const size_t m = sections.size();
  if (m < (closed ? 3u : 2u) || options.segments < 3) {
    Fail(ErrorKind::kInvalid, "MakeSweep",
         "needs at least " + std::to_string(closed ? 3 : 2) + " sections and 3 segments, got " +
             std::to_string(m) + " sections");
  }
  const double exponent = 2.0 / options.exponent;
  auto shape = [exponent](double value) {
    return std::copysign(std::pow(std::abs(value), exponent), value);
  };
  TriangleMesh side;
  std::vector<Eigen::Vector3f> tangents(m);
  const int segments = options.segments;
  for (size_t i = 0; i < m; ++i) {
    const Eigen::Vector3f& next =
        closed ? sections[(i + 1) % m].centre : sections[std::min(i + 1, m - 1)].centre;
    const Eigen::Vector3f& prev =
        closed ? sections[(i + m - 1) % m].centre : sections[i == 0 ? 0 : i - 1].centre;
    const Eigen::Vector3f tangent = next - prev;
    if (tangent.norm() < 1e-9f) {
      Fail(ErrorKind::kInvalid, "MakeSweep", "section " + std::to_string(i) + " repeats a centre");
    }
    const Eigen::Vector3f t = tangent.normalized();
    Eigen::Vector3f binormal = options.up_hint - options.up_hint.dot(t) * t;
    if (binormal.norm() < 1e-4f) {
      Fail(ErrorKind::kInvalid, "MakeSweep",
           "path tangent at section " + std::to_string(i) + " is parallel to the up hint");
    }
    binormal.normalize();
    const Eigen::Vector3f normal = binormal.cross(t);  // normal x binormal = tangent
    tangents[i] = t;
    for (int k = 0; k < segments; ++k) {
      const double angle = 2.0 * kPi * k / segments;
      const float u = static_cast<float>(shape(std::cos(angle)));
      const float v = static_cast<float>(shape(std::sin(angle)));
      AddVertex(side, sections[i].centre + sections[i].half_width * u * normal +
                          sections[i].half_height * v * binormal);
    }
  }
  auto at = [segments](size_t ring, int k) {
    return static_cast<uint32_t>(ring * segments + (k % segments));
  };
  const size_t strips = closed ? m : m - 1;
  for (size_t i = 0; i < strips; ++i) {
    const size_t i1 = (i + 1) % m;
    for (int k = 0; k < segments; ++k) {
      AddTriangle(side, at(i, k), at(i, k + 1), at(i1, k + 1));
      AddTriangle(side, at(i, k), at(i1, k + 1), at(i1, k));
    }
  }
  side.ComputeNormals();
  TriangleMesh mesh;
  AppendMesh(mesh, side);
  if (!closed) {
    for (int end = 0; end < 2; ++end) {
      const size_t ring = end == 0 ? 0 : m - 1;
      TriangleMesh cap;
      const uint32_t centre = AddVertex(cap, sections[ring].centre);
      for (int k = 0; k < segments; ++k) AddVertex(cap, side.positions[at(ring, k)]);
      for (int k = 0; k < segments; ++k) {
        const uint32_t a = 1 + k, b = 1 + (k + 1) % segments;
        if (end == 0) {
          AddTriangle(cap, centre, b, a);
        } else {
          AddTriangle(cap, centre, a, b);
        }
      }
      cap.normals.assign(cap.positions.size(), end == 0 ? Eigen::Vector3f(-tangents[ring])
                                                        : Eigen::Vector3f(tangents[ring]));
      AppendMesh(mesh, cap);
    }
  }
  return mesh;
}

std::vector<Eigen::Vector2f> CircleOutline(float radius, int segments,
                                           const Eigen::Vector2f& centre) {
  std::vector<Eigen::Vector2f> outline;
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * kPi * k / segments;
    outline.emplace_back(centre.x() + static_cast<float>(radius * std::cos(a)),
                         centre.y() + static_cast<float>(radius * std::sin(a)));
  }
  return outline;
}

std::vector<Eigen::Vector2f> EllipseOutline(float half_x, float half_y, int segments) {
  std::vector<Eigen::Vector2f> outline;
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * kPi * k / segments;
    outline.emplace_back(static_cast<float>(half_x * std::cos(a)),
                         static_cast<float>(half_y * std::sin(a)));
  }
  return outline;
}

std::vector<Eigen::Vector2f> SuperellipseOutline(float half_x, float half_y, float exponent,
                                                 int segments) {
  std::vector<Eigen::Vector2f> outline;
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * kPi * k / segments;
    const double c = std::cos(a), s = std::sin(a);
    outline.emplace_back(
        static_cast<float>(half_x * std::copysign(std::pow(std::abs(c), exponent), c)),
        static_cast<float>(half_y * std::copysign(std::pow(std::abs(s), exponent), s)));
  }
  return outline;
}

std::vector<Eigen::Vector2f> RoundedRectangleOutline(float length, float width, float corner_radius,
                                                     int corner_segments) {
  const float r = std::clamp(corner_radius, 0.0f, 0.5f * std::min(length, width));
  const float hx = 0.5f * length - r, hy = 0.5f * width - r;
  const Eigen::Vector2f centres[4] = {{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
  std::vector<Eigen::Vector2f> outline;
  for (int corner = 0; corner < 4; ++corner) {
    if (r <= 0.0f) {
      outline.push_back(centres[corner]);
      continue;
    }
    for (int s = 0; s <= corner_segments; ++s) {
      const double a = kPi / 2 * corner + (kPi / 2) * s / corner_segments;
      outline.emplace_back(centres[corner].x() + static_cast<float>(r * std::cos(a)),
                           centres[corner].y() + static_cast<float>(r * std::sin(a)));
    }
  }
  return outline;
}

TriangleMesh Translated(TriangleMesh mesh, const Eigen::Vector3f& offset) {
  for (auto& p : mesh.positions) p += offset;
  return mesh;
}

TriangleMesh Transformed(TriangleMesh mesh, const Eigen::Affine3f& transform) {
  TransformMesh(mesh, transform);
  return mesh;
}

}  // namespace eta::sim
