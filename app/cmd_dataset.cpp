// eta dataset generate: a Cornell-layout folder rendered from the simulator with physics-checked
// ground truth (the source-domain pre-training data, or target-environment data).
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "sim/gl/context.hpp"
#include "sim/truth/dataset_generator.hpp"

namespace eta::app {

namespace {

// checks.json: per object, how the physics checks of its antipodal candidates ended (held, or why
// not), and a one-line summary: which objects' geometric grasps the gripper cannot hold.
void WritePhysicsChecks(const sim::DatasetReport& report, const std::filesystem::path& out) {
  const auto to_json = [](const sim::PhysicsCheckTally& tally) {
    return nlohmann::json{{"checked", tally.checked},
                          {"held", tally.held},
                          {"unreachable", tally.unreachable},
                          {"failures", tally.failures}};
  };
  nlohmann::json objects = nlohmann::json::object();
  sim::PhysicsCheckTally total;
  for (const auto& [name, tally] : report.checks) {
    total.Add(tally);
    objects[name] = to_json(tally);
  }
  const nlohmann::json doc = {{"objects", objects}, {"total", to_json(total)}};
  WriteFileAtomic(out / "checks.json", doc.dump(2) + "\n");
  std::printf("physics checks: %d of %d held (%.1f %%), %d unreachable; per object in %s\n",
              total.held, total.checked, total.checked ? 100.0 * total.held / total.checked : 0.0,
              total.unreachable, (out / "checks.json").c_str());
  for (const auto& [message, count] : total.failures) {
    std::printf("  %6d  %s\n", count, message.c_str());
  }
}

}  // namespace

int RunDatasetGenerate(Args& args) {
  sim::DatasetSettings settings;
  settings.domain = sim::ParseDomain(args.ValueOr("--domain", "source"));
  settings.count = args.Int("--count", 100);
  settings.views_per_scene = args.Int("--views-per-scene", 1);
  settings.max_checked = args.Int("--max-checked", settings.max_checked);
  settings.max_kept = args.Int("--max-kept", settings.max_kept);
  settings.geometric_labels = args.Int("--geometric-labels", 0);
  const int seed = args.Int("--seed", 0);
  const std::string out = args.Require("--out");
  if (const auto list = args.Value("--objects")) {
    std::stringstream stream(*list);
    for (std::string name; std::getline(stream, name, ',');) {
      if (!name.empty()) settings.objects.push_back(name);
    }
  }
  const auto catalogue = LoadCatalogue(args);
  args.Finish();
  if (seed < 0) Fail(ErrorKind::kInvalid, "--seed", "must be >= 0");
  if (settings.geometric_labels < 0)
    Fail(ErrorKind::kInvalid, "--geometric-labels", "expected >= 0 (0 = physics-checked labels)");
  if (settings.max_checked < 1 || settings.max_kept < 1 || settings.max_kept > settings.max_checked)
    Fail(ErrorKind::kInvalid, "--max-checked/--max-kept",
         "need 1 <= --max-kept <= --max-checked, got " + std::to_string(settings.max_kept) +
             " and " + std::to_string(settings.max_checked));
  settings.seed = static_cast<uint64_t>(seed);
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  const auto start = std::chrono::steady_clock::now();
  const auto report =
      sim::GenerateDataset(catalogue, meshes, settings, out, [&](int done, int total) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double eta_s = elapsed / done * (total - done);
        std::fprintf(stderr, "\r[%-30s] %d/%d  %.0f s left ",
                     std::string(30 * done / total, '#').c_str(), done, total, eta_s);
      });
  std::fprintf(stderr, "\n");
  std::printf(
      "wrote %d samples to %s from %d scenes x %d views (%d scenes skipped: %s), "
      "%.1f rectangles per sample, %zu objects, %s domain, seed %d\n",
      report.written, out.c_str(), settings.count, settings.views_per_scene, report.skipped,
      settings.geometric_labels > 0 ? "no antipodal grasp in view" : "no grasp held",
      report.mean_rectangles, report.objects.size(),
      std::string(sim::ToString(settings.domain)).c_str(), seed);
  if (!report.checks.empty()) WritePhysicsChecks(report, out);
  return 0;
}

}  // namespace eta::app
