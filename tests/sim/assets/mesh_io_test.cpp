#include "sim/assets/mesh_io.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "engine/core/files.hpp"
#include "sim/assets/primitives.hpp"
#include "tests/sim/assets/test_util.hpp"

namespace eta::sim {
namespace {

using eta::sim::testing::ExpectError;
using eta::sim::testing::IsClosedOutwardShell;
using eta::sim::testing::ScratchDir;

void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// The box welded to 8 corners, for formats that index shared vertices.
void WeldedBox(float half, std::vector<Eigen::Vector3f>* corners, std::vector<uint32_t>* indices) {
  const TriangleMesh box = MakeBox(Eigen::Vector3f::Constant(half));
  std::map<std::tuple<float, float, float>, uint32_t> index_of;
  for (uint32_t i : box.indices) {
    const Eigen::Vector3f& p = box.positions[i];
    const auto key = std::make_tuple(p.x(), p.y(), p.z());
    auto it = index_of.find(key);
    if (it == index_of.end()) {
      it = index_of.emplace(key, static_cast<uint32_t>(corners->size())).first;
      corners->push_back(p);
    }
    indices->push_back(it->second);
  }
}

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t chunk = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) chunk |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) chunk |= static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(chunk >> 18) & 63];
    out += kAlphabet[(chunk >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(chunk >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[chunk & 63] : '=';
  }
  return out;
}

TEST(MeshIo, ObjRoundTripKeepsPartsAndGeometry) {
  ScratchDir dir("io");
  const TriangleMesh box = Translated(MakeBox(Eigen::Vector3f(0.02f, 0.01f, 0.005f)),
                                      Eigen::Vector3f(0.0f, 0.0f, 0.005f));
  const TriangleMesh post =
      Translated(MakeCylinder(0.004f, 0.03f, 16), Eigen::Vector3f(0.01f, 0.0f, 0.004f));
  const auto path = dir / "two_parts.obj";
  WriteObj(path, {{"base", box}, {"post", post}}, {"a test object"});
  const auto parts = LoadMeshParts(path);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].name, "base");
  EXPECT_EQ(parts[1].name, "post");
  EXPECT_EQ(parts[0].mesh.triangle_count(), box.triangle_count());
  EXPECT_EQ(parts[1].mesh.triangle_count(), post.triangle_count());
  for (const auto& part : parts) EXPECT_TRUE(IsClosedOutwardShell(part.mesh)) << part.name;
  const TriangleMesh merged = LoadMesh(path);
  EXPECT_EQ(merged.triangle_count(), box.triangle_count() + post.triangle_count());
  EXPECT_TRUE(merged.Bounds().min().isApprox(Eigen::Vector3f(-0.02f, -0.01f, 0.0f), 1e-5f));
  EXPECT_NEAR(merged.Bounds().max().z(), 0.034f, 1e-5f);
  // Positions are printed on a 10 micrometre grid: the volume moves by a fraction of a permille.
  const double volume = SignedVolume(box) + SignedVolume(post);
  EXPECT_NEAR(SignedVolume(merged), volume, 1e-3 * volume);
}

TEST(MeshIo, FormatObjIsCanonicalText) {
  TriangleMesh tri;
  tri.positions = {{0.0f, -0.0f, 0.1f}, {0.123456f, -1e-7f, 0.1f}, {0.0f, 0.05f, 0.1f}};
  tri.indices = {0, 1, 2};
  tri.ComputeNormals();
  const std::string text = FormatObj({{"tri angle", tri}}, {"header"});
  EXPECT_EQ(text,
            "# header\no tri_angle\nv 0 0 0.1\nv 0.12346 0 0.1\nv 0 0.05 0.1\n"
            "vn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\n");
  EXPECT_EQ(text, FormatObj({{"tri angle", tri}}, {"header"}));
  EXPECT_EQ(QuantizePosition(0.123456f), 0.12346f);
  EXPECT_EQ(std::signbit(QuantizePosition(-1e-7f)), false);
}

