#include "engine/knowledge/encoder.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "engine/core/error.hpp"
#include "engine/gnet/network.hpp"
#include "engine/knowledge/encoder_torch.hpp"
#include "engine/knowledge/object_crop.hpp"

namespace eta {
namespace knowledge_torch {

BasicBlockImpl::BasicBlockImpl(int64_t in_planes, int64_t planes, int64_t stride) {
  using torch::nn::Conv2dOptions;
  conv1 = register_module(
      "conv1",
      torch::nn::Conv2d(Conv2dOptions(in_planes, planes, 3).stride(stride).padding(1).bias(false)));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(planes));
  conv2 = register_module(
      "conv2",
      torch::nn::Conv2d(Conv2dOptions(planes, planes, 3).stride(1).padding(1).bias(false)));
  bn2 = register_module("bn2", torch::nn::BatchNorm2d(planes));
  if (stride != 1 || in_planes != planes) {
    downsample = register_module(
        "downsample",
        torch::nn::Sequential(
            torch::nn::Conv2d(Conv2dOptions(in_planes, planes, 1).stride(stride).bias(false)),
            torch::nn::BatchNorm2d(planes)));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor out = torch::relu(bn1(conv1(x)));
  out = bn2(conv2(out));
  const torch::Tensor identity = downsample ? downsample->forward(x) : x;
  return torch::relu(out + identity);
}

ResNetImpl::ResNetImpl(const EncoderConfig& config) {
  const int64_t w = config.base_width;
  conv1 = register_module(
      "conv1",
      torch::nn::Conv2d(torch::nn::Conv2dOptions(3, w, 7).stride(2).padding(3).bias(false)));
  bn1 = register_module("bn1", torch::nn::BatchNorm2d(w));
  const std::vector<int> blocks =
      config.depth == 34 ? std::vector<int>{3, 4, 6, 3} : std::vector<int>{2, 2, 2, 2};
  int64_t in_planes = w;
  auto make_layer = [&](int64_t planes, int count, int64_t stride) {
    torch::nn::Sequential layer;
    for (int i = 0; i < count; ++i) {
      layer->push_back(BasicBlock(in_planes, planes, i == 0 ? stride : 1));
      in_planes = planes;
    }
    return layer;
  };
  layer1 = register_module("layer1", make_layer(w, blocks[0], 1));
  layer2 = register_module("layer2", make_layer(2 * w, blocks[1], 2));
  layer3 = register_module("layer3", make_layer(4 * w, blocks[2], 2));
  layer4 = register_module("layer4", make_layer(8 * w, blocks[3], 2));
}

torch::Tensor ResNetImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1(conv1(x)));
  y = torch::max_pool2d(y, 3, 2, 1);
  y = layer4->forward(layer3->forward(layer2->forward(layer1->forward(y))));
  return y.mean({2, 3});
}

torch::Tensor EmbedView(ResNet& net, const std::vector<cv::Mat>& inputs) {
  c10::InferenceMode inference;
  net->eval();
  torch::Tensor f = net->forward(CropsToTensor(inputs));
  if (inputs.size() > 1) f = torch::nn::functional::normalize(f).mean(0, /*keepdim=*/true);
  return f.contiguous();
}

torch::Tensor CropsToTensor(const std::vector<cv::Mat>& crops) {
  if (crops.empty()) Fail(ErrorKind::kInvalid, "encoder input", "no images");
  const int rows = crops.front().rows, cols = crops.front().cols;
  torch::Tensor out = torch::empty({static_cast<int64_t>(crops.size()), 3, rows, cols});
  float* data = out.data_ptr<float>();
  constexpr float kMean[3] = {0.485f, 0.456f, 0.406f};
  constexpr float kStd[3] = {0.229f, 0.224f, 0.225f};
  const size_t plane = static_cast<size_t>(rows) * cols;
  for (size_t n = 0; n < crops.size(); ++n) {
    const cv::Mat& crop = crops[n];
    if (crop.rows != rows || crop.cols != cols || crop.type() != CV_8UC3) {
      Fail(ErrorKind::kInvalid, "encoder input " + std::to_string(n),
           "expected " + std::to_string(cols) + "x" + std::to_string(rows) + " CV_8UC3");
    }
    float* base = data + n * 3 * plane;
    for (int r = 0; r < rows; ++r) {
      const uint8_t* row = crop.ptr<uint8_t>(r);
      for (int c = 0; c < cols; ++c) {
        for (int ch = 0; ch < 3; ++ch) {
          base[ch * plane + static_cast<size_t>(r) * cols + c] =
              (row[3 * c + ch] / 255.0f - kMean[ch]) / kStd[ch];
        }
      }
    }
  }
  return out;
}

}  // namespace knowledge_torch

