#include "sim/experiment/methods.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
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

ObjectOutcome FirstViewOutcome(const BenchEnvironment& env, const std::string& object,
                               uint64_t scenario_seed, GraspDetector& detector) {
  ScenarioSettings settings;
  settings.domain = Domain::kTarget;
  settings.object = object;
  settings.seed = scenario_seed;
  settings.gripper_max_opening_m = env.loop.assess.embodied.gripper_max_opening_m;
  Scenario scenario(*env.catalogue, *env.meshes, settings);
  ObjectOutcome outcome;
  outcome.object = object;
  outcome.category = scenario.object().category;
  const auto truth = ScenarioTruthGrasps(scenario, scenario_seed);
  const auto viewpoints = MakeViewpoints(env.loop.viewpoints, scenario.ObjectCentre());
  Robot& robot = scenario.robot();
  if (viewpoints.empty() || !robot.MoveCameraTo(viewpoints.front().pose).ok) return outcome;
  const Frame frame = robot.camera().Capture();
  const auto grasps = detector.Predict(frame.depth, std::nullopt, frame.rgb, 1);
  outcome.steps = 1;
  if (grasps.empty()) return outcome;  // no peak above the threshold: wrong, nothing to execute
  outcome.decided = true;
  outcome.ee = 1.0;
  const auto rectangles = ProjectTruthGrasps(truth, frame.intrinsics, frame.pose);
  outcome.rect_correct = MatchGrasp(grasps.front(), rectangles).correct;
  const double depth =
      DepthAtPixel(frame.depth, grasps.front().centre(), env.loop.assess.quality.depth_window_px);
  const auto camera_grasp = ToCameraGrasp(grasps.front(), depth, frame.intrinsics);
  if (!camera_grasp) return outcome;
  const WorldGrasp world = CameraGraspInWorld(*camera_grasp, frame.pose);
  if (!robot.GraspReachable(world)) return outcome;
  outcome.success = robot.ExecuteGrasp(world).success;
  return outcome;
}

GraspDetector FinetuneOnGroundTruth(const BenchEnvironment& env, const BenchUnit& unit,
                                    const GraspDetector& detector) {
  const std::string labels = env.finetune_geometric_labels > 0
                                 ? "_geom" + std::to_string(env.finetune_geometric_labels)
                                 : "_checked";
  const std::string name = std::string("finetune-gt_") + ToString(unit.setting) + "_n" +
                           std::to_string(unit.objects) + "_s" + std::to_string(unit.seed) + labels;
  const fs::path cache = env.out / "cache";
  const fs::path weights = cache / (name + ".pt");
  std::error_code ec;
  if (fs::is_regular_file(weights, ec)) {
    return GraspDetector::Load(weights, detector.peak_settings());
  }
  // Annotated target-environment views: the test objects at placements of another seed stream
  // (dataset seeds never coincide with ObjectScenarioSeed's, which the tests use).
  const fs::path data = cache / name;
  if (!fs::is_regular_file(data / "complete", ec)) {
    fs::remove_all(data, ec);
    DatasetSettings settings;
    settings.domain = Domain::kTarget;
    settings.objects = TargetSequence(*env.catalogue, unit.objects);
    settings.count = unit.objects * env.finetune_views_per_object;
    settings.seed = 0x5eed0000ULL + unit.seed;
    settings.geometric_labels = env.finetune_geometric_labels;
    ProgressBar bar("  finetune-gt data", settings.count, env.progress);
    const auto report = GenerateDataset(*env.catalogue, *env.meshes, settings, data,
                                        [&](int done, int) { bar.Update(done); });
    if (report.written == 0) {
      Fail(ErrorKind::kRuntime, data.string(), "no ground-truth sample could be generated");
    }
    WriteFileAtomic(data / "complete", std::to_string(report.written) + " samples\n");
  }
  const GraspDataset dataset = GraspDataset::Open(data);
  GraspDetector tuned = detector.Clone();
  const int channels = tuned.network().info().input_channels;
  std::vector<TrainingSample> samples;
  for (size_t i = 0; i < dataset.size(); ++i) {
    const DatasetSample sample = dataset.Load(i, channels == 4);
    std::vector<ImageGrasp> labels;
    for (const auto& rectangle : sample.rectangles) labels.push_back(FromRectangle(rectangle));
    samples.push_back(MakeTrainingSample(sample.depth, CentredCropOrigin(sample.depth.size()),
                                         sample.rgb, channels, labels));
  }
  TrainerSettings trainer_settings;
  trainer_settings.learning_rate = env.finetune_learning_rate;
  trainer_settings.seed = unit.seed;
  GnetTrainer trainer(tuned.network(), trainer_settings);
  ProgressBar bar("  finetune-gt training", env.finetune_steps, env.progress);
  trainer.Fit(samples, env.finetune_steps, [&](int step, const LossTerms& loss) {
    char note[64];
    std::snprintf(note, sizeof(note), "loss %.4f", loss.total);
    bar.Update(step + 1, note);
    return true;
  });
  auto& info = tuned.network().mutable_info();
  info.training_data = info.training_data + " + finetune on " + data.string();
  tuned.network().Save(weights);
  return tuned;
}

