// `eta eval`: IoU accuracy of GNet weights on a Cornell- or Jacquard-layout folder, or (--oracle)
// of the ground truth itself, a check of labels, conventions and metric that must give 100 %.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/gnet/training.hpp"

namespace eta::app {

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
  args.Finish();
  if (weights.has_value() == oracle.has_value()) {
    Fail(ErrorKind::kInvalid, "eval",
         "give exactly one of --weights W and --oracle rectangles|targets");
  }
  if (!(from >= 0.0 && from < to && to <= 1.0)) {
    Fail(ErrorKind::kInvalid, "--from/--to", "need 0 <= from < to <= 1");
  }
  if (top < 1) Fail(ErrorKind::kInvalid, "--top", "must be >= 1");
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
    const nlohmann::json out = {{"dataset", dataset_dir},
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
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::fprintf(stderr, "\n");
  std::printf(
      "IoU accuracy %.2f%% (%d/%d correct, top-%d grasps, %d without a peak above 0.2, samples "
      "%zu..%zu of %s, %s)\n",
      100.0 * report.accuracy, report.correct, report.total, top, without_peak, begin, end,
      dataset_dir.c_str(), what.c_str());
  return 0;
}

}  // namespace eta::app
