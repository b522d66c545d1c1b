#pragma once
// Pretraining and evaluation of GNet on a Cornell- or Jacquard-layout folder, as GG-CNN's
// train_ggcnn.py / eval_ggcnn.py do: the first `train_fraction` of the (sorted) samples train,
// the rest validate; augmentation by random quarter turns and zoom in [0.5, 1]; validation is the
// IoU accuracy of the top grasp on un-augmented samples. Seeded: the same settings and seed give
// the same weights. Torch-free header.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/dataset/dataset.hpp"
#include "engine/gnet/network.hpp"
#include "engine/gnet/processing.hpp"

namespace eta {

struct PretrainSettings {
  GnetArchitecture architecture = GnetArchitecture::kGgcnn;
  int input_channels = 1;
  int epochs = 30;
  int batches_per_epoch = 0;  // 0 = one pass over the training split
  int batch_size = 8;
  double learning_rate = 1e-3;
  double train_fraction = 0.9;
  bool augment = true;
  uint64_t seed = 0;
  // When set, training starts from these weights (same architecture and input channels) instead
  // of a fresh seeded initialisation, e.g. fine-tuning published weights on a new domain.
  std::filesystem::path initial_weights;
  // When set, the best network so far is saved here whenever it changes (a run stopped early
  // still leaves its best epoch behind).
  std::filesystem::path checkpoint_path;
};

struct EpochReport {
  int epoch = 0;  // 1-based
  double mean_loss = 0.0;
  int validation_correct = 0;
  int validation_total = 0;
  double validation_accuracy = 0.0;  // 0 when there is no validation split
  double seconds = 0.0;
};

struct TrainingProgress {
  int epoch = 0, batch = 0, batches = 0;
  double loss = 0.0;
};

struct PretrainResult {
  GraspNetwork network;  // the best-validation epoch's weights (the last epoch's without a split)
  int best_epoch = 0;
  std::vector<EpochReport> epochs;
};

PretrainResult PretrainGnet(const GraspDataset& dataset, const PretrainSettings& settings,
                            const std::function<void(const TrainingProgress&)>& on_batch = {},
                            const std::function<void(const EpochReport&)>& on_epoch = {});

struct SampleEvaluation {
  std::string name;
  bool correct = false;
  double best_iou = 0.0;
  double max_quality = 0.0;  // highest post-processed quality in the window (peaks need > 0.2)
  std::vector<ImageGrasp> grasps;  // in the 300x300 sample window's pixels
};

struct EvaluationReport {
  int correct = 0;
  int total = 0;
  double accuracy = 0.0;
  std::vector<SampleEvaluation> samples;
};

// IoU accuracy over samples [begin, end) of `dataset` (un-augmented windows), counting a sample
// correct when any of its top_n grasps matches a ground-truth rectangle.
EvaluationReport EvaluateGnet(GraspNetwork& network, const GraspDataset& dataset, size_t begin,
                              size_t end, int top_n = 1, const PeakSettings& peaks = {},
                              const std::function<void(size_t done, size_t total)>& on_sample = {});

// Sanity checks of the labels, conventions and metric without a network (`eta eval --oracle`):
// each must score 100 % on any well-formed dataset.
enum class OracleSource {
  // Every ground-truth rectangle of the un-augmented window, turned into the grasp a perfect
  // network would report (centre, angle, length, jaw = length / 2), must match the ground truth.
  kRectangles,
  // The target maps training draws, fed through the network's post-processing and peak detection
  // as if they were its output: the top grasps must match the ground truth.
  kTargetMaps,
};
const char* ToString(OracleSource source);
OracleSource ParseOracleSource(const std::string& name);  // "rectangles" | "targets"

EvaluationReport EvaluateOracle(
    const GraspDataset& dataset, size_t begin, size_t end, OracleSource source, int top_n = 1,
    const PeakSettings& peaks = {},
    const std::function<void(size_t done, size_t total)>& on_sample = {});

}  // namespace eta
