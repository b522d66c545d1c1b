// eta run: a sequence of simulated objects, continually — knowledge retrieval, exploration, grasp,
// adaptation, pool + OPNet update — with one line per object (JSON summary last with --json).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/commands.hpp"
#include "app/method_options.hpp"
#include "app/run_options.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/paths.hpp"
#include "engine/session/session.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/continual_runner.hpp"

namespace eta::app {

ContinualOptions ReadContinualOptions(Args& args) {
  ContinualOptions o;
  sim::ContinualSettings& s = o.settings;
  s.domain = sim::ParseDomain(args.ValueOr("--domain", "target"));
  const int seed = args.Int("--seed", 0);
  if (seed < 0) Fail(ErrorKind::kInvalid, args.command(), "--seed must be >= 0");
  s.seed = static_cast<uint64_t>(seed);
  ReadLoopOptions(args, s.loop);
  s.loop.strategy = ParseStartStrategy(args.ValueOr("--strategy", "SE"));
  s.use_knowledge = !args.Flag("--no-knowledge");
  ReadAdaptOptions(args, s.adapt);
  s.oracle = args.Flag("--oracle");
  s.eval_views = sim::ParseEvalViews(args.ValueOr("--eval-views", "t1"));
  if (const auto truth = args.Value("--truth")) s.truth.kind = sim::ParseTruthKind(*truth);
  s.novelty_threshold = args.Double("--novelty", s.novelty_threshold);
  if (const auto start = args.Value("--undecided-start"))
    s.undecided_start = ParseUndecidedStart(*start, "--undecided-start");
  s.evaluate = !args.Flag("--no-eval");
  s.gripper_max_opening_m = ReadGripperOpening(args);
  o.weights = args.ValueOr("--weights", DefaultModelPath("ggcnn_source.pt").string());
  o.encoder = args.ValueOr("--encoder", DefaultModelPath(kDefaultEncoderFile).string());
  return o;
}

std::filesystem::path DefaultSourceCache() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::filesystem::path(xdg) / "eta" / "source_samples";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return std::filesystem::path(home) / ".cache" / "eta" / "source_samples";
  }
  return {};
}

int RunRun(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  const std::string objects_text = args.Require("--objects");
  ContinualOptions options = ReadContinualOptions(args);
  const bool json = args.Flag("--json");
  const auto session_dir = args.Value("--session");
  const auto pool_file = args.Value("--pool");
  // The source samples every adaptation step replays (generated once into this folder), as the
  // benchmarks do: without them the shipped update over-fits the object's few views.
  const std::string source_cache = args.ValueOr("--source-cache", DefaultSourceCache().string());
  args.Finish();
  const std::vector<std::string> objects = SplitList(objects_text);
  if (objects.empty()) Fail(ErrorKind::kInvalid, args.command(), "--objects lists no object");
  for (const auto& name : objects) catalogue.Find(name);  // clear error before any rendering

  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  sim::ContinualRunner runner(catalogue, meshes, sim::LoadDetectorOrFail(options.weights),
                              sim::LoadEncoderFor(options.settings.use_knowledge, options.encoder),
                              options.settings);
  if (options.settings.adapt.enabled && options.settings.adapt.replay_samples > 0 &&
      source_cache != "none" && !source_cache.empty()) {
    const int channels = runner.detector().network().info().input_channels;
    const sim::BenchEnvironment defaults;
    runner.SetReplaySamples(sim::LoadSourceSamples(catalogue, meshes, source_cache, channels,
                                                   defaults.source_replay_samples,
                                                   defaults.source_split_samples, !json)
                                .replay);
  }
  if (pool_file) {
    // Knowledge from an earlier run (its session's knowledge/pool.etapool); the file is only read.
    const std::string note = runner.LoadPool(*pool_file);
    if (!note.empty()) std::fprintf(stderr, "warning: %s\n", note.c_str());
  }
  std::optional<SessionWriter> session;
  if (session_dir) {
    SessionInfo info;
    info.seed = options.settings.seed;
    info.name = "run " + objects_text;
    session.emplace(SessionWriter::Create(*session_dir, info));
    runner.AttachSession(&*session);
  }
  const auto& s = options.settings;
  if (!json) {
    std::printf(
        "%zu objects, %s domain, seed %llu, knowledge %s, adaptation %s (%s-view, lr %g, %d steps, "
        "%s)\n",
        objects.size(), std::string(sim::ToString(s.domain)).c_str(),
        static_cast<unsigned long long>(s.seed), s.use_knowledge ? "on" : "off",
        s.adapt.enabled ? "on" : "off", ToString(s.adapt.views), s.adapt.learning_rate,
        s.adapt.steps, ToString(s.adapt.trainable));
    std::printf("%3s %-14s %5s %5s %4s %4s %-26s %4s %8s %8s %8s %7s  %s\n", "#", "object", "steps",
                "EE", "succ", "rect", "retrieval", "pred", "L_act", "L_know", "L", "adapt",
                "GNet from");
  }
  int correct = 0, success = 0;
  double ee_sum = 0;
  nlohmann::json per_object = nlohmann::json::array();
  runner.Run(objects, [&](const sim::ObjectEpisode& r) {
    correct += r.rect_correct ? 1 : 0;
    success += r.summary.grasp_success ? 1 : 0;
    ee_sum += r.summary.ee();
    per_object.push_back(sim::ToJson(r));
    if (json) return;
    char retrieval[64];
    if (!r.retrieval.queried) {
      std::snprintf(retrieval, sizeof(retrieval), "-");
    } else if (r.retrieval.entry < 0) {
      std::snprintf(retrieval, sizeof(retrieval), "new (empty pool)");
    } else {
      std::snprintf(retrieval, sizeof(retrieval), "%s #%d %.12s %.3f",
                    r.retrieval.matched ? "hit" : "new", r.retrieval.entry,
                    r.retrieval.entry_object.c_str(), r.retrieval.similarity);
    }
    char adapt[32];
    if (r.adapt.attempted) {
      std::snprintf(adapt, sizeof(adapt), "%s%.0fms", r.adapt.rolled_back ? "RB " : "", r.adapt.ms);
    } else {
      std::snprintf(adapt, sizeof(adapt), "-");
    }
    std::printf("%3d %-14.14s %5d %5.3f %4s %4s %-26s   o%d %8.4f %8.4f %8.4f %7s  %s\n", r.index,
                r.object.c_str(), r.summary.views_visited, r.summary.ee(),
                r.summary.grasp_success ? "yes" : "no", r.rect_correct ? "yes" : "no", retrieval,
                r.retrieval.predicted_group + 1, r.l_act, r.l_know, r.loss_total(), adapt,
                r.start.Describe().c_str());
    std::fflush(stdout);
  });
  const double n = static_cast<double>(objects.size());
  nlohmann::json summary = {{"objects", objects.size()},
                            {"accuracy", correct / n},
                            {"success", success / n},
                            {"mean_ee", ee_sum / n},
                            {"pool_entries", runner.pool().size()},
                            {"settings", sim::ToJson(s)},
                            {"per_object", per_object}};
  if (!json) {
    std::printf(
        "accuracy %.2f %% (%d / %zu), physical success %.2f %%, mean EE %.3f, pool %zu entries\n",
        100.0 * correct / n, correct, objects.size(), 100.0 * success / n, ee_sum / n,
        runner.pool().size());
  }
  std::printf("%s\n", summary.dump().c_str());
  return 0;
}

}  // namespace eta::app
