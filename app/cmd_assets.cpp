// `eta assets generate [--out DIR]`: rebuild the procedural object meshes and their catalogue.
// `eta assets list [--mesh-folder DIR [--mesh-scale M] | --catalogue FILE] [--json]`: what a
// folder of the user's meshes (or a catalogue) offers: what loaded, what was skipped and why.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/assets/procedural_objects.hpp"

namespace eta::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// "line 5: face needs ..." from "/abs/dir/bad.obj: line 5: face needs ...".
std::string WithoutFilePrefix(const std::string& message, const fs::path& file) {
  const std::string prefix = file.string() + ": ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

std::string Relative(const fs::path& file, const fs::path& dir) {
  const fs::path relative = file.lexically_relative(fs::absolute(dir).lexically_normal());
  return relative.empty() ? file.string() : relative.generic_string();
}

std::string Dimensions(const std::array<double, 3>& d) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.3f x %.3f x %.3f", d[0], d[1], d[2]);
  return text;
}

json EntryJson(const sim::ObjectEntry& e, const std::string& file) {
  return {{"name", e.name},           {"set", std::string(sim::ToString(e.set))},
          {"category", e.category},   {"file", file},
          {"triangles", e.triangles}, {"dimensions_m", e.dimensions},
          {"mass_kg", e.mass}};
}

int ListMeshFolder(const fs::path& folder, double scale, bool as_json) {
  sim::MeshFolderDefaults defaults;
  defaults.scale = scale;
  const auto start = std::chrono::steady_clock::now();
  const sim::MeshFolderScan scan = sim::ScanMeshFolder(folder, defaults);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Skipped files are listed below, on stdout; the other warnings go to stderr as everywhere.
  for (const auto& line : scan.warnings) std::fprintf(stderr, "warning: %s\n", line.c_str());
  if (as_json) {
    json loaded = json::array(), skipped = json::array();
    for (const auto& mesh : scan.loaded) {
      json row = EntryJson(mesh.entry, mesh.entry.mesh);
      row["texture"] = mesh.texture.empty() ? "" : Relative(mesh.texture, folder);
      loaded.push_back(std::move(row));
    }
    for (const auto& file : scan.skipped) {
      skipped.push_back({{"file", Relative(file.file, folder)},
                         {"object", file.object},
                         {"kind", std::string(ToString(file.kind))},
                         {"reason", WithoutFilePrefix(file.message, file.file)}});
    }
    const json out = {{"folder", fs::absolute(folder).lexically_normal().string()},
                      {"mesh_scale", scale},
                      {"loaded", loaded},
                      {"skipped", skipped},
                      {"warnings", scan.warnings},
                      {"seconds", seconds}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("%s: %zu meshes loaded, %zu skipped (--mesh-scale %g, %.2f s)\n",
                folder.string().c_str(), scan.loaded.size(), scan.skipped.size(), scale, seconds);
    if (!scan.loaded.empty()) {
      std::printf("%-24s %10s  %-27s %-18s %s\n", "name", "triangles", "bounding box (m)",
                  "texture", "file");
      for (const auto& mesh : scan.loaded) {
        const sim::ObjectEntry& e = mesh.entry;
        std::printf("%-24s %10zu  %-27s %-18s %s\n", e.name.c_str(), e.triangles,
                    Dimensions(e.dimensions).c_str(),
                    mesh.texture.empty() ? "-" : mesh.texture.filename().string().c_str(),
                    e.mesh.c_str());
      }
    }
    if (!scan.skipped.empty()) {
      std::printf("skipped:\n");
      for (const auto& file : scan.skipped) {
        std::printf("  %s: %s [%s]\n", Relative(file.file, folder).c_str(),
                    WithoutFilePrefix(file.message, file.file).c_str(),
                    std::string(ToString(file.kind)).c_str());
      }
    }
  }
  return scan.loaded.empty() ? 1 : 0;
}

int ListCatalogue(const fs::path& path, bool as_json) {
  const sim::ObjectCatalogue catalogue = sim::ObjectCatalogue::Load(path);
  const fs::path dir = fs::absolute(path).parent_path();
  if (as_json) {
    json loaded = json::array();
    for (const auto& e : catalogue.entries()) {
      loaded.push_back(EntryJson(e, Relative(e.mesh_path, dir)));
    }
    std::printf(
        "%s\n",
        json{{"catalogue", fs::absolute(path).string()}, {"loaded", loaded}}.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu objects\n", path.string().c_str(), catalogue.size());
  std::printf("%-24s %-10s %-10s %10s  %-27s %s\n", "name", "set", "category", "triangles",
              "bounding box (m)", "file");
  for (const auto& e : catalogue.entries()) {
    std::printf("%-24s %-10s %-10s %10zu  %-27s %s\n", e.name.c_str(),
                std::string(sim::ToString(e.set)).c_str(), e.category.c_str(), e.triangles,
                Dimensions(e.dimensions).c_str(), Relative(e.mesh_path, dir).c_str());
  }
  return 0;
}

}  // namespace

int RunAssetsGenerate(Args& args) {
  const std::filesystem::path out = args.ValueOr("--out", sim::DefaultObjectsDir().string());
  args.Finish();
  const sim::AssetGenerationReport report = sim::GenerateObjectAssets(out);
  std::printf(
      "wrote %zu objects (%zu target, %zu source, %zu validation), %zu triangles, %.2f MB to %s\n",
      report.objects, report.targets, report.sources, report.validation, report.triangles,
      static_cast<double>(report.bytes) / (1024.0 * 1024.0), out.string().c_str());
  std::printf("catalogue: %s\n", report.catalogue.string().c_str());
  return 0;
}

int RunAssetsList(Args& args) {
  const auto folder = args.Value("--mesh-folder");
  const auto catalogue = args.Value("--catalogue");
  const std::optional<double> scale = ReadMeshScale(args);
  const bool as_json = args.Flag("--json");
  args.Finish();
  if (folder && catalogue) {
    Fail(ErrorKind::kInvalid, "assets list", "give --mesh-folder or --catalogue, not both");
  }
  if (folder) return ListMeshFolder(*folder, scale.value_or(1.0), as_json);
  if (scale) {
    Fail(ErrorKind::kInvalid, "--mesh-scale",
         "applies to --mesh-folder meshes (a catalogue file gives each object its 'scale')");
  }
  return ListCatalogue(catalogue ? fs::path(*catalogue) : sim::DefaultCataloguePath(), as_json);
}

}  // namespace eta::app
