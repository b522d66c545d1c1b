#pragma once
// How a network is scored on an object (docs/method.md §8): the evaluation views are captured
// before anything moves (t1, or all V views), the ground truth is projected into each, and a
// network's accuracy on the object is whether its own top-1 (the reference post-processing,
// GG-CNN's min distance 20) matches some truth rectangle (angle < 30 degrees, Jaccard > 0.25).
// Every row of the tables is scored this way, each with its own network at its own moment.
#include <string>
#include <vector>

#include "engine/explore/viewpoints.hpp"
#include "engine/gnet/detector.hpp"
#include "engine/grasp/grasp.hpp"
#include "engine/perception/frame.hpp"
#include "engine/robot.hpp"
#include "sim/truth/antipodal.hpp"

namespace eta::sim {

enum class EvalViews { kFirst, kAll };
const char* ToString(EvalViews views);  // "t1" | "all"
// Error(kInvalid) naming `what` when `text` is neither.
EvalViews ParseEvalViews(const std::string& text, const std::string& what = "--eval-views");

struct EvaluationView {
  int viewpoint = -1;  // 0-based trajectory index (t_{viewpoint+1})
  Frame frame;
  std::vector<GraspRectangle> truth;  // the ground truth projected into this view
};

struct Evaluation {
  std::vector<EvaluationView> views;
  int truth_grasps = 0;  // in the world, before projection
  double ms = 0.0;       // moves + captures
};

// Moves the camera to the evaluation viewpoints (kFirst: the first reachable one, t1) and captures
// each; unreachable viewpoints are left out. Call before the episode touches the object.
Evaluation CaptureEvaluation(Robot& robot, const std::vector<Viewpoint>& viewpoints,
                             const std::vector<TruthGrasp>& truth, EvalViews which);

struct NetworkScore {
  int views = 0, correct = 0;
  std::vector<ImageGrasp> top1;    // per view; a view without any peak has quality 0, width 0
  std::vector<bool> view_correct;  // per view
  double accuracy() const { return views > 0 ? static_cast<double>(correct) / views : 0.0; }
};

// The network's top-1 on every evaluation view against that view's truth.
NetworkScore ScoreNetwork(GraspDetector& detector, const Evaluation& evaluation);
// Whether any view's top-1 moved (centre, angle or width) between two scores of the same views.
bool Top1Changed(const NetworkScore& before, const NetworkScore& after);

}  // namespace eta::sim
