#include "engine/loop/episode.hpp"

#include <algorithm>
#include <chrono>

#include "engine/core/error.hpp"

namespace eta {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The robot's own gripper bounds the width rule, whatever the settings said.
EpisodeSettings ForRobot(EpisodeSettings settings, const Robot& robot) {
  settings.loop.assess.embodied.gripper_max_opening_m = robot.max_opening_m();
  return settings;
}

}  // namespace

std::optional<CapturedView> CaptureFirstFrame(Robot& robot,
                                              const std::vector<Viewpoint>& viewpoints) {
  for (size_t i = 0; i < viewpoints.size(); ++i) {
    if (!robot.MoveCameraTo(viewpoints[i].pose).ok) continue;
    CapturedView view;
    view.frame = robot.camera().Capture();
    view.viewpoint = static_cast<int>(i);
    return view;
  }
  return std::nullopt;
}

Episode::Episode(Robot& robot, GraspDetector& detector, Segmenter& segmenter,
                 std::shared_ptr<const Reachability> reachability, KnowledgeModule* knowledge,
                 EpisodeSettings settings, EpisodeHooks hooks)
    : robot_(robot),
      detector_(detector),
      segmenter_(segmenter),
      knowledge_(knowledge),
      settings_(ForRobot(std::move(settings), robot)),
      hooks_(std::move(hooks)),
      loop_(robot, detector, segmenter, std::move(reachability), settings_.loop) {}

void Episode::set_settings(const EpisodeSettings& settings) {
  settings_ = ForRobot(settings, robot_);
  LoopSettings loop = settings_.loop;
  loop.seed = object_.seed;
  loop_.set_settings(loop);
}

void Episode::Begin(const EpisodeObject& object) {
  object_ = object;
  steps_.clear();
  embedding_.clear();
  extra_views_.clear();
  result_ = EpisodeResult{};
  LoopSettings loop = settings_.loop;
  loop.seed = object.seed;
  loop_.set_settings(loop);
  int start_group = object.knowledge_group;
  const bool explored_labels = settings_.adapt.label_views == LabelViews::kExplored &&
                               settings_.adapt.views == AdaptViews::kMulti;
  if (knowledge_ || explored_labels) {
    // I_t1: the encoder's input, and a view the embodied labels may project into.
    const auto t0 = Clock::now();
    auto first = CaptureFirstFrame(robot_, MakeViewpoints(loop.viewpoints, object.target));
    result_.timings.first_view_ms = MsSince(t0);
    // The object's mask on I_t1: the encoder's object-centred crop and the labels' projection.
    if (first && !first->frame.depth.empty()) first->mask = segmenter_.Segment(first->frame);
    if (first && knowledge_ && !first->frame.rgb.empty()) {
      // f_I -> top entry -> OPNet's start group (docs/method.md §3); the strategy decides whether
      // the start group steers the visiting order, the retrieval itself always runs.
      result_.retrieval = knowledge_->Retrieve(first->frame.rgb, first->mask, embedding_);
      result_.timings.encode_ms = result_.retrieval.encode_ms;
      result_.timings.retrieve_ms = result_.retrieval.retrieve_ms;
    }
    if (first && explored_labels && !first->frame.depth.empty())
      extra_views_.push_back(std::move(*first));
    robot_.Home();
    if (knowledge_) start_group = result_.retrieval.predicted_group;
  }
  if (memory_) {
    // The network this object explores with and adapts from (docs/method.md §7).
    const StateDict* matched = nullptr;
    const RetrievalResult& r = result_.retrieval;
    if (knowledge_ && r.matched && r.entry >= 0)
      matched = knowledge_->pool().gnet(static_cast<size_t>(r.entry)).get();
    result_.start = memory_->Start(detector_.network(), matched, r.entry, r.entry_object);
  }
  loop_.BeginObject(object.name, object.category, object.target, start_group);
}

const StepRecord& Episode::Step() {
  const auto t0 = Clock::now();
  steps_.push_back(loop_.Step());
  result_.timings.explore_ms += MsSince(t0);
  if (hooks_.on_step) hooks_.on_step(steps_.back());
  return steps_.back();
}

AdaptReport Episode::Adapt(const std::vector<TrainingSample>& replay,
                           std::vector<TrainingSample>* samples) {
  AdaptSettings adapt = settings_.adapt;
  adapt.enabled = true;
  adapt.seed = object_.seed;
  return AdaptOnEpisode(detector_.network(), steps_, replay, adapt, hooks_.relabel, extra_views_,
                        samples);
}

EpisodeResult Episode::Finish(const std::vector<TrainingSample>& replay) {
  if (!loop_.done()) Fail(ErrorKind::kRuntime, "episode", "Finish before the loop is done");
  result_.summary = loop_.summary();
  if (hooks_.before_adapt) hooks_.before_adapt(steps_);

  // Test-time adaptation of GNet on the episode's pseudo-labels (docs/method.md §7).
  std::vector<TrainingSample> samples;
  if (settings_.adapt.enabled) {
    result_.adapt = Adapt(replay, &samples);
    result_.l_act = KeptLoss(result_.adapt);
    result_.timings.adapt_ms = result_.adapt.ms;
  } else {
    result_.adapt = AdaptReport{};
    result_.adapt.note = "adaptation disabled";
  }

  // Knowledge update: (f_I, best group) into the pool for every explored object, decided or not
  // (docs/method.md §3: recognising a revisit needs an entry for it); OPNet learns from decided
  // entries only.
  const EpisodeSummary& summary = result_.summary;
  if (knowledge_ && !embedding_.empty() && summary.views_visited > 0) {
    const auto t0 = Clock::now();
    KnowledgeEntry entry;
    entry.embedding = embedding_;
    entry.best_group = std::max(0, summary.best_group);  // -1: no view had a candidate
    entry.decided = summary.decided_grasp;
    entry.thumbnail = result_.retrieval.thumbnail;
    entry.t1_axis_degrees = result_.retrieval.t1_axis_degrees;
    entry.object = object_.name;
    entry.category = object_.category;
    entry.provenance = object_.provenance;
    // A grasp that did not lift says its labels were wrong: the network adapted on them is not
    // handed to the object's next visit (docs/method.md §7, "What the pool remembers").
    const bool remember =
        settings_.adapt.remember == PoolRemember::kAlways || summary.grasp_success;
    if (memory_ && settings_.adapt.mode == AdaptMode::kPool && remember)
      entry.gnet = std::make_shared<const StateDict>(detector_.network().ExportStateDict());
    result_.l_know = knowledge_->Learn(std::move(entry));
    result_.pool_added = true;
    result_.timings.knowledge_ms = MsSince(t0);
  }
  // The object's samples join the memory; the base is consolidated on all of them so far.
  if (memory_) {
    result_.consolidation = memory_->Remember(samples, replay, object_.seed);
    result_.timings.adapt_ms += result_.consolidation.ms;
  }
  return result_;
}

}  // namespace eta
