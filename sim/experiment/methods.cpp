#include "sim/experiment/methods.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <system_error>

#include "engine/assess/assessor.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/progress.hpp"
#include "engine/dataset/dataset.hpp"
#include "engine/eval/rectangle_metric.hpp"
#include "engine/explore/start_strategy.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/gnet/processing.hpp"
#include "engine/gnet/trainer.hpp"
#include "sim/scenario/continual_runner.hpp"
#include "sim/truth/antipodal.hpp"
#include "sim/truth/dataset_generator.hpp"
#include "sim/truth/scenario_truth.hpp"

namespace eta::sim {
namespace fs = std::filesystem;

std::vector<std::string> TargetSequence(const ObjectCatalogue& catalogue, int count) {
  std::vector<std::string> names;
  for (const auto& entry : catalogue.InSet(ObjectSet::kTarget)) names.push_back(entry.name);
  if (count < 1 || static_cast<size_t>(count) > names.size()) {
    Fail(ErrorKind::kInvalid, "--objects",
         "the catalogue has " + std::to_string(names.size()) + " target objects; asked for " +
             std::to_string(count));
  }
  names.resize(static_cast<size_t>(count));
  return names;
}

fs::path PretrainedWeights(const BenchEnvironment& env, DomainSetting setting) {
  const bool cross = setting == DomainSetting::kCrossDomain;
  const fs::path weights = cross ? env.source_weights : env.same_domain_weights;
  std::error_code ec;
  if (!fs::is_regular_file(weights, ec)) {
    Fail(ErrorKind::kNotFound, weights.string(),
         cross ? "source-domain GG-CNN weights missing (assets/models/README.md: how to train "
                 "ggcnn_source.pt); pass --weights FILE"
               : "same-domain GG-CNN weights missing (assets/models/README.md: how to train "
                 "ggcnn_target_env.pt); pass --same-domain-weights FILE");
  }
  return weights;
}

GraspDetector LoadDetectorOrFail(const fs::path& weights) {
  if (!fs::exists(weights)) {
    Fail(ErrorKind::kNotFound, weights.string(),
         "GG-CNN weights not found; pass --weights FILE (a project checkpoint or a PyTorch state "
         "dict)");
  }
  return GraspDetector::Load(weights);
}

std::optional<ImageEncoder> LoadEncoderFor(bool use_knowledge, const fs::path& path) {
  if (!use_knowledge) return std::nullopt;
  if (!fs::exists(path)) {
    Fail(ErrorKind::kNotFound, path.string(),
         "encoder weights not found; pass --encoder FILE (a project checkpoint or a torchvision "
         "ResNet-18/34 state dict) or --no-knowledge");
  }
  return ImageEncoder::Load(path);
}

namespace {

fs::path CacheDir(const BenchEnvironment& env) {
  return env.cache.empty() ? env.out / "cache" : env.cache;
}

Scenario MakeTargetScenario(const BenchEnvironment& env, const std::string& object,
                            uint64_t scenario_seed) {
  ScenarioSettings settings;
  settings.domain = Domain::kTarget;
  settings.object = object;
  settings.seed = scenario_seed;
  settings.gripper_max_opening_m = env.loop.assess.embodied.gripper_max_opening_m;
  settings.finger_depth_m = env.loop.assess.embodied.finger_depth_m;
  return Scenario(*env.catalogue, *env.meshes, settings);
}

// A dataset folder generated once (the marker file "complete" says so; a partial one is redone).
GraspDataset CachedDataset(const fs::path& folder, const DatasetSettings& settings,
                           const BenchEnvironment& env, const std::string& label) {
  std::error_code ec;
  if (!fs::is_regular_file(folder / "complete", ec)) {
    fs::remove_all(folder, ec);
    ProgressBar bar("  " + label, settings.count, env.progress);
    const auto report = GenerateDataset(*env.catalogue, *env.meshes, settings, folder,
                                        [&](int done, int) { bar.Update(done); });
    if (report.written == 0) {
      Fail(ErrorKind::kRuntime, folder.string(), "no ground-truth sample could be generated");
    }
    WriteFileAtomic(folder / "complete", std::to_string(report.written) + " samples\n");
  }
  return GraspDataset::Open(folder);
}

TrainingSample SampleFrom(const DatasetSample& sample, int channels) {
  std::vector<ImageGrasp> labels;
  for (const auto& rectangle : sample.rectangles) labels.push_back(FromRectangle(rectangle));
  return MakeTrainingSample(sample.depth, CentredCropOrigin(sample.depth.size()), sample.rgb,
                            channels, labels);
}

// Top-1 accuracy on dataset samples (the reference post-processing, centred crop).
double DatasetAccuracy(GraspDetector& detector, const std::vector<DatasetSample>& samples) {
  if (samples.empty()) return 0.0;
  int correct = 0;
  for (const auto& sample : samples) {
    const auto top = detector.Predict(sample.depth, std::nullopt, sample.rgb, 1);
    if (!top.empty() && MatchGrasp(top.front(), sample.rectangles).correct) ++correct;
  }
  return static_cast<double>(correct) / static_cast<double>(samples.size());
}

double ParseNumber(const std::string& text, const std::string& field, const std::string& all) {
  try {
    size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size() && std::isfinite(value)) return value;
  } catch (const std::exception&) {
  }
  Fail(ErrorKind::kInvalid, "adaptation configuration '" + all + "'",
       field + ": expected a number, got '" + text + "'");
}

}  // namespace

