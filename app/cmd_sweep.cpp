// eta sweep: seeds x settings x methods as independent benchmark units, run as a Slurm job array
// (one array task per unit, `eta bench table --shard $SLURM_ARRAY_TASK_ID/N`) with a merge job
// that depends on it, or as local processes. Finished units are skipped, so a sweep resumes.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "app/run_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/paths.hpp"
#include "engine/experiment/units.hpp"

extern char** environ;

namespace eta::app {
namespace {
namespace fs = std::filesystem;

std::string Quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

fs::path SelfExecutable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) Fail(ErrorKind::kIo, "/proc/self/exe", "cannot find the eta binary: " + ec.message());
  return exe;
}

struct SweepPlan {
  UnitRequest request;
  std::vector<BenchUnit> units;
  std::vector<std::string> bench_args;  // the bench command without --shard
  fs::path out;
};

// The array indices (= unit indices) whose result file is missing.
std::vector<size_t> PendingUnits(const SweepPlan& plan) {
  std::vector<size_t> pending;
  for (size_t i = 0; i < plan.units.size(); ++i) {
    if (!ReadUnitResult(plan.out, plan.units[i])) pending.push_back(i);
  }
  return pending;
}

std::string IndexList(const std::vector<size_t>& indices) {
  // Slurm's --array takes ranges: 0-3,5,7-9.
  std::string list;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!list.empty()) list += ",";
    list += std::to_string(indices[i]);
    if (j > i) list.append("-").append(std::to_string(indices[j]));
    i = j + 1;
  }
  return list;
}

std::string CommandLine(const std::vector<std::string>& words) {
  std::string line;
  for (const auto& w : words) line.append(line.empty() ? "" : " ").append(Quote(w));
  return line;
}

std::string RunCapture(const std::string& command) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) Fail(ErrorKind::kIo, command, "could not start");
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  if (status != 0) {
    Fail(ErrorKind::kRuntime, command, "failed (status " + std::to_string(status) + "): " + output);
  }
  while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
  return output;
}

int SubmitSlurm(const SweepPlan& plan, const std::vector<size_t>& pending, Args& args) {
  const auto partition = args.Value("--partition");
  const auto time_limit = args.Value("--time");
  const int max_parallel = args.Int("--max-parallel", 0);
  const bool dry_run = args.Flag("--dry-run");
  args.Finish();
  const fs::path dir = plan.out / "sweep";
  const fs::path logs = dir / "logs";
  fs::create_directories(logs);
  std::string common;
  if (partition) common += "#SBATCH --partition=" + *partition + "\n";
  if (time_limit) common += "#SBATCH --time=" + *time_limit + "\n";
  const std::string assets = "export ETA_ASSETS_DIR=" + Quote(AssetsDir().string()) + "\n";
  std::string array = "#!/bin/bash\n# Written by `eta sweep`: one task per benchmark unit.\n";
  array += "#SBATCH --job-name=eta-sweep\n";
  array.append("#SBATCH --array=").append(IndexList(pending));
  if (max_parallel > 0) array.append("%").append(std::to_string(max_parallel));
  array += "\n";
  array += "#SBATCH --output=" + (logs / "unit-%a.log").string() + "\n" + common;
  array += "set -euo pipefail\n" + assets;
  array += "exec " + CommandLine(plan.bench_args) + " --shard \"${SLURM_ARRAY_TASK_ID}/" +
           std::to_string(plan.units.size()) + "\"\n";
  std::string merge = "#!/bin/bash\n# Written by `eta sweep`: combines the units' results.\n";
  merge += "#SBATCH --job-name=eta-sweep-merge\n";
  merge += "#SBATCH --output=" + (logs / "merge.log").string() + "\n" + common;
  merge += "set -euo pipefail\n" + assets;
  merge += "exec " + CommandLine({SelfExecutable().string(), "bench", "merge", plan.out.string()}) +
           "\n";
  WriteFileAtomic(dir / "array.sbatch", array);
  WriteFileAtomic(dir / "merge.sbatch", merge);
  std::printf("%zu unit(s), %zu to run; wrote %s and %s\n", plan.units.size(), pending.size(),
              (dir / "array.sbatch").c_str(), (dir / "merge.sbatch").c_str());
  if (dry_run) {
    std::printf("dry run: nothing submitted\n");
    return 0;
  }
  std::string array_id;
  std::string merge_command = "sbatch --parsable ";
  if (!pending.empty()) {
    array_id = RunCapture("sbatch --parsable " + Quote((dir / "array.sbatch").string()));
    array_id = array_id.substr(0, array_id.find(';'));
    merge_command += "--dependency=afterok:" + array_id + " ";
  }
  std::string merge_id = RunCapture(merge_command + Quote((dir / "merge.sbatch").string()));
  merge_id = merge_id.substr(0, merge_id.find(';'));
  std::printf("array job %s (%zu task(s)), merge job %s\n",
              array_id.empty() ? "-" : array_id.c_str(), pending.size(), merge_id.c_str());
  std::printf("{\"array_job\":\"%s\",\"merge_job\":\"%s\",\"tasks\":%zu}\n", array_id.c_str(),
              merge_id.c_str(), pending.size());
  return 0;
}

