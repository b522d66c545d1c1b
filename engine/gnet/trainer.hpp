#pragma once
// GNet training steps (docs/method.md §2, §7): Adam on the Smooth L1 loss summed over the four
// output maps (the paper's Eq. 1 / Eq. 14), over (input, target maps) samples. Pretraining
// (engine/gnet/training.hpp) and test-time adaptation both drive this. Torch-free header.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/gnet/network.hpp"
#include "engine/gnet/targets.hpp"

namespace eta {

struct TrainingSample {
  std::vector<cv::Mat> input;  // preprocessed planes, as GraspNetwork::Forward takes them
  TargetMaps targets;          // 300x300 CV_32FC1 each (width normalised by 150)
  // Optional 300x300 CV_32FC1 per-pixel weight of the loss on every map (empty = 1 everywhere):
  // 0 where the target is unknown, e.g. on the object but off its pseudo-labels (docs/method.md
  // §7, pseudo-negatives off the object only).
  cv::Mat loss_weight;
};

// A sample from one observation, e.g. for test-time adaptation with pseudo-labels: the detector's
// input for the 300x300 window at `crop_origin` (as GraspDetector::Detect prepares it) and target
// maps drawn from `labels` (full-image pixels; jaw <= 0 means width / 2). `rgb` is needed when
// `channels` is 4.
TrainingSample MakeTrainingSample(const cv::Mat& depth, cv::Point crop_origin, const cv::Mat& rgb,
                                  int channels, const std::vector<ImageGrasp>& labels);

// Which parameters the optimiser updates; the rest stay frozen.
enum class TrainableSet {
  kAll,      // every weight and bias
  kDecoder,  // GG-CNN: convt1..3 + heads; GG-CNN2: features.15/18 + heads
  kHeads,    // the four output heads only
  kBiases,   // every bias and nothing else: GG-CNN has no batch norm, so this is the small,
             // per-channel set closest to TENT's BN affine parameters
};
const char* ToString(TrainableSet set);
// "all" | "decoder" | "heads" | "biases"
TrainableSet ParseTrainableSet(const std::string& name);

struct TrainerSettings {
  double learning_rate = 1e-3;  // Adam, PyTorch defaults otherwise (betas 0.9/0.999, eps 1e-8)
  int batch_size = 8;
  TrainableSet trainable = TrainableSet::kAll;
  // When non-empty, overrides `trainable`: parameters whose name starts with any of these.
  std::vector<std::string> trainable_prefixes = {};
  uint64_t seed = 0;  // order of the samples Fit() draws
};

struct LossTerms {
  double total = 0.0, quality = 0.0, cos2 = 0.0, sin2 = 0.0, width = 0.0;
};

// Holds the optimiser state for one network; the network must outlive the trainer. Not
// thread-safe; use from the thread that owns the network.
class GnetTrainer {
 public:
  GnetTrainer(GraspNetwork& network, TrainerSettings settings);
  ~GnetTrainer();
  GnetTrainer(const GnetTrainer&) = delete;
  GnetTrainer& operator=(const GnetTrainer&) = delete;

  // One Adam step on exactly these samples (any count >= 1). Returns the loss before the step.
  LossTerms Step(const std::vector<const TrainingSample*>& batch);

  // Builds sample `index` of the training set when a batch needs it (loaded, augmented ...).
  using SampleSource = std::function<TrainingSample(size_t index)>;
  // After every step: its 0-based number and loss. Returning false stops the fit there.
  using StepCallback = std::function<bool(int step, const LossTerms& loss)>;
  // The one training loop (pretraining, fine-tuning on ground truth): `steps` steps on
  // mini-batches of min(batch_size, count) samples. The order is a seeded permutation of the
  // `count` samples, shuffled again (in place) whenever it is used up; a batch may span two
  // permutations. Returns the loss of every step taken.
  std::vector<double> Fit(size_t count, int steps, const SampleSource& sample,
                          const StepCallback& on_step = {});
  std::vector<double> Fit(const std::vector<TrainingSample>& samples, int steps,
                          const StepCallback& on_step = {});
  // Loss without updating (no gradients).
  LossTerms Evaluate(const std::vector<const TrainingSample*>& batch) const;

  int64_t TrainableParameterCount() const;
  std::vector<std::string> TrainableParameterNames() const;
  const TrainerSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eta
