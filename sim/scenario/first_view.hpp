#pragma once
// I_t1 and its instance mask for one placement of one object: what the knowledge encoder sees at
// the start of an episode (docs/method.md §3). The continual runner places object i of a run with
// seed s at scenario seed ObjectSeed(s, i); rendering the same seed here gives the same view, so
// the encoder's training and the threshold calibration work on exactly the runs' pictures.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim/scenario/scenario.hpp"

namespace eta::sim {

struct FirstView {
  std::string object, category;
  uint64_t seed = 0;
  cv::Mat rgb;   // CV_8UC3, RGB
  cv::Mat mask;  // CV_8UC1, 255 = the object (the renderer's instance ids)
};

// Needs a current GL context. Error(kRuntime) naming the object when no viewpoint is reachable.
FirstView RenderFirstView(const ObjectCatalogue& catalogue, MeshLibrary& meshes,
                          const std::string& object, Domain domain, uint64_t seed);

// A revisit sequence's first views: `objects` twice over in the target environment, visit i
// placed as a run with `run_seed` places its object i (ObjectSeed(run_seed, i)).
std::vector<FirstView> RenderRevisitFirstViews(const ObjectCatalogue& catalogue,
                                               MeshLibrary& meshes,
                                               const std::vector<std::string>& objects,
                                               uint64_t run_seed);

}  // namespace eta::sim