std::vector<std::string> ValidationSequence(const ObjectCatalogue& catalogue, int count) {
  std::vector<std::string> names;
  for (const auto& entry : catalogue.InSet(ObjectSet::kValidation)) names.push_back(entry.name);
  if (count < 1 || static_cast<size_t>(count) > names.size()) {
    Fail(ErrorKind::kInvalid, "--objects",
         catalogue.source().string() + " has " + std::to_string(names.size()) +
             " validation objects (set \"validation\"); asked for " + std::to_string(count));
  }
  names.resize(static_cast<size_t>(count));
  return names;
}

ObjectOutcome FirstViewOutcome(const BenchEnvironment& env, const std::string& object,
                               uint64_t scenario_seed, GraspDetector& detector) {
  Scenario scenario = MakeTargetScenario(env, object, scenario_seed);
  ObjectOutcome outcome;
  outcome.object = object;
  outcome.category = scenario.object().category;
  const Eigen::Isometry3d pose = scenario.scene().ObjectPose(scenario.object_id());
  const auto truth = env.truth_cache
                         ? env.truth_cache->Get(scenario, scenario_seed, pose, env.truth)
                         : ScenarioTruthGrasps(scenario, scenario_seed, env.truth);
  const auto viewpoints = MakeViewpoints(env.loop.viewpoints, scenario.ObjectCentre());
  Robot& robot = scenario.robot();
  const Evaluation evaluation = CaptureEvaluation(robot, viewpoints, truth, env.eval_views);
  const NetworkScore score = ScoreNetwork(detector, evaluation);
  outcome.eval_views = score.views;
  outcome.correct = outcome.correct_before = score.correct;
  if (evaluation.views.empty()) return outcome;  // no reachable view: wrong, nothing executed
  outcome.truth_rectangles = static_cast<int>(evaluation.views.front().truth.size());
  // Robot level: GG-CNN as published executes its top-1 on t1.
  outcome.steps = 1;
  const ImageGrasp& top = score.top1.front();
  if (!(top.width > 0.0)) return outcome;  // no peak above the threshold
  outcome.decided = true;
  outcome.ee = 1.0;
  outcome.rect_correct = score.view_correct.front();
  const Frame& frame = evaluation.views.front().frame;
  const double depth =
      DepthAtPixel(frame.depth, top.centre(), env.loop.assess.quality.depth_window_px);
  const auto camera_grasp = ToCameraGrasp(top, depth, frame.intrinsics);
  if (!camera_grasp) return outcome;
  const EmbodiedParameters& e = env.loop.assess.embodied;
  const WorldGrasp world = ExecutableGrasp(*camera_grasp, frame.pose, e.grasp_approach,
                                           robot.max_opening_m(), e.approach_margin_m);
  const GraspOutcome executed = robot.ExecuteGrasp(world);
  outcome.success = executed.success;
  outcome.grasp_result = executed.result;
  return outcome;
}