TEST(MeshIo, LoadsAsciiAndBinaryStl) {
  ScratchDir dir("io");
  const TriangleMesh box = MakeBox(Eigen::Vector3f(0.03f, 0.02f, 0.01f));
  std::ostringstream ascii;
  ascii << "solid box\n";
  std::string binary(80, ' ');
  const uint32_t count = static_cast<uint32_t>(box.triangle_count());
  binary.append(reinterpret_cast<const char*>(&count), 4);
  for (size_t t = 0; t < box.indices.size(); t += 3) {
    const Eigen::Vector3f n = box.normals[box.indices[t]];
    ascii << "facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\nouter loop\n";
    binary.append(reinterpret_cast<const char*>(n.data()), 12);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = box.positions[box.indices[t + k]];
      ascii << "vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
      binary.append(reinterpret_cast<const char*>(p.data()), 12);
    }
    ascii << "endloop\nendfacet\n";
    binary.append(2, '\0');
  }
  ascii << "endsolid box\n";
  WriteBytes(dir / "ascii.stl", ascii.str());
  WriteBytes(dir / "binary.stl", binary);
  for (const char* name : {"ascii.stl", "binary.stl"}) {
    const TriangleMesh loaded = LoadMesh(dir / name);
    EXPECT_EQ(loaded.triangle_count(), 12u) << name;
    EXPECT_TRUE(IsClosedOutwardShell(loaded)) << name;
    EXPECT_NEAR(SignedVolume(loaded), 0.06 * 0.04 * 0.02, 1e-9) << name;
  }
}

TEST(MeshIo, LoadsAsciiPly) {
  ScratchDir dir("io");
  std::vector<Eigen::Vector3f> corners;
  std::vector<uint32_t> indices;
  WeldedBox(0.02f, &corners, &indices);
  ASSERT_EQ(corners.size(), 8u);
  std::ostringstream ply;
  ply << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
         "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : corners) ply << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  for (size_t t = 0; t < indices.size(); t += 3) {
    ply << "3 " << indices[t] << ' ' << indices[t + 1] << ' ' << indices[t + 2] << "\n";
  }
  WriteBytes(dir / "cube.ply", ply.str());
  const TriangleMesh loaded = LoadMesh(dir / "cube.ply");
  EXPECT_EQ(loaded.triangle_count(), 12u);
  EXPECT_TRUE(IsClosedOutwardShell(loaded));
  EXPECT_NEAR(SignedVolume(loaded), 0.04 * 0.04 * 0.04, 1e-9);
}

TEST(MeshIo, GltfNodesAreTransformedAndTurnedZUp) {
  ScratchDir dir("io");
  const float positions[12] = {0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0, 0, 0, 0.1f};
  const uint16_t faces[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  std::string buffer(reinterpret_cast<const char*>(positions), sizeof(positions));
  buffer.append(reinterpret_cast<const char*>(faces), sizeof(faces));
  const std::string gltf =
      R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"name": "near", "mesh": 0, "translation": [0.0, 1.0, 0.0]},
              {"name": "big", "mesh": 0, "scale": [2.0, 2.0, 2.0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"byteLength": 72, "uri": "data:application/octet-stream;base64,)" +
      Base64(buffer) + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48, "target": 34962},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 24, "target": 34963}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                   "min": [0, 0, 0], "max": [0.1, 0.1, 0.1]},
                  {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}]})";
  WriteBytes(dir / "tetra.gltf", gltf);
  const auto parts = LoadMeshParts(dir / "tetra.gltf");
  ASSERT_EQ(parts.size(), 2u);
  const TriangleMesh& near = parts[0].name == "near" ? parts[0].mesh : parts[1].mesh;
  const TriangleMesh& big = parts[0].name == "near" ? parts[1].mesh : parts[0].mesh;
  // glTF +Y (up) becomes +Z: the translated copy floats 1 m above the table.
  EXPECT_TRUE(near.Bounds().min().isApprox(Eigen::Vector3f(0.0f, -0.1f, 1.0f), 1e-5f));
  EXPECT_TRUE(near.Bounds().max().isApprox(Eigen::Vector3f(0.1f, 0.0f, 1.1f), 1e-5f));
  EXPECT_NEAR(SignedVolume(near), 0.1 * 0.1 * 0.1 / 6, 1e-8);
  EXPECT_NEAR(SignedVolume(big), 8 * 0.1 * 0.1 * 0.1 / 6, 1e-7);
  EXPECT_TRUE(IsClosedOutwardShell(near));
  EXPECT_EQ(LoadMesh(dir / "tetra.gltf").triangle_count(), 8u);
}

TEST(MeshIo, MissingEmptyAndDirectoryPaths) {
  ScratchDir dir("io");
  ExpectError(ErrorKind::kNotFound, [&] { LoadMesh(dir / "nope.obj"); },
              {"nope.obj", "does not exist"});
  ExpectError(ErrorKind::kInvalid, [&] { LoadMesh(dir.path()); }, {"directory"});
  WriteBytes(dir / "empty.obj", "");
  ExpectError(ErrorKind::kInvalid, [&] { LoadMesh(dir / "empty.obj"); }, {"empty.obj", "empty"});
  WriteBytes(dir / "points.obj", "# only vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ExpectError(ErrorKind::kInvalid, [&] { LoadMesh(dir / "points.obj"); },
              {"points.obj", "no faces"});
}

