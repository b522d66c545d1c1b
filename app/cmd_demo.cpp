// eta demo: what scripts/run gives when there is no display — the method itself, headless, on a
// short sequence of target objects (docs/method.md "One object"): per object the retrieval, the
// decision and EE, the decided view with its candidates, hull and ground truth, the network's
// top-1 on t1 before and after the object's adaptation, and the pool's retrieval on a revisit.
// Everything lands in DIR/report.md with the pictures beside it.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands.hpp"
#include "app/method_options.hpp"
#include "app/run_options.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/paths.hpp"
#include "engine/core/strings.hpp"
#include "engine/explore/viewpoints.hpp"
#include "sim/experiment/methods.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/visualize.hpp"
#include "sim/scenario/continual_runner.hpp"
#include "sim/scenario/overview.hpp"

namespace eta::app {
namespace {

std::string Fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

const StepRecord* DecidedOrLastView(const std::vector<StepRecord>& steps) {
  const StepRecord* last = nullptr;
  for (const StepRecord& step : steps) {
    if (step.kind != StepKind::kView || step.frame.rgb.empty()) continue;
    if (step.decision.action == ViewAction::kGrasp) return &step;
    last = &step;
  }
  return last;
}

}  // namespace

int RunDemo(Args& args) {
  const std::filesystem::path out = args.ValueOr("--out", "out/demo");
  const auto catalogue = LoadCatalogue(args);
  const std::string objects_text = args.ValueOr("--objects", "comb,knife,fork,toothbrush,comb");
  sim::ContinualSettings settings;
  const int seed = args.Int("--seed", 0);
  if (seed < 0) Fail(ErrorKind::kInvalid, "--seed", "must be >= 0");
  settings.seed = static_cast<uint64_t>(seed);
  ReadLoopOptions(args, settings.loop);
  ReadAdaptOptions(args, settings.adapt);
  settings.gripper_max_opening_m = ReadGripperOpening(args);
  const std::filesystem::path weights =
      args.ValueOr("--weights", DefaultModelPath("ggcnn_source.pt").string());
  const std::filesystem::path encoder =
      args.ValueOr("--encoder", DefaultModelPath(kDefaultEncoderFile).string());
  args.Finish();
  const std::vector<std::string> objects = SplitList(objects_text);
  if (objects.empty()) Fail(ErrorKind::kInvalid, "--objects", "lists no object");
  for (const auto& name : objects) catalogue.Find(name);  // a clear error before any rendering

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  std::filesystem::create_directories(out / "objects");
  // A small replay pool of source samples (the adaptation's default replays 2 per step), cached
  // beside the report so a second demo starts at once.
  const std::filesystem::path source_cache = out / "cache";
  constexpr int kReplaySamples = 16;
  sim::ContinualRunner runner(catalogue, meshes, sim::LoadDetectorOrFail(weights),
                              sim::LoadEncoderFor(true, encoder), settings);
  if (settings.adapt.enabled && settings.adapt.replay_samples > 0) {
    std::printf("demo: source samples for replay (%d, cached in %s)\n", kReplaySamples,
                source_cache.string().c_str());
    runner.SetReplaySamples(
        sim::LoadSourceSamples(catalogue, meshes, source_cache,
                               runner.detector().network().info().input_channels, kReplaySamples, 0)
            .replay);
  }

  std::ostringstream rows;
  nlohmann::json report = nlohmann::json::array();
  runner.SetAfterObject([&](sim::Scenario& scenario, const sim::ObjectEpisode& r,
                            const std::vector<StepRecord>& steps, const sim::Evaluation& eval,
                            const std::vector<sim::TruthGrasp>& truth_grasps) {
    char stem[96];
    std::snprintf(stem, sizeof(stem), "%02d_%s", r.index, r.object.c_str());
    if (r.index == 0) {
      sim::WritePng(out / "overview.png",
                    sim::RenderOverview(scenario, MakeViewpoints(settings.loop.viewpoints,
                                                                 scenario.ObjectCentre())));
    }
    std::string decided_image = "—", t1_image = "—";
    if (const StepRecord* view = DecidedOrLastView(steps)) {
      // The truth at the object's pose before the episode, when the view was captured (the grasp
      // may have moved the object since).
      const auto truth =
          sim::ProjectTruthGrasps(truth_grasps, view->frame.intrinsics, view->frame.pose);
      decided_image =
          std::string("objects/") + stem + "_t" + std::to_string(view->viewpoint + 1) + ".png";
      sim::WritePng(out / decided_image,
                    sim::DrawViewReport(view->frame.rgb, truth, &view->decision, {}));
    }
    if (!eval.views.empty() && !r.before.top1.empty() && !r.after.top1.empty()) {
      t1_image = std::string("objects/") + stem + "_t1_top1.png";
      sim::WritePng(
          out / t1_image,
          sim::DrawViewReport(eval.views.front().frame.rgb, eval.views.front().truth, nullptr,
                              {{r.before.top1.front(), {255, 140, 0}, "before"},
                               {r.after.top1.front(), {230, 0, 230}, "after"}}));
    }
    const auto& s = r.summary;
    const std::string retrieval =
        !r.retrieval.queried ? "—"
        : r.retrieval.entry < 0
            ? "empty pool"
            : std::string(r.retrieval.matched ? "matched " : "new (nearest ") +
                  r.retrieval.entry_object + Fmt(", %.2f", r.retrieval.similarity) +
                  (r.retrieval.matched
                       ? ", start o" + std::to_string(r.retrieval.predicted_group + 1)
                       : std::string(")"));
    const auto yes = [](bool b) { return b ? "yes" : "no"; };
    rows << "| " << r.index + 1 << " | " << r.object << " | " << retrieval << " | "
         << (s.decided_grasp ? "t" + std::to_string(s.grasp_view + 1) : std::string("no")) << " | "
         << Fmt("%.3f", s.ee()) << " | " << yes(s.grasp_success) << " | " << r.pseudo_labels_correct
         << " / " << r.pseudo_labels << " | "
         << (r.adapt.attempted ? (r.adapt.rolled_back ? "rolled back" : "yes") : "no") << " | "
         << (r.before.correct ? "right" : "wrong") << " → " << (r.after.correct ? "right" : "wrong")
         << (r.top1_changed ? " (moved)" : " (same)") << " | " << r.truth_rectangles_t1 << " | "
         << (decided_image == "—" ? decided_image : "[view](" + decided_image + ")") << " · "
         << (t1_image == "—" ? t1_image : "[t1 top-1](" + t1_image + ")") << " |\n";
    report.push_back(sim::ToJson(r));
    std::printf("  %-12s decided %-3s EE %.3f success %-3s adapted %-3s t1 top-1 %s -> %s\n",
                r.object.c_str(), yes(s.decided_grasp), s.ee(), yes(s.grasp_success),
                yes(r.adapt.attempted && !r.adapt.rolled_back),
                r.before.correct ? "right" : "wrong", r.after.correct ? "right" : "wrong");
    std::fflush(stdout);
  });
  runner.Run(objects);

  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::ostringstream md;
  md << "# ETA Workbench headless demo\n\n"
     << "ETA (knowledge retrieval, exploration of 12 viewpoints, embodied filtering and scoring, "
     << "test-time adaptation, pool update) on " << objects.size()
     << " target objects in a row, seed " << settings.seed << ", shipped weights. "
     << "Renderer: " << context->Describe() << ". Took " << Fmt("%.1f", seconds) << " s.\n\n"
     << "- `overview.png`: the table, the arm and the viewpoint frusta of the first object\n"
     << "- per object, the decided view (or the last one visited when none decided): ground truth "
     << "thin blue, hull cyan with its centroid, candidates kept green / dropped red, the chosen "
     << "grasp yellow\n"
     << "- per object, its t1 evaluation view with the network's top-1 before (orange) and right "
     << "after (magenta) the object's adaptation, over the truth (docs/method.md §8)\n\n"
     << "| # | object | retrieval | decided | EE | lifted | pseudo-labels correct | adapted | "
        "t1 top-1 before → after | truth rects in t1 | images |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n"
     << rows.str();
  WriteFileAtomic(out / "report.json",
                  nlohmann::json({{"objects", report}, {"seconds", seconds}}).dump(1) + "\n");
  WriteFileAtomic(out / "report.md", md.str());
  std::printf("%s\nwrote %s/report.md\n", md.str().c_str(), out.string().c_str());
  return 0;
}

}  // namespace eta::app
