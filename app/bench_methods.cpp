#include "app/bench_methods.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <system_error>

#include "app/progress.hpp"
#include "app/run_options.hpp"
#include "engine/assess/assessor.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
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

namespace eta::app {
namespace fs = std::filesystem;

std::vector<std::string> TargetSequence(const sim::ObjectCatalogue& catalogue, int count) {
  std::vector<std::string> names;
  for (const auto& entry : catalogue.InSet(sim::ObjectSet::kTarget)) names.push_back(entry.name);
  if (count < 1 || static_cast<size_t>(count) > names.size()) {
    Fail(ErrorKind::kInvalid, "--objects",
         "the catalogue has " + std::to_string(names.size()) + " target objects; asked for " +
             std::to_string(count));
  }
  names.resize(static_cast<size_t>(count));
  return names;
}

fs::path PretrainedWeights(const BenchEnvironment& env, const std::string& setting) {
  const bool cross = setting == "cross-domain";
  if (!cross && setting != "same-domain") {
    Fail(ErrorKind::kInvalid, "--setting",
         "expected cross-domain or same-domain; got '" + setting + "'");
  }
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

ObjectOutcome FirstViewOutcome(const BenchEnvironment& env, const std::string& object,
                               uint64_t scenario_seed, GraspDetector& detector) {
  sim::ScenarioSettings settings;
  settings.domain = sim::Domain::kTarget;
  settings.object = object;
  settings.seed = scenario_seed;
  settings.gripper_max_opening_m = env.loop.assess.embodied.gripper_max_opening_m;
  sim::Scenario scenario(*env.catalogue, *env.meshes, settings);
  ObjectOutcome outcome;
  outcome.object = object;
  outcome.category = scenario.object().category;
  const auto truth = sim::ScenarioTruthGrasps(scenario, scenario_seed);
  const auto viewpoints = MakeViewpoints(env.loop.viewpoints, scenario.ObjectCentre());
  Robot& robot = scenario.robot();
  if (viewpoints.empty() || !robot.MoveCameraTo(viewpoints.front().pose).ok) return outcome;
  const Frame frame = robot.camera().Capture();
  const auto grasps = detector.Predict(frame.depth, std::nullopt, frame.rgb, 1);
  outcome.steps = 1;
  if (grasps.empty()) return outcome;  // no peak above the threshold: wrong, nothing to execute
  outcome.decided = true;
  outcome.ee = 1.0;
  const auto rectangles = sim::ProjectTruthGrasps(truth, frame.intrinsics, frame.pose);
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
  const std::string name = "finetune-gt_" + unit.setting + "_n" + std::to_string(unit.objects) +
                           "_s" + std::to_string(unit.seed) + labels;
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
    sim::DatasetSettings settings;
    settings.domain = sim::Domain::kTarget;
    settings.objects = TargetSequence(*env.catalogue, unit.objects);
    settings.count = unit.objects * env.finetune_views_per_object;
    settings.seed = 0x5eed0000ULL + unit.seed;
    settings.geometric_labels = env.finetune_geometric_labels;
    ProgressBar bar("  finetune-gt data", settings.count, env.progress);
    const auto report = sim::GenerateDataset(*env.catalogue, *env.meshes, settings, data,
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
  // Seeded epochs over the samples, batch by batch (so the progress bar can follow).
  ProgressBar bar("  finetune-gt training", env.finetune_steps, env.progress);
  std::mt19937_64 rng(unit.seed);
  std::vector<size_t> order(samples.size());
  std::iota(order.begin(), order.end(), size_t{0});
  size_t cursor = order.size();
  for (int step = 0; step < env.finetune_steps; ++step) {
    std::vector<const TrainingSample*> batch;
    while (batch.size() < static_cast<size_t>(trainer_settings.batch_size)) {
      if (cursor == order.size()) {
        std::shuffle(order.begin(), order.end(), rng);
        cursor = 0;
      }
      batch.push_back(&samples[order[cursor++]]);
    }
    const double loss = trainer.Step(batch).total;
    if (!std::isfinite(loss)) Fail(ErrorKind::kRuntime, name, "fine-tuning diverged (loss NaN)");
    char note[64];
    std::snprintf(note, sizeof(note), "loss %.4f", loss);
    bar.Update(step + 1, note);
  }
  auto& info = tuned.network().mutable_info();
  info.training_data = info.training_data + " + finetune on " + data.string();
  tuned.network().Save(weights);
  return tuned;
}

std::vector<ObjectOutcome> EtaOutcomes(const BenchEnvironment& env, const std::string& setting,
                                       uint64_t seed, const std::vector<std::string>& objects,
                                       const std::string& views, const std::string& strategy,
                                       double epsilon) {
  sim::ContinualSettings settings;
  settings.domain = sim::Domain::kTarget;
  settings.seed = seed;
  settings.loop = env.loop;
  if (epsilon >= 0) settings.loop.assess.quality.epsilon = epsilon;
  settings.use_knowledge = strategy.empty() || strategy == "KR";
  if (!settings.use_knowledge) settings.loop.strategy = ParseStartStrategy(strategy);
  settings.adapt.views = ParseAdaptViews(views);
  settings.adapt.seed = seed;
  settings.gripper_max_opening_m = env.loop.assess.embodied.gripper_max_opening_m;
  sim::ContinualRunner runner(*env.catalogue, *env.meshes,
                              GraspDetector::Load(PretrainedWeights(env, setting)),
                              LoadEncoderFor(settings, env.encoder_weights), settings);
  ProgressBar bar("  eta " + views + (strategy.empty() ? "" : " " + strategy),
                  static_cast<int>(objects.size()), env.progress);
  std::vector<ObjectOutcome> outcomes;
  std::map<std::string, int> visits;
  runner.Run(objects, [&](const sim::ObjectResult& r) {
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

}  // namespace eta::app
