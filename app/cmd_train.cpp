// `eta train`: pretrain GG-CNN / GG-CNN2 on a Cornell- or Jacquard-layout folder.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "engine/core/error.hpp"
#include "engine/gnet/training.hpp"

namespace eta::app {

int RunTrain(Args& args) {
  const std::string dataset_dir = args.Require("--dataset");
  const std::string out = args.Require("--out");
  PretrainSettings settings;
  settings.architecture = ParseGnetArchitecture(args.ValueOr("--arch", "ggcnn"));
  settings.input_channels = args.Flag("--rgb") ? 4 : 1;
  settings.epochs = args.Int("--epochs", 30);
  settings.batch_size = args.Int("--batch", 8);
  settings.batches_per_epoch = args.Int("--batches-per-epoch", 0);
  settings.learning_rate = args.Double("--lr", 1e-3);
  settings.train_fraction = args.Double("--split", 0.9);
  settings.augment = !args.Flag("--no-augment");
  const int seed = args.Int("--seed", 0);
  // One intra-op thread by default: the per-sample preparation between steps leaves OpenMP's
  // second thread spinning, and on a shared 2-core machine that made an epoch 2.4x slower.
  const int threads = args.Int("--threads", 1);
  // The first N samples only (sorted order), e.g. of a folder that is still being generated.
  const int limit = args.Int("--limit", 0);
  const bool json = args.Flag("--json");
  if (const auto init = args.Value("--init")) settings.initial_weights = *init;
  args.Finish();
  if (seed < 0) Fail(ErrorKind::kInvalid, "--seed", "must be >= 0");
  settings.seed = static_cast<uint64_t>(seed);
  settings.checkpoint_path = out;  // rewritten at every new best epoch
  SetTorchThreads(threads);

  if (limit < 0) Fail(ErrorKind::kInvalid, "--limit", "must be >= 0 (0 = every sample)");
  GraspDataset dataset = GraspDataset::Open(dataset_dir);
  if (limit > 0) dataset = dataset.Subset(0, static_cast<size_t>(limit));
  std::fprintf(stderr, "%s: %zu samples (%s layout), %s, %d input channel(s), seed %d\n",
               dataset_dir.c_str(), dataset.size(), ToString(dataset.layout()),
               ToString(settings.architecture), settings.input_channels, seed);
  auto on_batch = [&](const TrainingProgress& p) {
    constexpr int kBar = 30;
    const int filled = p.batch * kBar / p.batches;
    std::fprintf(stderr, "\repoch %d/%d [%s%s] %d/%d  loss %.5f", p.epoch, settings.epochs,
                 std::string(filled, '#').c_str(), std::string(kBar - filled, '.').c_str(), p.batch,
                 p.batches, p.loss);
    std::fflush(stderr);
  };
  auto on_epoch = [&](const EpochReport& r) {
    std::fprintf(
        stderr,
        "\repoch %d/%d: mean loss %.5f, validation IoU accuracy %.2f%% (%d/%d), %.1f s%20s\n",
        r.epoch, settings.epochs, r.mean_loss, 100.0 * r.validation_accuracy, r.validation_correct,
        r.validation_total, r.seconds, "");
  };
  PretrainResult result = PretrainGnet(dataset, settings, on_batch, on_epoch);
  result.network.Save(out);  // already there from the last best epoch; written again to be sure
  std::fprintf(stderr, "saved epoch %d (best validation) to %s\n", result.best_epoch, out.c_str());
  if (json) {
    nlohmann::json epochs = nlohmann::json::array();
    for (const EpochReport& r : result.epochs) {
      epochs.push_back({{"epoch", r.epoch},
                        {"mean_loss", r.mean_loss},
                        {"validation_accuracy", r.validation_accuracy},
                        {"validation_correct", r.validation_correct},
                        {"validation_total", r.validation_total},
                        {"seconds", r.seconds}});
    }
    const nlohmann::json report = {
        {"out", out}, {"best_epoch", result.best_epoch}, {"epochs", epochs}};
    std::printf("%s\n", report.dump(2).c_str());
  }
  return 0;
}

}  // namespace eta::app
