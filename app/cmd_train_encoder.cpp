// eta train encoder: renders views of the SOURCE objects (both table looks: the Cornell-like plain
// surface and the textured target-environment table, so the embedding learns to ignore the
// table), trains the knowledge encoder with a supervised contrastive loss over shape categories,
// and reports retrieval figures on the first views of the TARGET objects (never trained on).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/knowledge/encoder.hpp"
#include "engine/knowledge/encoder_training.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::app {
namespace {

struct View {
  cv::Mat crop;
  std::string object;
  int category = 0;
  uint64_t seed = 0;
};

// `count` views of `object` (t_1 first, the rest drawn from the trajectory), cropped for `encoder`.
std::vector<View> RenderViews(const sim::ObjectCatalogue& catalogue, sim::MeshLibrary& meshes,
                              const ImageEncoder& encoder, const std::string& object,
                              sim::Domain domain, uint64_t seed, int count, int category) {
  sim::ScenarioSettings settings;
  settings.domain = domain;
  settings.object = object;
  settings.seed = seed;
  sim::Scenario scenario(catalogue, meshes, settings);
  const auto viewpoints = MakeViewpoints(ViewpointSettings{}, scenario.ObjectCentre());
  std::vector<int> order(viewpoints.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::mt19937_64 rng(seed * 31 + 7);
  std::shuffle(order.begin() + 1, order.end(), rng);
  std::vector<View> out;
  for (int index : order) {
    if (static_cast<int>(out.size()) >= count) break;
    if (!scenario.robot().MoveCameraTo(viewpoints[static_cast<size_t>(index)].pose).ok) continue;
    out.push_back(
        {encoder.CropForInput(scenario.robot().camera().Capture().rgb), object, category, seed});
  }
  return out;
}

struct RetrievalFigures {
  double same_category_mean = 0, other_category_mean = 0;
  double same_category_above = 0, other_category_above = 0;  // fraction of pairs >= 0.95
  double revisit_mean = 0, revisit_above = 0;                // same object, another seed
  double nearest_category_accuracy = 0;                      // leave-one-out on first views
};

RetrievalFigures Measure(ImageEncoder& encoder, const std::vector<View>& first,
                         const std::vector<View>& second) {
  std::vector<cv::Mat> crops;
  for (const auto& v : first) crops.push_back(v.crop);
  const auto f = EncodeCrops(encoder, crops);
  crops.clear();
  for (const auto& v : second) crops.push_back(v.crop);
  const auto g = EncodeCrops(encoder, crops);
  RetrievalFigures out;
  int same = 0, other = 0, nn_correct = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    double best = -2;
    size_t best_j = i;
    for (size_t j = 0; j < f.size(); ++j) {
      if (i == j) continue;
      const double s = CosineSimilarity(f[i], f[j]);
      if (s > best) best = s, best_j = j;
      if (j < i) continue;
      if (first[i].category == first[j].category) {
        out.same_category_mean += s, out.same_category_above += s >= 0.95, ++same;
      } else {
        out.other_category_mean += s, out.other_category_above += s >= 0.95, ++other;
      }
    }
    nn_correct += first[best_j].category == first[i].category;
  }
  out.same_category_mean /= std::max(1, same);
  out.same_category_above /= std::max(1, same);
  out.other_category_mean /= std::max(1, other);
  out.other_category_above /= std::max(1, other);
  out.nearest_category_accuracy = static_cast<double>(nn_correct) / std::max<size_t>(1, f.size());
  for (size_t i = 0; i < std::min(f.size(), g.size()); ++i) {
    const double s = CosineSimilarity(f[i], g[i]);
    out.revisit_mean += s;
    out.revisit_above += s >= 0.95;
  }
  out.revisit_mean /= std::max<size_t>(1, std::min(f.size(), g.size()));
  out.revisit_above /= std::max<size_t>(1, std::min(f.size(), g.size()));
  return out;
}

nlohmann::json ToJson(const RetrievalFigures& r) {
  return {{"same_category_mean", r.same_category_mean},
          {"other_category_mean", r.other_category_mean},
          {"same_category_above_0.95", r.same_category_above},
          {"other_category_above_0.95", r.other_category_above},
          {"revisit_mean", r.revisit_mean},
          {"revisit_above_0.95", r.revisit_above},
          {"nearest_category_accuracy", r.nearest_category_accuracy}};
}

}  // namespace

