// eta bench table / eta bench ablation / eta bench merge: the paper's experiments (SPEC section
// 8) as independent units whose results are files; tables, CSV, JSON and plots come from the
// files alone, so a sharded run (--shard I/N) merges into the same bytes as a local run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/bench_methods.hpp"
#include "app/bench_units.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/paths.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/continual_runner.hpp"

namespace eta::app {
namespace {
namespace fs = std::filesystem;

struct RunOptions {
  BenchEnvironment env;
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
  options.env.finetune_steps = args.Int("--finetune-steps", options.env.finetune_steps);
  options.env.finetune_views_per_object =
      args.Int("--finetune-views", options.env.finetune_views_per_object);
  const std::string finetune_labels = args.ValueOr("--finetune-labels", "geometric");
  if (finetune_labels == "checked") {
    options.env.finetune_geometric_labels = 0;
  } else if (finetune_labels != "geometric") {
    Fail(ErrorKind::kInvalid, "--finetune-labels",
         "expected geometric or checked; got '" + finetune_labels + "'");
  }
  // The paper's opening range [W_max/10, W_max/4] (SPEC 5) is the default; "gripper" widens the
  // top to the whole gripper (W_max) — a documented deviation, reported beside the default.
  const std::string width_range = args.ValueOr("--width-range", "paper");
  if (width_range == "gripper") {
    options.env.loop.assess.embodied.width_max_fraction = 1.0;
  } else if (width_range != "paper") {
    Fail(ErrorKind::kInvalid, "--width-range",
         "expected paper or gripper; got '" + width_range + "'");
  }
  // W_max (SPEC 5 leaves it configurable): the Robotiq 2F-85 by default, or the 2F-140.
  options.env.loop.assess.embodied.gripper_max_opening_m = ReadGripperOpening(args);
  options.env.progress = !args.Flag("--no-progress");
  if (const auto shard = args.Value("--shard")) options.shard = ParseShard(*shard);
  options.json = args.Flag("--json");
  return options;
}

UnitResult RunUnit(const BenchEnvironment& env, const BenchUnit& unit, int number, int total) {
  const auto start = std::chrono::steady_clock::now();
  const auto objects = TargetSequence(*env.catalogue, unit.objects);
  std::fprintf(stderr, "unit %d/%d %s\n", number, total, unit.id().c_str());
  UnitResult result;
  result.unit = unit;
  if (unit.method == "baseline" || unit.method == "finetune-gt") {
    GraspDetector pretrained = GraspDetector::Load(PretrainedWeights(env, unit.setting));
    GraspDetector detector = unit.method == "baseline"
                                 ? std::move(pretrained)
                                 : FinetuneOnGroundTruth(env, unit, pretrained);
    ProgressBar bar("  " + unit.method, static_cast<int>(objects.size()), env.progress);
    for (size_t i = 0; i < objects.size(); ++i) {
      result.objects.push_back(FirstViewOutcome(
          env, objects[i], sim::ObjectSeed(unit.seed, static_cast<int>(i)), detector));
      bar.Update(static_cast<int>(i + 1), objects[i]);
    }
  } else if (unit.method == "eta-single" || unit.method == "eta-multi") {
    const std::string views = unit.method == "eta-single" ? "single" : "multi";
    std::vector<std::string> sequence = objects;
    if (unit.kind == "revisit") sequence.insert(sequence.end(), objects.begin(), objects.end());
    const std::string strategy = unit.kind == "strategies" ? unit.value : "";
    const double epsilon = unit.kind == "epsilon" ? std::stod(unit.value) : -1.0;
    result.objects = EtaOutcomes(env, unit.setting, unit.seed, sequence, views, strategy, epsilon);
  } else {
    Fail(ErrorKind::kInvalid, unit.method, "unknown method");
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// Every unit in a folder must come from the same settings: the first run records them in
// DIR/config.json, later runs (resumes, shards, sweeps) must match it.
void CheckRunConfig(const BenchEnvironment& env) {
  nlohmann::json config = {{"loop", ToJson(env.loop)},
                           {"source_weights", env.source_weights.filename().string()},
                           {"same_domain_weights", env.same_domain_weights.filename().string()},
                           {"encoder", env.encoder_weights.filename().string()},
                           {"finetune_steps", env.finetune_steps},
                           {"finetune_views_per_object", env.finetune_views_per_object},
                           {"finetune_learning_rate", env.finetune_learning_rate},
                           {"finetune_geometric_labels", env.finetune_geometric_labels}};
  const fs::path file = env.out / "config.json";
  std::error_code ec;
  if (fs::is_regular_file(file, ec)) {
    nlohmann::json recorded;
    try {
      recorded = nlohmann::json::parse(ReadFile(file));
    } catch (const nlohmann::json::exception& e) {
      Fail(ErrorKind::kParse, file.string(), std::string("corrupt run configuration: ") + e.what());
    }
    if (recorded != config) {
      Fail(ErrorKind::kInvalid, file.string(),
           "this folder holds results of a run with other settings (weights, loop, finetune); "
           "use another --out");
    }
    return;
  }
  WriteFileAtomic(file, config.dump(1) + "\n");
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
  std::printf("wrote %s/{units.csv,objects.csv,summary.csv,tables.md,results.json,*.png}\n",
              options.env.out.string().c_str());
  if (options.json) std::printf("%s\n", JsonSummaryLine(results).c_str());
  return 0;
}

// Runs this shard's unfinished units headless, then writes the outputs (unless sharded).
int RunAndFinish(const std::vector<BenchUnit>& units, const RunOptions& options) {
  CheckRunConfig(options.env);
  auto context = sim::CreateHeadlessContext();
  auto results = RunUnits(units, options.shard, options.env.out,
                          [&](const BenchUnit& unit, int number, int total) {
                            return RunUnit(options.env, unit, number, total);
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
  auto methods = SplitList(args.ValueOr("--methods", ""));
  if (methods.empty()) methods = TableMethods();
  args.Finish();
  for (const auto& m : methods) {
    if (std::find(TableMethods().begin(), TableMethods().end(), m) == TableMethods().end()) {
      Fail(ErrorKind::kInvalid, "--methods", "unknown method '" + m + "'");
    }
  }
  UnitRequest request;
  request.settings = settings;
  request.seeds = seeds;
  request.methods = methods;
  request.objects = objects;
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
  const UnitRequest request = AblationRequest(kind, settings, seeds, objects, values);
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