pid_t Spawn(const std::vector<std::string>& words, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const auto& w : words) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) Fail(ErrorKind::kRuntime, words[0], "could not start a unit process");
  return pid;
}

int RunLocal(const SweepPlan& plan, const std::vector<size_t>& pending, int jobs, bool json) {
  const fs::path logs = plan.out / "sweep" / "logs";
  fs::create_directories(logs);
  std::map<pid_t, size_t> running;
  size_t next = 0, failed = 0, finished = 0;
  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && static_cast<int>(running.size()) < jobs) {
      const size_t unit = pending[next++];
      auto words = plan.bench_args;
      words.push_back("--shard");
      words.push_back(std::to_string(unit) + "/" + std::to_string(plan.units.size()));
      running[Spawn(words, logs / ("unit-" + std::to_string(unit) + ".log"))] = unit;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    ++finished;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) ++failed;
    std::fprintf(stderr, "[%zu/%zu] unit %zu %s %s\n", finished, pending.size(), it->second,
                 plan.units[it->second].id().c_str(), ok ? "done" : "FAILED (see its log)");
    running.erase(it);
  }
  if (failed > 0) {
    Fail(ErrorKind::kRuntime, logs.string(),
         std::to_string(failed) + " unit(s) failed; rerun the same command to retry them only");
  }
  const auto results = ReadAllUnitResults(plan.out);
  std::printf("%s", WriteOutputs(results, plan.out).c_str());
  if (json) std::printf("%s\n", JsonSummaryLine(results).c_str());
  return 0;
}

}  // namespace

int RunSweep(Args& args) {
  SweepPlan plan;
  const auto out = args.Value("--out");
  if (!out) Fail(ErrorKind::kInvalid, "--out", "the output folder is required (--out DIR)");
  plan.out = fs::absolute(*out);
  const auto seeds_list = ParseSeeds(args.ValueOr("--seeds", "0"), "--seeds");
  const auto settings_flag = args.Value("--settings");
  const int objects = args.Int("--objects", 27);
  const auto ablation = args.Value("--ablation");
  auto join = [](const auto& items) {
    std::string text;
    for (const auto& i : items) text.append(text.empty() ? "" : ",").append(ToString(i));
    return text;
  };
  std::string seeds;
  for (const uint64_t s : seeds_list)
    seeds.append(seeds.empty() ? "" : ",").append(std::to_string(s));
  if (ablation) {
    plan.request = AblationRequest(*ablation, settings_flag, seeds_list, objects, std::nullopt);
    plan.bench_args = {SelfExecutable().string(), "bench", "ablation", "--kind", *ablation};
  } else {
    plan.request.seeds = seeds_list;
    plan.request.settings = ParseSettingList(settings_flag.value_or("cross-domain"));
    plan.request.methods = ParseMethodList(args.ValueOr("--methods", ""), "--methods");
    plan.request.objects = objects;
    plan.bench_args = {SelfExecutable().string(), "bench", "table", "--methods",
                       join(plan.request.methods)};
  }
  for (const auto& word : std::vector<std::string>{
           "--out", plan.out.string(), "--setting", join(plan.request.settings), "--seed", seeds,
           "--objects", std::to_string(objects), "--no-progress"}) {
    plan.bench_args.push_back(word);
  }
  // Flags passed through to every unit unchanged.
  for (const char* flag : {"--weights",
                           "--same-domain-weights",
                           "--encoder",
                           "--cache",
                           "--eval-views",
                           "--finetune-views",
                           "--finetune-labels",
                           "--finetune-round-steps",
                           "--finetune-patience",
                           "--finetune-max-steps",
                           "--finetune-lr",
                           "--gripper",
                           "--width-rule",
                           "--candidates",
                           "--approach",
                           "--approach-margin",
                           "--finger-depth",
                           "--peak-spacing",
                           "--peak-threshold",
                           "--epsilon",
                           "--views",
                           "--adapt-trainable",
                           "--adapt-lr",
                           "--adapt-steps",
                           "--adapt-replay",
                           "--adapt-labels",
                           "--adapt-guard",
                           "--adapt-negatives",
                           "--adapt-mode",
                           "--adapt-label-views",
                           "--adapt-confirm",
                           "--pool-remember",
                           "--consolidate-steps",
                           "--consolidate-batch",
                           "--consolidate-buffer",
                           "--consolidate-lr"}) {
    if (const auto value = args.Value(flag)) {
      plan.bench_args.push_back(flag);
      plan.bench_args.push_back(*value);
    }
  }
  const bool slurm = args.Flag("--slurm");
  const int local_jobs = args.Int("--local-jobs", 0);
  const bool json = args.Flag("--json");
  if (slurm == (local_jobs > 0)) {
    Fail(ErrorKind::kInvalid, "eta sweep", "choose one of --slurm or --local-jobs J (J >= 1)");
  }
  plan.units = ExpandUnits(plan.request);
  const auto pending = PendingUnits(plan);
  if (slurm) return SubmitSlurm(plan, pending, args);
  args.Finish();
  std::printf("%zu unit(s), %zu to run, %d at a time\n", plan.units.size(), pending.size(),
              local_jobs);
  return RunLocal(plan, pending, local_jobs, json);
}

}  // namespace eta::app
