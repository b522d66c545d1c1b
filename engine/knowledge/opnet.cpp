#include "engine/knowledge/opnet.hpp"

#include <torch/torch.h>

#include <unistd.h>
#include <cmath>
#include <set>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/gnet/network.hpp"
#include "engine/gnet/state_dict.hpp"

namespace eta {

struct OpNet::Impl {
  int input_dim = 0;
  OpNetSettings settings;
  mutable torch::nn::Linear fc1{nullptr}, fc2{nullptr};
  std::shared_ptr<torch::nn::Module> module;
  std::unique_ptr<torch::optim::Adam> optimiser;

  torch::Tensor Forward(const torch::Tensor& x) const { return fc2(torch::relu(fc1(x))); }

  torch::Tensor Inputs(const std::vector<std::vector<float>>& embeddings) const {
    torch::Tensor x = torch::empty({static_cast<int64_t>(embeddings.size()), input_dim});
    float* data = x.data_ptr<float>();
    for (size_t i = 0; i < embeddings.size(); ++i) {
      if (static_cast<int>(embeddings[i].size()) != input_dim) {
        Fail(ErrorKind::kInvalid, "OpNet input " + std::to_string(i),
             "has " + std::to_string(embeddings[i].size()) + " values, expected " +
                 std::to_string(input_dim));
      }
      double sq = 0;
      for (float v : embeddings[i]) sq += static_cast<double>(v) * v;
      const float inv = sq > 0 ? static_cast<float>(1.0 / std::sqrt(sq)) : 0.0f;
      for (int j = 0; j < input_dim; ++j)
        data[i * input_dim + j] = embeddings[i][static_cast<size_t>(j)] * inv;
    }
    return x;
  }

  torch::Tensor Labels(const std::vector<int>& labels) const {
    torch::Tensor y = torch::empty({static_cast<int64_t>(labels.size())}, torch::kInt64);
    for (size_t i = 0; i < labels.size(); ++i) {
      if (labels[i] < 0 || labels[i] >= settings.outputs) {
        Fail(ErrorKind::kInvalid, "OpNet label " + std::to_string(i),
             std::to_string(labels[i]) + " is outside [0, " + std::to_string(settings.outputs) +
                 ")");
      }
      y[static_cast<int64_t>(i)] = labels[i];
    }
    return y;
  }
};

OpNet::OpNet(int input_dim, OpNetSettings settings) : impl_(std::make_unique<Impl>()) {
  if (input_dim < 1) Fail(ErrorKind::kInvalid, "OpNet", "input dimension must be >= 1");
  if (settings.hidden < 1 || settings.outputs < 2)
    Fail(ErrorKind::kInvalid, "OpNet", "hidden >= 1 and outputs >= 2 required");
  if (!(settings.learning_rate > 0) || settings.steps < 0)
    Fail(ErrorKind::kInvalid, "OpNet", "learning rate > 0 and steps >= 0 required");
  ConfigureTorchRuntime();
  impl_->input_dim = input_dim;
  impl_->settings = settings;
  torch::manual_seed(settings.seed);
  impl_->module = std::make_shared<torch::nn::Module>();
  impl_->fc1 = impl_->module->register_module("fc1", torch::nn::Linear(input_dim, settings.hidden));
  impl_->fc2 =
      impl_->module->register_module("fc2", torch::nn::Linear(settings.hidden, settings.outputs));
  impl_->optimiser = std::make_unique<torch::optim::Adam>(
      impl_->module->parameters(),
      torch::optim::AdamOptions(settings.learning_rate).weight_decay(settings.weight_decay));
}

OpNet::OpNet(OpNet&&) noexcept = default;
OpNet& OpNet::operator=(OpNet&&) noexcept = default;
OpNet::~OpNet() = default;

OpNetPrediction OpNet::Predict(const std::vector<float>& embedding) const {
  torch::NoGradGuard no_grad;
  const torch::Tensor p =
      torch::softmax(impl_->Forward(impl_->Inputs({embedding})), 1).contiguous();
  OpNetPrediction out;
  out.probabilities.assign(p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
  for (size_t i = 1; i < out.probabilities.size(); ++i) {
    if (out.probabilities[i] > out.probabilities[static_cast<size_t>(out.group)])
      out.group = static_cast<int>(i);
  }
  return out;
}

double OpNet::Loss(const std::vector<std::vector<float>>& embeddings,
                   const std::vector<int>& labels) const {
  if (embeddings.size() != labels.size())
    Fail(ErrorKind::kInvalid, "OpNet", "embeddings and labels differ in count");
  if (embeddings.empty()) return 0.0;
  torch::NoGradGuard no_grad;
  return torch::cross_entropy_loss(impl_->Forward(impl_->Inputs(embeddings)), impl_->Labels(labels))
      .item<double>();
}

double OpNet::Train(const std::vector<std::vector<float>>& embeddings,
                    const std::vector<int>& labels) {
  if (embeddings.size() != labels.size())
    Fail(ErrorKind::kInvalid, "OpNet", "embeddings and labels differ in count");
  if (embeddings.empty()) return 0.0;
  const torch::Tensor x = impl_->Inputs(embeddings);
  const torch::Tensor y = impl_->Labels(labels);
  for (int step = 0; step < impl_->settings.steps; ++step) {
    impl_->optimiser->zero_grad();
    torch::Tensor loss = torch::cross_entropy_loss(impl_->Forward(x), y);
    loss.backward();
    impl_->optimiser->step();
  }
  return Loss(embeddings, labels);
}

int OpNet::input_dim() const { return impl_->input_dim; }
const OpNetSettings& OpNet::settings() const { return impl_->settings; }

namespace {
StateDict ExportOpNet(const torch::nn::Module& module) {
  StateDict state;
  for (const auto& p : module.named_parameters()) {
    const torch::Tensor t = p.value().detach().contiguous();
    NamedTensor named;
    named.name = p.key();
    named.shape.assign(t.sizes().begin(), t.sizes().end());
    named.values.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    state.tensors.push_back(std::move(named));
  }
  return state;
}
}  // namespace

void OpNet::Save(const std::filesystem::path& path) const {
  WriteStateDictArchive(path, ExportOpNet(*impl_->module));
}

std::string OpNet::SerializeToBytes() const {
  // The archive writer works on files; a temporary next to the system temp dir keeps it simple.
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("eta_opnet_" + std::to_string(getpid()) + "_" +
                    std::to_string(reinterpret_cast<uintptr_t>(this)) + ".pt");
  Save(tmp);
  std::string bytes = ReadFile(tmp);
  std::filesystem::remove(tmp);
  return bytes;
}

void OpNet::Load(const std::filesystem::path& path) {
  const StateDictArchive archive = ReadStateDictArchive(path);
  torch::NoGradGuard no_grad;
  auto params = impl_->module->named_parameters();
  if (archive.state.tensors.size() != params.size()) {
    Fail(ErrorKind::kInvalid, path.string(),
         "expected " + std::to_string(params.size()) + " OPNet tensors (fc1, fc2)");
  }
  for (auto& p : params) {
    const NamedTensor* t = archive.state.Find(p.key());
    const std::vector<int64_t> shape(p.value().sizes().begin(), p.value().sizes().end());
    if (!t || t->shape != shape)
      Fail(ErrorKind::kInvalid, path.string(), "entry '" + p.key() + "' missing or mis-shaped");
    p.value().copy_(torch::from_blob(const_cast<float*>(t->values.data()), shape, torch::kFloat32));
  }
}

}  // namespace eta