std::vector<ObjectOutcome> EtaOutcomes(const BenchEnvironment& env, DomainSetting setting,
                                       uint64_t seed, const std::vector<std::string>& objects,
                                       AdaptViews views, StartStrategy strategy, double epsilon) {
  ContinualSettings settings;
  settings.domain = Domain::kTarget;
  settings.seed = seed;
  settings.loop = env.loop;
  if (epsilon >= 0) settings.loop.assess.quality.epsilon = epsilon;
  settings.use_knowledge = strategy == StartStrategy::kKnowledge;
  if (!settings.use_knowledge) settings.loop.strategy = strategy;
  settings.adapt.views = views;
  settings.adapt.seed = seed;
  settings.gripper_max_opening_m = env.loop.assess.embodied.gripper_max_opening_m;
  ContinualRunner runner(*env.catalogue, *env.meshes,
                         GraspDetector::Load(PretrainedWeights(env, setting)),
                         LoadEncoderFor(settings.use_knowledge, env.encoder_weights), settings);
  ProgressBar bar(std::string("  eta ") + ToString(views) + " " + std::string(ToString(strategy)),
                  static_cast<int>(objects.size()), env.progress);
  std::vector<ObjectOutcome> outcomes;
  std::map<std::string, int> visits;
  runner.Run(objects, [&](const ObjectEpisode& r) {
    ObjectOutcome o;
    o.object = r.object;
    o.category = r.category;
    o.visit = ++visits[r.object];
    o.rect_correct = r.rect_correct;
    o.success = r.summary.grasp_success;
    o.decided = r.summary.decided_grasp;
    o.steps = r.summary.views_visited;
    o.ee = r.summary.ee();
    if (r.retrieval.queried) {
      o.retrieval = r.retrieval.matched ? "matched" : "new";
      o.similarity = r.retrieval.similarity;
      o.predicted_group = r.retrieval.predicted_group;
    }
    o.adapt_loss_before = r.adapt.loss_before;
    o.adapt_loss_after = r.adapt.loss_after;
    o.adapt_rolled_back = r.adapt.rolled_back;
    outcomes.push_back(o);
    bar.Update(static_cast<int>(outcomes.size()), r.object);
  });
  return outcomes;
}

UnitResult RunUnit(const BenchEnvironment& env, const BenchUnit& unit, int number, int total) {
  const auto start = std::chrono::steady_clock::now();
  const auto objects = TargetSequence(*env.catalogue, unit.objects);
  std::fprintf(stderr, "unit %d/%d %s\n", number, total, unit.id().c_str());
  UnitResult result;
  result.unit = unit;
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
    case Method::kEtaMulti: {
      const AdaptViews views =
          unit.method == Method::kEtaSingle ? AdaptViews::kSingle : AdaptViews::kMulti;
      std::vector<std::string> sequence = objects;
      if (unit.kind == ExperimentKind::kRevisit) {
        sequence.insert(sequence.end(), objects.begin(), objects.end());
      }
      const StartStrategy strategy = unit.kind == ExperimentKind::kStrategies
                                         ? ParseStartStrategy(unit.value)
                                         : StartStrategy::kKnowledge;
      const double epsilon = unit.kind == ExperimentKind::kEpsilon ? std::stod(unit.value) : -1.0;
      result.objects =
          EtaOutcomes(env, unit.setting, unit.seed, sequence, views, strategy, epsilon);
      break;
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void CheckRunConfig(const BenchEnvironment& env) {
  nlohmann::json config = {{"loop", ToJson(env.loop)},
                           {"source_weights", env.source_weights.filename().string()},
                           {"same_domain_weights", env.same_domain_weights.filename().string()},
                           {"encoder", env.encoder_weights.filename().string()},
                           {"finetune_steps", env.finetune_steps},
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
