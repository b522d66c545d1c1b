#include "engine/gnet/trainer.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>
#include <string_view>

#include "engine/core/error.hpp"
#include "engine/gnet/torch_network.hpp"

namespace eta {
namespace {

// Samples per forward/backward pass inside one step. The gradient of the mean loss over the
// batch is accumulated chunk by chunk (identical up to float rounding); small chunks keep every
// activation below glibc's 32 MiB mmap threshold so memory is reused instead of page-faulted in.
constexpr int64_t kMicroBatch = 2;

std::vector<std::string> PrefixesFor(TrainableSet set, GnetArchitecture architecture) {
  switch (set) {
    case TrainableSet::kAll:
      return {""};
    case TrainableSet::kHeads:
      return {"pos_output.", "cos_output.", "sin_output.", "width_output."};
    case TrainableSet::kBiases:
      return {""};  // every parameter, narrowed to the biases by IsTrainable
    case TrainableSet::kDecoder:
      if (architecture == GnetArchitecture::kGgcnn) {
        return {"convt1.",     "convt2.",     "convt3.",      "pos_output.",
                "cos_output.", "sin_output.", "width_output."};
      }
      return {"features.15.", "features.18.", "pos_output.",
              "cos_output.",  "sin_output.",  "width_output."};
  }
  return {""};
}

bool IsTrainable(const std::string& name, const std::vector<std::string>& prefixes,
                 bool biases_only) {
  constexpr std::string_view kBias = ".bias";
  if (biases_only && (name.size() < kBias.size() ||
                      name.compare(name.size() - kBias.size(), kBias.size(), kBias) != 0)) {
    return false;
  }
  return std::any_of(prefixes.begin(), prefixes.end(),
                     [&](const std::string& prefix) { return name.rfind(prefix, 0) == 0; });
}

// The per-pixel loss weights of samples [begin, end), or an undefined tensor when none has any.
torch::Tensor StackWeights(const std::vector<const TrainingSample*>& batch, size_t begin,
                           size_t end) {
  constexpr int kSize = GraspNetwork::kInputSize;
  bool any = false;
  for (size_t i = begin; i < end; ++i) any = any || !batch[i]->loss_weight.empty();
  if (!any) return {};
  torch::Tensor out = torch::ones({static_cast<int64_t>(end - begin), kSize, kSize});
  float* data = out.data_ptr<float>();
  for (size_t i = begin; i < end; ++i) {
    const cv::Mat& w = batch[i]->loss_weight;
    if (w.empty()) continue;
    if (w.rows != kSize || w.cols != kSize || w.type() != CV_32FC1 || !cv::checkRange(w)) {
      Fail(ErrorKind::kInvalid, "training sample " + std::to_string(i),
           "loss weight must be a finite 300x300 CV_32FC1 map");
    }
    float* dst = data + (i - begin) * kSize * kSize;
    for (int r = 0; r < kSize; ++r) std::memcpy(dst + r * kSize, w.ptr<float>(r), kSize * 4);
  }
  return out;
}

torch::Tensor Stack(const std::vector<const TrainingSample*>& batch, size_t begin, size_t end,
                    int channels, bool targets) {
  constexpr int kSize = GraspNetwork::kInputSize;
  const int64_t planes = targets ? 4 : channels;
  torch::Tensor out = torch::empty({static_cast<int64_t>(end - begin), planes, kSize, kSize});
  float* data = out.data_ptr<float>();
  for (size_t i = begin; i < end; ++i) {
    const TrainingSample& s = *batch[i];
    std::vector<cv::Mat> mats = targets ? std::vector<cv::Mat>{s.targets.quality, s.targets.cos2,
                                                               s.targets.sin2, s.targets.width}
                                        : s.input;
    if (static_cast<int64_t>(mats.size()) != planes) {
      Fail(ErrorKind::kInvalid, "training sample " + std::to_string(i),
           std::string(targets ? "target" : "input") + " has " + std::to_string(mats.size()) +
               " planes, expected " + std::to_string(planes));
    }
    for (int64_t c = 0; c < planes; ++c) {
      const cv::Mat& m = mats[static_cast<size_t>(c)];
      if (m.rows != kSize || m.cols != kSize || m.type() != CV_32FC1) {
        Fail(ErrorKind::kInvalid, "training sample " + std::to_string(i),
             std::string(targets ? "target" : "input") + " plane " + std::to_string(c) +
                 " must be 300x300 CV_32FC1");
      }
      if (!cv::checkRange(m)) {
        Fail(ErrorKind::kInvalid, "training sample " + std::to_string(i), "holds NaN/inf");
      }
      float* dst = data + (((i - begin) * planes + c) * kSize) * kSize;
      for (int r = 0; r < kSize; ++r)
        std::memcpy(dst + r * kSize, m.ptr<float>(r), kSize * sizeof(float));
    }
  }
  return out;
}

// Smooth L1 per map (mean over pixels and samples), as the paper's Eq. 1; with per-pixel weights
// the weighted sum over the same count (a weight of 0 removes a pixel, 1 everywhere is Eq. 1).
std::array<torch::Tensor, 4> MapLosses(const torch::Tensor& prediction, const torch::Tensor& target,
                                       const torch::Tensor& weight) {
  std::array<torch::Tensor, 4> losses;
  for (int64_t k = 0; k < 4; ++k) {
    if (!weight.defined()) {
      losses[k] = torch::smooth_l1_loss(prediction.select(1, k), target.select(1, k));
    } else {
      losses[k] = (torch::smooth_l1_loss(prediction.select(1, k), target.select(1, k),
                                         torch::Reduction::None) *
                   weight)
                      .mean();
    }
  }
  return losses;
}

}  // namespace

const char* ToString(TrainableSet set) {
  switch (set) {
    case TrainableSet::kAll:
      return "all";
    case TrainableSet::kDecoder:
      return "decoder";
    case TrainableSet::kHeads:
      return "heads";
    case TrainableSet::kBiases:
      return "biases";
  }
  return "all";
}

TrainableSet ParseTrainableSet(const std::string& name) {
  if (name == "all") return TrainableSet::kAll;
  if (name == "decoder") return TrainableSet::kDecoder;
  if (name == "heads") return TrainableSet::kHeads;
  if (name == "biases") return TrainableSet::kBiases;
  Fail(ErrorKind::kInvalid, "trainable parameters",
       "expected all, decoder, heads or biases, got '" + name + "'");
}

struct GnetTrainer::Impl {
  GraspNetwork& network;
  TrainerSettings settings;
  std::vector<std::string> names;
  std::vector<torch::Tensor> trainable;
  std::vector<torch::Tensor> frozen;
  std::unique_ptr<torch::optim::Adam> optimiser;
  std::mt19937_64 rng;