TEST(MeshIo, CorruptFilesAreParseErrorsNamingTheFile) {
  ScratchDir dir("io");
  std::mt19937 random(7);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(random() & 0xff);
  for (const char* name : {"noise.obj", "noise.stl", "noise.ply", "noise.glb"}) {
    WriteBytes(dir / name, noise);
    ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / name); }, {name});
  }
  WriteBytes(dir / "words.obj", "v 0 0 0\nthis is not an obj file\n");
  ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "words.obj"); },
              {"words.obj", "line 2", "unknown keyword"});
  WriteBytes(dir / "badnumber.obj", "v 0 0 0\nv 1 0 zero\nv 0 1 0\nf 1 2 3\n");
  ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "badnumber.obj"); }, {"line 2", "zero"});
  WriteBytes(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "range.obj"); }, {"line 4", "points past"});
  WriteBytes(dir / "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectError(ErrorKind::kInvalid, [&] { LoadMesh(dir / "nan.obj"); }, {"nan.obj", "non-finite"});
  WriteBytes(dir / "garbage.ply", "ply\nformat ascii 1.0\nelement vertex 3\nthis is broken\n");
  ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "garbage.ply"); },
              {"garbage.ply", "header line 4"});
  WriteBytes(
      dir / "body.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 zz 0\n");
  ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "body.ply"); }, {"body.ply", "assimp"});
  WriteBytes(dir / "headless.ply", "ply\nformat ascii 1.0\nelement vertex 3\n");
  ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "headless.ply"); },
              {"headless.ply", "end_header"});
}

TEST(MeshIo, TruncatedObjIsAParseErrorWithTheLine) {
  ScratchDir dir("io");
  const auto path = dir / "cylinder.obj";
  WriteObj(path, MakeCylinder(0.02f, 0.05f, 24));
  const std::string text = ReadFile(path);
  // Cut inside the last face line, as an interrupted copy or download would.
  const size_t last_face = text.rfind("\nf ");
  ASSERT_NE(last_face, std::string::npos);
  for (size_t cut : {last_face + 5, last_face + 9}) {
    WriteBytes(dir / "cut.obj", text.substr(0, cut));
    ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "cut.obj"); }, {"cut.obj", "line "});
  }
  // Cut in the middle of a vertex line: the faces are gone, and so is the last coordinate.
  const size_t second_vertex = text.find("\nv ", text.find("\nv ") + 1);
  WriteBytes(dir / "cut_vertex.obj", text.substr(0, second_vertex + 6));
  ExpectError(ErrorKind::kParse, [&] { LoadMesh(dir / "cut_vertex.obj"); },
              {"cut_vertex.obj", "vertex"});
}

TEST(MeshIo, LimitsRefuseLargeMeshes) {
  ScratchDir dir("io");
  const auto path = dir / "sphere.obj";
  WriteObj(path, MakeEllipsoid(Eigen::Vector3f::Constant(0.03f), 32, 16));
  MeshLimits small_file;
  small_file.max_file_bytes = 1000;
  ExpectError(ErrorKind::kResource, [&] { LoadMesh(path, small_file); }, {"sphere.obj", "bytes"});
  MeshLimits few_triangles;
  few_triangles.max_triangles = 100;
  ExpectError(ErrorKind::kResource, [&] { LoadMesh(path, few_triangles); }, {"triangles", "100"});
  MeshLimits few_vertices;
  few_vertices.max_vertices = 10;
  ExpectError(ErrorKind::kResource, [&] { LoadMesh(path, few_vertices); }, {"vertices"});
  // The same limits apply to formats without the OBJ pre-check.
  const TriangleMesh sphere = LoadMesh(path);
  std::ostringstream stl;
  stl << "solid s\n";
  for (size_t t = 0; t < sphere.indices.size(); t += 3) {
    stl << "facet normal 0 0 1\nouter loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& p = sphere.positions[sphere.indices[t + k]];
      stl << "vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
    }
    stl << "endloop\nendfacet\n";
  }
  stl << "endsolid s\n";
  WriteBytes(dir / "sphere.stl", stl.str());
  ExpectError(ErrorKind::kResource, [&] { LoadMesh(dir / "sphere.stl", few_triangles); },
              {"sphere.stl"});
}

TEST(MeshIo, SupportedExtensions) {
  EXPECT_TRUE(IsSupportedMeshFile("a/b/model.OBJ"));
  EXPECT_TRUE(IsSupportedMeshFile("x.glb"));
  EXPECT_TRUE(IsSupportedMeshFile("x.ply"));
  EXPECT_FALSE(IsSupportedMeshFile("x.json"));
  EXPECT_FALSE(IsSupportedMeshFile("obj"));
}

}  // namespace
}  // namespace eta::sim
