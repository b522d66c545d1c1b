#pragma once
// The torch side of GNet. Include ONLY from the few .cpp files that need libtorch (network.cpp,
// trainer.cpp and their tests): torch/torch.h costs ~15 s per translation unit.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "engine/gnet/network.hpp"

namespace eta::torchnet {

// Both architectures map [N, C, 300, 300] to [N, 4, 300, 300] (quality, cos 2phi, sin 2phi,
// width / 150), parameters named as in the published PyTorch code.
class GnetModule : public torch::nn::Module {
 public:
  // The fast path, autograd-compatible (used for inference and training).
  virtual torch::Tensor Forward(const torch::Tensor& x) = 0;
  // The stock layer stack, layer by layer as the reference forward() does.
  virtual torch::Tensor ForwardReference(const torch::Tensor& x) = 0;
  // Convolution weights (not biases) the reference initialises with Xavier-uniform.
  virtual std::vector<torch::Tensor> XavierInitialised() = 0;
};

// GG-CNN (Morrison et al., RSS 2018): conv 9/s3/32, 5/s2/16, 3/s2/8; transposed conv 3/s2/8,
// 5/s2/16, 9/s3/32 (paddings 3,2,1,1,2,3, output padding 1); four 2x2 heads. 62,420 parameters
// for depth input.
class Ggcnn : public GnetModule {
 public:
  explicit Ggcnn(int input_channels);
  torch::Tensor Forward(const torch::Tensor& x) override;
  torch::Tensor ForwardReference(const torch::Tensor& x) override;
  std::vector<torch::Tensor> XavierInitialised() override;

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::ConvTranspose2d convt1{nullptr}, convt2{nullptr}, convt3{nullptr};
  torch::nn::Conv2d pos_output{nullptr}, cos_output{nullptr}, sin_output{nullptr},
      width_output{nullptr};
};

// GG-CNN2 (Morrison et al., IJRR 2019), as models/ggcnn2.py: filter sizes [16, 16, 32, 16],
// dilations [2, 4], bilinear upsampling (align_corners=True, nn.UpsamplingBilinear2d), 1x1 heads.
// Parameters features.{0,2,5,7,10,12,15,18}.* and the four heads.
class Ggcnn2 : public GnetModule {
 public:
  explicit Ggcnn2(int input_channels);
  torch::Tensor Forward(const torch::Tensor& x) override;
  torch::Tensor ForwardReference(const torch::Tensor& x) override;
  std::vector<torch::Tensor> XavierInitialised() override;

  torch::nn::Sequential features{nullptr};
  torch::nn::Conv2d pos_output{nullptr}, cos_output{nullptr}, sin_output{nullptr},
      width_output{nullptr};
};

std::shared_ptr<GnetModule> MakeModule(GnetArchitecture architecture, int input_channels);

// The kernel that turns a strided transposed convolution into a stride-1 convolution followed by
// pixel shuffle: weight [Cin, Cout, k, k] -> [Cout * s * s, Cin, T, T] with T = ceil(k / s).
// Differentiable, so training updates the original weights.
torch::Tensor SubPixelKernel(const torch::Tensor& weight, int64_t stride);
// conv_transpose2d(x, weight, bias, stride, padding, output_padding) [then ReLU] computed as
// crop(pixel_shuffle(conv2d(x, SubPixelKernel(weight), bias repeated, padding T-1))).
torch::Tensor TransposedConvAsSubPixel(const torch::Tensor& x, const torch::Tensor& weight,
                                       const torch::Tensor& bias, int64_t stride, int64_t padding,
                                       int64_t output_padding, bool relu = false);
// [relu](pixel_shuffle(y, stride)[:, :, padding : padding + out_h, padding : padding + out_w]) in
// one pass (and one pass back): an autograd op of our own, since torch's pixel_shuffle backward
// is very slow. ReLU's gradient passes where the output is > 0, as torch's does.
torch::Tensor PixelShuffleCrop(const torch::Tensor& y, int64_t stride, int64_t padding,
                               int64_t out_h, int64_t out_w, bool relu);
// Inference only (no autograd): conv2d(PixelShuffleCrop(y, ..., relu=true), heads 2x2) streamed
// without the full-resolution intermediate (engine/gnet/fused_heads.hpp).
torch::Tensor ShuffleReluHeads(const torch::Tensor& y, int64_t stride, int64_t padding,
                               int64_t out_h, int64_t out_w, const torch::Tensor& heads_weight,
                               const torch::Tensor& heads_bias);

// Network input tensor [1, C, 300, 300] from preprocessed planes (copied).
torch::Tensor PlanesToTensor(const std::vector<cv::Mat>& planes, int expected_channels);

}  // namespace eta::torchnet

namespace eta {

struct GraspNetwork::Impl {
  GnetCheckpointInfo info;
  std::shared_ptr<torchnet::GnetModule> module;
};

}  // namespace eta
