#pragma once
// Training the knowledge encoder on rendered views (assets/models/README.md "## encoder").
//
// Objective: supervised contrastive learning (Khosla et al. 2020) on the L2-normalised embeddings,
// positives = views with the same label. The runner labels views by shape category, so that a
// new object of a known category lands near the objects of that category (the pool then hands
// OPNet knowledge about similar shapes) while other categories are pushed below the 0.95
// novelty threshold. Category rather than object identity because target objects are never seen
// in training: only the category vocabulary is shared between the source and target sets.
// Batches are label-balanced; augmentation: horizontal flip, brightness/contrast jitter and a
// small random shift of the crop. Torch-free header.
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/knowledge/encoder.hpp"

namespace eta {

struct EncoderTrainingSettings {
  int steps = 600;
  int labels_per_batch = 7;
  int views_per_label = 8;
  double learning_rate = 1e-3;  // Adam
  double weight_decay = 1e-4;
  double temperature = 0.1;
  uint64_t seed = 0;
};

struct EncoderTrainingProgress {
  int step = 0, steps = 0;
  double loss = 0.0;
};

// `crops`: CV_8UC3 RGB at the encoder's input size (ImageEncoder::CropForInput); `labels`
// integers >= 0. Trains `encoder` in place (train mode, then back to eval); returns every loss.
std::vector<double> TrainEncoderContrastive(
    ImageEncoder& encoder, const std::vector<cv::Mat>& crops, const std::vector<int>& labels,
    const EncoderTrainingSettings& settings,
    const std::function<void(const EncoderTrainingProgress&)>& on_step = {});

// Embeddings of many crops at once (eval mode, batches of 32).
std::vector<std::vector<float>> EncodeCrops(ImageEncoder& encoder,
                                            const std::vector<cv::Mat>& crops);

}  // namespace eta
