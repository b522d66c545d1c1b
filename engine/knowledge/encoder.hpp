#pragma once
// The knowledge encoder (docs/method.md §3): a ResNet mapping the RGB image of the first viewpoint
// to an embedding f_I in R^D (the global-average-pooled output of layer4, D = 8 * base width).
//
// Parameters and buffers carry torchvision's names (conv1, bn1, layer1.0.conv1, ...,
// layer4.1.downsample.0, fc), so a torchvision ResNet-18/34 state dict loads directly (its `fc.*`
// classifier is not part of the embedding and is ignored; see Load for num_batches_tracked).
// Width and input size are configurable because the shipped weights use a reduced-width ResNet-18
// (assets/models/README.md "## encoder" gives the reasons and the figures).
//
// Preprocessing: a square of side crop_fraction * min(height, width), resized to input_size
// (area), scaled to [0, 1] and normalised with ImageNet's mean and std, as torchvision's transforms
// do. Which square: `EncoderInput::kCentral` the image centre (the viewpoints look at the object
// centre); `kObject` the object-centred, axis-aligned, table-free crop of object_crop.hpp when a
// mask is given, and f_I the mean of the L2-normalised embeddings of that crop and its half turn.
//
// Torch-free header. One instance per thread.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/gnet/state_dict.hpp"

namespace eta {

enum class EncoderInput { kCentral, kObject };
const char* ToString(EncoderInput input);
EncoderInput ParseEncoderInput(const std::string& text, const std::string& where);

struct EncoderConfig {
  int depth = 18;              // 18 or 34 (basic blocks [2,2,2,2] / [3,4,6,3])
  int base_width = 64;         // channels of conv1 / layer1; torchvision: 64, D = 8 * base_width
  int input_size = 224;        // square network input, pixels
  double crop_fraction = 0.6;  // side of the square fed to the network, of min(height, width)
  EncoderInput input = EncoderInput::kCentral;  // checkpoints without the field are central
  // Object input only: the crop (and the network input) is this many times wider than tall, so a
  // long object, laid along the horizontal axis, fits without shrinking the picture.
  double object_aspect = 1.0;

  // The object crop's network input: input_size tall, object_aspect times as wide.
  int object_input_width() const;

  int embedding_dim() const { return 8 * base_width; }
  void Validate() const;  // Error(kInvalid) naming the field
};

struct EncoderInfo {
  EncoderConfig config;
  std::string training;  // what the weights were trained on
  uint64_t seed = 0;
  std::string origin;  // "eta checkpoint", "torchvision state dict", "initialised"
};

class ImageEncoder {
 public:
  // torchvision's initialisation (Kaiming-normal convs, BN weight 1 / bias 0), seeded.
  static ImageEncoder Create(const EncoderConfig& config, uint64_t seed);
  // A project checkpoint (its config travels in the archive record "eta_encoder.json") or a
  // torchvision ResNet-18/34 state dict (depth and width inferred from the names and shapes;
  // input_size / crop_fraction from `fallback`). `fc.*` and `*.num_batches_tracked` entries are
  // ignored; anything else unknown, missing or mis-shaped -> Error(kInvalid) naming the entry.
  static ImageEncoder Load(const std::filesystem::path& path, const EncoderConfig& fallback = {});
  // torch.load() of the file gives the state dict (torchvision names, no fc).
  void Save(const std::filesystem::path& path) const;

  ImageEncoder(ImageEncoder&&) noexcept;
  ImageEncoder& operator=(ImageEncoder&&) noexcept;
  ~ImageEncoder();

  // f_I for one RGB image (CV_8UC3, RGB order, any size >= 16x16) and the object's mask (CV_8UC1
  // of the image's size, or empty). Eval mode (BN running stats).
  std::vector<float> Encode(const cv::Mat& rgb, const cv::Mat& mask = {});
  // f_I from the inputs InputsFor made (for callers that also keep the crop).
  std::vector<float> EncodeInputs(const std::vector<cv::Mat>& inputs);
  // The network's inputs for one view (CV_8UC3): the object-centred crop and
  // its half turn when the config asks for them and the mask has an object, else the central crop.
  std::vector<cv::Mat> InputsFor(const cv::Mat& rgb, const cv::Mat& mask = {}) const;
  // The central crop resized to input_size x input_size (CV_8UC3).
  cv::Mat CropForInput(const cv::Mat& rgb) const;

  int embedding_dim() const;
  const EncoderInfo& info() const;
  EncoderInfo& mutable_info();
  int64_t ParameterCount() const;

  // Parameters and BN running statistics (float); num_batches_tracked is not exported.
  StateDict ExportStateDict() const;
  void ImportStateDict(const StateDict& state, std::string_view source);

  struct Impl;  // torch side (encoder.cpp, encoder_training.cpp)
  Impl& impl() { return *impl_; }

 private:
  explicit ImageEncoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Cosine similarity of two equal-length vectors, in double; 0 when either has zero norm.
double CosineSimilarity(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace eta
