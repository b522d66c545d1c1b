#include "sim/assets/mesh_io.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string_view>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"

namespace eta::sim {
namespace fs = std::filesystem;
namespace {

std::string LowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

bool ParseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *value);
  return error == std::errc() && end == token.data() + token.size();
}

bool ParseIndex(std::string_view token, long* value) {
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *value);
  return error == std::errc() && end == token.data() + token.size();
}

struct ObjCounts {
  size_t vertices = 0;
  size_t triangles = 0;
};

// Line-by-line syntax check of an OBJ file. assimp's OBJ reader is lenient: it silently accepts a
// file cut off in the middle of a face, or random bytes with a .obj name, so the strict check runs
// first and reports the line that is wrong.
ObjCounts CheckObjSyntax(const std::string& text, const std::string& where) {
  static const std::set<std::string_view> kKeywords = {
      "v",    "vt",         "vn",        "vp",     "f",      "l",      "p",        "o",
      "g",    "s",          "mg",        "usemtl", "mtllib", "usemap", "maplib",   "cstype",
      "deg",  "bmat",       "step",      "curv",   "curv2",  "surf",   "parm",     "trim",
      "hole", "scrv",       "sp",        "end",    "con",    "bevel",  "c_interp", "d_interp",
      "lod",  "shadow_obj", "trace_obj", "ctech",  "stech",  "call",   "csh",      "res"};
  size_t positions = 0, texcoords = 0, normals = 0;
  ObjCounts counts;
  size_t line_number = 0;
  size_t pos = 0;
  std::string joined;
  auto fail = [&](const std::string& what) {
    Fail(ErrorKind::kParse, where, "line " + std::to_string(line_number) + ": " + what);
  };
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view raw(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    for (char c : raw) {
      const unsigned char u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != '\t') || u == 0x7f) fail("binary data (control byte) in a text format");
    }
    // A trailing backslash continues the line.
    if (!raw.empty() && raw.back() == '\\') {
      joined.append(raw.substr(0, raw.size() - 1));
      joined.push_back(' ');
      continue;
    }
    std::string line_storage;
    std::string_view line = raw;
    if (!joined.empty()) {
      line_storage = joined + std::string(raw);
      joined.clear();
      line = line_storage;
    }
    const size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    const auto tokens = Tokens(line);
    if (tokens.empty()) continue;
    const std::string_view keyword = tokens[0];
    if (!kKeywords.count(keyword))
      fail("unknown keyword '" + std::string(keyword.substr(0, 40)) + "'");
    const size_t args = tokens.size() - 1;
    auto numbers = [&](size_t min_count, size_t max_count, const char* what) {
      if (args < min_count || args > max_count) {
        fail(std::string(what) + " needs " + std::to_string(min_count) +
             (min_count == max_count ? "" : ".." + std::to_string(max_count)) + " numbers, found " +
             std::to_string(args));
      }
      for (size_t i = 1; i < tokens.size(); ++i) {
        double value = 0.0;
        if (!ParseDouble(tokens[i], &value)) {
          fail(std::string(what) + " has a malformed number '" +
               std::string(tokens[i].substr(0, 40)) + "'");
        }
        if (!std::isfinite(value)) {
          Fail(ErrorKind::kInvalid, where,
               "line " + std::to_string(line_number) + ": non-finite number in " + what);
        }
      }
    };
    if (keyword == "v") {
      numbers(3, 7, "vertex");
      ++positions;
    } else if (keyword == "vt") {
      numbers(1, 3, "texture coordinate");
      ++texcoords;
    } else if (keyword == "vn") {
      numbers(3, 3, "normal");
      ++normals;
    } else if (keyword == "vp") {
      numbers(1, 3, "parameter vertex");
    } else if (keyword == "f" || keyword == "l" || keyword == "p") {
      const size_t min_refs = keyword == "f" ? 3 : keyword == "l" ? 2 : 1;
      if (args < min_refs) {
        fail(std::string(keyword == "f" ? "face" : "element") + " needs at least " +
             std::to_string(min_refs) + " vertices, found " + std::to_string(args));
      }
      int pattern = -1;  // bitmask of present fields: 1 texcoord, 2 normal
      for (size_t i = 1; i < tokens.size(); ++i) {
        const std::string_view ref = tokens[i];
        std::array<std::string_view, 3> fields{};
        size_t field_count = 0, start = 0;
        for (size_t c = 0; c <= ref.size(); ++c) {
          if (c == ref.size() || ref[c] == '/') {
            if (field_count == 3)
              fail("vertex reference '" + std::string(ref) + "' has too many '/'");
            fields[field_count++] = ref.substr(start, c - start);
            start = c + 1;
          }
        }
        const std::array<size_t, 3> limits = {positions, texcoords, normals};
        int this_pattern = 0;
        for (size_t f = 0; f < field_count; ++f) {
          if (fields[f].empty()) {
            if (f == 0 || f == field_count - 1) {
              fail("vertex reference '" + std::string(ref) + "' is incomplete");
            }
            continue;  // "v//vn"
          }
          long index = 0;
          if (!ParseIndex(fields[f], &index) || index == 0) {
            fail("vertex reference '" + std::string(ref) + "' is not a valid index");
          }
          const long count = static_cast<long>(limits[f]);
          if (index > count || index < -count) {
            fail("vertex reference '" + std::string(ref) + "' points past the " +
                 std::to_string(count) + " " +
                 (f == 0   ? "vertices"
                  : f == 1 ? "texture coordinates"
                           : "normals") +
                 " defined so far");
          }
          if (f > 0) this_pattern |= static_cast<int>(f);
        }
        if (pattern >= 0 && pattern != this_pattern) {
          fail("vertex reference '" + std::string(ref) + "' mixes index forms within one element");
        }
        pattern = this_pattern;
      }
      if (keyword == "f") counts.triangles += args - 2;
    }
  }
  if (!joined.empty()) fail("file ends with a line continuation");
  counts.vertices = positions;
  return counts;
}

