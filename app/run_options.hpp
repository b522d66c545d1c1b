#pragma once
// Flags shared by `eta run` and `eta bench adapt` (and any command that drives the continual
// runner): domain, seed, epsilon, knowledge and adaptation switches, GNet and encoder weights.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/args.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/encoder.hpp"
#include "sim/scenario/continual_runner.hpp"

namespace eta::app {

inline constexpr const char* kDefaultEncoderFile = "encoder_resnet18_w16.pt";

inline constexpr const char* kContinualFlagsUsage =
    "[--domain source|target] [--seed S] [--epsilon 4] [--no-knowledge] [--strategy SE|RV|RO|SO] "
    "[--no-adapt] [--views single|multi] [--lr 0.001] [--adapt-steps 10] "
    "[--trainable heads|decoder|all] [--no-rollback] [--novelty 0.95] [--no-eval] [--weights W] "
    "[--encoder E]";

struct ContinualOptions {
  sim::ContinualSettings settings;
  std::filesystem::path weights;
  std::filesystem::path encoder;
};

ContinualOptions ReadContinualOptions(Args& args);
std::vector<std::string> SplitList(const std::string& text);
GraspDetector LoadDetectorOrFail(const std::filesystem::path& weights);
// Empty when knowledge is off; kNotFound naming the file when it is on and the file is absent.
std::optional<ImageEncoder> LoadEncoderFor(const sim::ContinualSettings& settings,
                                           const std::filesystem::path& path);

}  // namespace eta::app