GraspDetector FinetuneOnGroundTruth(const BenchEnvironment& env, const BenchUnit& unit,
                                    const GraspDetector& detector) {
  const std::string labels = env.finetune_geometric_labels > 0
                                 ? "_annot" + std::to_string(env.finetune_geometric_labels)
                                 : "_checked";
  // One network per setting and object count: the training placements do not depend on the seed.
  const std::string name = std::string("finetune-gt_") + ToString(unit.setting) + "_n" +
                           std::to_string(unit.objects) + labels + "_v" +
                           std::to_string(env.finetune_views_per_object);
  const fs::path cache = CacheDir(env);
  const fs::path weights = cache / (name + ".pt");
  std::error_code ec;
  if (fs::is_regular_file(weights, ec)) {
    return GraspDetector::Load(weights, detector.peak_settings());
  }
  // Annotated target-environment views of the test objects at placements of other seed streams
  // (dataset seeds never coincide with ObjectSeed's): training views and held-out placements.
  DatasetSettings settings;
  settings.domain = Domain::kTarget;
  settings.objects = TargetSequence(*env.catalogue, unit.objects);
  settings.count = unit.objects * env.finetune_views_per_object;
  settings.seed = 0x5eed0000ULL;
  settings.geometric_labels = env.finetune_geometric_labels;
  settings.annotator_labels = true;
  const GraspDataset train_set = CachedDataset(cache / name, settings, env, "finetune-gt data");
  settings.count = unit.objects;
  settings.seed = 0x5eed1000ULL;
  const GraspDataset heldout_set =
      CachedDataset(cache / (name + "_heldout"), settings, env, "finetune-gt held-out");
  GraspDetector tuned = detector.Clone();
  const int channels = tuned.network().info().input_channels;
  std::vector<TrainingSample> samples;
  std::vector<DatasetSample> train_views, heldout_views;
  for (size_t i = 0; i < train_set.size(); ++i) {
    train_views.push_back(train_set.Load(i, channels == 4));
    samples.push_back(SampleFrom(train_views.back(), channels));
  }
  for (size_t i = 0; i < heldout_set.size(); ++i)
    heldout_views.push_back(heldout_set.Load(i, channels == 4));

  TrainerSettings trainer_settings;
  trainer_settings.learning_rate = env.finetune_learning_rate;
  trainer_settings.seed = 0;
  GnetTrainer trainer(tuned.network(), trainer_settings);
  nlohmann::json curve = nlohmann::json::array();
  const double start = DatasetAccuracy(tuned, heldout_views);
  curve.push_back({{"steps", 0},
                   {"heldout_accuracy", start},
                   {"train_accuracy", DatasetAccuracy(tuned, train_views)}});
  double best = start;
  int best_steps = 0, since_best = 0;
  GraspNetwork best_network = tuned.network().Clone();
  ProgressBar bar("  finetune-gt training", env.finetune_max_steps, env.progress);
  for (int steps = 0; steps < env.finetune_max_steps && since_best < env.finetune_patience;) {
    const int round = std::min(env.finetune_round_steps, env.finetune_max_steps - steps);
    trainer.Fit(samples, round, [&](int step, const LossTerms& loss) {
      char note[64];
      std::snprintf(note, sizeof(note), "loss %.4f, best held-out %.3f", loss.total, best);
      bar.Update(steps + step + 1, note);
      return true;
    });
    steps += round;
    const double heldout = DatasetAccuracy(tuned, heldout_views);
    curve.push_back({{"steps", steps},
                     {"heldout_accuracy", heldout},
                     {"train_accuracy", DatasetAccuracy(tuned, train_views)}});
    if (heldout > best) {
      best = heldout;
      best_steps = steps;
      since_best = 0;
      best_network = tuned.network().Clone();
    } else {
      ++since_best;
    }
  }
  GraspDetector chosen(std::move(best_network), detector.peak_settings());
  auto& info = chosen.network().mutable_info();
  info.training_data = info.training_data + " + finetune on " + (cache / name).string() + " (" +
                       std::to_string(best_steps) + " steps)";
  WriteFileAtomic(cache / (name + ".curve.json"),
                  nlohmann::json({{"chosen_steps", best_steps},
                                  {"heldout_accuracy", best},
                                  {"train_accuracy", DatasetAccuracy(chosen, train_views)},
                                  {"curve", curve}})
                          .dump(1) +
                      "\n");
  chosen.network().Save(weights);
  return chosen;
}

SourceSamples LoadSourceSamples(const BenchEnvironment& env, int channels) {
  DatasetSettings settings;
  settings.domain = Domain::kSource;
  settings.count = env.source_replay_samples + env.source_split_samples;
  settings.seed = 0x50c0000ULL;
  settings.geometric_labels =
      env.finetune_geometric_labels > 0 ? env.finetune_geometric_labels : 80;
  settings.annotator_labels = true;
  const fs::path folder = CacheDir(env) / ("source_samples_" + std::to_string(settings.count) +
                                           "_annot" + std::to_string(settings.geometric_labels));
  const GraspDataset dataset = CachedDataset(folder, settings, env, "source samples");
  SourceSamples out;
  for (size_t i = 0; i < dataset.size(); ++i) {
    DatasetSample sample = dataset.Load(i, true);
    if (static_cast<int>(i) < env.source_replay_samples) {
      out.replay.push_back(SampleFrom(sample, channels));
    } else {
      out.split.push_back(std::move(sample));
    }
  }
  return out;
}