// Header check for PLY: assimp 5.2's PLY reader loops forever on some malformed headers, so the
// header is read here first (it is short and text even in binary files).
ObjCounts CheckPlyHeader(const fs::path& path, const std::string& where) {
  static const std::set<std::string_view> kTypes = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  std::ifstream in(path, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  ObjCounts counts;
  size_t pos = 0, line_number = 0;
  auto fail = [&](const std::string& what) {
    Fail(ErrorKind::kParse, where, "PLY header line " + std::to_string(line_number) + ": " + what);
  };
  while (true) {
    const size_t end = head.find('\n', pos);
    if (end == std::string::npos) {
      Fail(ErrorKind::kParse, where, "PLY header has no end_header line in its first 64 KiB");
    }
    std::string_view line(head.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    for (char c : line) {
      const unsigned char u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != '\t') || u == 0x7f) fail("binary data in the header");
    }
    const auto tokens = Tokens(line);
    if (line_number == 1) {
      if (tokens.size() != 1 || (tokens[0] != "ply" && tokens[0] != "PLY"))
        fail("file does not start with 'ply'");
      continue;
    }
    if (tokens.empty()) continue;
    const std::string_view keyword = tokens[0];
    if (keyword == "end_header") break;
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (tokens.size() != 3 || (tokens[1] != "ascii" && tokens[1] != "binary_little_endian" &&
                                 tokens[1] != "binary_big_endian")) {
        fail("format must be ascii, binary_little_endian or binary_big_endian");
      }
    } else if (keyword == "element") {
      long count = 0;
      if (tokens.size() != 3 || !ParseIndex(tokens[2], &count) || count < 0) {
        fail("element needs a name and a non-negative count");
      }
      if (tokens[1] == "vertex") counts.vertices = static_cast<size_t>(count);
      if (tokens[1] == "face") counts.triangles = static_cast<size_t>(count);
    } else if (keyword == "property") {
      const bool list = tokens.size() == 5 && tokens[1] == "list" && kTypes.count(tokens[2]) &&
                        kTypes.count(tokens[3]);
      const bool scalar = tokens.size() == 3 && kTypes.count(tokens[1]);
      if (!list && !scalar) fail("malformed property '" + std::string(line.substr(0, 60)) + "'");
    } else {
      fail("unknown header keyword '" + std::string(keyword.substr(0, 40)) + "'");
    }
  }
  return counts;
}

Eigen::Matrix4f ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4f out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

struct SceneReader {
  const aiScene* scene;
  std::vector<MeshPart>* parts;
  bool trust_normals;  // STL facet normals are redundant with the winding and often wrong
  std::set<std::string> used_names;