namespace {

constexpr const char* kEncoderRecord = "eta_encoder.json";

bool Ignored(const std::string& name) {
  return name.rfind("fc.", 0) == 0 ||
         (name.size() > 20 && name.compare(name.size() - 20, 20, "num_batches_tracked") == 0);
}

// Every float tensor of the module that a state dict carries (parameters + BN statistics).
std::vector<std::pair<std::string, torch::Tensor>> StateTensors(
    const knowledge_torch::ResNet& net) {
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& p : net->named_parameters()) out.emplace_back(p.key(), p.value());
  for (const auto& b : net->named_buffers()) {
    if (!Ignored(b.key())) out.emplace_back(b.key(), b.value());
  }
  return out;
}

nlohmann::json ConfigJson(const EncoderInfo& info) {
  return {{"format", "eta-encoder"},
          {"version", 1},
          {"architecture", "resnet" + std::to_string(info.config.depth)},
          {"depth", info.config.depth},
          {"base_width", info.config.base_width},
          {"input_size", info.config.input_size},
          {"crop_fraction", info.config.crop_fraction},
          {"input", ToString(info.config.input)},
          {"object_aspect", info.config.object_aspect},
          {"embedding_dim", info.config.embedding_dim()},
          {"training", info.training},
          {"seed", info.seed}};
}

}  // namespace

const char* ToString(EncoderInput input) {
  return input == EncoderInput::kObject ? "object" : "central";
}

EncoderInput ParseEncoderInput(const std::string& text, const std::string& where) {
  if (text == "object") return EncoderInput::kObject;
  if (text == "central") return EncoderInput::kCentral;
  Fail(ErrorKind::kInvalid, where, "expected 'object' or 'central'; got '" + text + "'");
}

void EncoderConfig::Validate() const {
  if (depth != 18 && depth != 34) Fail(ErrorKind::kInvalid, "encoder.depth", "must be 18 or 34");
  if (base_width < 1 || base_width > 512)
    Fail(ErrorKind::kInvalid, "encoder.base_width", "must be in [1, 512]");
  if (input_size < 32 || input_size > 1024)
    Fail(ErrorKind::kInvalid, "encoder.input_size", "must be in [32, 1024]");
  if (!(crop_fraction > 0.05 && crop_fraction <= 1.0)) {
    Fail(ErrorKind::kInvalid, "encoder.crop_fraction", "must be in (0.05, 1]");
  }
  if (!(object_aspect >= 1.0 && object_aspect <= 4.0))
    Fail(ErrorKind::kInvalid, "encoder.object_aspect", "must be in [1, 4]");
}

int EncoderConfig::object_input_width() const {
  return static_cast<int>(std::lround(input_size * object_aspect));
}

ImageEncoder::ImageEncoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ImageEncoder::ImageEncoder(ImageEncoder&&) noexcept = default;
ImageEncoder& ImageEncoder::operator=(ImageEncoder&&) noexcept = default;
ImageEncoder::~ImageEncoder() = default;

ImageEncoder ImageEncoder::Create(const EncoderConfig& config, uint64_t seed) {
  config.Validate();
  ConfigureTorchRuntime();
  auto impl = std::make_unique<Impl>();
  impl->info.config = config;
  impl->info.seed = seed;
  impl->info.origin = "initialised";
  torch::manual_seed(seed);
  impl->net = knowledge_torch::ResNet(config);
  torch::NoGradGuard no_grad;
  for (auto& module : impl->net->modules(/*include_self=*/false)) {
    if (auto* conv = module->as<torch::nn::Conv2d>()) {
      torch::nn::init::kaiming_normal_(conv->weight, 0.0, torch::kFanOut, torch::kReLU);
    } else if (auto* bn = module->as<torch::nn::BatchNorm2d>()) {
      bn->weight.fill_(1.0);
      bn->bias.zero_();
    }
  }
  impl->net->eval();
  return ImageEncoder(std::move(impl));
}

