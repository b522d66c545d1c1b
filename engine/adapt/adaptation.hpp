#pragma once
// Test-time adaptation of GNet (docs/method.md §7, the paper's Eq. 14).
//
// Pseudo-labels: the *accepted* candidates of a view, i.e. those that passed every embodied
// constraint and primary criterion (CandidateRecord::kept) with S >= epsilon — the set Algorithm 1
// would have been willing to execute, not only the single executed one. Which views:
//   multi-view   every view whose decision was grasp (Algorithm 1 stops at the first, so in
//                practice the grasp view, wherever it was in the trajectory);
//   single-view  the first visited view only: it contributes when it decided grasp, otherwise the
//                object yields no pseudo-labels and GNet is not updated.
// Target maps are drawn exactly as in pretraining (MakeTrainingSample: GG-CNN's compact
// rectangles, cos/sin 2phi, width / 150) over the 300x300 window the detector used (centred).
//
// Update: Adam on Smooth L1 (GnetTrainer), `steps` full-batch steps on the pseudo-label samples
// (+ `replay_samples` source samples drawn per step when given), then frozen again. Guard: the
// weights before the update are kept; when L_act on the pseudo-labels after the update is not
// finite or exceeds L_act before it (or the update threw), they are restored. Torch-free header.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/gnet/network.hpp"
#include "engine/gnet/trainer.hpp"
#include "engine/loop/exploration_loop.hpp"

namespace eta {

enum class AdaptViews { kSingle, kMulti };
const char* ToString(AdaptViews views);               // "single" | "multi"
AdaptViews ParseAdaptViews(const std::string& text);  // also "single-view" / "multi-view"

struct AdaptSettings {
  bool enabled = true;
  AdaptViews views = AdaptViews::kMulti;
  // Defaults from a held-out check (tests/sim/scenario/adaptation_heldout_test.cpp, box, seed 3,
  // Cornell GG-CNN, 6 training / 6 held-out views, ETA_ADAPT_SWEEP=1): updating all weights lost
  // held-out views at every rate tried (lr 1e-4 x 10 steps: 3 -> 2 of 6 correct; 3e-4: 3 -> 1;
  // decoder 3e-4: 3 -> 1) while the heads only at 1e-3 x 10 kept them (3 -> 3) and raised the mean
  // top-1 IoU (0.180 -> 0.201). A few samples of one object overfit the encoder layers quickly.
  double learning_rate = 1e-3;  // Adam
  int steps = 10;               // full-batch steps per object
  TrainableSet trainable = TrainableSet::kHeads;
  int replay_samples = 0;        // source samples mixed into every step (0 = none)
  bool rollback = true;          // restore the previous weights when L_act rises / is non-finite
  int max_labels_per_view = 10;  // accepted candidates used per view, best S first
  uint64_t seed = 0;
};

nlohmann::json ToJson(const AdaptSettings& settings);

struct PseudoLabelView {
  int step_index = -1;
  int viewpoint = -1;
  int group = -1;
  cv::Mat depth, rgb;
  cv::Point crop_origin;           // the detector's 300x300 window (centred)
  std::vector<ImageGrasp> labels;  // accepted candidates, full-image pixels, best S first
};

// Accepted candidates of a decision: kept and S >= decision.epsilon, best S first.
std::vector<ImageGrasp> AcceptedCandidates(const ViewDecision& decision, int max_labels = 1 << 30);
std::vector<PseudoLabelView> CollectPseudoLabels(const std::vector<StepRecord>& steps,
                                                 AdaptViews views, int max_labels_per_view = 10);
std::vector<TrainingSample> MakePseudoLabelSamples(const std::vector<PseudoLabelView>& views,
                                                   int channels);

struct AdaptReport {
  bool attempted = false;  // there were pseudo-labels and adaptation was enabled
  int views = 0, labels = 0, steps = 0, replay = 0;
  double loss_before = 0.0;  // L_act on the pseudo-labels before the update
  double loss_after = 0.0;   // ... after it (before any rollback)
  std::vector<double> step_losses;
  bool rolled_back = false;
  std::string note;  // why nothing happened or why it rolled back
  double ms = 0.0;
};

nlohmann::json ToJson(const AdaptReport& report);

// Adapts `network` in place on `pseudo` (and `replay`, when settings.replay_samples > 0).
AdaptReport AdaptGnet(GraspNetwork& network, const std::vector<TrainingSample>& pseudo,
                      const std::vector<TrainingSample>& replay, const AdaptSettings& settings);

// One object's test-time adaptation: the episode's accepted candidates (settings.views) become
// pseudo-labels and `network` is adapted on them. `labels` in the report counts them.
AdaptReport AdaptOnEpisode(GraspNetwork& network, const std::vector<StepRecord>& steps,
                           const std::vector<TrainingSample>& replay,
                           const AdaptSettings& settings);
// L_act as the paper reports it: the loss the kept weights have on the pseudo-labels.
inline double KeptLoss(const AdaptReport& report) {
  if (!report.attempted) return 0.0;
  return report.rolled_back ? report.loss_before : report.loss_after;
}

// Writes the network as a checkpoint and returns the file's bytes (for a session's models/).
std::string GnetCheckpointBytes(const GraspNetwork& network);

}  // namespace eta
