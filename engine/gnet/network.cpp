#include <dlfcn.h>
#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/core/error.hpp"
#include "engine/gnet/fused_heads.hpp"
#include "engine/gnet/torch_network.hpp"

namespace eta {
namespace torchnet {
namespace {

using torch::nn::Conv2dOptions;
using torch::nn::ConvTranspose2dOptions;

torch::Tensor HeadsWeight(const std::vector<torch::nn::Conv2d>& heads) {
  std::vector<torch::Tensor> weights;
  for (const auto& head : heads) weights.push_back(head->weight);
  return torch::cat(weights, 0);
}

torch::Tensor HeadsBias(const std::vector<torch::nn::Conv2d>& heads) {
  std::vector<torch::Tensor> biases;
  for (const auto& head : heads) biases.push_back(head->bias);
  return torch::cat(biases, 0);
}

}  // namespace

torch::Tensor SubPixelKernel(const torch::Tensor& weight, int64_t stride) {
  // Transposed convolution: out[o][s*m + r - p] = b[o] + sum_{c,t} in[c][m - t] * W[c][o][s*t + r]
  // (per axis, r in [0, s), t in [0, T)). As a correlation over `in` padded by T - 1 this is a
  // stride-1 convolution with kernel K[(o, ry, rx)][c][jy][jx] = W[c][o][s*(T-1-jy) + ry][...x],
  // whose (o, ry, rx) channels pixel_shuffle interleaves back into the full-resolution image.
  const int64_t cin = weight.size(0), cout = weight.size(1), k = weight.size(2);
  const int64_t taps = (k + stride - 1) / stride;
  const torch::Tensor padded =
      torch::constant_pad_nd(weight, {0, taps * stride - k, 0, taps * stride - k});
  return padded.view({cin, cout, taps, stride, taps, stride})
      .flip({2, 4})
      .permute({1, 3, 5, 0, 2, 4})
      .reshape({cout * stride * stride, cin, taps, taps});
}

namespace {

// Z = [relu](crop(pixel_shuffle(Y))) as one pass each way. torch's pixel_shuffle backward
// (pixel_unshuffle of the sliced gradient) costs ~10x the convolution it follows in 1.13.
//
// Geometry, per plane: full-resolution row t (column x) comes from sub-pixel row my = (t + p) / s
// of phase ry = (t + p) % s (and likewise for columns), sub-pixel channel o * s * s + ry * s + rx.
// Both loops walk the full-resolution rows in order so that every row is produced (or consumed)
// in one sequential sweep.
// Branch-free ReLU and its gradient mask: with the data's random signs a compare-and-branch
// mispredicts half the time (10x slower than the copy itself).
inline float Relu(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits &= ~static_cast<uint32_t>(static_cast<int32_t>(bits) >> 31);  // sign set -> 0
  std::memcpy(&v, &bits, sizeof bits);
  return v;
}
inline float PassWherePositive(float gradient, float output) {
  uint32_t bits;
  std::memcpy(&bits, &gradient, sizeof bits);
  bits &= 0u - static_cast<uint32_t>(output > 0.0f);
  std::memcpy(&gradient, &bits, sizeof bits);
  return gradient;
}

// For each column phase rx, the sub-pixel columns mx whose column s * mx + rx - padding lies in
// [0, out_w): [begin[rx], end[rx]).
struct ColumnRanges {
  std::vector<int64_t> begin, end;
  ColumnRanges(int64_t s, int64_t padding, int64_t out_w, int64_t m2) : begin(s), end(s) {
    for (int64_t rx = 0; rx < s; ++rx) {
      int64_t b = 0;
      while (s * b + rx - padding < 0) ++b;
      int64_t e = b;
      while (e < m2 && s * e + rx - padding < out_w) ++e;
      begin[rx] = b;
      end[rx] = e;
    }
  }
};

class PixelShuffleCropFunction : public torch::autograd::Function<PixelShuffleCropFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& y_in,
                               int64_t stride, int64_t padding, int64_t out_h, int64_t out_w,
                               bool relu) {
    const torch::Tensor y = y_in.contiguous();
    const int64_t s = stride, n = y.size(0), channels = y.size(1) / (s * s), m1 = y.size(2),
                  m2 = y.size(3);
    torch::Tensor z = torch::empty({n, channels, out_h, out_w}, y.options());
    const float* src = y.data_ptr<float>();
    float* dst = z.data_ptr<float>();
    const ColumnRanges columns(s, padding, out_w, m2);
    at::parallel_for(0, n * channels, 1, [&](int64_t begin, int64_t end) {
      for (int64_t plane = begin; plane < end; ++plane) {
        const float* phases = src + plane * s * s * m1 * m2;
        for (int64_t t = 0; t < out_h; ++t) {
          const int64_t my = (t + padding) / s, ry = (t + padding) % s;
          float* out = dst + (plane * out_h + t) * out_w;
          for (int64_t rx = 0; rx < s; ++rx) {
            const float* in = phases + ((ry * s + rx) * m1 + my) * m2;
            float* o = out + rx - padding;  // o[s * mx] is column s * mx + rx - padding
            if (relu) {
              for (int64_t mx = columns.begin[rx]; mx < columns.end[rx]; ++mx)
                o[s * mx] = Relu(in[mx]);
            } else {
              for (int64_t mx = columns.begin[rx]; mx < columns.end[rx]; ++mx) o[s * mx] = in[mx];
            }
          }
        }
      }
    });
    ctx->saved_data["stride"] = stride;
    ctx->saved_data["padding"] = padding;
    ctx->saved_data["relu"] = relu;
    ctx->saved_data["m1"] = m1;
    ctx->saved_data["m2"] = m2;
    ctx->save_for_backward({z});
    return z;
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const torch::Tensor z = ctx->get_saved_variables()[0];
    const torch::Tensor grad_z = grads[0].contiguous();
    const int64_t s = ctx->saved_data["stride"].toInt();
    const int64_t padding = ctx->saved_data["padding"].toInt();
    const bool relu = ctx->saved_data["relu"].toBool();
    const int64_t m1 = ctx->saved_data["m1"].toInt(), m2 = ctx->saved_data["m2"].toInt();
    const int64_t n = z.size(0), channels = z.size(1), out_h = z.size(2), out_w = z.size(3);
    // Sub-pixel positions outside the crop get no gradient.
    torch::Tensor grad_y = torch::zeros({n, channels * s * s, m1, m2}, z.options());
    const float* gz = grad_z.data_ptr<float>();
    const float* zv = z.data_ptr<float>();
    float* gy = grad_y.data_ptr<float>();
    const ColumnRanges columns(s, padding, out_w, m2);
    at::parallel_for(0, n * channels, 1, [&](int64_t begin, int64_t end) {
      for (int64_t plane = begin; plane < end; ++plane) {
        float* phases = gy + plane * s * s * m1 * m2;
        for (int64_t t = 0; t < out_h; ++t) {
          const int64_t my = (t + padding) / s, ry = (t + padding) % s;
          const float* g = gz + (plane * out_h + t) * out_w + (0 - padding);
          const float* zr = zv + (plane * out_h + t) * out_w + (0 - padding);
          for (int64_t rx = 0; rx < s; ++rx) {
            float* out = phases + ((ry * s + rx) * m1 + my) * m2;
            if (relu) {
              for (int64_t mx = columns.begin[rx]; mx < columns.end[rx]; ++mx) {
                out[mx] = PassWherePositive(g[s * mx + rx], zr[s * mx + rx]);
              }
            } else {
              for (int64_t mx = columns.begin[rx]; mx < columns.end[rx]; ++mx)
                out[mx] = g[s * mx + rx];
            }
          }
        }
      }
    });
    return {grad_y,          torch::Tensor(), torch::Tensor(),
            torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor PixelShuffleCrop(const torch::Tensor& y, int64_t stride, int64_t padding,
                               int64_t out_h, int64_t out_w, bool relu) {
  TORCH_CHECK(
      y.dim() == 4 && y.size(1) % (stride * stride) == 0 && y.scalar_type() == torch::kFloat,
      "PixelShuffleCrop: expected float [N, C*s*s, H, W]");
  TORCH_CHECK(y.size(2) * stride >= padding + out_h && y.size(3) * stride >= padding + out_w,
              "PixelShuffleCrop: output window outside the shuffled image");
  return PixelShuffleCropFunction::apply(y, stride, padding, out_h, out_w, relu);
}

torch::Tensor ShuffleReluHeads(const torch::Tensor& y_in, int64_t stride, int64_t padding,
                               int64_t out_h, int64_t out_w, const torch::Tensor& heads_weight,
                               const torch::Tensor& heads_bias) {
  const torch::Tensor y = y_in.contiguous();
  const torch::Tensor w = heads_weight.contiguous(), b = heads_bias.contiguous();
  TORCH_CHECK(
      w.dim() == 4 && w.size(2) == 2 && w.size(3) == 2 && w.size(1) * stride * stride == y.size(1),
      "ShuffleReluHeads: heads must be 2x2 over the shuffled channels");
  gnet_kernels::SubPixelLayout layout;
  layout.channels = w.size(1);
  layout.stride = stride;
  layout.padding = padding;
  layout.sub_rows = y.size(2);
  layout.sub_cols = y.size(3);
  layout.full_rows = out_h;
  layout.full_cols = out_w;
  const int64_t heads = w.size(0), n = y.size(0);
  torch::Tensor out = torch::empty({n, heads, out_h - 1, out_w - 1}, y.options());
  for (int64_t i = 0; i < n; ++i) {
    const float* sample = y.data_ptr<float>() + i * y.size(1) * y.size(2) * y.size(3);
    float* target = out.data_ptr<float>() + i * heads * (out_h - 1) * (out_w - 1);
    at::parallel_for(0, out_h - 1, 16, [&](int64_t begin, int64_t end) {
      gnet_kernels::ShuffleReluHeads2x2(sample, layout, w.data_ptr<float>(), b.data_ptr<float>(),
                                        heads, target, begin, end);
    });
  }
  return out;
}

torch::Tensor TransposedConvAsSubPixel(const torch::Tensor& x, const torch::Tensor& weight,
                                       const torch::Tensor& bias, int64_t stride, int64_t padding,
                                       int64_t output_padding, bool relu) {
  const int64_t k = weight.size(2);
  const int64_t taps = (k + stride - 1) / stride;
  const int64_t out_h = (x.size(2) - 1) * stride - 2 * padding + k + output_padding;
  const int64_t out_w = (x.size(3) - 1) * stride - 2 * padding + k + output_padding;
  const torch::Tensor y = torch::conv2d(x, SubPixelKernel(weight, stride),
                                        bias.repeat_interleave(stride * stride), 1, taps - 1);
  // Pixel-shuffled row index i holds transposed-conv output row i - padding.
  return PixelShuffleCrop(y, stride, padding, out_h, out_w, relu);
}

Ggcnn::Ggcnn(int input_channels) {
  conv1 = register_module(
      "conv1", torch::nn::Conv2d(Conv2dOptions(input_channels, 32, 9).stride(3).padding(3)));
  conv2 =
      register_module("conv2", torch::nn::Conv2d(Conv2dOptions(32, 16, 5).stride(2).padding(2)));
  conv3 = register_module("conv3", torch::nn::Conv2d(Conv2dOptions(16, 8, 3).stride(2).padding(1)));
  convt1 = register_module(
      "convt1", torch::nn::ConvTranspose2d(
                    ConvTranspose2dOptions(8, 8, 3).stride(2).padding(1).output_padding(1)));
  convt2 = register_module(
      "convt2", torch::nn::ConvTranspose2d(
                    ConvTranspose2dOptions(8, 16, 5).stride(2).padding(2).output_padding(1)));
  convt3 = register_module(
      "convt3", torch::nn::ConvTranspose2d(
                    ConvTranspose2dOptions(16, 32, 9).stride(3).padding(3).output_padding(1)));
  pos_output = register_module("pos_output", torch::nn::Conv2d(Conv2dOptions(32, 1, 2)));
  cos_output = register_module("cos_output", torch::nn::Conv2d(Conv2dOptions(32, 1, 2)));
  sin_output = register_module("sin_output", torch::nn::Conv2d(Conv2dOptions(32, 1, 2)));
  width_output = register_module("width_output", torch::nn::Conv2d(Conv2dOptions(32, 1, 2)));
}

torch::Tensor Ggcnn::Forward(const torch::Tensor& input) {
  torch::Tensor x = torch::relu(torch::conv2d(input, conv1->weight, conv1->bias, 3, 3));
  x = torch::relu(torch::conv2d(x, conv2->weight, conv2->bias, 2, 2));
  x = torch::relu(torch::conv2d(x, conv3->weight, conv3->bias, 2, 1));
  x = TransposedConvAsSubPixel(x, convt1->weight, convt1->bias, 2, 1, 1, /*relu=*/true);
  x = TransposedConvAsSubPixel(x, convt2->weight, convt2->bias, 2, 2, 1, /*relu=*/true);
  const std::vector<torch::nn::Conv2d> heads = {pos_output, cos_output, sin_output, width_output};
  if (!torch::GradMode::is_enabled()) {
    // Inference: convt3's sub-pixel convolution, then shuffle + ReLU + heads in one pass.
    const torch::Tensor y = torch::conv2d(x, SubPixelKernel(convt3->weight, 3),
                                          convt3->bias.repeat_interleave(9), 1, 2);
    return ShuffleReluHeads(y, 3, 3, (x.size(2) - 1) * 3 - 6 + 9 + 1,
                            (x.size(3) - 1) * 3 - 6 + 9 + 1, HeadsWeight(heads), HeadsBias(heads));
  }
  x = TransposedConvAsSubPixel(x, convt3->weight, convt3->bias, 3, 3, 1, /*relu=*/true);
  // The four 2x2 heads as one 4-channel convolution (same arithmetic per output channel).
  return torch::conv2d(x, HeadsWeight(heads), HeadsBias(heads));
}

torch::Tensor Ggcnn::ForwardReference(const torch::Tensor& input) {
  torch::Tensor x = torch::relu(conv1->forward(input));
  x = torch::relu(conv2->forward(x));
  x = torch::relu(conv3->forward(x));
  x = torch::relu(convt1->forward(x));
  x = torch::relu(convt2->forward(x));
  x = torch::relu(convt3->forward(x));
  return torch::cat({pos_output->forward(x), cos_output->forward(x), sin_output->forward(x),
                     width_output->forward(x)},
                    1);
}

std::vector<torch::Tensor> Ggcnn::XavierInitialised() {
  return {conv1->weight,      conv2->weight,       conv3->weight,      convt1->weight,
          convt2->weight,     convt3->weight,      pos_output->weight, cos_output->weight,
          sin_output->weight, width_output->weight};
}

Ggcnn2::Ggcnn2(int input_channels) {
  auto conv = [](int in, int out, int k, int padding, int dilation = 1) {
    return torch::nn::Conv2d(Conv2dOptions(in, out, k).padding(padding).dilation(dilation));
  };
  auto up = [] {
    return torch::nn::Upsample(torch::nn::UpsampleOptions()
                                   .scale_factor(std::vector<double>{2.0, 2.0})
                                   .mode(torch::kBilinear)
                                   .align_corners(true));
  };
  torch::nn::Sequential seq;
  seq->push_back(conv(input_channels, 16, 11, 5));                                 // 0
  seq->push_back(torch::nn::ReLU());                                               // 1
  seq->push_back(conv(16, 16, 5, 2));                                              // 2
  seq->push_back(torch::nn::ReLU());                                               // 3
  seq->push_back(torch::nn::MaxPool2d(torch::nn::MaxPool2dOptions(2).stride(2)));  // 4
  seq->push_back(conv(16, 16, 5, 2));                                              // 5
  seq->push_back(torch::nn::ReLU());                                               // 6
  seq->push_back(conv(16, 16, 5, 2));                                              // 7
  seq->push_back(torch::nn::ReLU());                                               // 8
  seq->push_back(torch::nn::MaxPool2d(torch::nn::MaxPool2dOptions(2).stride(2)));  // 9
  seq->push_back(conv(16, 32, 5, 4, 2));                                           // 10: dilated
  seq->push_back(torch::nn::ReLU());                                               // 11
  seq->push_back(conv(32, 32, 5, 8, 4));                                           // 12: dilated
  seq->push_back(torch::nn::ReLU());                                               // 13
  seq->push_back(up());                                                            // 14
  seq->push_back(conv(32, 16, 3, 1));                                              // 15
  seq->push_back(torch::nn::ReLU());                                               // 16
  seq->push_back(up());                                                            // 17
  seq->push_back(conv(16, 16, 3, 1));                                              // 18
  seq->push_back(torch::nn::ReLU());                                               // 19
  features = register_module("features", seq);
  pos_output = register_module("pos_output", torch::nn::Conv2d(Conv2dOptions(16, 1, 1)));
  cos_output = register_module("cos_output", torch::nn::Conv2d(Conv2dOptions(16, 1, 1)));
  sin_output = register_module("sin_output", torch::nn::Conv2d(Conv2dOptions(16, 1, 1)));
  width_output = register_module("width_output", torch::nn::Conv2d(Conv2dOptions(16, 1, 1)));
}

torch::Tensor Ggcnn2::Forward(const torch::Tensor& input) {
  const torch::Tensor x = features->forward(input);
  const std::vector<torch::nn::Conv2d> heads = {pos_output, cos_output, sin_output, width_output};
  return torch::conv2d(x, HeadsWeight(heads), HeadsBias(heads));
}

torch::Tensor Ggcnn2::ForwardReference(const torch::Tensor& input) {
  const torch::Tensor x = features->forward(input);
  return torch::cat({pos_output->forward(x), cos_output->forward(x), sin_output->forward(x),
                     width_output->forward(x)},
                    1);
}

std::vector<torch::Tensor> Ggcnn2::XavierInitialised() {
  std::vector<torch::Tensor> weights;
  for (const auto& p : named_parameters()) {
    if (p.key().size() > 7 && p.key().compare(p.key().size() - 7, 7, ".weight") == 0) {
      weights.push_back(p.value());
    }
  }
  return weights;
}

std::shared_ptr<GnetModule> MakeModule(GnetArchitecture architecture, int input_channels) {
  if (input_channels != 1 && input_channels != 4) {
    Fail(ErrorKind::kInvalid, "GNet",
         "input channels must be 1 (depth) or 4 (RGB-D), got " + std::to_string(input_channels));
  }
  if (architecture == GnetArchitecture::kGgcnn) return std::make_shared<Ggcnn>(input_channels);
  return std::make_shared<Ggcnn2>(input_channels);
}

torch::Tensor PlanesToTensor(const std::vector<cv::Mat>& planes, int expected_channels) {
  if (static_cast<int>(planes.size()) != expected_channels) {
    Fail(ErrorKind::kInvalid, "GNet input",
         "network expects " + std::to_string(expected_channels) + " input channel(s), got " +
             std::to_string(planes.size()));
  }
  constexpr int kSize = GraspNetwork::kInputSize;
  torch::Tensor input = torch::empty({1, expected_channels, kSize, kSize});
  float* out = input.data_ptr<float>();
  for (int c = 0; c < expected_channels; ++c) {
    const cv::Mat& plane = planes[static_cast<size_t>(c)];
    if (plane.rows != kSize || plane.cols != kSize || plane.type() != CV_32FC1) {
      Fail(ErrorKind::kInvalid, "GNet input",
           "channel " + std::to_string(c) + " must be a 300x300 CV_32FC1 image");
    }
    if (!cv::checkRange(plane)) {
      Fail(ErrorKind::kInvalid, "GNet input", "channel " + std::to_string(c) + " holds NaN/inf");
    }
    for (int r = 0; r < kSize; ++r) {
      std::memcpy(out + (static_cast<size_t>(c) * kSize + r) * kSize, plane.ptr<float>(r),
                  kSize * sizeof(float));
    }
  }
  return input;
}

}  // namespace torchnet

namespace {

constexpr const char* kMetadataRecord = "eta_metadata.json";

GnetRawMaps TensorToMaps(const torch::Tensor& output) {
  const torch::Tensor out = output.contiguous();
  const int h = static_cast<int>(out.size(2)), w = static_cast<int>(out.size(3));
  GnetRawMaps maps;
  cv::Mat* targets[4] = {&maps.quality, &maps.cos2, &maps.sin2, &maps.width};
  const float* data = out.data_ptr<float>();
  for (int c = 0; c < 4; ++c) {
    *targets[c] = cv::Mat(h, w, CV_32FC1);
    std::memcpy(targets[c]->data, data + static_cast<size_t>(c) * h * w, sizeof(float) * h * w);
  }
  return maps;
}

void InitialiseLikeReference(torchnet::GnetModule& module, uint64_t seed) {
  // torch's generator is process-global: serialise seeded initialisation.
  static std::mutex generator_mutex;
  std::lock_guard<std::mutex> lock(generator_mutex);
  torch::NoGradGuard no_grad;
  torch::manual_seed(seed);
  // Re-draw every parameter in construction order (module constructors drew from an unseeded
  // state), exactly as PyTorch's reset_parameters does, then Xavier-uniform the weights.
  for (auto& child : module.modules(/*include_self=*/false)) {
    if (auto* conv = child->as<torch::nn::Conv2dImpl>()) conv->reset_parameters();
    if (auto* convt = child->as<torch::nn::ConvTranspose2dImpl>()) convt->reset_parameters();
  }
  for (auto& weight : module.XavierInitialised()) torch::nn::init::xavier_uniform_(weight, 1.0);
}

GnetArchitecture InferArchitecture(const StateDict& state, std::string_view source) {
  if (state.Find("conv1.weight") && state.Find("convt3.weight")) return GnetArchitecture::kGgcnn;
  if (state.Find("features.0.weight")) return GnetArchitecture::kGgcnn2;
  std::string names;
  for (size_t i = 0; i < state.tensors.size() && i < 6; ++i)
    names += (i ? ", " : "") + state.tensors[i].name;
  Fail(ErrorKind::kInvalid, source,
       "not a GG-CNN / GG-CNN2 state dict (no conv1.weight+convt3.weight or features.0.weight; "
       "found " +
           (names.empty() ? std::string("no tensors") : names) + ")");
}

int InferInputChannels(const StateDict& state, GnetArchitecture architecture,
                       std::string_view source) {
  const char* first =
      architecture == GnetArchitecture::kGgcnn ? "conv1.weight" : "features.0.weight";
  const NamedTensor* t = state.Find(first);
  if (t == nullptr || t->shape.size() != 4) {
    Fail(ErrorKind::kInvalid, std::string(source) + ": " + first, "missing or not a 4-d tensor");
  }
  return static_cast<int>(t->shape[1]);
}

}  // namespace

const char* ToString(GnetArchitecture architecture) {
  return architecture == GnetArchitecture::kGgcnn ? "ggcnn" : "ggcnn2";
}

GnetArchitecture ParseGnetArchitecture(std::string_view name) {
  if (name == "ggcnn") return GnetArchitecture::kGgcnn;
  if (name == "ggcnn2") return GnetArchitecture::kGgcnn2;
  Fail(ErrorKind::kInvalid, "architecture",
       "expected ggcnn or ggcnn2, got '" + std::string(name) + "'");
}

void ConfigureTorchRuntime() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Two intra-op threads (this machine's cores); ETA_TORCH_THREADS overrides, e.g. 1 when other
    // work keeps both cores busy (OpenMP's spinning barriers degrade badly when oversubscribed).
    int threads = 2;
    if (const char* env = std::getenv("ETA_TORCH_THREADS"))
      threads = std::clamp(std::atoi(env), 1, 64);
    torch::set_num_threads(threads);
    // libtorch here calls BLAS through OpenBLAS (pthread build). Its own worker threads compete
    // with OpenMP's for the same two cores and make some ops 10-30x slower; keep it serial.
    using SetThreads = void (*)(int);
    if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
      set(1);
    }
    // Keep freed memory in the heap instead of handing it back to the kernel: every fresh page
    // costs a fault (several microseconds in this VM), which made a 24 MB tensor's zero-fill 15x
    // slower than the fill itself. Blocks below glibc's 32 MiB cap for the mmap threshold come
    // from the heap, and the heap is only trimmed above 1 GiB of free top memory (a training
    // step peaks at a few hundred MB; trainer.cpp keeps its tensors below the cap).
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  });
}

