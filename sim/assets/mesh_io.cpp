#include "sim/assets/mesh_io.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string_view>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/limits.hpp"
#include "engine/dataset/images.hpp"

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

// "1 vertex normal", "2 vertex normals".
std::string Counted(size_t count, const std::string& noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

struct ObjCounts {
  size_t vertices = 0;
  size_t triangles = 0;
  // OBJ only: `vn` lines that cannot shade (trimesh writes `vn nan nan nan` for degenerate faces)
  // and the material libraries the file names.
  size_t unusable_normal_lines = 0;
  size_t first_unusable_normal_line = 0;
  std::vector<std::pair<std::string, size_t>> material_libraries;  // name, line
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
    // Returns false when a number is non-finite and `non_finite_is_error` is off.
    auto numbers = [&](size_t min_count, size_t max_count, const char* what,
                       bool non_finite_is_error = true) {
      if (args < min_count || args > max_count) {
        fail(std::string(what) + " needs " + std::to_string(min_count) +
             (min_count == max_count ? "" : ".." + std::to_string(max_count)) + " numbers, found " +
             std::to_string(args));
      }
      bool all_finite = true;
      for (size_t i = 1; i < tokens.size(); ++i) {
        double value = 0.0;
        if (!ParseDouble(tokens[i], &value)) {
          fail(std::string(what) + " has a malformed number '" +
               std::string(tokens[i].substr(0, 40)) + "'");
        }
        if (!std::isfinite(value)) {
          if (non_finite_is_error) {
            Fail(ErrorKind::kInvalid, where,
                 "line " + std::to_string(line_number) + ": non-finite number in " + what);
          }
          all_finite = false;
        }
      }
      return all_finite;
    };
    if (keyword == "v") {
      numbers(3, 7, "vertex");
      ++positions;
    } else if (keyword == "vt") {
      numbers(1, 3, "texture coordinate");
      ++texcoords;
    } else if (keyword == "vn") {
      // A normal that cannot shade is replaced after the import, not an error (see ImportParts).
      bool usable = numbers(3, 3, "normal", /*non_finite_is_error=*/false);
      if (usable) {
        double length_squared = 0.0;
        for (size_t i = 1; i < tokens.size(); ++i) {
          double value = 0.0;
          ParseDouble(tokens[i], &value);
          length_squared += value * value;
        }
        usable = length_squared > 1e-24;
      }
      if (!usable && counts.unusable_normal_lines++ == 0) {
        counts.first_unusable_normal_line = line_number;
      }
      ++normals;
    } else if (keyword == "mtllib") {
      // The rest of the line is one file name (exporters write names with spaces that way).
      const size_t start = line.find("mtllib") + 6;
      std::string_view name = line.substr(start);
      while (!name.empty() && (name.front() == ' ' || name.front() == '\t')) name.remove_prefix(1);
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
      if (!name.empty()) counts.material_libraries.emplace_back(std::string(name), line_number);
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

// The diffuse texture of every material a mesh uses, read once per file (parts sharing an image
// share one MeshTexture, so merging them keeps it).
struct MaterialTextures {
  std::vector<std::shared_ptr<const MeshTexture>> decoded;  // by material index
  std::vector<std::string> files;                           // by material index; empty: none
};

std::shared_ptr<const MeshTexture> ToTexture(const cv::Mat& rgb, const std::string& source) {
  auto texture = std::make_shared<MeshTexture>();
  texture->width = rgb.cols;
  texture->height = rgb.rows;
  texture->source = source;
  texture->rgb.resize(static_cast<size_t>(rgb.cols) * rgb.rows * 3);
  for (int row = 0; row < rgb.rows; ++row) {
    std::memcpy(texture->rgb.data() + static_cast<size_t>(row) * rgb.cols * 3, rgb.ptr(row),
                static_cast<size_t>(rgb.cols) * 3);
  }
  return texture;
}

// An image inside the file (glTF/GLB, FBX): compressed bytes, or raw BGRA texels.
cv::Mat DecodeEmbedded(const aiTexture& embedded, const std::string& where) {
  if (embedded.mHeight == 0) {
    const std::string_view bytes(reinterpret_cast<const char*>(embedded.pcData), embedded.mWidth);
    CheckImageHeader(bytes, where, CurrentInputLimits());
    cv::Mat bgr;
    try {
      bgr = cv::imdecode(
          cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
          cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      Fail(ErrorKind::kParse, where, std::string("cannot decode the embedded image: ") + e.what());
    }
    if (bgr.empty()) Fail(ErrorKind::kParse, where, "cannot decode the embedded image");
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return rgb;
  }
  CheckImagePixels(embedded.mWidth, embedded.mHeight, where, CurrentInputLimits());
  cv::Mat rgb(static_cast<int>(embedded.mHeight), static_cast<int>(embedded.mWidth), CV_8UC3);
  for (int row = 0; row < rgb.rows; ++row) {
    for (int col = 0; col < rgb.cols; ++col) {
      const aiTexel& texel = embedded.pcData[static_cast<size_t>(row) * rgb.cols + col];
      rgb.at<cv::Vec3b>(row, col) = cv::Vec3b(texel.r, texel.g, texel.b);
    }
  }
  return rgb;
}

MaterialTextures ReadMaterialTextures(const aiScene& scene, const fs::path& mesh_path, bool decode,
                                      std::vector<std::string>& warnings) {
  const std::string where = mesh_path.string();
  MaterialTextures textures;
  textures.decoded.resize(scene.mNumMaterials);
  textures.files.resize(scene.mNumMaterials);
  std::vector<bool> used(scene.mNumMaterials, false);
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    if (scene.mMeshes[m]->mMaterialIndex < scene.mNumMaterials) {
      used[scene.mMeshes[m]->mMaterialIndex] = true;
    }
  }
  std::map<std::string, std::shared_ptr<const MeshTexture>> by_file;
  std::set<std::string> reported;
  for (unsigned m = 0; m < scene.mNumMaterials; ++m) {
    aiString name;
    if (!used[m] ||
        scene.mMaterials[m]->GetTexture(aiTextureType_DIFFUSE, 0, &name) != AI_SUCCESS ||
        name.length == 0) {
      continue;
    }
    std::string file = name.C_Str();
    const aiTexture* embedded = scene.GetEmbeddedTexture(name.C_Str());
    fs::path resolved;
    if (embedded == nullptr) {
      std::replace(file.begin(), file.end(), '\\', '/');  // exported on Windows
      resolved = fs::path(file).is_absolute() ? fs::path(file) : mesh_path.parent_path() / file;
      resolved = resolved.lexically_normal();
      std::error_code ec;
      if (!fs::is_regular_file(resolved, ec)) {
        if (reported.insert(file).second) {
          warnings.push_back(where + ": texture '" + file + "' does not exist (looked for " +
                             resolved.string() + "); drawn in the catalogue colour");
        }
        continue;
      }
      file = resolved.string();
    } else {
      file = where + " (embedded texture " + file + ")";
    }
    textures.files[m] = file;
    if (!decode) continue;
    if (const auto it = by_file.find(file); it != by_file.end()) {
      textures.decoded[m] = it->second;
      continue;
    }
    try {
      const cv::Mat rgb = embedded ? DecodeEmbedded(*embedded, file) : ReadRgbImage(resolved);
      textures.decoded[m] = by_file[file] = ToTexture(rgb, file);
    } catch (const Error& e) {
      textures.files[m].clear();
      if (reported.insert(file).second) {
        warnings.push_back(where +
                           ": texture unusable, drawn in the catalogue colour: " + e.what());
      }
    }
  }
  return textures;
}

struct SceneReader {
  const aiScene* scene;
  const MaterialTextures* textures;
  std::vector<MeshPart>* parts;
  std::vector<std::string>* part_texture_files;  // one per part; empty: untextured
  bool trust_normals;  // STL facet normals are redundant with the winding and often wrong
  std::set<std::string> used_names;
  size_t replaced_normals = 0;
  size_t parts_without_texcoords = 0;  // a textured material on a mesh without (u, v)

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
      const bool has_normals = trust_normals && source->mNormals != nullptr;
      std::vector<bool> unusable;
      size_t unusable_count = 0;
      if (has_normals) {
        unusable.assign(source->mNumVertices, false);
        for (unsigned v = 0; v < source->mNumVertices; ++v) {
          const aiVector3D& n = source->mNormals[v];
          mesh.normals.emplace_back(n.x, n.y, n.z);
          if (!IsUsableNormal(mesh.normals.back())) {
            unusable[v] = true;
            ++unusable_count;
          }
        }
      }
      std::string texture_file;
      const unsigned material = source->mMaterialIndex;
      if (material < textures->files.size() && !textures->files[material].empty()) {
        if (source->HasTextureCoords(0)) {
          texture_file = textures->files[material];
          if (const auto& texture = textures->decoded[material]) {
            mesh.texture = texture;
            mesh.texcoords.reserve(source->mNumVertices);
            for (unsigned v = 0; v < source->mNumVertices; ++v) {
              const aiVector3D& uv = source->mTextureCoords[0][v];
              mesh.texcoords.emplace_back(uv.x, uv.y);
            }
          }
        } else {
          ++parts_without_texcoords;
        }
      }
      for (unsigned f = 0; f < source->mNumFaces; ++f) {
        const aiFace& face = source->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines carry no surface
        mesh.indices.insert(mesh.indices.end(),
                            {face.mIndices[0], face.mIndices[1], face.mIndices[2]});
      }
      if (mesh.indices.empty()) continue;
      if (!has_normals || unusable_count == mesh.positions.size()) {
        mesh.normals.clear();
        mesh = WithCreaseNormals(mesh, 60.0f);
      } else if (unusable_count > 0) {
        RecomputeNormals(mesh, unusable, 60.0f);
      }
      if (has_normals) replaced_normals += unusable_count;
      TransformMesh(mesh, transform);
      parts->push_back(std::move(part));
      part_texture_files->push_back(texture_file);
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) Visit(node->mChildren[c], world);
  }
};

MeshFileLoad ImportParts(const fs::path& path, const MeshLoadOptions& options) {
  const MeshLimits& limits = options.limits;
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
  MeshFileLoad load;
  const std::string ext = LowerExtension(path);
  ObjCounts obj;
  if (ext == ".obj") {
    obj = CheckObjSyntax(ReadFile(path), where);
    check_counts(obj.vertices, obj.triangles);
    if (obj.triangles == 0) Fail(ErrorKind::kInvalid, where, "OBJ file has no faces");
    std::set<std::string> reported;
    for (const auto& [library, line] : obj.material_libraries) {
      std::string file = library;
      std::replace(file.begin(), file.end(), '\\', '/');
      const fs::path resolved =
          fs::path(file).is_absolute() ? fs::path(file) : path.parent_path() / file;
      if (!fs::is_regular_file(resolved, ec) && reported.insert(file).second) {
        load.warnings.push_back(where + ": line " + std::to_string(line) + ": material library '" +
                                library +
                                "' does not exist beside it; drawn in the catalogue colour");
      }
    }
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
  const MaterialTextures textures =
      ReadMaterialTextures(*scene, path, options.decode_textures, load.warnings);
  std::vector<std::string> part_texture_files;
  SceneReader reader{scene, &textures, &load.parts, &part_texture_files, ext != ".stl", {}};
  reader.Visit(scene->mRootNode, root);
  size_t instanced_vertices = 0, instanced_triangles = 0;
  for (const auto& part : load.parts) {
    instanced_vertices += part.mesh.positions.size();
    instanced_triangles += part.mesh.triangle_count();
  }
  check_counts(instanced_vertices, instanced_triangles);
  if (instanced_triangles == 0) Fail(ErrorKind::kInvalid, where, "mesh file contains no triangles");
  for (const auto& part : load.parts) part.mesh.Validate(where + " (part '" + part.name + "')");

  load.replaced_normals = reader.replaced_normals;
  if (load.replaced_normals > 0) {
    const size_t count = load.replaced_normals;
    std::string message = where + ": " + Counted(count, "vertex normal") +
                          (count == 1 ? " is" : " are") + " non-finite or zero";
    if (obj.unusable_normal_lines > 0) {
      message += " (from " + Counted(obj.unusable_normal_lines, "`vn` line") +
                 ", the first on line " + std::to_string(obj.first_unusable_normal_line) + ")";
    }
    load.warnings.push_back(message + "; replaced by normals recomputed from the faces");
  }
  if (reader.parts_without_texcoords > 0) {
    load.warnings.push_back(where + ": " + Counted(reader.parts_without_texcoords, "part") +
                            " with a textured material but no texture coordinates; drawn in the "
                            "catalogue colour");
  }
  // One mesh carries one image: textured only when every part uses the same one.
  const std::set<std::string> distinct(part_texture_files.begin(), part_texture_files.end());
  if (distinct.size() == 1 && !distinct.begin()->empty()) {
    load.texture = *distinct.begin();
  } else if (distinct.size() > 1) {
    load.warnings.push_back(where + ": its parts use " + std::to_string(distinct.size()) +
                            " different textures (or none); one object is drawn with one image, "
                            "so it is drawn in the catalogue colour");
  }
  return load;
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

MeshFileLoad LoadMeshFile(const fs::path& path, const MeshLoadOptions& options) {
  return ImportParts(path, options);
}

TriangleMesh LoadMesh(const fs::path& path, const MeshLimits& limits) {
  TriangleMesh merged;
  for (const auto& part : LoadMeshParts(path, limits)) AppendMesh(merged, part.mesh);
  merged.Validate(path.string());
  return merged;
}

std::vector<MeshPart> LoadMeshParts(const fs::path& path, const MeshLimits& limits) {
  MeshLoadOptions options;
  options.limits = limits;
  return ImportParts(path, options).parts;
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
