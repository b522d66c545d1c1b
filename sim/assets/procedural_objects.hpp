#pragma once
// The built-in object library: 27 household TARGET objects in the spirit of the paper's test set,
// 27 SOURCE (Cornell-like) objects from other shape families, and 27 VALIDATION objects, one per
// target: another instance of the same kind of thing, for choosing defaults and never in a test
// table. Built from primitives with realistic dimensions. Everything is deterministic: the same
// build gives byte-identical files.
//
// Frame of every generated mesh: metres, Z up, the object resting in its natural pose with the
// origin at the centre of its bounding box's bottom face (so it stands on z = 0).
#include <filesystem>
#include <vector>

#include "sim/assets/catalogue.hpp"
#include "sim/assets/mesh_io.hpp"

namespace eta::sim {

struct ProceduralObject {
  ObjectEntry entry;            // mesh = "<name>.obj"; dimensions, triangles and parts filled in
  std::vector<MeshPart> parts;  // placed in the object frame, positions on the OBJ print grid
};

// All built-in objects in catalogue order: targets, sources, validation objects.
std::vector<ProceduralObject> BuildProceduralObjects();

struct AssetGenerationReport {
  size_t objects = 0;
  size_t targets = 0;
  size_t sources = 0;
  size_t validation = 0;
  size_t triangles = 0;
  size_t bytes = 0;  // mesh files + catalogue
  std::filesystem::path catalogue;
};

// Writes <out_dir>/<name>.obj for every object and <out_dir>/catalogue.json (atomically). Files of
// other names in out_dir are left alone.
AssetGenerationReport GenerateObjectAssets(const std::filesystem::path& out_dir);

}  // namespace eta::sim
