#include "app/method_options.hpp"

#include <string>

#include "engine/assess/settings.hpp"
#include "engine/core/error.hpp"

namespace eta::app {

void ReadLoopOptions(Args& args, LoopSettings& settings) {
  if (const auto rule = args.Value("--width-rule"))
    settings.assess.embodied.width_rule = ParseWidthRule(*rule, "--width-rule");
  if (const auto approach = args.Value("--approach"))
    settings.assess.embodied.grasp_approach = ParseGraspApproach(*approach, "--approach");
  settings.assess.embodied.approach_margin_m =
      args.Double("--approach-margin", settings.assess.embodied.approach_margin_m);
  if (!(settings.assess.embodied.approach_margin_m >= 0.0))
    Fail(ErrorKind::kInvalid, "--approach-margin", "must be a margin >= 0 in metres");
  settings.assess.embodied.finger_depth_m =
      args.Double("--finger-depth", settings.assess.embodied.finger_depth_m);
  if (!(settings.assess.embodied.finger_depth_m >= 0.0 &&
        settings.assess.embodied.finger_depth_m <= 0.1))
    Fail(ErrorKind::kInvalid, "--finger-depth", "must be a depth in [0, 0.1] metres");
  settings.candidates_per_view = args.Int("--candidates", settings.candidates_per_view);
  settings.candidate_spacing_px = args.Int("--peak-spacing", settings.candidate_spacing_px);
  settings.candidate_threshold = args.Double("--peak-threshold", settings.candidate_threshold);
  settings.assess.quality.epsilon = args.Double("--epsilon", settings.assess.quality.epsilon);
  ValidateCandidateSettings(settings);
}

void ReadAdaptOptions(Args& args, AdaptSettings& settings) {
  if (args.Flag("--no-adapt")) settings.enabled = false;
  if (const auto views = args.Value("--views")) settings.views = ParseAdaptViews(*views);
  if (const auto trainable = args.Value("--adapt-trainable"))
    settings.trainable = ParseTrainableSet(*trainable);
  settings.learning_rate = args.Double("--adapt-lr", settings.learning_rate);
  settings.steps = args.Int("--adapt-steps", settings.steps);
  settings.replay_samples = args.Int("--adapt-replay", settings.replay_samples);
  settings.max_labels_per_view = args.Int("--adapt-labels", settings.max_labels_per_view);
  settings.source_guard_tolerance = args.Double("--adapt-guard", settings.source_guard_tolerance);
  if (const auto negatives = args.Value("--adapt-negatives"))
    settings.negatives = ParsePseudoNegatives(*negatives);
  if (args.Flag("--no-rollback")) settings.rollback = false;
  if (const auto mode = args.Value("--adapt-mode")) settings.mode = ParseAdaptMode(*mode);
  if (const auto views = args.Value("--adapt-label-views"))
    settings.label_views = ParseLabelViews(*views);
  if (const auto confirm = args.Value("--adapt-confirm"))
    settings.confirm = ParseAdaptConfirm(*confirm);
  if (const auto remember = args.Value("--pool-remember"))
    settings.remember = ParsePoolRemember(*remember);
  settings.consolidate_steps = args.Int("--consolidate-steps", settings.consolidate_steps);
  settings.consolidate_batch = args.Int("--consolidate-batch", settings.consolidate_batch);
  settings.buffer_views = args.Int("--consolidate-buffer", settings.buffer_views);
  settings.consolidate_learning_rate =
      args.Double("--consolidate-lr", settings.consolidate_learning_rate);
  if (!(settings.learning_rate > 0) || settings.steps < 1 || settings.replay_samples < 0 ||
      settings.max_labels_per_view < 1) {
    Fail(ErrorKind::kInvalid, args.command(),
         "need --adapt-lr > 0, --adapt-steps >= 1, --adapt-replay >= 0, --adapt-labels >= 1");
  }
  if (settings.consolidate_steps < 0 || settings.consolidate_batch < 1 ||
      settings.buffer_views < 1) {
    Fail(ErrorKind::kInvalid, args.command(),
         "need --consolidate-steps >= 0, --consolidate-batch >= 1, --consolidate-buffer >= 1");
  }
}

}  // namespace eta::app