  void Visit(const aiNode* node, const Eigen::Matrix4f& parent) {
    const Eigen::Matrix4f world = parent * ToEigen(node->mTransformation);
    Eigen::Affine3f transform;
    transform.matrix() = world;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* source = scene->mMeshes[node->mMeshes[m]];
      MeshPart part;
      std::string name = node->mName.length > 0 ? node->mName.C_Str() : "";
      if (name.empty() || name == "defaultobject") name = source->mName.C_Str();
      if (name.empty()) name = "part";
      std::string unique = name;
      for (int k = 2; used_names.count(unique); ++k) unique = name + "_" + std::to_string(k);
      used_names.insert(unique);
      part.name = unique;
      TriangleMesh& mesh = part.mesh;
      mesh.positions.reserve(source->mNumVertices);
      for (unsigned v = 0; v < source->mNumVertices; ++v) {
        const aiVector3D& p = source->mVertices[v];
        mesh.positions.emplace_back(p.x, p.y, p.z);
      }
      bool normals_usable = trust_normals && source->mNormals != nullptr;
      if (normals_usable) {
        for (unsigned v = 0; v < source->mNumVertices; ++v) {
          const aiVector3D& n = source->mNormals[v];
          Eigen::Vector3f normal(n.x, n.y, n.z);
          if (!normal.allFinite() || normal.norm() < 1e-12f) normals_usable = false;
          mesh.normals.push_back(normal);
        }
      }
      for (unsigned f = 0; f < source->mNumFaces; ++f) {
        const aiFace& face = source->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines carry no surface
        mesh.indices.insert(mesh.indices.end(),
                            {face.mIndices[0], face.mIndices[1], face.mIndices[2]});
      }
      if (mesh.indices.empty()) continue;
      if (!normals_usable) mesh = WithCreaseNormals(mesh, 60.0f);
      TransformMesh(mesh, transform);
      parts->push_back(std::move(part));
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) Visit(node->mChildren[c], world);
  }
};

std::vector<MeshPart> ImportParts(const fs::path& path, const MeshLimits& limits) {
  const std::string where = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) Fail(ErrorKind::kNotFound, where, "mesh file does not exist");
  if (fs::is_directory(path, ec))
    Fail(ErrorKind::kInvalid, where, "is a directory, expected a mesh file");
  const uintmax_t bytes = fs::file_size(path, ec);
  if (ec) Fail(ErrorKind::kIo, where, "cannot read the file size: " + ec.message());
  if (bytes == 0) Fail(ErrorKind::kInvalid, where, "mesh file is empty (0 bytes)");
  if (bytes > limits.max_file_bytes) {
    Fail(ErrorKind::kResource, where,
         "mesh file has " + std::to_string(bytes) + " bytes, more than the limit of " +
             std::to_string(limits.max_file_bytes));
  }
  auto check_counts = [&](size_t vertices, size_t triangles) {
    if (vertices > limits.max_vertices) {
      Fail(ErrorKind::kResource, where,
           "mesh has " + std::to_string(vertices) + " vertices, more than the limit of " +
               std::to_string(limits.max_vertices));
    }
    if (triangles > limits.max_triangles) {
      Fail(ErrorKind::kResource, where,
           "mesh has " + std::to_string(triangles) + " triangles, more than the limit of " +
               std::to_string(limits.max_triangles));
    }
  };
  const std::string ext = LowerExtension(path);
  if (ext == ".obj") {
    const ObjCounts counts = CheckObjSyntax(ReadFile(path), where);
    check_counts(counts.vertices, counts.triangles);
    if (counts.triangles == 0) Fail(ErrorKind::kInvalid, where, "OBJ file has no faces");
  } else if (ext == ".ply") {
    const ObjCounts counts = CheckPlyHeader(path, where);
    check_counts(counts.vertices, counts.triangles);
  }

  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Normals missing from the file are rebuilt with creases (WithCreaseNormals) after the import:
  // assimp's GenSmoothNormals averages across sharp corners of indexed meshes.
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                         aiProcess_SortByPType | aiProcess_ValidateDataStructure;
  const aiScene* scene = importer.ReadFile(path.string(), flags);
  if (scene == nullptr) {
    Fail(ErrorKind::kParse, where,
         std::string("assimp cannot read the mesh: ") + importer.GetErrorString());
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mRootNode == nullptr) {
    Fail(ErrorKind::kInvalid, where, "the file holds no mesh geometry (incomplete scene)");
  }
  size_t vertices = 0, triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    vertices += scene->mMeshes[m]->mNumVertices;
    triangles += scene->mMeshes[m]->mNumFaces;
  }
  check_counts(vertices, triangles);

  Eigen::Matrix4f root = Eigen::Matrix4f::Identity();
  if (ext == ".gltf" || ext == ".glb") {
    // glTF is Y up by specification; the workbench is Z up: rotate +90 degrees about X.
    root << 1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1;
  }
  std::vector<MeshPart> parts;
  SceneReader reader{scene, &parts, ext != ".stl", {}};
  reader.Visit(scene->mRootNode, root);
  size_t instanced_vertices = 0, instanced_triangles = 0;
  for (const auto& part : parts) {
    instanced_vertices += part.mesh.positions.size();
    instanced_triangles += part.mesh.triangle_count();
  }
  check_counts(instanced_vertices, instanced_triangles);
  if (instanced_triangles == 0) Fail(ErrorKind::kInvalid, where, "mesh file contains no triangles");
  for (const auto& part : parts) part.mesh.Validate(where + " (part '" + part.name + "')");
  return parts;
}

