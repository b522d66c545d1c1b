#include "engine/knowledge/encoder_training.hpp"

#include <algorithm>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/core/error.hpp"
#include "engine/knowledge/encoder_torch.hpp"
#include "engine/knowledge/object_crop.hpp"

namespace eta {
namespace {

// A new placement, approximately: the crop turned by a random half turn plus up to 15 deg
// (object_crop.hpp aligns the axis only up to its sign and to the mask's noise), shifted by up to
// 4 % of the side, and the object's pixels (not the normalisation-grey background) under another
// light: gain 0.75-1.25, each channel a further 0.9-1.1, offset +-15.
cv::Mat Augment(const cv::Mat& crop, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const cv::Scalar grey = NormalisationMeanRgb();
  cv::Mat background;
  cv::inRange(crop, grey - cv::Scalar(1, 1, 1), grey + cv::Scalar(1, 1, 1), background);
  cv::Mat lit;
  crop.convertTo(lit, CV_32FC3);
  const double gain = 0.75 + 0.5 * unit(rng), offset = (unit(rng) - 0.5) * 30.0;
  lit = lit.mul(cv::Scalar(gain * (0.9 + 0.2 * unit(rng)), gain * (0.9 + 0.2 * unit(rng)),
                           gain * (0.9 + 0.2 * unit(rng))));
  lit += cv::Scalar(offset, offset, offset);
  cv::Mat out;
  lit.convertTo(out, CV_8UC3);
  out.setTo(grey, background);
  const double angle = (unit(rng) < 0.5 ? 180.0 : 0.0) + (2 * unit(rng) - 1) * 15.0;
  const double max_shift = crop.cols * 0.04;
  cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(crop.cols / 2.0f, crop.rows / 2.0f), angle, 1.0);
  m.at<double>(0, 2) += (2 * unit(rng) - 1) * max_shift;
  m.at<double>(1, 2) += (2 * unit(rng) - 1) * max_shift;
  cv::warpAffine(out, out, m, crop.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, grey);
  return out;
}

}  // namespace

std::vector<double> TrainEncoderContrastive(
    ImageEncoder& encoder, const std::vector<cv::Mat>& crops, const std::vector<int>& labels,
    const EncoderTrainingSettings& settings,
    const std::function<void(const EncoderTrainingProgress&)>& on_step) {
  if (crops.size() != labels.size() || crops.empty()) {
    Fail(ErrorKind::kInvalid, "encoder training", "need as many labels as crops, at least one");
  }
  std::map<int, std::vector<size_t>> by_label;
  for (size_t i = 0; i < labels.size(); ++i) by_label[labels[i]].push_back(i);
  std::vector<int> label_ids;
  for (const auto& [label, members] : by_label) label_ids.push_back(label);
  if (label_ids.size() < 2)
    Fail(ErrorKind::kInvalid, "encoder training", "need at least two labels");

  auto& net = encoder.impl().net;
  net->train();
  torch::manual_seed(settings.seed);
  torch::optim::Adam optimiser(
      net->parameters(),
      torch::optim::AdamOptions(settings.learning_rate).weight_decay(settings.weight_decay));
  std::mt19937_64 rng(settings.seed * 0x9E3779B97F4A7C15ull + 5);
  std::vector<double> losses;
  const int per_batch =
      std::min<int>(settings.labels_per_batch, static_cast<int>(label_ids.size()));
  for (int step = 0; step < settings.steps; ++step) {
    std::vector<int> chosen = label_ids;
    std::shuffle(chosen.begin(), chosen.end(), rng);
    chosen.resize(static_cast<size_t>(per_batch));
    std::vector<cv::Mat> batch;
    std::vector<int64_t> batch_labels;
    for (int label : chosen) {
      const auto& members = by_label[label];
      for (int v = 0; v < settings.views_per_label; ++v) {
        const size_t pick =
            members[std::uniform_int_distribution<size_t>(0, members.size() - 1)(rng)];
        batch.push_back(Augment(crops[pick], rng));
        batch_labels.push_back(label);
      }
    }
    const torch::Tensor x = knowledge_torch::CropsToTensor(batch);
    const torch::Tensor y = torch::tensor(batch_labels, torch::kInt64);
    const torch::Tensor z = torch::nn::functional::normalize(
        net->forward(x), torch::nn::functional::NormalizeFuncOptions().dim(1));
    const int64_t n = z.size(0);
    const torch::Tensor logits = torch::matmul(z, z.t()) / settings.temperature;
    const torch::Tensor self = torch::eye(n, torch::kBool);
    const torch::Tensor positive =
        y.unsqueeze(0).eq(y.unsqueeze(1)).logical_and(self.logical_not());
    // log softmax over every other sample of the batch (the anchor itself excluded).
    const torch::Tensor masked = logits.masked_fill(self, -1e9);
    const torch::Tensor log_prob = masked - torch::logsumexp(masked, 1, /*keepdim=*/true);
    const torch::Tensor pos = positive.to(torch::kFloat32);
    const torch::Tensor per_anchor = -(log_prob * pos).sum(1) / pos.sum(1).clamp_min(1.0);
    const torch::Tensor loss = per_anchor.mean();
    optimiser.zero_grad();
    loss.backward();
    optimiser.step();
    losses.push_back(loss.item<double>());
    if (on_step) {
      on_step({step + 1, settings.steps, losses.back()});
      net->train();  // the callback may have measured the encoder in eval mode
    }
  }
  net->eval();
  return losses;
}

std::vector<std::vector<float>> EncodeViews(ImageEncoder& encoder,
                                            const std::vector<std::vector<cv::Mat>>& views) {
  std::vector<std::vector<float>> out;
  for (const auto& inputs : views) out.push_back(encoder.EncodeInputs(inputs));
  return out;
}

std::vector<std::vector<float>> EncodeCrops(ImageEncoder& encoder,
                                            const std::vector<cv::Mat>& crops) {
  auto& net = encoder.impl().net;
  net->eval();
  c10::InferenceMode inference;
  std::vector<std::vector<float>> out;
  for (size_t begin = 0; begin < crops.size(); begin += 32) {
    const size_t end = std::min(crops.size(), begin + 32);
    const std::vector<cv::Mat> chunk(crops.begin() + static_cast<long>(begin),
                                     crops.begin() + static_cast<long>(end));
    const torch::Tensor f = net->forward(knowledge_torch::CropsToTensor(chunk)).contiguous();
    const int64_t d = f.size(1);
    for (int64_t i = 0; i < f.size(0); ++i) {
      out.emplace_back(f.data_ptr<float>() + i * d, f.data_ptr<float>() + (i + 1) * d);
    }
  }
  return out;
}

}  // namespace eta