void SetTorchThreads(int threads) {
  ConfigureTorchRuntime();
  if (threads < 1) Fail(ErrorKind::kInvalid, "torch threads", "must be >= 1");
  torch::set_num_threads(threads);
}

int TorchThreads() {
  ConfigureTorchRuntime();
  return torch::get_num_threads();
}

GraspNetwork::GraspNetwork(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GraspNetwork::GraspNetwork(GraspNetwork&&) noexcept = default;
GraspNetwork& GraspNetwork::operator=(GraspNetwork&&) noexcept = default;
GraspNetwork::~GraspNetwork() = default;

GraspNetwork GraspNetwork::Create(GnetArchitecture architecture, int input_channels,
                                  uint64_t seed) {
  ConfigureTorchRuntime();
  auto impl = std::make_unique<Impl>();
  impl->module = torchnet::MakeModule(architecture, input_channels);
  InitialiseLikeReference(*impl->module, seed);
  impl->info.architecture = architecture;
  impl->info.input_channels = input_channels;
  impl->info.seed = seed;
  impl->info.origin = "initialised";
  return GraspNetwork(std::move(impl));
}

GraspNetwork GraspNetwork::Load(const std::filesystem::path& path) {
  ConfigureTorchRuntime();
  const std::string source = path.string();
  const StateDictArchive archive = ReadStateDictArchive(path);
  GnetCheckpointInfo info;
  const auto metadata = archive.extra_records.find(kMetadataRecord);
  if (metadata != archive.extra_records.end()) {
    try {
      const nlohmann::json j = nlohmann::json::parse(metadata->second);
      if (j.value("format", std::string()) != "eta-gnet") {
        Fail(ErrorKind::kParse, source + ": " + kMetadataRecord, "format is not \"eta-gnet\"");
      }
      if (j.at("version").get<int>() > 1) {
        Fail(ErrorKind::kUnsupported, source + ": " + kMetadataRecord,
             "checkpoint version " + std::to_string(j.at("version").get<int>()) +
                 " is newer than this build");
      }
      info.architecture = ParseGnetArchitecture(j.at("architecture").get<std::string>());
      info.input_channels = j.at("input_channels").get<int>();
      info.training_data = j.value("training_data", std::string());
      info.seed = j.value("seed", uint64_t{0});
      info.epochs = j.value("epochs", 0);
    } catch (const nlohmann::json::exception& e) {
      Fail(ErrorKind::kParse, source + ": " + kMetadataRecord, e.what());
    }
    info.origin = "eta checkpoint";
  } else {
    info.architecture = InferArchitecture(archive.state, source);
    info.input_channels = InferInputChannels(archive.state, info.architecture, source);
    info.training_data = "reference PyTorch state dict " + path.filename().string();
    info.origin = "pytorch state dict";
  }
  auto impl = std::make_unique<Impl>();
  impl->module = torchnet::MakeModule(info.architecture, info.input_channels);
  impl->info = info;
  GraspNetwork network(std::move(impl));
  network.ImportStateDict(archive.state, source);
  return network;
}

void GraspNetwork::Save(const std::filesystem::path& path) const {
  const nlohmann::json metadata = {
      {"format", "eta-gnet"},
      {"version", 1},
      {"architecture", ToString(impl_->info.architecture)},
      {"input_channels", impl_->info.input_channels},
      {"training_data", impl_->info.training_data},
      {"seed", impl_->info.seed},
      {"epochs", impl_->info.epochs},
      {"parameters", ParameterCount()},
  };
  WriteStateDictArchive(path, ExportStateDict(), {{kMetadataRecord, metadata.dump(2) + "\n"}});
}

GraspNetwork GraspNetwork::Clone() const {
  auto impl = std::make_unique<Impl>();
  impl->info = impl_->info;
  impl->module = torchnet::MakeModule(impl_->info.architecture, impl_->info.input_channels);
  torch::NoGradGuard no_grad;
  const auto source = impl_->module->named_parameters();
  for (auto& p : impl->module->named_parameters()) p.value().copy_(source[p.key()]);
  return GraspNetwork(std::move(impl));
}

const GnetCheckpointInfo& GraspNetwork::info() const { return impl_->info; }
GnetCheckpointInfo& GraspNetwork::mutable_info() { return impl_->info; }

int64_t GraspNetwork::ParameterCount() const {
  int64_t count = 0;
  for (const auto& p : impl_->module->parameters()) count += p.numel();
  return count;
}

GnetRawMaps GraspNetwork::Forward(const std::vector<cv::Mat>& planes) {
  c10::InferenceMode inference;
  const torch::Tensor input = torchnet::PlanesToTensor(planes, impl_->info.input_channels);
  return TensorToMaps(impl_->module->Forward(input));
}

GnetRawMaps GraspNetwork::ForwardReference(const std::vector<cv::Mat>& planes) {
  c10::InferenceMode inference;
  const torch::Tensor input = torchnet::PlanesToTensor(planes, impl_->info.input_channels);
  return TensorToMaps(impl_->module->ForwardReference(input));
}

StateDict GraspNetwork::ExportStateDict() const {
  StateDict state;
  for (const auto& p : impl_->module->named_parameters()) {
    const torch::Tensor t = p.value().detach().contiguous();
    NamedTensor named;
    named.name = p.key();
    named.shape.assign(t.sizes().begin(), t.sizes().end());
    named.values.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    state.tensors.push_back(std::move(named));
  }
  return state;
}

void GraspNetwork::ImportStateDict(const StateDict& state, std::string_view source) {
  const std::string where(source);
  auto parameters = impl_->module->named_parameters();
  std::set<std::string> expected;
  for (const auto& p : parameters) expected.insert(p.key());
  for (const NamedTensor& t : state.tensors) {
    if (expected.count(t.name) == 0) {
      Fail(ErrorKind::kInvalid, where + ": '" + t.name + "'",
           std::string("unexpected parameter for ") + ToString(impl_->info.architecture) +
               " (input channels " + std::to_string(impl_->info.input_channels) + ")");
    }
  }
  torch::NoGradGuard no_grad;
  for (auto& p : parameters) {
    const NamedTensor* t = state.Find(p.key());
    if (t == nullptr) Fail(ErrorKind::kInvalid, where + ": '" + p.key() + "'", "missing parameter");
    const std::vector<int64_t> shape(p.value().sizes().begin(), p.value().sizes().end());
    if (t->shape != shape) {
      NamedTensor wanted;
      wanted.shape = shape;
      Fail(ErrorKind::kInvalid, where + ": '" + p.key() + "'",
           "shape " + t->ShapeString() + ", expected " + wanted.ShapeString());
    }
    for (float v : t->values) {
      if (!std::isfinite(v))
        Fail(ErrorKind::kInvalid, where + ": '" + p.key() + "'", "holds NaN/inf");
    }
    p.value().copy_(torch::from_blob(const_cast<float*>(t->values.data()), t->shape));
  }
}

}  // namespace eta
