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
// GG-CNN's targets are dense, so a pseudo-labelled view also says "no grasp" wherever there is no
// label. `negatives` = kOffObject (default) counts that only off the object mask: on the object,
// away from the few accepted candidates, the truth is unknown (the object may well be graspable
// there), and teaching "no grasp" on it made the network's quality collapse (docs/method.md §7).
//
// Update: Adam on Smooth L1 (GnetTrainer), `steps` full-batch steps on the pseudo-label samples
// (+ `replay_samples` source samples drawn per step when given), then frozen again. Guards: the
// weights before the update are kept; they are restored when L_act on the pseudo-labels after the
// update is not finite or exceeds L_act before it (or the update threw), and, with
// `source_guard_tolerance` >= 0 and replay samples given, when the loss on a fixed set of
// kSourceGuardSamples source samples rose by more than that fraction (forgetting). Torch-free.
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/gnet/network.hpp"
#include "engine/gnet/trainer.hpp"
#include "engine/loop/exploration_loop.hpp"

namespace eta {

enum class AdaptViews { kSingle, kMulti };
enum class PseudoNegatives { kEverywhere, kOffObject };
// Where the next object's adaptation starts (docs/method.md §7, "Where knowledge lives"):
//   kPool         the GNet stored with the retrieved pool entry when retrieval matched, else the
//                 consolidated base; the object's adapted GNet is stored with its own pool entry
//   kConsolidate  the base, trained after every object on all pseudo-labelled views so far
//   kContinual    the last adapted network (the first reading of the paper)
//   kEpisodic     the source weights, every object (a lower reference)
enum class AdaptMode { kPool, kConsolidate, kContinual, kEpisodic };
// Which views carry labels: kDecided = the views whose decision was grasp (or the first view,
// single-view); kExplored = also every other captured view of the object (t1 included) into
// which an accepted grasp projects visibly (the embodied labels, docs/method.md §7).
enum class LabelViews { kDecided, kExplored };
// kLift: the labels of an executed grasp that did not lift are dropped.
enum class AdaptConfirm { kNone, kLift };
// Which adapted GNets the pool mode stores in the object's pool entry (docs/method.md §7, "What the
// pool remembers"): kLifted only when the executed grasp lifted the object, kAlways every one.
enum class PoolRemember { kLifted, kAlways };
const char* ToString(AdaptMode mode);  // "pool" | "consolidate" | "continual" | "episodic"
AdaptMode ParseAdaptMode(const std::string& text);
const char* ToString(LabelViews views);  // "decided" | "explored"
LabelViews ParseLabelViews(const std::string& text);
const char* ToString(AdaptConfirm confirm);  // "none" | "lift"
AdaptConfirm ParseAdaptConfirm(const std::string& text);
const char* ToString(PoolRemember remember);  // "lifted" | "always"
PoolRemember ParsePoolRemember(const std::string& text);
const char* ToString(PseudoNegatives negatives);  // "everywhere" | "off-object"
PseudoNegatives ParsePseudoNegatives(const std::string& text);
const char* ToString(AdaptViews views);               // "single" | "multi"
AdaptViews ParseAdaptViews(const std::string& text);  // also "single-view" / "multi-view"

struct AdaptSettings {
  bool enabled = true;
  AdaptViews views = AdaptViews::kMulti;
  // Defaults chosen on validation objects by `eta bench ablation --kind adaptation --validation`
  // (docs/results.md, "Adaptation sweep"; the reasons in docs/method.md §7).
  double learning_rate = 1e-3;  // Adam
  int steps = 30;               // full-batch steps per object
  TrainableSet trainable = TrainableSet::kDecoder;
  int replay_samples = 2;        // source samples mixed into every step (0 = none)
  bool rollback = true;          // restore the previous weights when L_act rises / is non-finite
  int max_labels_per_view = 10;  // accepted candidates used per view, best S first
  PseudoNegatives negatives = PseudoNegatives::kOffObject;
  double source_guard_tolerance = -1.0;  // < 0: no forgetting guard
  // episodic: chosen on the validation objects' revisits once retrieval recognised them
  // (docs/results.md, "What a revisit starts from"): starting a recognised object from its own
  // adapted GNet decided fewer of its second visits than starting it from the source.
  AdaptMode mode = AdaptMode::kEpisodic;
  LabelViews label_views = LabelViews::kDecided;
  AdaptConfirm confirm = AdaptConfirm::kNone;
  PoolRemember remember = PoolRemember::kLifted;
  // Consolidation of the base (kPool, kConsolidate): after each object, `consolidate_steps` Adam
  // steps from the base on `consolidate_batch` views drawn from the last `buffer_views`
  // pseudo-labelled views (+ replay_samples source samples), at consolidate_learning_rate (0: the
  // adaptation's), trainable as above.
  int consolidate_steps = 0;  // 0: the base stays the source weights
  int consolidate_batch = 4;
  int buffer_views = 64;
  double consolidate_learning_rate = 0.0;  // 0: learning_rate
  uint64_t seed = 0;
};

nlohmann::json ToJson(const AdaptSettings& settings);

struct PseudoLabelView {
  int step_index = -1;  // -1: a view captured outside the loop's steps (I_t1)
  int viewpoint = -1;
  int group = -1;
  cv::Mat depth, rgb;
  Intrinsics intrinsics;           // of the camera that captured it
  CameraPose pose;                 // camera -> world at capture time
  cv::Mat mask;                    // the object mask (full image; empty = unknown)
  cv::Point crop_origin;           // the detector's 300x300 window (centred)
  std::vector<ImageGrasp> labels;  // accepted candidates, full-image pixels, best S first
};

// Accepted candidates of a decision: kept and S >= decision.epsilon, best S first.
std::vector<ImageGrasp> AcceptedCandidates(const ViewDecision& decision, int max_labels = 1 << 30);
std::vector<PseudoLabelView> CollectPseudoLabels(const std::vector<StepRecord>& steps,
                                                 AdaptViews views, int max_labels_per_view = 10);
// A view the robot captured of the object outside the loop's steps (I_t1 at Begin), with its mask.
struct CapturedView {
  Frame frame;
  cv::Mat mask;
  int viewpoint = 0;
};
// The views adaptation trains on, as `settings` say: CollectPseudoLabels (settings.views), minus
// the labels of a grasp that did not lift (confirm = lift), plus the embodied projections into
// the other captured views (label_views = explored, multi-view; engine/adapt/embodied_labels.hpp).
struct AdaptationViewCounts {
  int projected_views = 0;   // views labelled by projection only
  bool unconfirmed = false;  // a view's labels were dropped: its grasp did not lift
};
std::vector<PseudoLabelView> AdaptationViews(const std::vector<StepRecord>& steps,
                                             const std::vector<CapturedView>& extra_views,
                                             const AdaptSettings& settings,
                                             AdaptationViewCounts* counts = nullptr);
std::vector<TrainingSample> MakePseudoLabelSamples(
    const std::vector<PseudoLabelView>& views, int channels,
    PseudoNegatives negatives = PseudoNegatives::kOffObject);

struct AdaptReport {
  bool attempted = false;  // there were pseudo-labels and adaptation was enabled
  int views = 0, labels = 0, steps = 0, replay = 0;
  double loss_before = 0.0;  // L_act on the pseudo-labels before the update
  double loss_after = 0.0;   // ... after it (before any rollback)
  std::vector<double> step_losses;
  bool rolled_back = false;
  // The forgetting guard's loss on its source samples before / after (0 when not run).
  double source_loss_before = 0.0, source_loss_after = 0.0;
  std::string note;          // why nothing happened or why it rolled back
  int projected_views = 0;   // views labelled by projecting accepted grasps (label_views explored)
  bool unconfirmed = false;  // labels dropped: the executed grasp did not lift (confirm lift)
  double ms = 0.0;
};

nlohmann::json ToJson(const AdaptReport& report);

constexpr int kSourceGuardSamples = 8;

// Adapts `network` in place on `pseudo` (and `replay`, when settings.replay_samples > 0).
AdaptReport AdaptGnet(GraspNetwork& network, const std::vector<TrainingSample>& pseudo,
                      const std::vector<TrainingSample>& replay, const AdaptSettings& settings);

// One object's test-time adaptation: the episode's accepted candidates (settings.views) become
// pseudo-labels and `network` is adapted on them. `labels` in the report counts them.
// `relabel`, when given, replaces the views' labels before training (the oracle diagnostic puts
// each view's ground-truth rectangles there, docs/method.md §7).
using Relabel = std::function<void(std::vector<PseudoLabelView>& views)>;
AdaptReport AdaptOnEpisode(GraspNetwork& network, const std::vector<StepRecord>& steps,
                           const std::vector<TrainingSample>& replay, const AdaptSettings& settings,
                           const Relabel& relabel = {},
                           const std::vector<CapturedView>& extra_views = {},
                           std::vector<TrainingSample>* samples_out = nullptr);
// L_act as the paper reports it: the loss the kept weights have on the pseudo-labels.
inline double KeptLoss(const AdaptReport& report) {
  if (!report.attempted) return 0.0;
  return report.rolled_back ? report.loss_before : report.loss_after;
}

// Writes the network as a checkpoint and returns the file's bytes (for a session's models/).
std::string GnetCheckpointBytes(const GraspNetwork& network);

}  // namespace eta
