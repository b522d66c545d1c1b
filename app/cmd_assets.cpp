// `eta assets generate [--out DIR]`: rebuild the procedural object meshes and their catalogue.
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/assets/procedural_objects.hpp"

namespace eta::app {

int RunAssetsGenerate(Args& args) {
  const std::filesystem::path out = args.ValueOr("--out", sim::DefaultObjectsDir().string());
  args.Finish();
  const sim::AssetGenerationReport report = sim::GenerateObjectAssets(out);
  std::printf("wrote %zu objects (%zu target, %zu source), %zu triangles, %.2f MB to %s\n",
              report.objects, report.targets, report.sources, report.triangles,
              static_cast<double>(report.bytes) / (1024.0 * 1024.0), out.string().c_str());
  std::printf("catalogue: %s\n", report.catalogue.string().c_str());
  return 0;
}

}  // namespace eta::app
