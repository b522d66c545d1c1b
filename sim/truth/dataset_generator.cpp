#include "sim/truth/dataset_generator.hpp"

#include "sim/truth/scenario_truth.hpp"

#include <algorithm>

#include <cstdio>
#include <numbers>
#include <random>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"
#include "engine/explore/viewpoints.hpp"
#include "sim/truth/antipodal.hpp"

namespace eta::sim {

DatasetReport GenerateDataset(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                              const DatasetSettings& settings, const std::filesystem::path& out,
                              const std::function<void(int, int)>& progress) {
  if (settings.count < 1) Fail(ErrorKind::kInvalid, "dataset", "--count must be >= 1");
  DatasetReport report;
  report.objects = settings.objects;
  if (report.objects.empty()) {
    const ObjectSet set =
        settings.domain == Domain::kSource ? ObjectSet::kSource : ObjectSet::kTarget;
    for (const auto& e : catalogue.InSet(set)) report.objects.push_back(e.name);
  }
  if (report.objects.empty()) Fail(ErrorKind::kInvalid, "dataset", "no objects in the chosen set");
  for (const auto& name : report.objects) catalogue.Find(name);
  std::filesystem::create_directories(out);
  std::mt19937_64 rng(settings.seed * 0x9E3779B97F4A7C15ull + 101);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (settings.views_per_scene < 1)
    Fail(ErrorKind::kInvalid, "dataset", "views per scene must be >= 1");
  int total_rectangles = 0;
  // samples.csv: which scene, object and view each sample shows (per-object evaluation).
  std::string index = "sample,scene,object,view,rectangles\n";
  for (int i = 0; i < settings.count; ++i) {
    ScenarioSettings scenario_settings;
    scenario_settings.domain = settings.domain;
    scenario_settings.object = report.objects[static_cast<size_t>(i) % report.objects.size()];
    scenario_settings.seed = settings.seed * 100003ull + static_cast<uint64_t>(i);
    scenario_settings.position_jitter_m = 0.03;
    Scenario scenario(catalogue, meshes, scenario_settings);
    const Eigen::Vector3d centre = scenario.ObjectCentre();
    // Camera poses first: the order of the draws fixes what a seed produces.
    std::vector<CameraPose> cameras;
    for (int v = 0; v < settings.views_per_scene; ++v) {
      if (settings.domain == Domain::kSource) {
        // Cornell-like: roughly top-down from 0.45-0.6 m, a few degrees of tilt, any image
        // rotation.
        const double height = 0.45 + 0.15 * unit(rng);
        const double tilt = 0.12 * unit(rng), tilt_dir = 2 * std::numbers::pi * unit(rng);
        const double roll = 2 * std::numbers::pi * unit(rng);
        const Eigen::Vector3d eye =
            centre + height * Eigen::Vector3d(std::sin(tilt) * std::cos(tilt_dir),
                                              std::sin(tilt) * std::sin(tilt_dir), std::cos(tilt));
        cameras.push_back(
            CameraPose::LookAt(eye, centre, Eigen::Vector3d(std::cos(roll), std::sin(roll), 0)));
      } else {
        const auto viewpoints = MakeViewpoints(ViewpointSettings{}, centre);
        cameras.push_back(
            viewpoints[static_cast<size_t>(unit(rng) * viewpoints.size()) % viewpoints.size()]
                .pose);
      }
    }
    scenario.robot().Home();
    const auto& object = scenario.scene().object(scenario.object_id());
    AntipodalSettings antipodal;
    antipodal.seed = scenario_settings.seed;
    antipodal.friction = 1.2 * object.spec.friction;
    const Eigen::Isometry3d pose = scenario.scene().ObjectPose(scenario.object_id());
    const auto candidates = SampleAntipodalGrasps(*object.spec.mesh, pose, antipodal);
    SimRobotSettings robot;
    // The grasps are checked once per scene (world frame) and projected into every view.
    ScenarioTruthSettings annotator;
    annotator.kind = TruthKind::kGeometric;
    annotator.max_kept = settings.geometric_labels;
    const auto held =
        settings.geometric_labels > 0 && settings.annotator_labels
            ? ScenarioTruthGrasps(scenario, scenario_settings.seed, pose, annotator)
        : settings.geometric_labels > 0
            ? std::vector<TruthGrasp>(
                  candidates.begin(),
                  candidates.begin() +
                      std::min<size_t>(candidates.size(),
                                       static_cast<size_t>(settings.geometric_labels)))
            : CheckGraspsInPhysics(candidates, object.spec, pose, scenario.scene().table(), robot,
                                   settings.max_checked, settings.max_kept,
                                   &report.checks[scenario_settings.object]);
    bool wrote_any = false;
    for (size_t view = 0; view < cameras.size(); ++view) {
      const CameraPose& camera = cameras[view];
      if (held.empty()) break;
      static_cast<SimCamera&>(scenario.robot().camera()).set_pose(camera);
      const Frame frame = scenario.robot().camera().Capture();
      const auto rectangles = ProjectTruthGrasps(held, frame.intrinsics, frame.pose);
      if (rectangles.empty()) continue;
      char stem[32];
      std::snprintf(stem, sizeof(stem), "pcd%04d", report.written);
      WriteRgbImage(out / (std::string(stem) + "r.png"), frame.rgb);
      WriteDepthTiff(out / (std::string(stem) + "d.tiff"), frame.depth);
      WriteCornellRectangles(out / (std::string(stem) + "cpos.txt"), rectangles);
      index += std::string(stem) + "," + std::to_string(i) + "," + scenario_settings.object + "," +
               std::to_string(view) + "," + std::to_string(rectangles.size()) + "\n";
      ++report.written;
      wrote_any = true;
      total_rectangles += static_cast<int>(rectangles.size());
    }
    if (!wrote_any) ++report.skipped;
    if (progress) progress(i + 1, settings.count);
  }
  WriteFileAtomic(out / "samples.csv", index);
  report.mean_rectangles =
      report.written > 0 ? static_cast<double>(total_rectangles) / report.written : 0.0;
  return report;
}

}  // namespace eta::sim
