#pragma once
// The torch side of the knowledge encoder. Include ONLY from encoder.cpp and encoder_training.cpp
// (torch/torch.h costs ~15 s per translation unit).
#include <torch/torch.h>

#include "engine/knowledge/encoder.hpp"

namespace eta::knowledge_torch {

// torchvision.models.resnet.BasicBlock, with its attribute names.
struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(int64_t in_planes, int64_t planes, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  torch::nn::Sequential downsample{nullptr};  // conv1x1 + bn when the shape changes
};
TORCH_MODULE(BasicBlock);

// torchvision.models.resnet.ResNet without the classifier: forward returns the pooled features.
struct ResNetImpl : torch::nn::Module {
  explicit ResNetImpl(const EncoderConfig& config);
  torch::Tensor forward(const torch::Tensor& x);  // [N, 3, S, S] -> [N, D]

  torch::nn::Conv2d conv1{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr};
  torch::nn::Sequential layer1{nullptr}, layer2{nullptr}, layer3{nullptr}, layer4{nullptr};
};
TORCH_MODULE(ResNet);

// [N, 3, H, W] normalised input from equal-sized crops (CV_8UC3 RGB).
torch::Tensor CropsToTensor(const std::vector<cv::Mat>& crops);
// f_I of one view from its network inputs (ImageEncoder::InputsFor): the output for one input,
// the mean of the L2-normalised outputs for the object crop and its half turn. Eval mode.
torch::Tensor EmbedView(ResNet& net, const std::vector<cv::Mat>& inputs);

}  // namespace eta::knowledge_torch

namespace eta {

struct ImageEncoder::Impl {
  EncoderInfo info;
  knowledge_torch::ResNet net{nullptr};
};

}  // namespace eta
