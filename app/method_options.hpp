#pragma once
// The method's flags every command that runs it reads the same way (`eta explore`, `eta run`,
// `eta gui`, `eta demo`, `eta bench ...`): the width rule and candidate peaks of the loop
// (docs/method.md §5, §6) and the test-time adaptation (docs/method.md §7).
#include "app/args.hpp"
#include "engine/adapt/adaptation.hpp"
#include "engine/loop/exploration_loop.hpp"

namespace eta::app {

inline constexpr const char* kLoopFlagsUsage =
    "[--width-rule ggcnn|opening|gripper] [--candidates 200] [--peak-spacing 2] "
    "[--peak-threshold 0.2] [--epsilon 4]";
inline constexpr const char* kAdaptFlagsUsage =
    "[--no-adapt] [--views single|multi] [--adapt-trainable heads|decoder|all|biases] "
    "[--adapt-lr 0.001] [--adapt-steps 10] [--adapt-replay 2] [--adapt-labels 10] "
    "[--adapt-guard 0.1] [--adapt-negatives off-object|everywhere] [--no-rollback]";

// Reads the loop flags into `settings` (unset flags keep its values); Error(kInvalid) naming the
// flag for a bad value.
void ReadLoopOptions(Args& args, LoopSettings& settings);
// Reads the adaptation flags into `settings`; `--no-adapt` clears settings.enabled.
void ReadAdaptOptions(Args& args, AdaptSettings& settings);

}  // namespace eta::app
