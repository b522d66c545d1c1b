#include "sim/assets/catalogue.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/paths.hpp"

namespace eta::sim {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      const size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitution});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Rounds for stable, readable JSON: 0.06800000369 -> 0.068. Dividing by the integer 10^decimals
// (not multiplying by 10^-decimals) gives the double nearest the decimal, which prints short.
double Rounded(double value, int decimals = 6) {
  const double scale = std::pow(10.0, decimals);
  const double r = std::round(value * scale) / scale;
  return r == 0.0 ? 0.0 : r;
}

bool ValidName(std::string_view name) {
  if (name.empty() || name.size() > 128) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

std::string CategoryList() {
  std::string list;
  for (const auto& c : ObjectCategories()) list += (list.empty() ? "" : ", ") + c;
  return list;
}

// Field readers for one catalogue object; every failure names the file, index, name and field.
class FieldReader {
 public:
  FieldReader(const json& object, std::string where) : object_(object), where_(std::move(where)) {}

  const json& Required(const char* field) const {
    const auto it = object_.find(field);
    if (it == object_.end())
      Fail(ErrorKind::kParse, where_, std::string("missing field '") + field + "'");
    return *it;
  }
  const json* Optional(const char* field) const {
    const auto it = object_.find(field);
    return it == object_.end() ? nullptr : &*it;
  }
  std::string String(const json& value, const char* field) const {
    if (!value.is_string())
      Fail(ErrorKind::kParse, where_, std::string("field '") + field + "' must be a string");
    return value.get<std::string>();
  }
  double Number(const json& value, const char* field) const {
    if (!value.is_number())
      Fail(ErrorKind::kParse, where_, std::string("field '") + field + "' must be a number");
    return value.get<double>();
  }
  std::array<double, 3> Triple(const json& value, const char* field) const {
    if (!value.is_array() || value.size() != 3 ||
        !std::all_of(value.begin(), value.end(), [](const json& v) { return v.is_number(); })) {
      Fail(ErrorKind::kParse, where_,
           std::string("field '") + field + "' must be an array of 3 numbers");
    }
    return {value[0].get<double>(), value[1].get<double>(), value[2].get<double>()};
  }
  const std::string& where() const { return where_; }

 private:
  const json& object_;
  std::string where_;
};

// Generic file stems (YCB, Sketchfab exports) say nothing about the object: use a folder name.
std::string NameForMeshFile(const fs::path& file, const fs::path& root) {
  static const std::set<std::string> kGenericStems = {
      "textured", "nontextured", "textured_simple", "model", "mesh", "untitled", "scene", "object"};
  static const std::set<std::string> kGenericFolders = {"google_16k", "google_64k", "google_512k",
                                                        "tsdf",       "poisson",    "meshes",
                                                        "mesh",       "models",     "model"};
  std::string name = file.stem().string();
  if (kGenericStems.count(name)) {
    for (fs::path folder = file.parent_path();
         !folder.empty() && folder != root && folder != folder.parent_path();
         folder = folder.parent_path()) {
      const std::string candidate = folder.filename().string();
      if (!kGenericFolders.count(candidate)) {
        name = candidate;
        break;
      }
    }
  }
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) c = '_';
  }
  if (name.empty()) name = "object";
  return name.substr(0, 120);
}

// A stable, pleasant colour from a name (FNV-1a hash -> hue), so renders of user meshes differ.
std::array<double, 3> ColourForName(const std::string& name) {
  uint32_t hash = 2166136261u;
  for (unsigned char c : name) hash = (hash ^ c) * 16777619u;
  const double hue = (hash % 360u) / 60.0, s = 0.55, v = 0.85;
  const double c = v * s, x = c * (1.0 - std::abs(std::fmod(hue, 2.0) - 1.0)), m = v - c;
  std::array<double, 3> rgb{};
  const int sector = static_cast<int>(hue);
  const double table[6][3] = {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}};
  for (int k = 0; k < 3; ++k) rgb[k] = Rounded(table[sector % 6][k] + m, 3);
  return rgb;
}

}  // namespace

std::string_view ToString(ObjectSet set) {
  switch (set) {
    case ObjectSet::kSource:
      return "source";
    case ObjectSet::kTarget:
      return "target";
    case ObjectSet::kValidation:
      return "validation";
  }
  return "unknown";  // not an ObjectSet value; ParseObjectSet refuses it
}

