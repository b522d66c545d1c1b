#pragma once
// Embodied constraints (docs/method.md §5) and quality assessment (docs/method.md §6, paper Eqs.
// 12-16) of the grasp candidates of one view, producing records meant to be saved and displayed.
//
// Per candidate, in this order (Algorithm 1 drops constraint failures before scoring, but every
// criterion is still evaluated and recorded so the GUI can show why):
//   depth        z at the centre in [CL_min, CL_max]                          value: metres
//   width        the width rule's quantity of the metric opening w * z / fx    value: metres
//                (ggcnn: half of it in [W_max / 10, W_max / 4]; opening; gripper)
//   reachable    the TCP pose has an IK solution within limits (injected)     value: 1 / 0
//   centre       the centre pixel lies on the mask (Eq. 12)                   value: 1 / 0
//   corners      no rectangle corner inside or on the hull (Eq. 15)           value: # inside
//   score        S = lambda1 / max(||q - m||, d_min) + lambda2 / ||w||  (Eq. 16, pixels; w is
//                the width rule's quantity)
// A candidate is kept when every criterion passes (skipped ones count as passing) and S is
// finite; the view's decision is Grasp with the kept candidate of highest S when that S >=
// epsilon (Eq. 17), else Explore.
#include <limits>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/assess/reachability.hpp"
#include "engine/assess/settings.hpp"
#include "engine/grasp/grasp.hpp"
#include "engine/perception/frame.hpp"
#include "engine/perception/hull.hpp"

namespace eta {

enum class Verdict { kPass, kFail, kSkipped };
const char* ToString(Verdict verdict);  // "pass", "fail", "skipped"

struct Criterion {
  Verdict verdict = Verdict::kFail;
  double value = std::numeric_limits<double>::quiet_NaN();  // NaN = not measurable
  std::string detail;  // why, in a few words ("0.031 m > max 0.021 m", "no depth reading")

  bool passed() const { return verdict != Verdict::kFail; }
};

struct ScoreTerms {
  bool valid = false;
  double centroid_distance_px = std::numeric_limits<double>::quiet_NaN();  // ||q - m||
  double centre_term = std::numeric_limits<double>::quiet_NaN();  // lambda1 / max(d, d_min)
  double width_term = std::numeric_limits<double>::quiet_NaN();   // lambda2 / w
  double score = std::numeric_limits<double>::quiet_NaN();        // S
  bool centre_capped = false;  // d < d_min: the division guard applied
  std::string reason;          // why not valid
};

struct CandidateRecord {
  int index = 0;  // position in the detector's list
  ImageGrasp grasp;
  GraspRectangle rectangle;
  Criterion depth;
  Criterion width;
  Criterion reachable;
  Criterion centre_on_mask;
  Criterion corners_off_hull;
  double corner_max_inside_px = std::numeric_limits<double>::quiet_NaN();  // > 0: into the hull
  ScoreTerms score;
  bool constraints_passed = false;  // depth, width, reachable
  bool primary_passed = false;      // centre, corners
  bool kept = false;                // all of the above and a valid score
  std::string drop_reason;          // first failing criterion; empty when kept
  std::optional<CameraGrasp> camera_grasp;
  std::optional<Eigen::Isometry3d> tcp_in_world;
};

enum class ViewAction { kGrasp, kExplore };
const char* ToString(ViewAction action);  // "grasp", "explore"

struct ViewDecision {
  ViewAction action = ViewAction::kExplore;
  int best = -1;  // index into `candidates` of the kept candidate with the highest S, or -1
  double best_score = std::numeric_limits<double>::quiet_NaN();
  double epsilon = 4.0;
  std::string reason;
  ObjectHull hull;
  std::vector<CandidateRecord> candidates;

  const CandidateRecord* best_candidate() const {
    return best >= 0 ? &candidates[static_cast<size_t>(best)] : nullptr;
  }
};

// NaN values are written as null; the hull as polygon + centroid.
nlohmann::json ToJson(const Criterion& criterion);
nlohmann::json ToJson(const CandidateRecord& record);
nlohmann::json ToJson(const ViewDecision& decision);

// --- The individual criteria, usable on their own (and unit-tested one by one). ---
// Depth of the grasp point: the centre pixel (window 0) or the median of the valid readings in
// the (2r + 1)^2 window; NaN when there is none. Valid = finite and > 0.
double DepthAtPixel(const cv::Mat& depth, const Eigen::Vector2d& pixel, int window_px);
Criterion CheckDepth(double depth_m, const EmbodiedParameters& params);
// `opening_m` is the metric opening; the criterion's value is the rule's quantity (metres).
Criterion CheckWidth(double opening_m, const EmbodiedParameters& params);
// An empty mask (no pixels set) fails with "empty mask".
Criterion CheckCentreOnMask(const cv::Mat& mask, const Eigen::Vector2d& centre);
// An empty hull fails with "empty mask". `max_inside_px` receives the largest signed distance of
// a corner into the hull (> 0 inside).
Criterion CheckCornersOffHull(const ObjectHull& hull, const GraspRectangle& rectangle,
                              double* max_inside_px = nullptr);
ScoreTerms ComputeScore(const Eigen::Vector2d& centre, const ObjectHull& hull, double width_px,
                        const QualitySettings& settings);

class GraspAssessor {
 public:
  // Validates the settings (Error(kInvalid)). `reachability` may be null: the criterion is then
  // recorded as skipped ("no reachability model").
  explicit GraspAssessor(AssessSettings settings = {},
                         std::shared_ptr<const Reachability> reachability = nullptr);

  // The frame needs a CV_32FC1 depth image matching its intrinsics; the mask (CV_8UC1, same
  // size) comes from a Segmenter. An empty cv::Mat mask counts as "nothing segmented".
  // Candidates are in the frame's full-image pixel coordinates. Throws Error(kInvalid) for a
  // malformed frame or mask; never for bad candidates (those are recorded as dropped).
  ViewDecision Assess(const Frame& frame, const std::vector<ImageGrasp>& candidates,
                      const cv::Mat& mask) const;
  // One candidate against a precomputed hull (Assess computes the hull once per view).
  CandidateRecord AssessCandidate(const Frame& frame, const ImageGrasp& grasp, int index,
                                  const cv::Mat& mask, const ObjectHull& hull) const;

  const AssessSettings& settings() const { return settings_; }

 private:
  AssessSettings settings_;
  std::shared_ptr<const Reachability> reachability_;
};

}  // namespace eta
