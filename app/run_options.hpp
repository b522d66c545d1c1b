#pragma once
// Flags shared by `eta run` and `eta bench adapt` (and any command that drives the continual
// runner): domain, seed, epsilon, knowledge and adaptation switches, GNet and encoder weights.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/args.hpp"
#include "engine/core/strings.hpp"  // SplitList
#include "engine/gnet/detector.hpp"
#include "engine/knowledge/encoder.hpp"
#include "sim/experiment/methods.hpp"  // LoadDetectorOrFail, LoadEncoderFor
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

}  // namespace eta::app