ObjectSet ParseObjectSet(std::string_view text, std::string_view where) {
  if (text == "source") return ObjectSet::kSource;
  if (text == "target") return ObjectSet::kTarget;
  if (text == "validation") return ObjectSet::kValidation;
  Fail(ErrorKind::kInvalid, where,
       "set must be \"source\", \"target\" or \"validation\", got \"" + std::string(text) + "\"");
}

const std::vector<std::string>& ObjectCategories() {
  static const std::vector<std::string> categories = {
      "handle", "round", "box", "cylinder", "ring", "container", "elongated", "other"};
  return categories;
}

bool IsKnownCategory(std::string_view category) {
  const auto& all = ObjectCategories();
  return std::find(all.begin(), all.end(), category) != all.end();
}

void ValidateEntry(const ObjectEntry& e, const std::string& where) {
  if (!ValidName(e.name)) {
    Fail(ErrorKind::kInvalid, where,
         "field 'name' must be 1..128 characters of letters, digits, '_', '-', '.', got \"" +
             e.name + "\"");
  }
  if (!IsKnownCategory(e.category)) {
    Fail(ErrorKind::kInvalid, where,
         "field 'category' is \"" + e.category + "\", expected one of: " + CategoryList());
  }
  if (e.mesh.empty() && e.mesh_path.empty())
    Fail(ErrorKind::kInvalid, where, "field 'mesh' is empty");
  if (!(std::isfinite(e.mass) && e.mass > 0.0)) {
    Fail(ErrorKind::kInvalid, where, "field 'mass' must be a positive number of kilograms");
  }
  if (!(std::isfinite(e.friction) && e.friction >= 0.0 && e.friction <= 10.0)) {
    Fail(ErrorKind::kInvalid, where, "field 'friction' must be in [0, 10]");
  }
  if (!(std::isfinite(e.scale) && e.scale > 0.0)) {
    Fail(ErrorKind::kInvalid, where, "field 'scale' must be a positive number");
  }
  for (double c : e.colour) {
    if (!(c >= 0.0 && c <= 1.0))
      Fail(ErrorKind::kInvalid, where, "field 'colour' values must be in [0, 1]");
  }
  for (double d : e.dimensions) {
    if (!(std::isfinite(d) && d >= 0.0)) {
      Fail(ErrorKind::kInvalid, where, "field 'dimensions' values must be finite and >= 0");
    }
  }
}

ObjectCatalogue::ObjectCatalogue(std::vector<ObjectEntry> entries, fs::path source)
    : entries_(std::move(entries)), source_(std::move(source)) {
  if (entries_.empty()) Fail(ErrorKind::kInvalid, source_.string(), "catalogue has no objects");
  std::set<std::string> names;
  for (size_t i = 0; i < entries_.size(); ++i) {
    const std::string where =
        source_.string() + ": objects[" + std::to_string(i) + "] ('" + entries_[i].name + "')";
    ValidateEntry(entries_[i], where);
    if (!names.insert(entries_[i].name).second) {
      Fail(ErrorKind::kInvalid, where, "duplicate object name '" + entries_[i].name + "'");
    }
  }
}

