// eta demo: the headless tour scripts/run gives when there is no display. Renders the default
// tabletop from every viewpoint (RGB, depth, mask), an overview with the viewpoint frusta, and writes
// a short report (Markdown + JSON) of what it saw.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/core/files.hpp"
#include "engine/explore/viewpoints.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/visualize.hpp"
#include "sim/scenario/overview.hpp"

namespace eta::app {

int RunDemo(Args& args) {
  const std::filesystem::path out = args.ValueOr("--out", "out/demo");
  const auto catalogue = LoadCatalogue(args);
  const auto settings = ReadScenarioSettings(args, catalogue);
  args.Finish();
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  sim::Scenario scenario(catalogue, meshes, settings);
  const auto viewpoints = MakeViewpoints(ViewpointSettings{}, scenario.ObjectCentre());
  std::filesystem::create_directories(out / "views");
  sim::WritePng(out / "overview.png", sim::RenderOverview(scenario, viewpoints));

  nlohmann::json report;
  report["object"] = {{"name", scenario.object().name}, {"category", scenario.object().category}};
  report["domain"] = std::string(sim::ToString(settings.domain));
  report["seed"] = settings.seed;
  report["renderer"] = context->Describe();
  report["catalogue_objects"] = catalogue.size();
  std::ostringstream table;
  table << "| view | group | azimuth | elevation | reachable | object pixels | depth at centre (m) |\n"
        << "|---|---|---|---|---|---|---|\n";
  for (const auto& v : viewpoints) {
    nlohmann::json row = {{"view", v.index}, {"group", v.group}};
    const MotionResult moved = scenario.robot().MoveCameraTo(v.pose);
    row["reachable"] = moved.ok;
    int pixels = 0;
    double centre_depth = 0.0;
    if (moved.ok) {
      const Frame frame = scenario.robot().camera().Capture();
      const cv::Mat mask = frame.instance_ids == static_cast<int>(scenario.object_id());
      pixels = cv::countNonZero(mask);
      centre_depth = frame.depth.at<float>(frame.depth.rows / 2, frame.depth.cols / 2);
      char name[32];
      std::snprintf(name, sizeof(name), "%02d", v.index);
      sim::WritePng(out / "views" / (std::string(name) + "_rgb.png"), frame.rgb);
      sim::WritePng(out / "views" / (std::string(name) + "_depth.png"), sim::ColouriseDepth(frame.depth));
      sim::WritePng(out / "views" / (std::string(name) + "_mask.png"), sim::MaskToRgb(mask));
    }
    row["object_pixels"] = pixels;
    row["centre_depth_m"] = centre_depth;
    report["views"].push_back(row);
    char line[200];
    std::snprintf(line, sizeof(line), "| %d | o%d | %.0f° | %.0f° | %s | %d | %.3f |\n", v.index,
                  v.group + 1, v.azimuth_rad * 180.0 / 3.14159265358979, v.elevation_rad * 180.0 / 3.14159265358979,
                  moved.ok ? "yes" : "no", pixels, centre_depth);
    table << line;
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  report["seconds"] = seconds;
  std::ostringstream md;
  md << "# ETA Workbench headless demo\n\n"
     << "Object **" << scenario.object().name << "** (" << scenario.object().category << "), "
     << sim::ToString(settings.domain) << " domain, seed " << settings.seed << ".\n"
     << "Renderer: " << context->Describe() << ". Took " << seconds << " s.\n\n"
     << "- `overview.png`: the table, the arm and the 12 viewpoint frusta coloured by observation group\n"
     << "- `views/NN_rgb.png`, `NN_depth.png` (colour-mapped, scale bar), `NN_mask.png` (exact instance mask)\n\n"
     << table.str();
  WriteFileAtomic(out / "report.json", report.dump(2) + "\n");
  WriteFileAtomic(out / "report.md", md.str());
  std::printf("%s", md.str().c_str());
  std::printf("\nwrote %s\n", out.string().c_str());
  return 0;
}

}  // namespace eta::app
