#pragma once
// OPNet (docs/method.md §3): two fully connected layers with ReLU mapping a knowledge embedding to
// logits over the O observation positions; k = argmax. Trained with cross-entropy L_know on
// (embedding -> index of the observation group that produced the accepted grasp) after each
// object, continuing from its current weights (continual). Inputs are L2-normalised first, so the
// scale of the encoder's features does not matter (retrieval is by cosine too). Torch-free header.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

namespace eta {

struct OpNetSettings {
  int hidden = 64;
  int outputs = 4;              // O, the observation groups
  double learning_rate = 1e-2;  // Adam
  int steps = 60;               // full-batch steps per update
  double weight_decay = 0.0;
  uint64_t seed = 0;  // initialisation
};

struct OpNetPrediction {
  int group = 0;                      // argmax
  std::vector<double> probabilities;  // softmax of the logits
};

class OpNet {
 public:
  OpNet(int input_dim, OpNetSettings settings = {});
  OpNet(OpNet&&) noexcept;
  OpNet& operator=(OpNet&&) noexcept;
  ~OpNet();

  OpNetPrediction Predict(const std::vector<float>& embedding) const;
  // settings.steps Adam steps on the whole set; returns L_know (mean cross-entropy) after the last
  // step, evaluated without updating. Labels must be in [0, outputs). Empty set -> 0, no update.
  double Train(const std::vector<std::vector<float>>& embeddings, const std::vector<int>& labels);
  double Loss(const std::vector<std::vector<float>>& embeddings,
              const std::vector<int>& labels) const;

  int input_dim() const;
  const OpNetSettings& settings() const;
  void Save(const std::filesystem::path& path) const;  // fc1.*, fc2.* state dict
  std::string SerializeToBytes() const;                // the same archive, in memory
  void Load(const std::filesystem::path& path);        // shapes must match (kInvalid)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eta
