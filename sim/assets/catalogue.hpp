#pragma once
// The object catalogue: which objects exist, which set they belong to (source = Cornell-like
// pre-training objects, target = the household test objects, validation = other household objects
// of the same kinds, for choosing defaults), their shape category (the label the knowledge pool
// groups by), physical properties and mesh file. Stored as JSON next to the meshes;
// built-in objects live in assets/objects/catalogue.json, and a folder of the user's own meshes
// (e.g. YCB .obj/.stl/.ply) becomes a catalogue with FromMeshFolder.
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/error.hpp"
#include "sim/assets/mesh_io.hpp"

namespace eta::sim {

inline constexpr int kCatalogueFormatVersion = 1;

// kValidation: household objects like the targets but never the same ones; hyper-parameters are
// chosen on them so that no test object is seen before a test table.
enum class ObjectSet { kSource, kTarget, kValidation };
std::string_view ToString(ObjectSet set);
// "source" | "target" | "validation"; anything else throws Error(kInvalid) naming `where`.
ObjectSet ParseObjectSet(std::string_view text, std::string_view where);

// The fixed category vocabulary, in this order: handle, round, box, cylinder, ring, container,
// elongated, other ("other" is for user meshes nobody has classified).
const std::vector<std::string>& ObjectCategories();
bool IsKnownCategory(std::string_view category);

struct ObjectEntry {
  std::string name;      // unique; letters, digits, '_', '-', '.'
  std::string category;  // one of ObjectCategories()
  ObjectSet set = ObjectSet::kTarget;
  std::string mesh;                 // as written in the catalogue (relative to its folder)
  std::filesystem::path mesh_path;  // resolved location of the mesh file
  double mass = 0.0;                // kg, > 0
  double friction = 0.0;            // Coulomb coefficient, >= 0
  double scale = 1.0;               // mesh units -> metres, > 0
  std::array<double, 3> colour{0.7, 0.7, 0.7};  // linear RGB in [0, 1] for rendering
  // Optional (0 / empty = unknown):
  std::array<double, 3> dimensions{0.0, 0.0, 0.0};  // bounding-box extents in metres (x, y, z)
  size_t triangles = 0;
  std::vector<std::string> parts;  // names of the closed shells in the mesh file
  std::string description;
};

// Throws Error(kInvalid) naming `where` and the field when a value is out of range.
void ValidateEntry(const ObjectEntry& entry, const std::string& where);

struct MeshFolderDefaults {
  std::string category = "other";
  ObjectSet set = ObjectSet::kTarget;
  double scale = 1.0;  // metres per mesh unit, e.g. 0.001 for meshes in millimetres
  double friction = 0.7;
  double density = 400.0;  // kg/m^3, mass = density * enclosed volume (bounding box / 2 if open)
  bool recursive = true;   // YCB keeps each model in <object>/google_16k/textured.obj
  MeshLimits limits;
};

// Outside these, a mesh's largest extent (after the scale) is probably in other units: warned
// about, with the --mesh-scale that would bring it to tabletop size.
inline constexpr double kLargestPlausibleObjectM = 1.0;
inline constexpr double kSmallestPlausibleObjectM = 0.005;

// A mesh file of a folder that could not be loaded.
struct SkippedMeshFile {
  std::filesystem::path file;
  std::string object;  // the name it would have had
  ErrorKind kind = ErrorKind::kParse;
  std::string message;  // the loader's error: the file, the line where known, the reason
};

// A mesh file of a folder that loaded.
struct ScannedMesh {
  ObjectEntry entry;
  std::filesystem::path texture;  // the image its RGB is drawn with; empty: the entry's colour
};

// Everything ScanMeshFolder found; nothing in it has been printed.
struct MeshFolderScan {
  std::filesystem::path dir;
  std::vector<ScannedMesh> loaded;       // sorted by path
  std::vector<SkippedMeshFile> skipped;  // sorted by path
  // One line per file and problem, each naming the file: repaired normals, a missing material
  // library or texture, implausible units.
  std::vector<std::string> warnings;
};

// Loads every supported mesh file under `dir` (sorted by path) to fill dimensions, triangle count,
// parts and mass. A file that cannot be loaded is skipped (listed with its error), not fatal.
// Names are file stems; generic stems such as YCB's "textured" take the object folder's name.
// Textures are only looked for here, not decoded. Folder missing or no mesh files at all ->
// kNotFound; bad defaults -> kInvalid.
MeshFolderScan ScanMeshFolder(const std::filesystem::path& dir,
                              const MeshFolderDefaults& defaults = {});

class ObjectCatalogue {
 public:
  ObjectCatalogue() = default;
  // Validates every entry and that names are unique; throws Error(kInvalid) for an empty list.
  explicit ObjectCatalogue(std::vector<ObjectEntry> entries,
                           std::filesystem::path source = "(in memory)");

  // Strict reader. Errors name the file, the object index (and name) and the field:
  // missing file -> kNotFound; not JSON, missing field or wrong type -> kParse; format_version
  // newer than kCatalogueFormatVersion -> kUnsupported; empty objects list -> kInvalid "catalogue
  // has no objects"; values out of range or duplicate names -> kInvalid; mesh file absent ->
  // kNotFound.
  static ObjectCatalogue Load(const std::filesystem::path& json_path);

  // The objects of ScanMeshFolder(dir, defaults); its skipped files are remembered, so asking
  // for one of them (Find) throws that file's own error. Throws when no file loaded: the file's
  // error when there was one, else kind of the first with every file named.
  static ObjectCatalogue FromMeshFolder(const std::filesystem::path& dir,
                                        const MeshFolderDefaults& defaults = {});
  static ObjectCatalogue FromMeshFolder(const MeshFolderScan& scan);

  // JSON text (2-space indent, fixed key order, trailing newline) with mesh paths relative to
  // `directory` where possible; Save writes exactly this, atomically.
  std::string ToJson(const std::filesystem::path& directory) const;
  void Save(const std::filesystem::path& json_path) const;

  const std::vector<ObjectEntry>& entries() const { return entries_; }
  size_t size() const { return entries_.size(); }
  const std::filesystem::path& source() const { return source_; }

  // Throws Error(kNotFound) listing the closest names; for a mesh file that was skipped while
  // reading a folder, that file's error instead.
  const ObjectEntry& Find(std::string_view name) const;
  const ObjectEntry* TryFind(std::string_view name) const;
  std::vector<ObjectEntry> InSet(ObjectSet set) const;
  std::vector<ObjectEntry> InCategory(std::string_view category) const;
  std::vector<std::string> Names() const;
  const std::vector<SkippedMeshFile>& skipped() const { return skipped_; }

 private:
  std::vector<ObjectEntry> entries_;
  std::filesystem::path source_;
  std::vector<SkippedMeshFile> skipped_;
};

// <source tree>/assets/objects, where `eta assets generate` writes by default.
std::filesystem::path DefaultObjectsDir();
// DefaultObjectsDir() / "catalogue.json".
std::filesystem::path DefaultCataloguePath();

}  // namespace eta::sim