// Fixed-point text without trailing zeros; "-0" prints as "0" so output is canonical.
void AppendNumber(std::string& out, double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  double rounded = std::round(value * scale) / scale;
  if (rounded == 0.0) rounded = 0.0;  // drops the sign of -0
  char buffer[48];
  const int length = std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, rounded);
  std::string_view text(buffer, static_cast<size_t>(length));
  if (text.find('.') != std::string_view::npos) {
    while (text.back() == '0') text.remove_suffix(1);
    if (text.back() == '.') text.remove_suffix(1);
  }
  if (text == "-0") text = "0";
  out.append(text);
}

}  // namespace

TriangleMesh LoadMesh(const fs::path& path, const MeshLimits& limits) {
  TriangleMesh merged;
  for (const auto& part : ImportParts(path, limits)) AppendMesh(merged, part.mesh);
  merged.Validate(path.string());
  return merged;
}

std::vector<MeshPart> LoadMeshParts(const fs::path& path, const MeshLimits& limits) {
  return ImportParts(path, limits);
}

bool IsSupportedMeshFile(const fs::path& path) {
  static const std::set<std::string> kExtensions = {".obj", ".stl", ".ply", ".gltf", ".glb",
                                                    ".off", ".dae", ".fbx", ".3ds"};
  return kExtensions.count(LowerExtension(path)) > 0;
}

float QuantizePosition(float value) {
  const double rounded = std::round(static_cast<double>(value) * 1e5) / 1e5;
  return rounded == 0.0 ? 0.0f : static_cast<float>(rounded);
}

std::string FormatObj(const std::vector<MeshPart>& parts,
                      const std::vector<std::string>& header_comments) {
  std::string out;
  for (const auto& line : header_comments) out += "# " + line + "\n";
  size_t base = 1;
  for (const auto& part : parts) {
    part.mesh.Validate("FormatObj part '" + part.name + "'");
    std::string name = part.name.empty() ? "part" : part.name;
    for (char& c : name) {
      if (c == ' ' || c == '\t' || c == '#') c = '_';
    }
    out += "o " + name + "\n";
    for (const auto& p : part.mesh.positions) {
      out += "v ";
      for (int k = 0; k < 3; ++k) {
        AppendNumber(out, p[k], 5);
        out += k < 2 ? ' ' : '\n';
      }
    }
    for (const auto& n : part.mesh.normals) {
      out += "vn ";
      const Eigen::Vector3f unit = n.normalized();
      for (int k = 0; k < 3; ++k) {
        AppendNumber(out, unit[k], 4);
        out += k < 2 ? ' ' : '\n';
      }
    }
    for (size_t t = 0; t + 2 < part.mesh.indices.size(); t += 3) {
      out += "f";
      for (int k = 0; k < 3; ++k) {
        const std::string index = std::to_string(base + part.mesh.indices[t + k]);
        out += ' ' + index + "//" + index;
      }
      out += '\n';
    }
    base += part.mesh.positions.size();
  }
  return out;
}

void WriteObj(const fs::path& path, const std::vector<MeshPart>& parts,
              const std::vector<std::string>& header_comments) {
  if (parts.empty()) Fail(ErrorKind::kInvalid, path.string(), "no mesh parts to write");
  WriteFileAtomic(path, FormatObj(parts, header_comments));
}

void WriteObj(const fs::path& path, const TriangleMesh& mesh) {
  WriteObj(path, {MeshPart{path.stem().string(), mesh}});
}

}  // namespace eta::sim