ImageEncoder ImageEncoder::Load(const std::filesystem::path& path, const EncoderConfig& fallback) {
  StateDictArchive archive;
  try {
    archive = ReadStateDictArchive(path);
  } catch (const Error& error) {
    if (error.kind() != ErrorKind::kUnsupported) throw;
    Fail(ErrorKind::kUnsupported, path.string(),
         std::string(error.what()) +
             " (a torchvision state dict holds int64 'num_batches_tracked' entries, which this "
             "reader does not take: re-save it without them, e.g. torch.save({k: v for k, v in "
             "sd.items() if not k.endswith('num_batches_tracked')}, 'resnet18.pt'))");
  }
  EncoderConfig config = fallback;
  std::string origin = "torchvision state dict";
  std::string training;
  uint64_t seed = 0;
  if (auto it = archive.extra_records.find(kEncoderRecord); it != archive.extra_records.end()) {
    nlohmann::json meta;
    try {
      meta = nlohmann::json::parse(it->second);
      config.depth = meta.at("depth").get<int>();
      config.base_width = meta.at("base_width").get<int>();
      config.input_size = meta.at("input_size").get<int>();
      config.crop_fraction = meta.at("crop_fraction").get<double>();
      config.object_aspect = meta.value("object_aspect", 1.0);
      config.input = ParseEncoderInput(meta.value("input", std::string("central")),
                                       path.string() + ": " + kEncoderRecord + " input");
      training = meta.value("training", "");
      seed = meta.value("seed", uint64_t{0});
    } catch (const nlohmann::json::exception& e) {
      Fail(ErrorKind::kParse, path.string() + ": " + kEncoderRecord, e.what());
    }
    origin = "eta checkpoint";
  } else {
    const NamedTensor* conv1 = archive.state.Find("conv1.weight");
    if (!conv1 || conv1->shape.size() != 4 || conv1->shape[1] != 3) {
      Fail(ErrorKind::kInvalid, path.string(),
           "not a ResNet state dict: no 'conv1.weight' of shape [W, 3, 7, 7]");
    }
    config.base_width = static_cast<int>(conv1->shape[0]);
    config.depth = archive.state.Find("layer3.2.conv1.weight") ? 34 : 18;
  }
  ImageEncoder encoder = Create(config, seed);
  encoder.ImportStateDict(archive.state, path.string());
  encoder.impl_->info.origin = origin;
  encoder.impl_->info.training = training;
  return encoder;
}

void ImageEncoder::Save(const std::filesystem::path& path) const {
  WriteStateDictArchive(path, ExportStateDict(),
                        {{kEncoderRecord, ConfigJson(impl_->info).dump(2) + "\n"}});
}

StateDict ImageEncoder::ExportStateDict() const {
  StateDict state;
  for (const auto& [name, tensor] : StateTensors(impl_->net)) {
    const torch::Tensor t = tensor.detach().to(torch::kFloat32).contiguous();
    NamedTensor named;
    named.name = name;
    named.shape.assign(t.sizes().begin(), t.sizes().end());
    named.values.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    state.tensors.push_back(std::move(named));
  }
  return state;
}

