#include "app/scene_options.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/core/error.hpp"

namespace eta::app {
namespace {

double ParseMeshScale(const std::string& text) {
  double scale = 0.0;
  size_t end = 0;
  try {
    scale = std::stod(text, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  if (end != text.size() || !std::isfinite(scale) || !(scale > 0.0)) {
    Fail(ErrorKind::kInvalid, "--mesh-scale",
         "expected metres per mesh unit, a positive number (0.001 for millimetres), got '" + text +
             "'");
  }
  return scale;
}

}  // namespace

sim::ObjectCatalogue LoadCatalogue(Args& args) {
  const auto folder = args.Value("--mesh-folder");
  const auto file = args.Value("--catalogue");
  const std::optional<double> scale = ReadMeshScale(args);
  if (folder && file)
    Fail(ErrorKind::kInvalid, args.command(), "give --catalogue or --mesh-folder, not both");
  if (scale && !folder) {
    Fail(ErrorKind::kInvalid, "--mesh-scale",
         "applies to --mesh-folder meshes (a catalogue file gives each object its 'scale')");
  }
  if (folder) {
    sim::MeshFolderDefaults defaults;
    defaults.scale = scale.value_or(1.0);
    const sim::MeshFolderScan scan = sim::ScanMeshFolder(*folder, defaults);
    PrintMeshFolderWarnings(scan, stderr);
    return sim::ObjectCatalogue::FromMeshFolder(scan);
  }
  return sim::ObjectCatalogue::Load(file ? std::filesystem::path(*file)
                                         : sim::DefaultCataloguePath());
}

std::optional<double> ReadMeshScale(Args& args) {
  const auto scale = args.Value("--mesh-scale");
  if (!scale) return std::nullopt;
  return ParseMeshScale(*scale);
}

void PrintMeshFolderWarnings(const sim::MeshFolderScan& scan, std::FILE* out) {
  for (const auto& line : scan.warnings) std::fprintf(out, "warning: %s\n", line.c_str());
  for (const auto& skipped : scan.skipped) {
    std::fprintf(out, "warning: skipped %s\n", skipped.message.c_str());
  }
}

sim::ScenarioSettings ReadScenarioSettings(Args& args, const sim::ObjectCatalogue& catalogue) {
  sim::ScenarioSettings settings;
  settings.domain = sim::ParseDomain(args.ValueOr("--domain", "target"));
  const auto targets = catalogue.InSet(sim::ObjectSet::kTarget);
  const std::string fallback =
      targets.empty() ? catalogue.entries().front().name : targets.front().name;
  settings.object = args.ValueOr("--object", fallback);
  catalogue.Find(settings.object);  // a clear error listing close names, before any rendering
  const int seed = args.Int("--seed", 0);
  if (seed < 0) Fail(ErrorKind::kInvalid, args.command(), "--seed must be >= 0");
  settings.seed = static_cast<uint64_t>(seed);
  settings.gripper_max_opening_m = ReadGripperOpening(args);
  return settings;
}

double ReadGripperOpening(Args& args) {
  const std::string gripper = args.ValueOr("--gripper", "2f85");
  if (gripper == "2f85") return 0.085;
  if (gripper == "2f140") return 0.140;
  Fail(ErrorKind::kInvalid, "--gripper", "expected 2f85 or 2f140; got '" + gripper + "'");
}

}  // namespace eta::app