SourceSamples LoadSourceSamples(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                                const fs::path& folder, int channels, int replay, int split,
                                bool progress) {
  BenchEnvironment env;
  env.catalogue = &catalogue;
  env.meshes = &meshes;
  env.out = env.cache = folder;
  env.source_replay_samples = replay;
  env.source_split_samples = split;
  env.progress = progress;
  return LoadSourceSamples(env, channels);
}

double SourceSplitAccuracy(GraspDetector& detector, const SourceSamples& samples) {
  return DatasetAccuracy(detector, samples.split);
}

AdaptSettings ParseAdaptConfiguration(const std::string& text, const AdaptSettings& base) {
  AdaptSettings adapt = base;
  if (text == "none") {
    adapt.enabled = false;
    return adapt;
  }
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t slash = text.find('/', start);
    fields.push_back(
        text.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  adapt.enabled = true;
  if (text.find('=') != std::string::npos) {
    // Keyed: only the named settings change, e.g. "mode=pool/trainable=decoder/steps=30".
    for (const std::string& field : fields) {
      const size_t eq = field.find('=');
      if (eq == std::string::npos)
        Fail(ErrorKind::kInvalid, "adaptation configuration '" + text + "'",
             "field '" + field + "' is not key=value");
      const std::string key = field.substr(0, eq), value = field.substr(eq + 1);
      if (key == "mode")
        adapt.mode = ParseAdaptMode(value);
      else if (key == "trainable")
        adapt.trainable = ParseTrainableSet(value);
      else if (key == "lr")
        adapt.learning_rate = ParseNumber(value, key, text);
      else if (key == "steps")
        adapt.steps = static_cast<int>(ParseNumber(value, key, text));
      else if (key == "replay")
        adapt.replay_samples = static_cast<int>(ParseNumber(value, key, text));
      else if (key == "labels")
        adapt.max_labels_per_view = static_cast<int>(ParseNumber(value, key, text));
      else if (key == "guard")
        adapt.source_guard_tolerance = ParseNumber(value, key, text);
      else if (key == "negatives")
        adapt.negatives = ParsePseudoNegatives(value);
      else if (key == "label-views")
        adapt.label_views = ParseLabelViews(value);
      else if (key == "confirm")
        adapt.confirm = ParseAdaptConfirm(value);
      else if (key == "remember")
        adapt.remember = ParsePoolRemember(value);
      else if (key == "csteps")
        adapt.consolidate_steps = static_cast<int>(ParseNumber(value, key, text));
      else if (key == "cbatch")
        adapt.consolidate_batch = static_cast<int>(ParseNumber(value, key, text));
      else if (key == "buffer")
        adapt.buffer_views = static_cast<int>(ParseNumber(value, key, text));
      else if (key == "clr")
        adapt.consolidate_learning_rate = ParseNumber(value, key, text);
      else
        Fail(ErrorKind::kInvalid, "adaptation configuration '" + text + "'",
             "unknown key '" + key +
                 "' (mode, trainable, lr, steps, replay, labels, guard, negatives, label-views, "
                 "confirm, remember, csteps, cbatch, buffer, clr)");
    }
  } else if (fields.size() == 7) {
    adapt.trainable = ParseTrainableSet(fields[0]);
    adapt.learning_rate = ParseNumber(fields[1], "learning rate", text);
    adapt.steps = static_cast<int>(ParseNumber(fields[2], "steps", text));
    adapt.replay_samples = static_cast<int>(ParseNumber(fields[3], "replay", text));
    adapt.max_labels_per_view = static_cast<int>(ParseNumber(fields[4], "labels", text));
    adapt.source_guard_tolerance = ParseNumber(fields[5], "guard", text);
    adapt.negatives = ParsePseudoNegatives(fields[6]);
  } else {
    Fail(ErrorKind::kInvalid, "adaptation configuration '" + text + "'",
         "expected none, key=value/... or trainable/lr/steps/replay/labels/guard/negatives (7 "
         "fields), got " +
             std::to_string(fields.size()));
  }
  if (!(adapt.learning_rate > 0) || adapt.steps < 1 || adapt.replay_samples < 0 ||
      adapt.max_labels_per_view < 1 || adapt.consolidate_steps < 0 || adapt.consolidate_batch < 1 ||
      adapt.buffer_views < 1) {
    Fail(
        ErrorKind::kInvalid, "adaptation configuration '" + text + "'",
        "need lr > 0, steps >= 1, replay >= 0, labels >= 1, csteps >= 0, cbatch >= 1, buffer >= 1");
  }
  return adapt;
}

UnitResult EtaOutcomes(const BenchEnvironment& env, DomainSetting setting, uint64_t seed,
                       const std::vector<std::string>& objects, const EtaRun& run) {
  ContinualSettings settings;
  settings.domain = Domain::kTarget;
  settings.seed = seed;
  settings.loop = run.loop;
  settings.use_knowledge = run.strategy == StartStrategy::kKnowledge;
  if (!settings.use_knowledge) settings.loop.strategy = run.strategy;
  settings.adapt = run.adapt;
  settings.undecided_start = run.undecided_start;
  settings.adapt.views =
      run.method == Method::kEtaSingle ? AdaptViews::kSingle : AdaptViews::kMulti;
  settings.adapt.seed = seed;
  settings.oracle = run.method == Method::kEtaOracle;
  settings.keep_evaluations = run.measure_forgetting;
  settings.eval_views = env.eval_views;
  settings.truth = env.truth;
  settings.gripper_max_opening_m = run.loop.assess.embodied.gripper_max_opening_m;
  ContinualRunner runner(*env.catalogue, *env.meshes,
                         GraspDetector::Load(PretrainedWeights(env, setting)),
                         LoadEncoderFor(settings.use_knowledge, env.encoder_weights), settings);
  runner.SetTruthCache(env.truth_cache);
  UnitResult result;
  std::optional<SourceSamples> source;
  const bool replays = settings.adapt.enabled && (settings.adapt.replay_samples > 0 ||
                                                  settings.adapt.source_guard_tolerance >= 0);
  if (replays || run.measure_forgetting) {
    source = LoadSourceSamples(env, runner.detector().network().info().input_channels);
    if (replays) runner.SetReplaySamples(source->replay);
    if (run.measure_forgetting)
      result.source_accuracy_before = SourceSplitAccuracy(runner.detector(), *source);
  }
  ProgressBar bar(
      std::string("  ") + ToString(run.method) + " " + std::string(ToString(run.strategy)),
      static_cast<int>(objects.size()), env.progress);
  std::map<std::string, int> visits;
  runner.Run(objects, [&](const ObjectEpisode& r) {
    ObjectOutcome o;
    o.object = r.object;
    o.category = r.category;
    o.visit = ++visits[r.object];
    o.eval_views = r.after.views;
    o.correct = r.after.correct;
    o.correct_before = r.before.correct;
    o.top1_changed = r.top1_changed;
    o.truth_rectangles = r.truth_rectangles_t1;
    o.rect_correct = r.rect_correct;
    o.success = r.summary.grasp_success;
    o.grasp_result = r.summary.grasp_result;
    o.decided = r.summary.decided_grasp;
    o.steps = r.summary.views_visited;
    o.grasp_group = r.summary.decided_grasp ? r.summary.grasp_group : -1;
    o.ee = r.summary.ee();
    if (r.retrieval.queried) {
      o.retrieval = r.retrieval.matched ? "matched" : "new";
      o.similarity = r.retrieval.similarity;
      o.retrieved_object = r.retrieval.entry_object;
      o.retrieved_category = r.retrieval.entry_category;
      o.predicted_group = r.retrieval.predicted_group;
    }
    o.adapted = r.adapt.attempted && !r.adapt.rolled_back;
    o.adapt_loss_before = r.adapt.loss_before;
    o.adapt_loss_after = r.adapt.loss_after;
    o.adapt_rolled_back = r.adapt.rolled_back;
    o.pseudo_labels = r.pseudo_labels;
    o.pseudo_labels_correct = r.pseudo_labels_correct;
    o.adapt_ms = r.adapt.ms + r.consolidation.ms;
    o.start_network = r.start.Describe();
    result.objects.push_back(o);
    bar.Update(static_cast<int>(result.objects.size()), r.object);
  });
  if (run.measure_forgetting) {
    const std::vector<NetworkScore> end = runner.ScoreEarlierObjects();
    for (size_t i = 0; i < end.size() && i < result.objects.size(); ++i)
      result.objects[i].correct_end = end[i].views > 0 && end[i].view_correct.front() ? 1 : 0;
    result.source_accuracy_after = SourceSplitAccuracy(runner.detector(), *source);
  }
  return result;
}

UnitResult RunUnit(const BenchEnvironment& env, const BenchUnit& unit, int number, int total) {
  const auto start = std::chrono::steady_clock::now();
  const auto objects = unit.validation ? ValidationSequence(*env.catalogue, unit.objects)
                                       : TargetSequence(*env.catalogue, unit.objects);
  std::fprintf(stderr, "unit %d/%d %s\n", number, total, unit.id().c_str());
  UnitResult result;
  switch (unit.method) {
    case Method::kBaseline:
    case Method::kFinetuneGt: {
      GraspDetector pretrained = GraspDetector::Load(PretrainedWeights(env, unit.setting));
      GraspDetector detector = unit.method == Method::kBaseline
                                   ? std::move(pretrained)
                                   : FinetuneOnGroundTruth(env, unit, pretrained);
      ProgressBar bar(std::string("  ") + ToString(unit.method), static_cast<int>(objects.size()),
                      env.progress);
      for (size_t i = 0; i < objects.size(); ++i) {
        result.objects.push_back(FirstViewOutcome(
            env, objects[i], ObjectSeed(unit.seed, static_cast<int>(i)), detector));
        bar.Update(static_cast<int>(i + 1), objects[i]);
      }
      break;
    }
    case Method::kEtaSingle:
    case Method::kEtaMulti:
    case Method::kEtaOracle: {
      std::vector<std::string> sequence = objects;
      // Each object met twice: the revisit and strategy ablations report the second visit too.
      if (unit.kind == ExperimentKind::kRevisit || unit.kind == ExperimentKind::kAdaptation ||
          unit.kind == ExperimentKind::kStrategies) {
        sequence.insert(sequence.end(), objects.begin(), objects.end());
      }
      EtaRun run;
      run.method = unit.method;
      run.loop = env.loop;
      run.adapt = env.adapt;
      run.undecided_start = env.undecided_start;
      if (unit.kind == ExperimentKind::kStrategies) run.strategy = ParseStartStrategy(unit.value);
      if (unit.kind == ExperimentKind::kEpsilon)
        run.loop.assess.quality.epsilon = std::stod(unit.value);
      if (unit.kind == ExperimentKind::kWidth)
        run.loop.assess.embodied.width_rule = ParseWidthRule(unit.value, "width ablation value");
      if (unit.kind == ExperimentKind::kAdaptation) {
        run.adapt = ParseAdaptConfiguration(unit.value, env.adapt);
        run.measure_forgetting = true;
      }
      result = EtaOutcomes(env, unit.setting, unit.seed, sequence, run);
      break;
    }
  }
  result.unit = unit;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void CheckRunConfig(const BenchEnvironment& env) {
  nlohmann::json config = {{"loop", ToJson(env.loop)},
                           {"source_weights", env.source_weights.filename().string()},
                           {"same_domain_weights", env.same_domain_weights.filename().string()},
                           {"encoder", env.encoder_weights.filename().string()},
                           {"eval_views", ToString(env.eval_views)},
                           {"truth", TruthSettingsKey(env.truth)},
                           {"adapt", ToJson(env.adapt)},
                           {"undecided_start", std::string(ToString(env.undecided_start))},
                           {"finetune_round_steps", env.finetune_round_steps},
                           {"finetune_patience", env.finetune_patience},
                           {"finetune_max_steps", env.finetune_max_steps},
                           {"finetune_views_per_object", env.finetune_views_per_object},
                           {"finetune_learning_rate", env.finetune_learning_rate},
                           {"finetune_geometric_labels", env.finetune_geometric_labels}};
  const fs::path file = env.out / "config.json";
  std::error_code ec;
  if (fs::is_regular_file(file, ec)) {
    nlohmann::json recorded;
    try {
      recorded = nlohmann::json::parse(ReadFile(file));
    } catch (const nlohmann::json::exception& e) {
      Fail(ErrorKind::kParse, file.string(), std::string("corrupt run configuration: ") + e.what());
    }
    if (recorded != config) {
      Fail(ErrorKind::kInvalid, file.string(),
           "this folder holds results of a run with other settings (weights, loop, finetune); "
           "use another --out");
    }
    return;
  }
  WriteFileAtomic(file, config.dump(1) + "\n");
}

}  // namespace eta::sim
