#include "engine/adapt/adaptation.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/adapt/embodied_labels.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/gnet/processing.hpp"

namespace eta {

const char* ToString(AdaptViews views) { return views == AdaptViews::kSingle ? "single" : "multi"; }

AdaptViews ParseAdaptViews(const std::string& text) {
  if (text == "single" || text == "single-view") return AdaptViews::kSingle;
  if (text == "multi" || text == "multi-view") return AdaptViews::kMulti;
  Fail(ErrorKind::kInvalid, "adapt views", "'" + text + "' is not single or multi");
}

const char* ToString(PseudoNegatives negatives) {
  return negatives == PseudoNegatives::kEverywhere ? "everywhere" : "off-object";
}

PseudoNegatives ParsePseudoNegatives(const std::string& text) {
  if (text == "everywhere") return PseudoNegatives::kEverywhere;
  if (text == "off-object") return PseudoNegatives::kOffObject;
  Fail(ErrorKind::kInvalid, "adapt negatives",
       "expected everywhere or off-object, got '" + text + "'");
}

const char* ToString(AdaptMode mode) {
  switch (mode) {
    case AdaptMode::kPool:
      return "pool";
    case AdaptMode::kConsolidate:
      return "consolidate";
    case AdaptMode::kContinual:
      return "continual";
    case AdaptMode::kEpisodic:
      return "episodic";
  }
  return "?";
}

AdaptMode ParseAdaptMode(const std::string& text) {
  for (AdaptMode m :
       {AdaptMode::kPool, AdaptMode::kConsolidate, AdaptMode::kContinual, AdaptMode::kEpisodic})
    if (text == ToString(m)) return m;
  Fail(ErrorKind::kInvalid, "adapt mode",
       "expected pool, consolidate, continual or episodic, got '" + text + "'");
}

const char* ToString(LabelViews views) {
  return views == LabelViews::kDecided ? "decided" : "explored";
}

LabelViews ParseLabelViews(const std::string& text) {
  if (text == "decided") return LabelViews::kDecided;
  if (text == "explored") return LabelViews::kExplored;
  Fail(ErrorKind::kInvalid, "adapt label views",
       "expected decided or explored, got '" + text + "'");
}

const char* ToString(AdaptConfirm confirm) {
  return confirm == AdaptConfirm::kNone ? "none" : "lift";
}

const char* ToString(PoolRemember remember) {
  return remember == PoolRemember::kLifted ? "lifted" : "always";
}

PoolRemember ParsePoolRemember(const std::string& text) {
  if (text == "lifted") return PoolRemember::kLifted;
  if (text == "always") return PoolRemember::kAlways;
  Fail(ErrorKind::kInvalid, "pool remember", "expected lifted or always, got '" + text + "'");
}

AdaptConfirm ParseAdaptConfirm(const std::string& text) {
  if (text == "none") return AdaptConfirm::kNone;
  if (text == "lift") return AdaptConfirm::kLift;
  Fail(ErrorKind::kInvalid, "adapt confirm", "expected none or lift, got '" + text + "'");
}

nlohmann::json ToJson(const AdaptSettings& s) {
  return {{"enabled", s.enabled},
          {"views", ToString(s.views)},
          {"learning_rate", s.learning_rate},
          {"steps", s.steps},
          {"trainable", ToString(s.trainable)},
          {"replay_samples", s.replay_samples},
          {"rollback", s.rollback},
          {"max_labels_per_view", s.max_labels_per_view},
          {"negatives", ToString(s.negatives)},
          {"source_guard_tolerance", s.source_guard_tolerance},
          {"mode", ToString(s.mode)},
          {"label_views", ToString(s.label_views)},
          {"confirm", ToString(s.confirm)},
          {"remember", ToString(s.remember)},
          {"consolidate_steps", s.consolidate_steps},
          {"consolidate_batch", s.consolidate_batch},
          {"buffer_views", s.buffer_views},
          {"consolidate_learning_rate", s.consolidate_learning_rate},
          {"seed", s.seed}};
}

nlohmann::json ToJson(const AdaptReport& r) {
  auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json losses = nlohmann::json::array();
  for (double v : r.step_losses) losses.push_back(finite(v));
  return {{"attempted", r.attempted},
          {"views", r.views},
          {"labels", r.labels},
          {"steps", r.steps},
          {"replay", r.replay},
          {"loss_before", finite(r.loss_before)},
          {"loss_after", finite(r.loss_after)},
          {"step_losses", losses},
          {"rolled_back", r.rolled_back},
          {"source_loss_before", finite(r.source_loss_before)},
          {"source_loss_after", finite(r.source_loss_after)},
          {"note", r.note},
          {"projected_views", r.projected_views},
          {"unconfirmed", r.unconfirmed},
          {"ms", r.ms}};
}

std::vector<ImageGrasp> AcceptedCandidates(const ViewDecision& decision, int max_labels) {
  std::vector<const CandidateRecord*> accepted;
  for (const auto& c : decision.candidates) {
    if (c.kept && std::isfinite(c.score.score) && c.score.score >= decision.epsilon)
      accepted.push_back(&c);
  }
  std::stable_sort(accepted.begin(), accepted.end(),
                   [](const CandidateRecord* a, const CandidateRecord* b) {
                     return a->score.score > b->score.score;
                   });
  std::vector<ImageGrasp> out;
  for (const auto* c : accepted) {
    if (static_cast<int>(out.size()) >= max_labels) break;
    out.push_back(c->grasp);
  }
  return out;
}

std::vector<PseudoLabelView> CollectPseudoLabels(const std::vector<StepRecord>& steps,
                                                 AdaptViews views, int max_labels_per_view) {
  std::vector<PseudoLabelView> out;
  for (const StepRecord& step : steps) {
    if (step.kind != StepKind::kView || step.frame.depth.empty()) continue;
    const bool grasp = step.decision.action == ViewAction::kGrasp;
    if (views == AdaptViews::kMulti && !grasp) continue;
    PseudoLabelView view;
    view.step_index = step.index;
    view.viewpoint = step.viewpoint;
    view.group = step.group;
    view.depth = step.frame.depth;
    view.rgb = step.frame.rgb;
    view.intrinsics = step.frame.intrinsics;
    view.pose = step.frame.pose;
    view.mask = step.mask;
    view.crop_origin = CentredCropOrigin(step.frame.depth.size());
    view.labels = AcceptedCandidates(step.decision, max_labels_per_view);
    if (!view.labels.empty()) out.push_back(std::move(view));
    if (views == AdaptViews::kSingle) break;  // the first visited view only
  }
  return out;
}

std::vector<PseudoLabelView> AdaptationViews(const std::vector<StepRecord>& steps,
                                             const std::vector<CapturedView>& extra_views,
                                             const AdaptSettings& settings,
                                             AdaptationViewCounts* counts) {
  AdaptationViewCounts unused;
  if (!counts) counts = &unused;
  *counts = {};
  std::vector<PseudoLabelView> views =
      CollectPseudoLabels(steps, settings.views, settings.max_labels_per_view);
  if (settings.confirm == AdaptConfirm::kLift) {
    // The view whose decision was executed: the last grasp-deciding view before the grasp step.
    int executed_view = -1;
    for (const StepRecord& step : steps) {
      if (step.kind == StepKind::kView && step.decision.action == ViewAction::kGrasp)
        executed_view = step.index;
      if (step.kind == StepKind::kGrasp && step.outcome && step.outcome->attempted &&
          !step.outcome->success) {
        const size_t before = views.size();
        views.erase(
            std::remove_if(views.begin(), views.end(),
                           [&](const PseudoLabelView& v) { return v.step_index == executed_view; }),
            views.end());
        if (views.size() < before) counts->unconfirmed = true;
      }
    }
  }
  if (settings.label_views != LabelViews::kExplored || settings.views != AdaptViews::kMulti ||
      views.empty())
    return views;
  // Every captured view not already labelled, in capture order (the loop's steps, then t1 when it
  // was captured apart and no step visited its viewpoint).
  struct Target {
    const Frame* frame;
    const cv::Mat* mask;
    int step_index, viewpoint, group;
  };
  std::vector<Target> targets;
  const auto labelled = [&](int step_index) {
    for (const auto& v : views)
      if (v.step_index == step_index) return true;
    return false;
  };
  std::vector<int> visited;
  for (const StepRecord& step : steps) {
    if (step.kind != StepKind::kView || step.frame.depth.empty()) continue;
    visited.push_back(step.viewpoint);
    if (!labelled(step.index))
      targets.push_back({&step.frame, &step.mask, step.index, step.viewpoint, step.group});
  }
  for (const CapturedView& extra : extra_views) {
    if (extra.frame.depth.empty() ||
        std::find(visited.begin(), visited.end(), extra.viewpoint) != visited.end())
      continue;
    targets.push_back({&extra.frame, &extra.mask, -1, extra.viewpoint, -1});
  }
  std::map<int, const StepRecord*> by_index;
  for (const StepRecord& step : steps) by_index[step.index] = &step;
  const std::vector<PseudoLabelView> sources = views;
  for (const Target& target : targets) {
    PseudoLabelView view;
    view.step_index = target.step_index;
    view.viewpoint = target.viewpoint;
    view.group = target.group;
    view.depth = target.frame->depth;
    view.rgb = target.frame->rgb;
    view.intrinsics = target.frame->intrinsics;
    view.pose = target.frame->pose;
    view.mask = *target.mask;
    view.crop_origin = CentredCropOrigin(target.frame->depth.size());
    for (const PseudoLabelView& source : sources) {
      const Frame& from = by_index.at(source.step_index)->frame;
      for (const ImageGrasp& label : source.labels) {
        if (static_cast<int>(view.labels.size()) >= settings.max_labels_per_view) break;
        if (auto projected = ProjectLabel(label, from, *target.frame, *target.mask))
          view.labels.push_back(*projected);
      }
    }
    if (!view.labels.empty()) {
      views.push_back(std::move(view));
      ++counts->projected_views;
    }
  }
  return views;
}

std::vector<TrainingSample> MakePseudoLabelSamples(const std::vector<PseudoLabelView>& views,
                                                   int channels, PseudoNegatives negatives) {
  std::vector<TrainingSample> samples;
  for (const auto& v : views) {
    TrainingSample sample = MakeTrainingSample(v.depth, v.crop_origin, v.rgb, channels, v.labels);
    if (negatives == PseudoNegatives::kOffObject && !v.mask.empty()) {
      // Weight 0 on the object's pixels of the window, 1 off it and on every labelled pixel.
      const cv::Rect window(v.crop_origin,
                            cv::Size(GraspNetwork::kInputSize, GraspNetwork::kInputSize));
      const cv::Rect inside = window & cv::Rect(cv::Point(0, 0), v.mask.size());
      cv::Mat on_object = cv::Mat::zeros(window.size(), CV_8UC1);
      if (inside.area() > 0) {
        v.mask(inside).copyTo(on_object(inside - v.crop_origin));
      }
      sample.loss_weight = cv::Mat::ones(window.size(), CV_32FC1);
      sample.loss_weight.setTo(0.0f, on_object);
      sample.loss_weight.setTo(1.0f, sample.targets.quality > 0.0f);
    }
    samples.push_back(std::move(sample));
  }
  return samples;
}

AdaptReport AdaptGnet(GraspNetwork& network, const std::vector<TrainingSample>& pseudo,
                      const std::vector<TrainingSample>& replay, const AdaptSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  AdaptReport report;
  report.views = static_cast<int>(pseudo.size());
  if (!settings.enabled) {
    report.note = "adaptation disabled";
    return report;
  }
  if (pseudo.empty()) {
    report.note = "no pseudo-labels";
    return report;
  }
  if (!(settings.learning_rate > 0) || settings.steps < 1) {
    Fail(ErrorKind::kInvalid, "adapt", "learning_rate > 0 and steps >= 1 required");
  }
  report.attempted = true;
  std::vector<const TrainingSample*> own;
  for (const auto& s : pseudo) own.push_back(&s);
  GraspNetwork previous = network.Clone();
  std::mt19937_64 rng(settings.seed * 0x9E3779B97F4A7C15ull + 11);
  std::string failure;
  {
    TrainerSettings ts;
    ts.learning_rate = settings.learning_rate;
    ts.batch_size = static_cast<int>(pseudo.size());
    ts.trainable = settings.trainable;
    ts.seed = settings.seed;
    GnetTrainer trainer(network, ts);
    // The forgetting guard's fixed source samples (drawn once per object, by the seed).
    std::vector<const TrainingSample*> source_guard;
    if (settings.source_guard_tolerance >= 0 && !replay.empty()) {
      std::mt19937_64 pick(settings.seed * 0x2545F4914F6CDD1Dull + 7);
      for (int i = 0; i < std::min<int>(kSourceGuardSamples, static_cast<int>(replay.size())); ++i)
        source_guard.push_back(
            &replay[std::uniform_int_distribution<size_t>(0, replay.size() - 1)(pick)]);
    }
    try {
      report.loss_before = trainer.Evaluate(own).total;
      if (!source_guard.empty()) report.source_loss_before = trainer.Evaluate(source_guard).total;
      const int replay_count = replay.empty() ? 0 : std::max(0, settings.replay_samples);
      for (int step = 0; step < settings.steps; ++step) {
        std::vector<const TrainingSample*> batch = own;
        for (int r = 0; r < replay_count; ++r) {
          batch.push_back(
              &replay[std::uniform_int_distribution<size_t>(0, replay.size() - 1)(rng)]);
        }
        report.replay = replay_count;
        report.step_losses.push_back(trainer.Step(batch).total);
        ++report.steps;
      }
      report.loss_after = trainer.Evaluate(own).total;
      if (!source_guard.empty()) report.source_loss_after = trainer.Evaluate(source_guard).total;
    } catch (const Error& error) {
      failure = std::string("update failed: ") + error.what();
      report.loss_after = std::numeric_limits<double>::quiet_NaN();
    }
  }
  if (!failure.empty()) {
    report.note = failure;
  } else if (!std::isfinite(report.loss_after)) {
    report.note = "L_act after the update is not finite";
  } else if (report.loss_after > report.loss_before) {
    report.note = "L_act rose on the pseudo-labels";
  } else if (report.source_loss_before > 0 &&
             report.source_loss_after >
                 report.source_loss_before * (1.0 + settings.source_guard_tolerance)) {
    report.note = "the loss on source samples rose by " +
                  std::to_string(static_cast<int>(std::lround(
                      100.0 * (report.source_loss_after / report.source_loss_before - 1.0)))) +
                  " %";
  }
  if (!report.note.empty() && (settings.rollback || !failure.empty())) {
    network = std::move(previous);
    report.rolled_back = true;
  }
  report.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

AdaptReport AdaptOnEpisode(GraspNetwork& network, const std::vector<StepRecord>& steps,
                           const std::vector<TrainingSample>& replay, const AdaptSettings& settings,
                           const Relabel& relabel, const std::vector<CapturedView>& extra_views,
                           std::vector<TrainingSample>* samples_out) {
  AdaptationViewCounts counts;
  auto views = AdaptationViews(steps, extra_views, settings, &counts);
  if (relabel) {
    relabel(views);
    views.erase(std::remove_if(views.begin(), views.end(),
                               [](const PseudoLabelView& v) { return v.labels.empty(); }),
                views.end());
  }
  const auto samples =
      MakePseudoLabelSamples(views, network.info().input_channels, settings.negatives);
  AdaptReport report = AdaptGnet(network, samples, replay, settings);
  for (const auto& v : views) report.labels += static_cast<int>(v.labels.size());
  report.projected_views = counts.projected_views;
  report.unconfirmed = counts.unconfirmed;
  if (report.note == "no pseudo-labels" && counts.unconfirmed)
    report.note = "the executed grasp did not lift (its labels were dropped)";
  if (samples_out) *samples_out = samples;
  return report;
}

std::string GnetCheckpointBytes(const GraspNetwork& network) {
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("eta_gnet_" + std::to_string(getpid()) + "_" +
                    std::to_string(reinterpret_cast<uintptr_t>(&network)) + ".pt");
  network.Save(tmp);
  std::string bytes = ReadFile(tmp);
  std::filesystem::remove(tmp);
  return bytes;
}

}  // namespace eta