int RunTrainEncoder(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  const std::string out = args.Require("--out");
  const int seeds = args.Int("--seeds", 4);
  const int views = args.Int("--views", 6);
  EncoderConfig config;
  config.base_width = args.Int("--width", 16);
  config.input_size = args.Int("--input", 128);
  config.crop_fraction = args.Double("--crop", config.crop_fraction);
  EncoderTrainingSettings training;
  training.steps = args.Int("--steps", training.steps);
  training.learning_rate = args.Double("--lr", training.learning_rate);
  training.temperature = args.Double("--temperature", training.temperature);
  const int seed = args.Int("--seed", 0);
  const bool json = args.Flag("--json");
  args.Finish();
  if (seeds < 1 || views < 1 || seed < 0)
    Fail(ErrorKind::kInvalid, args.command(), "--seeds, --views >= 1, --seed >= 0");
  training.seed = static_cast<uint64_t>(seed);
  config.Validate();
  ImageEncoder encoder = ImageEncoder::Create(config, static_cast<uint64_t>(seed));

  const auto& categories = sim::ObjectCategories();
  auto category_index = [&](const std::string& c) {
    return static_cast<int>(std::find(categories.begin(), categories.end(), c) -
                            categories.begin());
  };
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<cv::Mat> crops;
  std::vector<int> labels;
  const auto sources = catalogue.InSet(sim::ObjectSet::kSource);
  for (const auto& entry : sources) {
    for (int s = 0; s < seeds; ++s) {
      for (sim::Domain domain : {sim::Domain::kSource, sim::Domain::kTarget}) {
        const uint64_t scene_seed =
            500000 + static_cast<uint64_t>(seed) * 1000 + static_cast<uint64_t>(s);
        for (auto& v : RenderViews(catalogue, meshes, encoder, entry.name, domain, scene_seed,
                                   views, category_index(entry.category))) {
          crops.push_back(v.crop);
          labels.push_back(v.category);
        }
      }
    }
  }
  const double render_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!json)
    std::printf("rendered %zu views of %zu source objects in %.1f s\n", crops.size(),
                sources.size(), render_s);

  // Held-out evaluation: the first view t_1 of every target object in the target domain, two seeds.
  std::vector<View> first, second;
  for (const auto& entry : catalogue.InSet(sim::ObjectSet::kTarget)) {
    for (auto& v : RenderViews(catalogue, meshes, encoder, entry.name, sim::Domain::kTarget, 0, 1,
                               category_index(entry.category)))
      first.push_back(v);
    for (auto& v : RenderViews(catalogue, meshes, encoder, entry.name, sim::Domain::kTarget, 1, 1,
                               category_index(entry.category)))
      second.push_back(v);
  }
  const RetrievalFigures before = Measure(encoder, first, second);

  const auto t1 = std::chrono::steady_clock::now();
  const auto losses = TrainEncoderContrastive(
      encoder, crops, labels, training, [&](const EncoderTrainingProgress& p) {
        if (!json && (p.step % 50 == 0 || p.step == p.steps)) {
          std::printf("  step %4d / %d  loss %.4f\n", p.step, p.steps, p.loss);
          std::fflush(stdout);
        }
      });
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const RetrievalFigures after = Measure(encoder, first, second);
  encoder.mutable_info().training =
      "supervised contrastive by category on " + std::to_string(crops.size()) + " views of " +
      std::to_string(sources.size()) + " source objects (source + target table looks), " +
      std::to_string(training.steps) + " steps, seed " + std::to_string(seed);
  encoder.mutable_info().seed = static_cast<uint64_t>(seed);
  encoder.Save(out);
  const nlohmann::json result = {{"out", out},
                                 {"views", crops.size()},
                                 {"render_s", render_s},
                                 {"train_s", train_s},
                                 {"parameters", encoder.ParameterCount()},
                                 {"embedding_dim", encoder.embedding_dim()},
                                 {"first_loss", losses.front()},
                                 {"last_loss", losses.back()},
                                 {"target_before", ToJson(before)},
                                 {"target_after", ToJson(after)}};
  if (!json) {
    std::printf(
        "trained in %.1f s; target first views: same-category cos %.3f -> %.3f, other %.3f -> "
        "%.3f, "
        "NN category accuracy %.3f -> %.3f, revisit >= 0.95 %.2f -> %.2f\n",
        train_s, before.same_category_mean, after.same_category_mean, before.other_category_mean,
        after.other_category_mean, before.nearest_category_accuracy,
        after.nearest_category_accuracy, before.revisit_above, after.revisit_above);
  }
  std::printf("%s\n", result.dump().c_str());
  return 0;
}

}  // namespace eta::app
