// eta bench recognition: the novelty threshold's calibration (docs/method.md §3, "Recognition").
// Renders I_t1 of every visit of the revisit sequences (each object twice, placed as run seed s
// places object i: ObjectSeed(s, i)), encodes it with the masks the runs use, and reports for
// every threshold the share of second visits whose top-1 entry is the same object (recognised)
// and of first visits matched to another object (false match), the pool holding every earlier
// visit. The validation objects choose the threshold; --objects test shows the same on the test
// objects (reported, never used to choose).
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/run_options.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/paths.hpp"
#include "engine/core/strings.hpp"
#include "engine/experiment/bar_chart.hpp"
#include "engine/experiment/units.hpp"
#include "engine/knowledge/encoder_training.hpp"
#include "engine/knowledge/knowledge_pool.hpp"
#include "engine/knowledge/object_crop.hpp"
#include "engine/knowledge/recognition.hpp"
#include "sim/gl/context.hpp"
#include "sim/scenario/first_view.hpp"

namespace eta::app {

int RunBenchRecognition(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  const std::string encoder_path =
      args.ValueOr("--encoder", DefaultModelPath(kDefaultEncoderFile).string());
  const std::string which = args.ValueOr("--objects", "validation");
  const auto seeds = ParseSeeds(args.ValueOr("--seed", "0-2"), "--seed");
  const double first = args.Double("--from", 0.80), last = args.Double("--to", 0.995);
  const double step = args.Double("--step", 0.005);
  const double preferred =
      args.Double("--novelty", kPaperNoveltyThreshold);  // kept if it qualifies
  const std::string png = args.ValueOr("--png", "");
  const std::string cross_fit = args.ValueOr("--cross-fit", "");
  const std::string crops_png = args.ValueOr("--crops", "");
  const bool json = args.Flag("--json");
  args.Finish();
  if (which != "validation" && which != "test")
    Fail(ErrorKind::kInvalid, "--objects", "expected validation or test; got '" + which + "'");
  const auto names = which == "validation" ? sim::ValidationSequence(catalogue, 27)
                                           : sim::TargetSequence(catalogue, 27);
  // Cross-fitted (validation only): encoder k was trained without the validation objects whose
  // index is k mod 2 (eta train encoder --hold-out-fold k) and judges only those, against a pool
  // of every earlier visit encoded by it.
  std::vector<std::string> encoder_paths = {encoder_path};
  if (!cross_fit.empty()) {
    if (which != "validation")
      Fail(ErrorKind::kInvalid, "--cross-fit", "calibrates on the validation objects only");
    encoder_paths = SplitList(cross_fit);
    if (encoder_paths.size() != 2)
      Fail(ErrorKind::kInvalid, "--cross-fit", "expected FOLD0.pt,FOLD1.pt");
  }
  std::map<std::string, int> fold_of;
  for (size_t i = 0; i < names.size(); ++i) fold_of[names[i]] = static_cast<int>(i % 2);
  std::vector<ImageEncoder> encoders;
  for (const auto& path : encoder_paths) encoders.push_back(ImageEncoder::Load(path));

  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<RecognitionVisit>> sequences;
  std::vector<uint64_t> sequence_seeds;
  std::vector<cv::Mat> mosaic;  // per object: its two visits' crops under each seed
  for (const uint64_t seed : seeds) {
    const std::vector<sim::FirstView> views =
        sim::RenderRevisitFirstViews(catalogue, meshes, names, seed);
    for (size_t k = 0; k < encoders.size(); ++k) {
      std::vector<std::vector<cv::Mat>> inputs;
      for (const auto& v : views) inputs.push_back(encoders[k].InputsFor(v.rgb, v.mask));
      if (k == 0) {
        for (const auto& in : inputs) mosaic.push_back(in.front());
      }
      const auto embeddings = EncodeViews(encoders[k], inputs);
      std::vector<RecognitionVisit> visits;
      for (size_t i = 0; i < views.size(); ++i) {
        const bool counted =
            encoders.size() == 1 || fold_of.at(views[i].object) == static_cast<int>(k);
        visits.push_back({views[i].object, views[i].category, embeddings[i], counted});
      }
      sequences.push_back(std::move(visits));
      sequence_seeds.push_back(seed);
    }
  }
  if (!crops_png.empty()) {
    // Rows: objects; columns: first and second visit of seed 0, then of seed 1, ...
    const size_t n = names.size();
    std::vector<cv::Mat> grid;
    for (size_t i = 0; i < n; ++i) {
      for (size_t s = 0; s < seeds.size(); ++s) {
        grid.push_back(mosaic[s * 2 * n + i]);
        grid.push_back(mosaic[s * 2 * n + n + i]);
      }
    }
    WriteCropMosaic(grid, static_cast<int>(2 * seeds.size()), crops_png);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto curve = RecognitionCurve(sequences, ThresholdRange(first, last, step));
  // Validation objects choose; on the test objects the mistakes and the marker are the default's.
  const double chosen = which == "validation" ? ChooseNoveltyThreshold(curve, preferred, 0.90, 0.10)
                                              : kDefaultNoveltyThreshold;

  nlohmann::json points = nlohmann::json::array();
  if (!json) {
    std::printf("%s objects, %zu seeds, encoder %s%s (%.1f s)\n\n", which.c_str(), seeds.size(),
                cross_fit.empty() ? encoder_path.c_str() : cross_fit.c_str(),
                cross_fit.empty() ? "" : " (cross-fitted)", seconds);
    std::printf("| threshold | recognised | false match | same category |\n|---|---|---|---|\n");
  }
  for (const auto& p : curve) {
    points.push_back({{"threshold", p.threshold},
                      {"recognised", p.recognised},
                      {"false_match", p.false_match},
                      {"same_category", p.same_category}});
    if (!json) {
      std::printf("| %.3f | %.1f %% | %.1f %% | %.1f %% |\n", p.threshold, 100 * p.recognised,
                  100 * p.false_match, 100 * p.same_category);
    }
  }
  if (!json && which == "validation") {
    std::printf(
        "\nthreshold the curve supports (recognised >= 90 %%, false match <= 10 %%; %.2f "
        "when it qualifies): %.3f\n",
        preferred, chosen);
  } else if (!json) {
    std::printf(
        "\nthe default threshold %.3f (chosen on the validation objects; the test objects "
        "only report)\n",
        chosen);
  }
  // Where the chosen threshold goes wrong: each missed revisit and each false match, by seed.
  nlohmann::json mistakes = nlohmann::json::array();
  for (size_t s = 0; s < sequences.size(); ++s) {
    const auto& visits = sequences[s];
    const auto tops = TopMatches(visits);
    for (size_t i = 1; i < visits.size(); ++i) {
      if (!visits[i].counted) continue;
      const RecognitionVisit& top = visits[static_cast<size_t>(tops[i].entry)];
      const bool same = top.object == visits[i].object;
      const bool matched = tops[i].similarity >= chosen;
      if (tops[i].second ? same && matched : !(matched && !same)) continue;
      const uint64_t seed = sequence_seeds[s];
      mistakes.push_back({{"seed", seed},
                          {"visit", tops[i].second ? 2 : 1},
                          {"object", visits[i].object},
                          {"top", top.object},
                          {"similarity", tops[i].similarity}});
      if (!json) {
        std::printf("  seed %llu, %s visit of %s: top entry %s at %.3f\n",
                    static_cast<unsigned long long>(seed), tops[i].second ? "second" : "first",
                    visits[i].object.c_str(), top.object.c_str(), tops[i].similarity);
      }
    }
  }
  if (!png.empty()) {
    LineChart chart;
    chart.title = "Recognition against the novelty threshold (" + which + " objects, " +
                  std::to_string(seeds.size()) + " seeds)";
    chart.x_label = "novelty threshold";
    chart.y_label = "share of visits";
    chart.series = {"recognised (second visits)", "false match (first visits)",
                    "... of the same category"};
    chart.values.resize(3);
    for (const auto& p : curve) {
      chart.x.push_back(p.threshold);
      chart.values[0].push_back(p.recognised);
      chart.values[1].push_back(p.false_match);
      chart.values[2].push_back(p.same_category);
    }
    chart.marker_x = chosen;
    char label[32];
    std::snprintf(label, sizeof(label), "%.3f", chosen);
    chart.marker_label = std::string(which == "validation" ? "chosen " : "default ") + label;
    WriteLineChart(chart, png);
  }
  const nlohmann::json result = {{"objects", which},
                                 {"encoder", cross_fit.empty() ? encoder_path : cross_fit},
                                 {"cross_fitted", !cross_fit.empty()},
                                 {"seeds", seeds.size()},
                                 {"chosen_threshold", chosen},
                                 {"render_encode_s", seconds},
                                 {"curve", points},
                                 {"mistakes_at_chosen", mistakes}};
  std::printf("%s\n", result.dump().c_str());
  return 0;
}

}  // namespace eta::app
