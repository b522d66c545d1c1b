#include "sim/scenario/first_view.hpp"

#include "engine/core/error.hpp"
#include "engine/explore/viewpoints.hpp"
#include "engine/loop/episode.hpp"
#include "engine/perception/instance_segmenter.hpp"
#include "sim/scenario/continual_runner.hpp"

namespace eta::sim {

FirstView RenderFirstView(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                          const std::string& object, Domain domain, uint64_t seed) {
  ScenarioSettings settings;
  settings.domain = domain;
  settings.object = object;
  settings.seed = seed;
  Scenario scenario(catalogue, meshes, settings);
  auto first = CaptureFirstFrame(scenario.robot(),
                                 MakeViewpoints(ViewpointSettings{}, scenario.ObjectCentre()));
  if (!first) {
    Fail(ErrorKind::kRuntime, "first view of " + object,
         "no viewpoint reachable at seed " + std::to_string(seed));
  }
  FirstView view;
  view.object = scenario.object().name;
  view.category = scenario.object().category;
  view.seed = seed;
  view.rgb = first->frame.rgb;
  view.mask =
      InstanceMaskSegmenter(static_cast<int32_t>(scenario.object_id())).Segment(first->frame);
  return view;
}

std::vector<FirstView> RenderRevisitFirstViews(const ObjectCatalogue& catalogue,
                                               MeshLibrary& meshes,
                                               const std::vector<std::string>& objects,
                                               uint64_t run_seed) {
  std::vector<FirstView> views;
  for (size_t i = 0; i < 2 * objects.size(); ++i) {
    views.push_back(RenderFirstView(catalogue, meshes, objects[i % objects.size()], Domain::kTarget,
                                    ObjectSeed(run_seed, static_cast<int>(i))));
  }
  return views;
}

}  // namespace eta::sim
