// `eta eval`: IoU accuracy of GNet weights on a Cornell- or Jacquard-layout folder, or (--oracle)
// of the ground truth itself, a check of labels, conventions and metric that must give 100 %.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/gnet/training.hpp"

namespace eta::app {
namespace {

namespace fs = std::filesystem;

// Sample name -> object, from the samples.csv that `eta dataset generate` writes.
std::map<std::string, std::string> ReadSampleObjects(const fs::path& dataset_dir) {
  const fs::path file = dataset_dir / "samples.csv";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    Fail(ErrorKind::kNotFound, file.string(),
         "--by-object needs the samples.csv that `eta dataset generate` writes next to the "
         "samples");
  }
  std::istringstream in(ReadFile(file));
  std::string line;
  std::getline(in, line);
  if (line.rfind("sample,scene,object,", 0) != 0) {
    Fail(ErrorKind::kParse, file.string(),
         "expected the header 'sample,scene,object,view,rectangles', got '" + line + "'");
  }
  std::map<std::string, std::string> objects;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    std::vector<std::string> fields;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    if (fields.size() < 3 || fields[0].empty() || fields[2].empty()) {
      Fail(ErrorKind::kParse, file.string() + ":" + std::to_string(row),
           "expected sample,scene,object,view,rectangles; got '" + line + "'");
    }
    objects[fields[0]] = fields[2];
  }
  return objects;
}

struct ObjectScore {
  int correct = 0;
  int total = 0;
};

std::map<std::string, ObjectScore> ScoreByObject(const EvaluationReport& report,
                                                 const std::map<std::string, std::string>& objects,
                                                 const fs::path& dataset_dir) {
  std::map<std::string, ObjectScore> scores;
  for (const auto& s : report.samples) {
    const auto it = objects.find(s.name);
    if (it == objects.end()) {
      Fail(ErrorKind::kInvalid, (dataset_dir / "samples.csv").string(),
           "sample " + s.name + " is not listed (samples.csv from another dataset?)");
    }
    ObjectScore& score = scores[it->second];
    ++score.total;
    score.correct += s.correct ? 1 : 0;
  }
  return scores;
}

}  // namespace

int RunEval(Args& args) {
  const std::string dataset_dir = args.Require("--dataset");
  const std::optional<std::string> weights = args.Value("--weights");
  const std::optional<std::string> oracle = args.Value("--oracle");
  const double from = args.Double("--from", 0.0);
  const double to = args.Double("--to", 1.0);
  // Grasps in --json are in the 300x300 sample window's pixels. Sample indices (sorted order)
  // instead of fractions: --begin A --end B evaluates [A, B).
  const int first = args.Int("--begin", -1);
  const int last = args.Int("--end", -1);
  const int top = args.Int("--top", 1);
  const int threads = args.Int("--threads", 1);
  const bool json = args.Flag("--json");
  const bool by_object = args.Flag("--by-object");
  args.Finish();
  if (weights.has_value() == oracle.has_value()) {
    Fail(ErrorKind::kInvalid, "eval",
         "give exactly one of --weights W and --oracle rectangles|targets");
  }
  if (!(from >= 0.0 && from < to && to <= 1.0)) {
    Fail(ErrorKind::kInvalid, "--from/--to", "need 0 <= from < to <= 1");
  }
  if (top < 1) Fail(ErrorKind::kInvalid, "--top", "must be >= 1");
  // Read before the evaluation runs, so a missing or corrupt index fails at once.
  const auto sample_objects =
      by_object ? ReadSampleObjects(dataset_dir) : std::map<std::string, std::string>{};
  const GraspDataset dataset = GraspDataset::Open(dataset_dir);
  size_t begin = static_cast<size_t>(std::floor(from * dataset.size()));
  size_t end = static_cast<size_t>(std::floor(to * dataset.size()));
  if (first >= 0) begin = static_cast<size_t>(first);
  if (last >= 0) end = std::min(dataset.size(), static_cast<size_t>(last));
  if (begin >= end) Fail(ErrorKind::kInvalid, "--begin/--end", "empty sample range");
  auto progress = [&](size_t done, size_t total) {
    if (!json && (done % 10 == 0 || done == total)) std::fprintf(stderr, "\r%zu/%zu", done, total);
  };
  EvaluationReport report;
  std::string what;
  if (oracle) {
    const OracleSource source = ParseOracleSource(*oracle);
    report = EvaluateOracle(dataset, begin, end, source, top, PeakSettings{}, progress);
    what = std::string("oracle ") + ToString(source);
  } else {
    SetTorchThreads(threads);
    GraspNetwork network = GraspNetwork::Load(*weights);
    report = EvaluateGnet(network, dataset, begin, end, top, PeakSettings{}, progress);
    what = *weights;
  }
  int without_peak = 0;
  for (const auto& s : report.samples) without_peak += s.grasps.empty() ? 1 : 0;
  const auto scores = by_object ? ScoreByObject(report, sample_objects, dataset_dir)
                                : std::map<std::string, ObjectScore>{};
  if (json) {
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& s : report.samples) {
      nlohmann::json grasps = nlohmann::json::array();
      for (const ImageGrasp& g : s.grasps) {
        grasps.push_back({{"x", g.x},
                          {"y", g.y},
                          {"angle", g.angle},
                          {"length", g.width},
                          {"quality", g.quality}});
      }
      samples.push_back({{"name", s.name},
                         {"correct", s.correct},
                         {"best_iou", s.best_iou},
                         {"max_quality", s.max_quality},
                         {"grasps", grasps}});
    }
    nlohmann::json out = {{"dataset", dataset_dir},
                          {"weights", weights.value_or("")},
                          {"oracle", oracle.value_or("")},
                          {"samples_from", begin},
                          {"samples_to", end},
                          {"top", top},
                          {"correct", report.correct},
                          {"total", report.total},
                          {"accuracy", report.accuracy},
                          {"samples_without_peak", without_peak},
                          {"samples", samples}};
    if (by_object) {
      out["by_object"] = nlohmann::json::object();
      for (const auto& [name, score] : scores) {
        out["by_object"][name] = {{"correct", score.correct}, {"total", score.total}};
      }
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::fprintf(stderr, "\n");
  std::printf(
      "IoU accuracy %.2f%% (%d/%d correct, top-%d grasps, %d without a peak above 0.2, samples "
      "%zu..%zu of %s, %s)\n",
      100.0 * report.accuracy, report.correct, report.total, top, without_peak, begin, end,
      dataset_dir.c_str(), what.c_str());
  for (const auto& [name, score] : scores) {
    std::printf("  %-20s %4d/%-4d %6.1f%%\n", name.c_str(), score.correct, score.total,
                100.0 * score.correct / score.total);
  }
  return 0;
}

}  // namespace eta::app
