#include "app/scene_options.hpp"

#include "engine/core/error.hpp"

namespace eta::app {

sim::ObjectCatalogue LoadCatalogue(Args& args) {
  const auto folder = args.Value("--mesh-folder");
  const auto file = args.Value("--catalogue");
  if (folder && file) Fail(ErrorKind::kInvalid, args.command(), "give --catalogue or --mesh-folder, not both");
  if (folder) return sim::ObjectCatalogue::FromMeshFolder(*folder);
  return sim::ObjectCatalogue::Load(file ? std::filesystem::path(*file) : sim::DefaultCataloguePath());
}

sim::ScenarioSettings ReadScenarioSettings(Args& args, const sim::ObjectCatalogue& catalogue) {
  sim::ScenarioSettings settings;
  settings.domain = sim::ParseDomain(args.ValueOr("--domain", "target"));
  const auto targets = catalogue.InSet(sim::ObjectSet::kTarget);
  const std::string fallback = targets.empty() ? catalogue.entries().front().name : targets.front().name;
  settings.object = args.ValueOr("--object", fallback);
  catalogue.Find(settings.object);  // a clear error listing close names, before any rendering
  const int seed = args.Int("--seed", 0);
  if (seed < 0) Fail(ErrorKind::kInvalid, args.command(), "--seed must be >= 0");
  settings.seed = static_cast<uint64_t>(seed);
  return settings;
}

}  // namespace eta::app
