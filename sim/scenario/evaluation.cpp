#include "sim/scenario/evaluation.hpp"

#include <chrono>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/eval/rectangle_metric.hpp"

namespace eta::sim {

const char* ToString(EvalViews views) { return views == EvalViews::kAll ? "all" : "t1"; }

EvalViews ParseEvalViews(const std::string& text, const std::string& what) {
  if (text == "t1") return EvalViews::kFirst;
  if (text == "all") return EvalViews::kAll;
  Fail(ErrorKind::kInvalid, what, "expected t1 or all, got \"" + text + "\"");
}

Evaluation CaptureEvaluation(Robot& robot, const std::vector<Viewpoint>& viewpoints,
                             const std::vector<TruthGrasp>& truth, EvalViews which) {
  const auto start = std::chrono::steady_clock::now();
  Evaluation evaluation;
  evaluation.truth_grasps = static_cast<int>(truth.size());
  for (size_t i = 0; i < viewpoints.size(); ++i) {
    if (!robot.MoveCameraTo(viewpoints[i].pose).ok) continue;
    EvaluationView view;
    view.viewpoint = static_cast<int>(i);
    view.frame = robot.camera().Capture();
    view.truth = ProjectTruthGrasps(truth, view.frame.intrinsics, view.frame.pose);
    evaluation.views.push_back(std::move(view));
    if (which == EvalViews::kFirst) break;
  }
  evaluation.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return evaluation;
}

NetworkScore ScoreNetwork(GraspDetector& detector, const Evaluation& evaluation) {
  NetworkScore score;
  for (const EvaluationView& view : evaluation.views) {
    const auto grasps = detector.Predict(view.frame.depth, std::nullopt, view.frame.rgb, 1);
    const ImageGrasp top = grasps.empty() ? ImageGrasp{} : grasps.front();
    const bool correct = !grasps.empty() && MatchGrasp(top, view.truth).correct;
    score.top1.push_back(top);
    score.view_correct.push_back(correct);
    ++score.views;
    if (correct) ++score.correct;
  }
  return score;
}

bool Top1Changed(const NetworkScore& before, const NetworkScore& after) {
  if (before.top1.size() != after.top1.size()) return true;
  for (size_t i = 0; i < before.top1.size(); ++i) {
    const ImageGrasp& a = before.top1[i];
    const ImageGrasp& b = after.top1[i];
    // A pixel, a degree or a pixel of width: below that the rectangle metric cannot tell.
    if (std::abs(a.x - b.x) >= 1.0 || std::abs(a.y - b.y) >= 1.0 ||
        std::abs(a.angle - b.angle) >= M_PI / 180.0 || std::abs(a.width - b.width) >= 1.0) {
      return true;
    }
  }
  return false;
}

}  // namespace eta::sim
