#pragma once
// GNet: the GG-CNN and GG-CNN2 grasp networks (docs/method.md §2), torch-free interface.
//
// Both map a 300x300 input (1 channel: preprocessed depth; 4 channels: depth + normalised RGB) to
// four 300x300 maps: grasp quality, cos(2 phi), sin(2 phi) and width / 150 px. Parameters carry
// the names of the published PyTorch code (conv1.weight ... width_output.bias for GG-CNN,
// features.N.* + the four heads for GG-CNN2), so reference state dicts load directly.
//
// One instance per thread: Forward reuses internal buffers. Instances are independent (Clone()
// copies the weights).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "engine/gnet/state_dict.hpp"

namespace eta {

enum class GnetArchitecture { kGgcnn, kGgcnn2 };
const char* ToString(GnetArchitecture architecture);
// "ggcnn" | "ggcnn2"; Error(kInvalid) otherwise.
GnetArchitecture ParseGnetArchitecture(std::string_view name);

// Travels with the project's checkpoints (the record "eta_metadata.json" of the archive).
struct GnetCheckpointInfo {
  GnetArchitecture architecture = GnetArchitecture::kGgcnn;
  int input_channels = 1;     // 1 = depth, 4 = depth + RGB
  std::string training_data;  // what the weights were trained on (dataset path, description)
  uint64_t seed = 0;          // the training / initialisation seed
  int epochs = 0;             // training epochs behind these weights (0 = unknown / none)
  std::string origin;         // "eta checkpoint", "pytorch state dict", "initialised"
};

// Raw network outputs, each 300x300 CV_32FC1 (width still normalised: multiply by 150 for px).
struct GnetRawMaps {
  cv::Mat quality, cos2, sin2, width;
};

class GraspNetwork {
 public:
  static constexpr int kInputSize = 300;

  // Fresh weights as the reference code initialises them (Xavier-uniform conv weights, PyTorch's
  // default uniform biases), seeded.
  static GraspNetwork Create(GnetArchitecture architecture, int input_channels, uint64_t seed);
  // Loads a project checkpoint or a reference PyTorch state dict (architecture and input channels
  // inferred from the parameter names and shapes). Wrong names or shapes -> Error(kInvalid)
  // naming the parameter.
  static GraspNetwork Load(const std::filesystem::path& path);
  // Writes a checkpoint that PyTorch can also load (torch.load gives the state dict).
  void Save(const std::filesystem::path& path) const;

  GraspNetwork(GraspNetwork&&) noexcept;
  GraspNetwork& operator=(GraspNetwork&&) noexcept;
  ~GraspNetwork();
  GraspNetwork Clone() const;

  const GnetCheckpointInfo& info() const;
  GnetCheckpointInfo& mutable_info();
  int64_t ParameterCount() const;

  // Inference on one preprocessed input: `planes` = input_channels images, 300x300 CV_32FC1.
  // The fast path (sub-pixel transposed convolutions, fused heads); outputs equal the stock layer
  // stack to ~1e-6.
  GnetRawMaps Forward(const std::vector<cv::Mat>& planes);
  // The same through the stock torch::nn layers (ConvTranspose2d ...), for equivalence checks.
  GnetRawMaps ForwardReference(const std::vector<cv::Mat>& planes);

  StateDict ExportStateDict() const;
  // Strict: every parameter present with its exact shape, nothing extra.
  void ImportStateDict(const StateDict& state, std::string_view source);

  struct Impl;  // torch side, see engine/gnet/torch_network.hpp
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  explicit GraspNetwork(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Process-wide libtorch settings, applied once (idempotent, thread-safe): 2 intra-op threads,
// OpenBLAS kept single-threaded (its own thread pool fights OpenMP's on 2 cores), and glibc malloc
// told to keep freed memory instead of returning large blocks to the kernel (fresh pages are slow).
void ConfigureTorchRuntime();

// Intra-op threads for GNet from now on (after ConfigureTorchRuntime's default of 2, or
// ETA_TORCH_THREADS). Measured here: when other processes or threads keep the two cores busy,
// OpenMP's spinning barriers make 2 threads 3-20x slower than 1; choose 1 for a busy machine.
void SetTorchThreads(int threads);
int TorchThreads();

}  // namespace eta
