// eta train encoder: instance discrimination across placements (docs/method.md §3). Renders the
// first view I_t1 of every SOURCE and VALIDATION object at many placements in the target
// environment (yaw, position, light, table texture all drawn from the placement seed), takes the
// object-centred crop of each, and trains the ResNet with a supervised contrastive loss whose
// positives are the same object. The training curve is the loss and, every --eval-every steps,
// recognition and false matches at the novelty threshold on the validation objects' revisit
// sequences (run seeds 0-2, the placements `eta bench ablation --kind revisit --validation` uses,
// none of them a training placement). Test objects are never rendered here.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/strings.hpp"
#include "engine/knowledge/encoder.hpp"
#include "engine/knowledge/encoder_training.hpp"
#include "engine/knowledge/knowledge_pool.hpp"
#include "engine/knowledge/object_crop.hpp"
#include "engine/knowledge/recognition.hpp"
#include "sim/experiment/methods.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/first_view.hpp"

namespace eta::app {
namespace {

// Training placements: scene seeds far from every run's ObjectSeed(s, i) for s < 700.
uint64_t TrainingPlacementSeed(int placement, size_t object) {
  return 700000000ull + 1000ull * static_cast<uint64_t>(placement) + object;
}

}  // namespace

int RunTrainEncoder(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  const std::string out = args.Require("--out");
  const int placements = args.Int("--placements", 12);
  const int eval_every = args.Int("--eval-every", 100);
  EncoderConfig config;
  config.base_width = args.Int("--width", 16);
  config.input_size = args.Int("--input", 112);
  config.crop_fraction = args.Double("--crop", config.crop_fraction);
  config.input = EncoderInput::kObject;
  config.object_aspect = args.Double("--aspect", 1.0);
  EncoderTrainingSettings training;
  training.steps = args.Int("--steps", training.steps);
  training.learning_rate = args.Double("--lr", training.learning_rate);
  training.temperature = args.Double("--temperature", training.temperature);
  training.labels_per_batch = args.Int("--objects-per-batch", 16);
  training.views_per_label = args.Int("--views-per-object", 4);
  const double threshold = args.Double("--novelty", kDefaultNoveltyThreshold);
  const int seed = args.Int("--seed", 0);
  const std::string mosaic = args.ValueOr("--mosaic", "");
  const std::string sets = args.ValueOr("--sets", "source,validation");
  // Cross-fitting the threshold's calibration: leave out every validation object whose index in
  // the validation set is congruent to the fold mod 2 (eta bench recognition --cross-fit).
  const int hold_out_fold = args.Int("--hold-out-fold", -1);
  const bool json = args.Flag("--json");
  args.Finish();
  std::vector<sim::ObjectSet> train_sets;
  for (const auto& set : SplitList(sets)) {
    if (set == "source") {
      train_sets.push_back(sim::ObjectSet::kSource);
    } else if (set == "validation") {
      train_sets.push_back(sim::ObjectSet::kValidation);
    } else {
      Fail(ErrorKind::kInvalid, "--sets",
           "expected source and/or validation (test objects are never trained on); got '" + set +
               "'");
    }
  }
  if (train_sets.empty()) Fail(ErrorKind::kInvalid, "--sets", "no object set given");
  if (hold_out_fold > 1) Fail(ErrorKind::kInvalid, "--hold-out-fold", "expected 0 or 1");
  if (placements < 2 || seed < 0 || eval_every < 1 || training.views_per_label < 2) {
    Fail(ErrorKind::kInvalid, args.command(),
         "--placements >= 2, --views-per-object >= 2, --eval-every >= 1, --seed >= 0");
  }
  training.seed = static_cast<uint64_t>(seed);
  config.Validate();
  ImageEncoder encoder = ImageEncoder::Create(config, static_cast<uint64_t>(seed));

  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<cv::Mat> crops;
  std::vector<int> labels;
  std::vector<std::string> names;
  for (sim::ObjectSet set : train_sets) {
    const auto entries = catalogue.InSet(set);
    for (size_t i = 0; i < entries.size(); ++i) {
      if (set == sim::ObjectSet::kValidation && hold_out_fold >= 0 &&
          static_cast<int>(i % 2) == hold_out_fold)
        continue;
      names.push_back(entries[i].name);
    }
  }
  for (size_t k = 0; k < names.size(); ++k) {
    for (int p = 0; p < placements; ++p) {
      const sim::FirstView view = sim::RenderFirstView(
          catalogue, meshes, names[k], sim::Domain::kTarget, TrainingPlacementSeed(p, k));
      const std::vector<cv::Mat> inputs = encoder.InputsFor(view.rgb, view.mask);
      if (inputs.size() < 2) {
        Fail(ErrorKind::kRuntime, "train encoder",
             names[k] + " is not visible in its first view at placement " + std::to_string(p));
      }
      crops.push_back(inputs.front());
      labels.push_back(static_cast<int>(k));
    }
  }
  if (!mosaic.empty()) WriteCropMosaic(crops, placements, mosaic);
  // The calibration pictures: each validation object twice, placed as run seeds 0-2 place them.
  const auto sequence_names = sim::ValidationSequence(catalogue, 27);
  std::vector<std::vector<sim::FirstView>> validation;
  for (uint64_t s = 0; s < 3; ++s)
    validation.push_back(sim::RenderRevisitFirstViews(catalogue, meshes, sequence_names, s));
  const double render_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!json) {
    std::printf(
        "rendered %zu training views (%zu objects x %d placements) and %zu validation "
        "views in %.1f s\n",
        crops.size(), names.size(), placements, 3 * 2 * sequence_names.size(), render_s);
  }

