#include "engine/gnet/training.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

#include "engine/core/error.hpp"
#include "engine/eval/rectangle_metric.hpp"
#include "engine/gnet/targets.hpp"
#include "engine/gnet/trainer.hpp"

namespace eta {
namespace {

size_t SplitIndex(size_t count, double fraction) {
  return static_cast<size_t>(std::floor(fraction * static_cast<double>(count)));
}

TrainingSample LoadTrainingSample(const GraspDataset& dataset, size_t index, int channels,
                                  const Augmentation& augmentation) {
  const DatasetSample sample = dataset.Load(index, channels == 4);
  GnetSample prepared = MakeGnetSample(sample, dataset.layout(), channels, augmentation);
  return {std::move(prepared.input), std::move(prepared.targets)};
}

}  // namespace

TrainingSample MakeTrainingSample(const cv::Mat& depth, cv::Point crop_origin, const cv::Mat& rgb,
                                  int channels, const std::vector<ImageGrasp>& labels) {
  TrainingSample sample;
  sample.input = PrepareGnetInput(depth, crop_origin, rgb, channels);
  std::vector<GraspRectangle> rectangles;
  for (ImageGrasp g : labels) {
    g.x -= crop_origin.x;
    g.y -= crop_origin.y;
    rectangles.push_back(ToRectangle(g));
  }
  sample.targets = DrawTargetMaps(rectangles, cv::Size(kGnetCropSize, kGnetCropSize));
  return sample;
}

PretrainResult PretrainGnet(const GraspDataset& dataset, const PretrainSettings& settings,
                            const std::function<void(const TrainingProgress&)>& on_batch,
                            const std::function<void(const EpochReport&)>& on_epoch) {
  if (settings.epochs < 1 || settings.batch_size < 1 || settings.batches_per_epoch < 0) {
    Fail(ErrorKind::kInvalid, "training", "epochs and batch size must be >= 1");
  }
  if (!(settings.train_fraction > 0.0 && settings.train_fraction <= 1.0)) {
    Fail(ErrorKind::kInvalid, "training", "train fraction must be in (0, 1]");
  }
  const size_t split = SplitIndex(dataset.size(), settings.train_fraction);
  if (split == 0)
    Fail(ErrorKind::kInvalid, dataset.folder().string(), "no training samples in the split");

  GraspNetwork network =
      settings.initial_weights.empty()
          ? GraspNetwork::Create(settings.architecture, settings.input_channels, settings.seed)
          : GraspNetwork::Load(settings.initial_weights);
  if (network.info().architecture != settings.architecture ||
      network.info().input_channels != settings.input_channels) {
    Fail(ErrorKind::kInvalid, settings.initial_weights.string(),
         std::string("initial weights are ") + ToString(network.info().architecture) + " with " +
             std::to_string(network.info().input_channels) + " input channel(s), expected " +
             ToString(settings.architecture) + " with " + std::to_string(settings.input_channels));
  }
  network.mutable_info().seed = settings.seed;
  network.mutable_info().training_data =
      dataset.folder().string() + " (" + ToString(dataset.layout()) + ", first " +
      std::to_string(split) + " of " + std::to_string(dataset.size()) + " samples)" +
      (settings.initial_weights.empty()
           ? std::string()
           : ", initialised from " + settings.initial_weights.filename().string());
  TrainerSettings trainer_settings;
  trainer_settings.learning_rate = settings.learning_rate;
  trainer_settings.batch_size = settings.batch_size;
  trainer_settings.seed = settings.seed + 1;
  std::mt19937_64 augment_rng(settings.seed + 2);  // the order comes from the trainer's seed
  std::uniform_int_distribution<int> turns(0, 3);
  std::uniform_real_distribution<double> zoom(0.5, 1.0);

  const int batches =
      settings.batches_per_epoch > 0
          ? settings.batches_per_epoch
          : static_cast<int>((split + settings.batch_size - 1) / settings.batch_size);
  PretrainResult result{network.Clone(), 0, {}};
  double best_accuracy = -1.0;
  GnetTrainer trainer(network, trainer_settings);  // one Adam state for the whole run
  const auto load = [&](size_t index) {
    Augmentation augmentation;
    if (settings.augment) {
      augmentation.quarter_turns = turns(augment_rng);
      augmentation.zoom = zoom(augment_rng);
    }
    return LoadTrainingSample(dataset, index, settings.input_channels, augmentation);
  };
  auto epoch_start = std::chrono::steady_clock::now();
  double loss_sum = 0.0;
  const auto on_step = [&](int step, const LossTerms& loss) {
    const int epoch = step / batches + 1;
    const int batch = step % batches + 1;
    loss_sum += loss.total;
    if (on_batch) on_batch({epoch, batch, batches, loss.total});
    if (batch < batches) return true;
    EpochReport report;
    report.epoch = epoch;
    report.mean_loss = loss_sum / batches;
    if (split < dataset.size()) {
      const EvaluationReport validation = EvaluateGnet(network, dataset, split, dataset.size(), 1);
      report.validation_correct = validation.correct;
      report.validation_total = validation.total;
      report.validation_accuracy = validation.accuracy;
    }
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
    network.mutable_info().epochs = epoch;
    // Keep the best validation epoch (the reference saves on every IoU improvement; on a tie the
    // later, longer-trained epoch wins).
    if (split == dataset.size() || report.validation_accuracy >= best_accuracy) {
      best_accuracy = report.validation_accuracy;
      result.network = network.Clone();
      result.best_epoch = epoch;
      if (!settings.checkpoint_path.empty()) result.network.Save(settings.checkpoint_path);
    }
    result.epochs.push_back(report);
    if (on_epoch) on_epoch(report);
    loss_sum = 0.0;
    epoch_start = std::chrono::steady_clock::now();
    return true;
  };
  trainer.Fit(split, settings.epochs * batches, load, on_step);
  return result;
}

EvaluationReport EvaluateGnet(GraspNetwork& network, const GraspDataset& dataset, size_t begin,
                              size_t end, int top_n, const PeakSettings& peaks,
                              const std::function<void(size_t, size_t)>& on_sample) {
  if (begin > end || end > dataset.size()) {
    Fail(ErrorKind::kInvalid, dataset.folder().string(), "evaluation range out of bounds");
  }
  EvaluationReport report;
  const int channels = network.info().input_channels;
  for (size_t i = begin; i < end; ++i) {
    const DatasetSample sample = dataset.Load(i, channels == 4);
    const GnetSample prepared = MakeGnetSample(sample, dataset.layout(), channels, Augmentation{});
    const GraspMaps maps = PostProcessMaps(network.Forward(prepared.input));
    SampleEvaluation evaluation;
    evaluation.name = sample.name;
    double max_quality = 0.0;
    cv::minMaxLoc(maps.quality, nullptr, &max_quality);
    evaluation.max_quality = max_quality;
    evaluation.grasps = DetectGrasps(maps, top_n, cv::Point(0, 0), peaks);
    for (const ImageGrasp& g : evaluation.grasps) {
      const GraspMatch match = MatchGrasp(g, prepared.rectangles);
      evaluation.correct = evaluation.correct || match.correct;
      evaluation.best_iou = std::max(evaluation.best_iou, match.best_iou);
    }
    report.correct += evaluation.correct ? 1 : 0;
    report.total += 1;
    report.samples.push_back(std::move(evaluation));
    if (on_sample) on_sample(i - begin + 1, end - begin);
  }
  report.accuracy = report.total > 0 ? static_cast<double>(report.correct) / report.total : 0.0;
  return report;
}

const char* ToString(OracleSource source) {
  return source == OracleSource::kRectangles ? "rectangles" : "targets";
}

OracleSource ParseOracleSource(const std::string& name) {
  if (name == "rectangles") return OracleSource::kRectangles;
  if (name == "targets") return OracleSource::kTargetMaps;
  Fail(ErrorKind::kInvalid, "oracle", "expected rectangles or targets, got '" + name + "'");
}

EvaluationReport EvaluateOracle(const GraspDataset& dataset, size_t begin, size_t end,
                                OracleSource source, int top_n, const PeakSettings& peaks,
                                const std::function<void(size_t, size_t)>& on_sample) {
  if (begin > end || end > dataset.size()) {
    Fail(ErrorKind::kInvalid, dataset.folder().string(), "evaluation range out of bounds");
  }
  EvaluationReport report;
  for (size_t i = begin; i < end; ++i) {
    const DatasetSample sample = dataset.Load(i, false);
    const GnetSample prepared = MakeGnetSample(sample, dataset.layout(), 1, Augmentation{});
    SampleEvaluation evaluation;
    evaluation.name = sample.name;
    if (source == OracleSource::kRectangles) {
      // Correct only when every rectangle, as a predicted grasp, matches.
      evaluation.correct = !prepared.rectangles.empty();
      evaluation.best_iou = prepared.rectangles.empty() ? 0.0 : 1.0;
      for (const GraspRectangle& r : prepared.rectangles) {
        ImageGrasp g = FromRectangle(r);
        g.jaw = g.width / 2.0;
        const GraspMatch match = MatchGrasp(g, prepared.rectangles);
        evaluation.correct = evaluation.correct && match.correct;
        evaluation.best_iou = std::min(evaluation.best_iou, match.best_iou);
        evaluation.grasps.push_back(g);
      }
      evaluation.max_quality = 1.0;
    } else {
      const TargetMaps& t = prepared.targets;
      const GraspMaps maps = PostProcessMaps({t.quality, t.cos2, t.sin2, t.width});
      double max_quality = 0.0;
      cv::minMaxLoc(maps.quality, nullptr, &max_quality);
      evaluation.max_quality = max_quality;
      evaluation.grasps = DetectGrasps(maps, top_n, cv::Point(0, 0), peaks);
      for (const ImageGrasp& g : evaluation.grasps) {
        const GraspMatch match = MatchGrasp(g, prepared.rectangles);
        evaluation.correct = evaluation.correct || match.correct;
        evaluation.best_iou = std::max(evaluation.best_iou, match.best_iou);
      }
    }
    report.correct += evaluation.correct ? 1 : 0;
    report.total += 1;
    report.samples.push_back(std::move(evaluation));
    if (on_sample) on_sample(i - begin + 1, end - begin);
  }
  report.accuracy = report.total > 0 ? static_cast<double>(report.correct) / report.total : 0.0;
  return report;
}

}  // namespace eta
