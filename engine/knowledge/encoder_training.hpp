#pragma once
// Training the knowledge encoder on rendered views (assets/models/README.md "## encoder").
//
// Objective: supervised contrastive learning (Khosla et al. 2020) on the L2-normalised embeddings,
// positives = views with the same label. `eta train encoder` labels views by object instance, each
// object rendered at many placements (instance discrimination across placements, docs/method.md
// §3): the same object placed anew must land close, every other object apart. Batches are
// label-balanced; augmentation (Augment in the .cpp): a half turn plus a small turn, a small
// shift, and another light on the object's pixels. Torch-free header.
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
// `on_step` may use the encoder (e.g. measure it): training resumes in train mode after it.
std::vector<double> TrainEncoderContrastive(
    ImageEncoder& encoder, const std::vector<cv::Mat>& crops, const std::vector<int>& labels,
    const EncoderTrainingSettings& settings,
    const std::function<void(const EncoderTrainingProgress&)>& on_step = {});

// f_I of each view from its inputs (ImageEncoder::InputsFor), exactly as ImageEncoder::Encode.
std::vector<std::vector<float>> EncodeViews(ImageEncoder& encoder,
                                            const std::vector<std::vector<cv::Mat>>& views);
// Embeddings of many crops at once (eval mode, batches of 32).
std::vector<std::vector<float>> EncodeCrops(ImageEncoder& encoder,
                                            const std::vector<cv::Mat>& crops);

}  // namespace eta