  auto measure = [&]() {
    std::vector<std::vector<RecognitionVisit>> sequences;
    for (const auto& views : validation) {
      std::vector<std::vector<cv::Mat>> inputs;
      for (const auto& v : views) inputs.push_back(encoder.InputsFor(v.rgb, v.mask));
      const auto embeddings = EncodeViews(encoder, inputs);
      std::vector<RecognitionVisit> visits;
      for (size_t i = 0; i < views.size(); ++i)
        visits.push_back({views[i].object, views[i].category, embeddings[i]});
      sequences.push_back(std::move(visits));
    }
    return RecognitionCurve(sequences, {threshold}).front();
  };
  nlohmann::json curve = nlohmann::json::array();
  auto record = [&](int step, double loss) {
    const RecognitionPoint p = measure();
    curve.push_back({{"step", step},
                     {"loss", loss},
                     {"recognised", p.recognised},
                     {"false_match", p.false_match},
                     {"same_category", p.same_category}});
    if (!json) {
      std::printf(
          "  step %4d  loss %.4f  validation at %.2f: recognised %5.1f %%  false match "
          "%5.1f %% (same category %4.1f %%)\n",
          step, loss, threshold, 100 * p.recognised, 100 * p.false_match, 100 * p.same_category);
      std::fflush(stdout);
    }
  };
  record(0, 0.0);
  const auto t1 = std::chrono::steady_clock::now();
  const auto losses = TrainEncoderContrastive(encoder, crops, labels, training,
                                              [&](const EncoderTrainingProgress& p) {
                                                if (p.step % eval_every == 0 || p.step == p.steps)
                                                  record(p.step, p.loss);
                                              });
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  encoder.mutable_info().training =
      "instance discrimination (supervised contrastive, positives = the same object) on " +
      std::to_string(crops.size()) + " object-centred first views of " +
      std::to_string(names.size()) + " objects (" + sets +
      (hold_out_fold >= 0 ? ", validation fold " + std::to_string(hold_out_fold) + " held out"
                          : std::string()) +
      ") x " + std::to_string(placements) + " target-environment placements, " +
      std::to_string(training.steps) + " steps, seed " + std::to_string(seed);
  encoder.mutable_info().seed = static_cast<uint64_t>(seed);
  encoder.Save(out);
  const nlohmann::json result = {{"out", out},
                                 {"views", crops.size()},
                                 {"objects", names.size()},
                                 {"render_s", render_s},
                                 {"train_s", train_s},
                                 {"parameters", encoder.ParameterCount()},
                                 {"embedding_dim", encoder.embedding_dim()},
                                 {"first_loss", losses.front()},
                                 {"last_loss", losses.back()},
                                 {"curve", curve}};
  if (!json) std::printf("trained in %.1f s, saved %s\n", train_s, out.c_str());
  std::printf("%s\n", result.dump().c_str());
  return 0;
}

}  // namespace eta::app
