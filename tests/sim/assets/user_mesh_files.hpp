#pragma once
// Mesh files as researchers have them, written as text by the tests themselves: trimesh-style OBJ
// exports (YCB's textured.obj: shared v/vt/vn per vertex, `mtllib material.mtl`), with NaN or zero
// normals where trimesh writes them, ASCII STL in millimetres, and an MTL with map_Kd. Header-only
// and free of project code, so the app tests can use it as well.
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace eta::sim::testing {

inline void WriteTextFile(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

struct SphereObjOptions {
  double radius = 0.04;
  double centre_z = 0.04;
  int rings = 16;     // latitude bands
  int segments = 24;  // longitude bands
  bool normals = true;
  bool texcoords = true;
  std::string mtllib;          // `mtllib NAME` + `usemtl material_0` when not empty
  std::set<int> nan_normals;   // vertex numbers (0-based) whose vn is `nan nan nan`
  std::set<int> zero_normals;  // vertex numbers whose vn is `0 0 0`
};

// A UV sphere as trimesh exports it: one v/vt/vn line each per vertex (the seam and the pole rows
// duplicated, as texture coordinates need), faces `f a/a/a`. Vertex (ring i, column j) is number
// i * (segments + 1) + j; degenerate pole triangles are left out.
inline std::string SphereObj(const SphereObjOptions& o) {
  const double pi = 3.14159265358979323846;
  std::string text = "# https://github.com/mikedh/trimesh\n";
  if (!o.mtllib.empty()) text += "mtllib " + o.mtllib + "\nusemtl material_0\n";
  const int columns = o.segments + 1;
  char line[160];
  std::string vt, vn;
  for (int i = 0; i <= o.rings; ++i) {
    const double polar = pi * i / o.rings;
    for (int j = 0; j < columns; ++j) {
      const double azimuth = 2.0 * pi * j / o.segments;
      const double nx = std::sin(polar) * std::cos(azimuth),
                   ny = std::sin(polar) * std::sin(azimuth), nz = std::cos(polar);
      std::snprintf(line, sizeof(line), "v %.8f %.8f %.8f\n", o.radius * nx, o.radius * ny,
                    o.centre_z + o.radius * nz);
      text += line;
      std::snprintf(line, sizeof(line), "vt %.8f %.8f\n", static_cast<double>(j) / o.segments,
                    1.0 - static_cast<double>(i) / o.rings);
      vt += line;
      const int number = i * columns + j;
      if (o.nan_normals.count(number)) {
        vn += "vn nan nan nan\n";
      } else if (o.zero_normals.count(number)) {
        vn += "vn 0.00000000 0.00000000 0.00000000\n";
      } else {
        std::snprintf(line, sizeof(line), "vn %.8f %.8f %.8f\n", nx, ny, nz);
        vn += line;
      }
    }
  }
  if (o.texcoords) text += vt;
  if (o.normals) text += vn;
  auto corner = [&](int number) {
    const std::string n = std::to_string(number + 1);
    if (o.texcoords && o.normals) return n + "/" + n + "/" + n;
    if (o.texcoords) return n + "/" + n;
    if (o.normals) return n + "//" + n;
    return n;
  };
  for (int i = 0; i < o.rings; ++i) {
    for (int j = 0; j < o.segments; ++j) {
      const int a = i * columns + j, b = a + 1, c = a + columns, d = c + 1;
      if (i > 0) text += "f " + corner(a) + " " + corner(c) + " " + corner(b) + "\n";
      if (i + 1 < o.rings) text += "f " + corner(b) + " " + corner(c) + " " + corner(d) + "\n";
    }
  }
  return text;
}

// Line number (1-based) of vertex `number`'s `vn` line in SphereObj(o).
inline size_t SphereNormalLine(const SphereObjOptions& o, int number) {
  const size_t header = 1 + (o.mtllib.empty() ? 0 : 2);
  const size_t vertices = static_cast<size_t>(o.rings + 1) * (o.segments + 1);
  return header + vertices + (o.texcoords ? vertices : 0) + static_cast<size_t>(number) + 1;
}

// An axis-aligned box standing on z = 0, in whatever unit the numbers are (STL has none), as the
// ASCII STL CAD tools write: 12 facets with normals.
inline std::string BoxStl(double size_x, double size_y, double size_z) {
  const double x[2] = {-size_x / 2, size_x / 2}, y[2] = {-size_y / 2, size_y / 2},
               z[2] = {0.0, size_z};
  // Corner index bits: x | y << 1 | z << 2. Two counter-clockwise triangles per face.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const double normals[6][3] = {{0, 0, -1}, {0, 0, 1},  {0, -1, 0},
                                {0, 1, 0},  {-1, 0, 0}, {1, 0, 0}};
  std::string text = "solid box\n";
  char line[160];
  for (int f = 0; f < 6; ++f) {
    for (const auto& tri : {std::array<int, 3>{faces[f][0], faces[f][1], faces[f][2]},
                            std::array<int, 3>{faces[f][0], faces[f][2], faces[f][3]}}) {
      std::snprintf(line, sizeof(line), "  facet normal %g %g %g\n    outer loop\n", normals[f][0],
                    normals[f][1], normals[f][2]);
      text += line;
      for (int c : tri) {
        std::snprintf(line, sizeof(line), "      vertex %.6f %.6f %.6f\n", x[c & 1],
                      y[(c >> 1) & 1], z[(c >> 2) & 1]);
        text += line;
      }
      text += "    endloop\n  endfacet\n";
    }
  }
  return text + "endsolid box\n";
}

// The MTL trimesh writes beside textured.obj, naming `texture` as the diffuse map.
inline std::string MaterialMtl(const std::string& texture) {
  return "newmtl material_0\nKa 0.4 0.4 0.4\nKd 0.4 0.4 0.4\nKs 0.4 0.4 0.4\nNs 10\nillum 2\n"
         "map_Kd " +
         texture + "\n";
}

}  // namespace eta::sim::testing