ObjectCatalogue ObjectCatalogue::Load(const fs::path& json_path) {
  const std::string file = json_path.string();
  const std::string text = ReadFile(json_path);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for 1e999
    Fail(ErrorKind::kParse, file, std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object()) Fail(ErrorKind::kParse, file, "top level must be a JSON object");
  const auto version = root.find("format_version");
  if (version == root.end()) Fail(ErrorKind::kParse, file, "missing field 'format_version'");
  if (!version->is_number_integer())
    Fail(ErrorKind::kParse, file, "field 'format_version' must be an integer");
  const int64_t format_version = version->get<int64_t>();
  if (format_version > kCatalogueFormatVersion) {
    Fail(ErrorKind::kUnsupported, file,
         "format_version " + std::to_string(format_version) +
             " is newer than this build understands (up to " +
             std::to_string(kCatalogueFormatVersion) + ")");
  }
  if (format_version < 1) {
    Fail(ErrorKind::kInvalid, file,
         "format_version must be >= 1, got " + std::to_string(format_version));
  }
  const auto objects = root.find("objects");
  if (objects == root.end()) Fail(ErrorKind::kParse, file, "missing field 'objects'");
  if (!objects->is_array()) Fail(ErrorKind::kParse, file, "field 'objects' must be an array");
  if (objects->empty()) Fail(ErrorKind::kInvalid, file, "catalogue has no objects");

  const fs::path directory = fs::absolute(json_path).parent_path();
  std::vector<ObjectEntry> entries;
  for (size_t i = 0; i < objects->size(); ++i) {
    const json& object = (*objects)[i];
    std::string where = file + ": objects[" + std::to_string(i) + "]";
    if (!object.is_object()) Fail(ErrorKind::kParse, where, "must be a JSON object");
    if (const auto name = object.find("name"); name != object.end() && name->is_string()) {
      where += " ('" + name->get<std::string>() + "')";
    }
    const FieldReader read(object, where);
    ObjectEntry e;
    e.name = read.String(read.Required("name"), "name");
    e.category = read.String(read.Required("category"), "category");
    const std::string set = read.String(read.Required("set"), "set");
    e.mesh = read.String(read.Required("mesh"), "mesh");
    e.mass = read.Number(read.Required("mass"), "mass");
    e.friction = read.Number(read.Required("friction"), "friction");
    e.scale = read.Number(read.Required("scale"), "scale");
    e.colour = read.Triple(read.Required("colour"), "colour");
    e.set = ParseObjectSet(set, where + " field 'set'");
    if (const json* v = read.Optional("dimensions")) e.dimensions = read.Triple(*v, "dimensions");
    if (const json* v = read.Optional("triangles")) {
      if (!v->is_number_unsigned())
        Fail(ErrorKind::kParse, where, "field 'triangles' must be a non-negative integer");
      e.triangles = v->get<size_t>();
    }
    if (const json* v = read.Optional("parts")) {
      if (!v->is_array())
        Fail(ErrorKind::kParse, where, "field 'parts' must be an array of strings");
      for (const json& part : *v) e.parts.push_back(read.String(part, "parts"));
    }
    if (const json* v = read.Optional("description"))
      e.description = read.String(*v, "description");
    ValidateEntry(e, where);
    const fs::path mesh(e.mesh);
    e.mesh_path = mesh.is_absolute() ? mesh : (directory / mesh).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(e.mesh_path, ec)) {
      Fail(ErrorKind::kNotFound, where, "mesh file '" + e.mesh_path.string() + "' does not exist");
    }
    entries.push_back(std::move(e));
  }
  return ObjectCatalogue(std::move(entries), json_path);
}

namespace {

std::string Metres(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g", value);
  return text;
}

// A mesh whose largest extent is not tabletop-sized is probably in other units: the power of ten
// that brings it to about 10 cm, or empty when it is plausible as it is.
std::string UnitsWarning(const fs::path& file, const Eigen::Vector3d& extent, double scale) {
  const double largest = extent.maxCoeff();
  if (!(largest > 0.0) ||
      (largest <= kLargestPlausibleObjectM && largest >= kSmallestPlausibleObjectM)) {
    return "";
  }
  const double power = std::round(std::log10(0.1 / largest));
  const double suggested = scale * std::pow(10.0, power);
  std::string units;
  if (std::abs(suggested - 0.001) < 1e-12) units = "millimetres";
  if (std::abs(suggested - 0.01) < 1e-12) units = "centimetres";
  if (std::abs(suggested - 1.0) < 1e-12) units = "metres";
  std::string text =
      file.string() + ": bounding box " + Metres(extent.x()) + " x " + Metres(extent.y()) + " x " +
      Metres(extent.z()) + " m at --mesh-scale " + Metres(scale) + " is " +
      (largest > kLargestPlausibleObjectM ? "larger than 1 m" : "smaller than 5 mm") + "; ";
  text += units.empty() ? "pass" : "if the file is in " + units + ", pass";
  return text + " --mesh-scale " + Metres(suggested) + " (metres per mesh unit)";
}

}  // namespace

