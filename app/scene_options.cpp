#include "app/scene_options.hpp"

#include <string>

#include "engine/core/error.hpp"

namespace eta::app {

sim::ObjectCatalogue LoadCatalogue(Args& args) {
  const auto folder = args.Value("--mesh-folder");
  const auto file = args.Value("--catalogue");
  if (folder && file)
    Fail(ErrorKind::kInvalid, args.command(), "give --catalogue or --mesh-folder, not both");
  if (folder) return sim::ObjectCatalogue::FromMeshFolder(*folder);
  return sim::ObjectCatalogue::Load(file ? std::filesystem::path(*file)
                                         : sim::DefaultCataloguePath());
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
