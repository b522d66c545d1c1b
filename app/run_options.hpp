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

inline constexpr const char* kDefaultEncoderFile = "encoder_instance_w16.pt";

inline constexpr const char* kContinualFlagsUsage =
    "[--domain source|target] [--seed S] [--no-knowledge] [--strategy SE|RV|RO|SO] "
    "[--novelty 0.95] [--undecided-start opnet|o1] [--no-eval] [--eval-views t1|all] [--oracle] "
    "[--weights W] [--encoder E] "
    "plus the loop and adaptation flags (eta help)";

struct ContinualOptions {
  sim::ContinualSettings settings;
  std::filesystem::path weights;
  std::filesystem::path encoder;
};

ContinualOptions ReadContinualOptions(Args& args);

// $XDG_CACHE_HOME/eta/source_samples, else ~/.cache/eta/source_samples; empty when neither is set.
// Where `eta run` and the workbench keep the source samples the adaptation replays.
std::filesystem::path DefaultSourceCache();

}  // namespace eta::app