void ImageEncoder::ImportStateDict(const StateDict& state, std::string_view source) {
  const std::string where(source);
  const auto expected = StateTensors(impl_->net);
  std::set<std::string> names;
  for (const auto& [name, tensor] : expected) names.insert(name);
  for (const auto& t : state.tensors) {
    if (!names.count(t.name) && !Ignored(t.name)) {
      Fail(ErrorKind::kInvalid, where,
           "unexpected entry '" + t.name + "' for a ResNet-" +
               std::to_string(impl_->info.config.depth) + " encoder");
    }
  }
  torch::NoGradGuard no_grad;
  for (const auto& [name, tensor] : expected) {
    const NamedTensor* t = state.Find(name);
    if (!t) Fail(ErrorKind::kInvalid, where, "missing entry '" + name + "'");
    const std::vector<int64_t> shape(tensor.sizes().begin(), tensor.sizes().end());
    if (t->shape != shape) {
      Fail(ErrorKind::kInvalid, where,
           "entry '" + name + "' has shape " + t->ShapeString() + ", expected " +
               NamedTensor{name, shape, {}}.ShapeString());
    }
    torch::Tensor value =
        torch::from_blob(const_cast<float*>(t->values.data()), shape, torch::kFloat32);
    tensor.copy_(value);
  }
}

namespace {

void CheckEncoderImage(const cv::Mat& rgb) {
  if (rgb.empty() || rgb.type() != CV_8UC3 || rgb.rows < 16 || rgb.cols < 16) {
    Fail(ErrorKind::kInvalid, "ImageEncoder::Encode",
         "expected a CV_8UC3 RGB image of at least 16x16");
  }
}

}  // namespace

cv::Mat ImageEncoder::CropForInput(const cv::Mat& rgb) const {
  CheckEncoderImage(rgb);
  const EncoderConfig& c = impl_->info.config;
  const int side =
      std::max(1, static_cast<int>(std::lround(c.crop_fraction * std::min(rgb.rows, rgb.cols))));
  const cv::Rect window((rgb.cols - side) / 2, (rgb.rows - side) / 2, side, side);
  cv::Mat crop;
  cv::resize(rgb(window), crop, cv::Size(c.input_size, c.input_size), 0, 0,
             side > c.input_size ? cv::INTER_AREA : cv::INTER_LINEAR);
  return crop;
}

std::vector<cv::Mat> ImageEncoder::InputsFor(const cv::Mat& rgb, const cv::Mat& mask) const {
  const EncoderConfig& c = impl_->info.config;
  if (c.input != EncoderInput::kObject || mask.empty()) return {CropForInput(rgb)};
  CheckEncoderImage(rgb);
  if (mask.type() != CV_8UC1 || mask.size() != rgb.size()) {
    Fail(ErrorKind::kInvalid, "ImageEncoder::Encode",
         "expected the object mask as CV_8UC1 of the image's size");
  }
  const int side =
      std::max(1, static_cast<int>(std::lround(c.crop_fraction * std::min(rgb.rows, rgb.cols))));
  const cv::Size region(static_cast<int>(std::lround(side * c.object_aspect)), side);
  const cv::Size input(c.object_input_width(), c.input_size);
  cv::Mat crop = ObjectCentredCrop(rgb, mask, region, input, false);
  if (crop.empty()) return {CropForInput(rgb)};  // too few object pixels to place a crop
  return {crop, ObjectCentredCrop(rgb, mask, region, input, true)};
}

std::vector<float> ImageEncoder::Encode(const cv::Mat& rgb, const cv::Mat& mask) {
  return EncodeInputs(InputsFor(rgb, mask));
}

std::vector<float> ImageEncoder::EncodeInputs(const std::vector<cv::Mat>& inputs) {
  const torch::Tensor f = knowledge_torch::EmbedView(impl_->net, inputs);
  return std::vector<float>(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
}

int ImageEncoder::embedding_dim() const { return impl_->info.config.embedding_dim(); }
const EncoderInfo& ImageEncoder::info() const { return impl_->info; }
EncoderInfo& ImageEncoder::mutable_info() { return impl_->info; }

int64_t ImageEncoder::ParameterCount() const {
  int64_t count = 0;
  for (const auto& p : impl_->net->parameters()) count += p.numel();
  return count;
}

double CosineSimilarity(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size())
    Fail(ErrorKind::kInvalid, "CosineSimilarity", "vectors differ in length");
  double dot = 0, na = 0, nb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    dot += static_cast<double>(a[i]) * b[i];
    na += static_cast<double>(a[i]) * a[i];
    nb += static_cast<double>(b[i]) * b[i];
  }
  if (na <= 0 || nb <= 0) return 0.0;
  return dot / (std::sqrt(na) * std::sqrt(nb));
}

}  // namespace eta