MeshFolderScan ScanMeshFolder(const fs::path& dir, const MeshFolderDefaults& defaults) {
  const std::string where = dir.string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) Fail(ErrorKind::kNotFound, where, "mesh folder does not exist");
  if (!IsKnownCategory(defaults.category)) {
    Fail(ErrorKind::kInvalid, where,
         "default category \"" + defaults.category + "\" is not one of: " + CategoryList());
  }
  if (!(defaults.density > 0.0) || !(defaults.scale > 0.0) || !std::isfinite(defaults.scale)) {
    Fail(ErrorKind::kInvalid, where, "default density and scale must be positive");
  }
  std::vector<fs::path> files;
  auto consider = [&](const fs::directory_entry& item) {
    if (item.is_regular_file() && IsSupportedMeshFile(item.path())) files.push_back(item.path());
  };
  if (defaults.recursive) {
    for (const auto& item : fs::recursive_directory_iterator(dir)) consider(item);
  } else {
    for (const auto& item : fs::directory_iterator(dir)) consider(item);
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    Fail(ErrorKind::kNotFound, where,
         "no mesh files (.obj .stl .ply .gltf .glb ...) in the folder");
  }
  MeshFolderScan scan;
  scan.dir = dir;
  std::set<std::string> names;
  const fs::path root = fs::absolute(dir).lexically_normal();
  MeshLoadOptions options;
  options.limits = defaults.limits;
  options.decode_textures = false;  // the scenario decodes the one it draws
  for (const auto& file : files) {
    const fs::path absolute = fs::absolute(file).lexically_normal();
    const std::string base = NameForMeshFile(absolute, root);
    MeshFileLoad load;
    try {
      load = LoadMeshFile(absolute, options);
    } catch (const Error& e) {
      scan.skipped.push_back({absolute, base, e.kind(), e.what()});
      continue;
    }
    scan.warnings.insert(scan.warnings.end(), load.warnings.begin(), load.warnings.end());
    TriangleMesh merged;
    ObjectEntry e;
    for (const auto& part : load.parts) {
      AppendMesh(merged, part.mesh);
      e.parts.push_back(part.name);
    }
    e.name = base;
    for (int k = 2; names.count(e.name); ++k) e.name = base + "_" + std::to_string(k);
    names.insert(e.name);
    e.category = defaults.category;
    e.set = defaults.set;
    e.mesh_path = absolute;
    e.mesh = absolute.lexically_relative(root).generic_string();
    e.scale = defaults.scale;
    e.friction = defaults.friction;
    e.colour = ColourForName(e.name);
    const Eigen::AlignedBox3f box = merged.Bounds();
    const Eigen::Vector3d extent = box.sizes().cast<double>() * defaults.scale;
    e.dimensions = {Rounded(extent.x()), Rounded(extent.y()), Rounded(extent.z())};
    e.triangles = merged.triangle_count();
    const MeshTopology topology = AnalyzeTopology(merged);
    const double cube = defaults.scale * defaults.scale * defaults.scale;
    double volume = topology.closed() && topology.signed_volume > 0.0
                        ? topology.signed_volume * cube
                        : 0.5 * extent.prod();
    e.mass = Rounded(std::clamp(volume * defaults.density, 0.005, 5.0), 4);
    e.description = "user mesh " + absolute.filename().string();
    if (std::string units = UnitsWarning(absolute, extent, defaults.scale); !units.empty()) {
      scan.warnings.push_back(std::move(units));
    }
    scan.loaded.push_back({std::move(e), load.texture});
  }
  return scan;
}

ObjectCatalogue ObjectCatalogue::FromMeshFolder(const fs::path& dir,
                                                const MeshFolderDefaults& defaults) {
  return FromMeshFolder(ScanMeshFolder(dir, defaults));
}

ObjectCatalogue ObjectCatalogue::FromMeshFolder(const MeshFolderScan& scan) {
  if (scan.loaded.empty()) {
    if (scan.skipped.size() == 1) throw Error(scan.skipped[0].kind, scan.skipped[0].message);
    std::string message = scan.dir.string() + ": none of the " +
                          std::to_string(scan.skipped.size()) + " mesh files could be loaded";
    for (const auto& skipped : scan.skipped) message += "; " + skipped.message;
    throw Error(scan.skipped.empty() ? ErrorKind::kNotFound : scan.skipped[0].kind, message);
  }
  std::vector<ObjectEntry> entries;
  for (const auto& mesh : scan.loaded) entries.push_back(mesh.entry);
  ObjectCatalogue catalogue(std::move(entries), scan.dir);
  catalogue.skipped_ = scan.skipped;
  return catalogue;
}

