// `eta eval`: IoU accuracy of GNet weights on a Cornell- or Jacquard-layout folder.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/gnet/training.hpp"

namespace eta::app {

int RunEval(Args& args) {
  const std::string dataset_dir = args.Require("--dataset");
  const std::string weights = args.Require("--weights");
  const double from = args.Double("--from", 0.0);
  const double to = args.Double("--to", 1.0);
  const int top = args.Int("--top", 1);
  const bool json = args.Flag("--json");
  args.Finish();
  if (!(from >= 0.0 && from < to && to <= 1.0)) {
    Fail(ErrorKind::kInvalid, "--from/--to", "need 0 <= from < to <= 1");
  }
  if (top < 1) Fail(ErrorKind::kInvalid, "--top", "must be >= 1");
  const GraspDataset dataset = GraspDataset::Open(dataset_dir);
  GraspNetwork network = GraspNetwork::Load(weights);
  const size_t begin = static_cast<size_t>(std::floor(from * dataset.size()));
  const size_t end = static_cast<size_t>(std::floor(to * dataset.size()));
  const EvaluationReport report = EvaluateGnet(network, dataset, begin, end, top, PeakSettings{},
                                               [&](size_t done, size_t total) {
                                                 if (!json)
                                                   std::fprintf(stderr, "\r%zu/%zu", done, total);
                                               });
  if (json) {
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& s : report.samples) {
      samples.push_back({{"name", s.name}, {"correct", s.correct}, {"best_iou", s.best_iou}});
    }
    const nlohmann::json out = {{"dataset", dataset_dir},
                                {"weights", weights},
                                {"samples_from", begin},
                                {"samples_to", end},
                                {"top", top},
                                {"correct", report.correct},
                                {"total", report.total},
                                {"accuracy", report.accuracy},
                                {"samples", samples}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::fprintf(stderr, "\n");
  std::printf("IoU accuracy %.2f%% (%d/%d correct, top-%d grasps, samples %zu..%zu of %s)\n",
              100.0 * report.accuracy, report.correct, report.total, top, begin, end,
              dataset_dir.c_str());
  return 0;
}

}  // namespace eta::app