  Impl(GraspNetwork& net, TrainerSettings s)
      : network(net), settings(std::move(s)), rng(settings.seed) {}

  torchnet::GnetModule& module() { return *network.impl().module; }
  int channels() const { return network.info().input_channels; }

  LossTerms Run(const std::vector<const TrainingSample*>& batch, bool backward) {
    if (batch.empty()) Fail(ErrorKind::kInvalid, "GnetTrainer", "empty batch");
    LossTerms terms;
    const size_t n = batch.size();
    for (size_t begin = 0; begin < n; begin += kMicroBatch) {
      const size_t end = std::min(n, begin + static_cast<size_t>(kMicroBatch));
      const torch::Tensor x = Stack(batch, begin, end, channels(), false);
      const torch::Tensor y = Stack(batch, begin, end, channels(), true);
      const double share = static_cast<double>(end - begin) / static_cast<double>(n);
      const auto losses = MapLosses(module().Forward(x), y, StackWeights(batch, begin, end));
      const torch::Tensor total = (losses[0] + losses[1] + losses[2] + losses[3]) * share;
      if (backward) total.backward();
      terms.total += total.item<double>();
      terms.quality += losses[0].item<double>() * share;
      terms.cos2 += losses[1].item<double>() * share;
      terms.sin2 += losses[2].item<double>() * share;
      terms.width += losses[3].item<double>() * share;
    }
    return terms;
  }
};

GnetTrainer::GnetTrainer(GraspNetwork& network, TrainerSettings settings)
    : impl_(std::make_unique<Impl>(network, std::move(settings))) {
  ConfigureTorchRuntime();
  const TrainerSettings& s = impl_->settings;
  if (!(s.learning_rate > 0.0) || s.batch_size < 1) {
    Fail(ErrorKind::kInvalid, "GnetTrainer", "learning rate must be > 0 and batch size >= 1");
  }
  const std::vector<std::string> prefixes =
      s.trainable_prefixes.empty() ? PrefixesFor(s.trainable, network.info().architecture)
                                   : s.trainable_prefixes;
  for (auto& p : impl_->module().named_parameters()) {
    const bool train = IsTrainable(
        p.key(), prefixes, s.trainable_prefixes.empty() && s.trainable == TrainableSet::kBiases);
    p.value().set_requires_grad(train);
    if (train) {
      impl_->names.push_back(p.key());
      impl_->trainable.push_back(p.value());
    } else {
      impl_->frozen.push_back(p.value());
    }
  }
  if (impl_->trainable.empty()) {
    Fail(ErrorKind::kInvalid, "GnetTrainer", "no parameter matches the trainable selection");
  }
  impl_->optimiser = std::make_unique<torch::optim::Adam>(
      impl_->trainable, torch::optim::AdamOptions(s.learning_rate));
}

GnetTrainer::~GnetTrainer() {
  // Frozen parameters become trainable again for whoever trains this network next.
  for (auto& p : impl_->frozen) p.set_requires_grad(true);
}

LossTerms GnetTrainer::Step(const std::vector<const TrainingSample*>& batch) {
  impl_->module().train();
  impl_->optimiser->zero_grad();
  const LossTerms terms = impl_->Run(batch, /*backward=*/true);
  if (!std::isfinite(terms.total)) {
    Fail(ErrorKind::kRuntime, "GnetTrainer", "loss is not finite; the step was not applied");
  }
  impl_->optimiser->step();
  return terms;
}

LossTerms GnetTrainer::Evaluate(const std::vector<const TrainingSample*>& batch) const {
  torch::NoGradGuard no_grad;
  return impl_->Run(batch, /*backward=*/false);
}

std::vector<double> GnetTrainer::Fit(size_t count, int steps, const SampleSource& sample,
                                     const StepCallback& on_step) {
  if (count == 0) Fail(ErrorKind::kInvalid, "GnetTrainer", "no training samples");
  std::vector<double> losses;
  std::vector<size_t> order(count);
  std::iota(order.begin(), order.end(), size_t{0});
  size_t next = count;  // shuffle before the first batch
  const size_t batch_size = std::min(count, static_cast<size_t>(impl_->settings.batch_size));
  for (int step = 0; step < steps; ++step) {
    std::vector<TrainingSample> batch;
    while (batch.size() < batch_size) {
      if (next == count) {
        std::shuffle(order.begin(), order.end(), impl_->rng);
        next = 0;
      }
      batch.push_back(sample(order[next++]));
    }
    std::vector<const TrainingSample*> pointers;
    for (const auto& s : batch) pointers.push_back(&s);
    const LossTerms loss = Step(pointers);
    losses.push_back(loss.total);
    if (on_step && !on_step(step, loss)) break;
  }
  return losses;
}

std::vector<double> GnetTrainer::Fit(const std::vector<TrainingSample>& samples, int steps,
                                     const StepCallback& on_step) {
  // TrainingSample holds cv::Mat headers: the copies share the pixels.
  return Fit(
      samples.size(), steps, [&](size_t i) { return samples[i]; }, on_step);
}

int64_t GnetTrainer::TrainableParameterCount() const {
  int64_t count = 0;
  for (const auto& p : impl_->trainable) count += p.numel();
  return count;
}

std::vector<std::string> GnetTrainer::TrainableParameterNames() const { return impl_->names; }
const TrainerSettings& GnetTrainer::settings() const { return impl_->settings; }

}  // namespace eta