std::string ObjectCatalogue::ToJson(const fs::path& directory) const {
  ordered_json root;
  root["format_version"] = kCatalogueFormatVersion;
  root["units"] = "metres";
  root["frame"] =
      "Z up; generated meshes have their origin at the centre of the bounding box's bottom face, "
      "resting on z = 0 in their natural pose";
  root["categories"] = ObjectCategories();
  ordered_json objects = ordered_json::array();
  const fs::path base = fs::absolute(directory).lexically_normal();
  for (const auto& e : entries_) {
    ordered_json o;
    o["name"] = e.name;
    o["category"] = e.category;
    o["set"] = std::string(ToString(e.set));
    std::string mesh = e.mesh;
    if (!e.mesh_path.empty()) {
      const fs::path relative =
          fs::absolute(e.mesh_path).lexically_normal().lexically_relative(base);
      mesh = relative.empty() ? fs::absolute(e.mesh_path).string() : relative.generic_string();
    }
    o["mesh"] = mesh;
    o["mass"] = Rounded(e.mass);
    o["friction"] = Rounded(e.friction);
    o["scale"] = Rounded(e.scale, 9);
    o["colour"] = {Rounded(e.colour[0], 4), Rounded(e.colour[1], 4), Rounded(e.colour[2], 4)};
    if (e.dimensions != std::array<double, 3>{0.0, 0.0, 0.0}) {
      o["dimensions"] = {Rounded(e.dimensions[0]), Rounded(e.dimensions[1]),
                         Rounded(e.dimensions[2])};
    }
    if (e.triangles > 0) o["triangles"] = e.triangles;
    if (!e.parts.empty()) o["parts"] = e.parts;
    if (!e.description.empty()) o["description"] = e.description;
    objects.push_back(std::move(o));
  }
  root["objects"] = std::move(objects);
  return root.dump(2) + "\n";
}

void ObjectCatalogue::Save(const fs::path& json_path) const {
  WriteFileAtomic(json_path, ToJson(fs::absolute(json_path).parent_path()));
}

const ObjectEntry* ObjectCatalogue::TryFind(std::string_view name) const {
  for (const auto& e : entries_) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

const ObjectEntry& ObjectCatalogue::Find(std::string_view name) const {
  if (const ObjectEntry* e = TryFind(name)) return *e;
  for (const auto& skipped : skipped_) {
    if (skipped.object == name) throw Error(skipped.kind, skipped.message);
  }
  std::vector<std::pair<size_t, std::string>> ranked;
  for (const auto& e : entries_) {
    size_t distance = EditDistance(name, e.name);
    if (!name.empty() && e.name.find(name) != std::string::npos)
      distance = std::min<size_t>(distance, 1);
    ranked.emplace_back(distance, e.name);
  }
  std::sort(ranked.begin(), ranked.end());
  const size_t tolerance = std::max<size_t>(3, name.size() / 2);
  std::string close;
  for (size_t i = 0; i < ranked.size() && i < 5 && ranked[i].first <= tolerance; ++i) {
    close += (close.empty() ? "" : ", ") + ranked[i].second;
  }
  std::string message = "no object named '" + std::string(name) + "'";
  if (!close.empty()) {
    message += "; close names: " + close;
  } else {
    message += "; " + std::to_string(entries_.size()) + " objects, e.g. " + entries_.front().name;
  }
  if (!skipped_.empty()) {
    message += " (" + std::to_string(skipped_.size()) +
               " mesh files of the folder could not be loaded; `eta assets list --mesh-folder` "
               "says why)";
  }
  Fail(ErrorKind::kNotFound, source_.string(), message);
}

std::vector<ObjectEntry> ObjectCatalogue::InSet(ObjectSet set) const {
  std::vector<ObjectEntry> out;
  for (const auto& e : entries_) {
    if (e.set == set) out.push_back(e);
  }
  return out;
}

std::vector<ObjectEntry> ObjectCatalogue::InCategory(std::string_view category) const {
  std::vector<ObjectEntry> out;
  for (const auto& e : entries_) {
    if (e.category == category) out.push_back(e);
  }
  return out;
}

std::vector<std::string> ObjectCatalogue::Names() const {
  std::vector<std::string> names;
  for (const auto& e : entries_) names.push_back(e.name);
  return names;
}

fs::path DefaultObjectsDir() { return AssetsDir() / "objects"; }
fs::path DefaultCataloguePath() { return DefaultObjectsDir() / "catalogue.json"; }

}  // namespace eta::sim
