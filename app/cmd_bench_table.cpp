// eta bench table / eta bench ablation / eta bench merge: the flags of the paper's experiments
// (docs/method.md §8). The units, shards and outputs are engine/experiment's, the protocol of one
// unit is sim/experiment's; this file only reads flags and prints.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/method_options.hpp"
#include "app/run_options.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/paths.hpp"
#include "engine/experiment/units.hpp"
#include "sim/experiment/methods.hpp"
#include "sim/gl/context.hpp"

namespace eta::app {
namespace {
namespace fs = std::filesystem;

struct RunOptions {
  sim::BenchEnvironment env;
  Shard shard;
  bool json = false;
};

// Reads the flags every bench subcommand shares.
RunOptions ReadRunOptions(Args& args, const sim::ObjectCatalogue& catalogue,
                          sim::MeshLibrary& meshes) {
  RunOptions options;
  options.env.catalogue = &catalogue;
  options.env.meshes = &meshes;
  const auto out = args.Value("--out");
  if (!out) Fail(ErrorKind::kInvalid, "--out", "the output folder is required (--out DIR)");
  options.env.out = *out;
  options.env.source_weights =
      args.ValueOr("--weights", DefaultModelPath("ggcnn_source.pt").string());
  options.env.same_domain_weights =
      args.ValueOr("--same-domain-weights", DefaultModelPath("ggcnn_target_env.pt").string());
  options.env.encoder_weights =
      args.ValueOr("--encoder", DefaultModelPath(kDefaultEncoderFile).string());
  if (const auto cache = args.Value("--cache")) options.env.cache = *cache;
  options.env.eval_views = sim::ParseEvalViews(args.ValueOr("--eval-views", "t1"));
  if (const auto truth = args.Value("--truth"))
    options.env.truth.kind = sim::ParseTruthKind(*truth);
  ReadLoopOptions(args, options.env.loop);
  ReadAdaptOptions(args, options.env.adapt);
  if (const auto start = args.Value("--undecided-start"))
    options.env.undecided_start = ParseUndecidedStart(*start, "--undecided-start");
  options.env.finetune_views_per_object =
      args.Int("--finetune-views", options.env.finetune_views_per_object);
  options.env.finetune_round_steps =
      args.Int("--finetune-round-steps", options.env.finetune_round_steps);
  options.env.finetune_patience = args.Int("--finetune-patience", options.env.finetune_patience);
  options.env.finetune_max_steps = args.Int("--finetune-max-steps", options.env.finetune_max_steps);
  options.env.finetune_learning_rate =
      args.Double("--finetune-lr", options.env.finetune_learning_rate);
  if (options.env.finetune_round_steps < 1 || options.env.finetune_max_steps < 1 ||
      options.env.finetune_patience < 1 || !(options.env.finetune_learning_rate > 0)) {
    Fail(ErrorKind::kInvalid, "--finetune-*", "rounds, patience and max steps >= 1, lr > 0");
  }
  const std::string finetune_labels = args.ValueOr("--finetune-labels", "geometric");
  if (finetune_labels == "checked") {
    options.env.finetune_geometric_labels = 0;
  } else if (finetune_labels != "geometric") {
    Fail(ErrorKind::kInvalid, "--finetune-labels",
         "expected geometric or checked; got '" + finetune_labels + "'");
  }
  // W_max (docs/method.md §5: configurable): the Robotiq 2F-85 by default, or the 2F-140.
  options.env.loop.assess.embodied.gripper_max_opening_m = ReadGripperOpening(args);
  options.env.progress = !args.Flag("--no-progress");
  if (const auto shard = args.Value("--shard")) options.shard = ParseShard(*shard);
  options.json = args.Flag("--json");
  return options;
}

int Finish(const std::vector<UnitResult>& results, const RunOptions& options) {
  if (options.shard.count > 1) {
    std::printf("shard %d/%d: %zu unit(s) in %s/units; combine with `eta bench merge %s`\n",
                options.shard.index, options.shard.count, results.size(),
                options.env.out.string().c_str(), options.env.out.string().c_str());
    return 0;
  }
  const std::string md = WriteOutputs(results, options.env.out);
  std::printf("%s", md.c_str());
  std::printf(
      "wrote %s/{units.csv,objects.csv,summary.csv,tables.md,per_object.md,results.json,*.png}\n",
      options.env.out.string().c_str());
  if (options.json) std::printf("%s\n", JsonSummaryLine(results).c_str());
  return 0;
}

// Runs this shard's unfinished units headless, then writes the outputs (unless sharded).
int RunAndFinish(const std::vector<BenchUnit>& units, const RunOptions& options) {
  sim::CheckRunConfig(options.env);
  auto context = sim::CreateHeadlessContext();
  // One truth per object placement for every unit of the run (docs/method.md §8), kept on disk
  // beside the other caches so shards, resumes and sweeps share it.
  const fs::path cache = options.env.cache.empty() ? options.env.out / "cache" : options.env.cache;
  sim::TruthCache truth_cache(cache / "truth");
  sim::BenchEnvironment env = options.env;
  env.truth_cache = &truth_cache;
  auto results = RunUnits(units, options.shard, options.env.out,
                          [&](const BenchUnit& unit, int number, int total) {
                            return sim::RunUnit(env, unit, number, total);
                          });
  return Finish(results, options);
}

}  // namespace

int RunBenchTable(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  sim::MeshLibrary meshes;
  RunOptions options = ReadRunOptions(args, catalogue, meshes);
  const auto settings = ParseSettingList(args.ValueOr("--setting", "cross-domain"));
  const int objects = args.Int("--objects", 27);
  const auto seeds = ParseSeeds(args.ValueOr("--seed", "0"), "--seed");
  const auto methods = ParseMethodList(args.ValueOr("--methods", ""), "--methods");
  const bool validation = args.Flag("--validation");
  args.Finish();
  UnitRequest request;
  request.settings = settings;
  request.seeds = seeds;
  request.methods = methods;
  request.objects = objects;
  request.validation = validation;
  const auto units = ExpandUnits(request);
  return RunAndFinish(units, options);
}

int RunBenchAblation(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  sim::MeshLibrary meshes;
  RunOptions options = ReadRunOptions(args, catalogue, meshes);
  const std::string kind = args.ValueOr("--kind", "");
  const auto settings = args.Value("--setting");
  const int objects = args.Int("--objects", 27);
  const auto seeds = ParseSeeds(args.ValueOr("--seed", "0"), "--seed");
  const auto values = args.Value("--values");
  const bool validation = args.Flag("--validation");
  UnitRequest request = AblationRequest(kind, settings, seeds, objects, values);
  if (validation) request.validation = true;
  if (const auto methods = args.Value("--methods"))
    request.methods = ParseMethodList(*methods, "--methods");
  args.Finish();
  const auto units = ExpandUnits(request);
  return RunAndFinish(units, options);
}

int RunBenchMerge(Args& args) {
  const bool json = args.Flag("--json");
  const auto positionals = args.Positionals();
  args.Finish();
  if (positionals.size() != 1) {
    Fail(ErrorKind::kInvalid, "bench merge", "expected one folder: eta bench merge DIR");
  }
  const fs::path dir = positionals.front();
  const auto results = ReadAllUnitResults(dir);
  RunOptions options;
  options.env.out = dir;
  options.json = json;
  std::fprintf(stderr, "merging %zu unit result(s) from %s/units\n", results.size(), dir.c_str());
  return Finish(results, options);
}

}  // namespace eta::app
