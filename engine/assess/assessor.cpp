#include "engine/assess/assessor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/perception/segmenter.hpp"

namespace eta {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Fmt(double value, int digits = 3) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

Criterion Make(Verdict verdict, double value, std::string detail) {
  Criterion c;
  c.verdict = verdict;
  c.value = value;
  c.detail = std::move(detail);
  return c;
}

bool FiniteGrasp(const ImageGrasp& g) {
  return std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(g.width) &&
         std::isfinite(g.angle) && std::isfinite(g.jaw);
}

}  // namespace

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kPass:
      return "pass";
    case Verdict::kFail:
      return "fail";
    case Verdict::kSkipped:
      return "skipped";
  }
  return "?";
}

const char* ToString(ViewAction action) {
  return action == ViewAction::kGrasp ? "grasp" : "explore";
}

double DepthAtPixel(const cv::Mat& depth, const Eigen::Vector2d& pixel, int window_px) {
  if (depth.empty() || depth.type() != CV_32FC1) return kNaN;
  const auto centre = NearestPixel(depth.size(), pixel);
  if (!centre) return kNaN;
  const auto valid = [](float z) { return std::isfinite(z) && z > 0.0f; };
  if (window_px <= 0) {
    const float z = depth.at<float>(*centre);
    return valid(z) ? z : kNaN;
  }
  std::vector<float> readings;
  for (int r = std::max(0, centre->y - window_px);
       r <= std::min(depth.rows - 1, centre->y + window_px); ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = std::max(0, centre->x - window_px);
         c <= std::min(depth.cols - 1, centre->x + window_px); ++c) {
      if (valid(row[c])) readings.push_back(row[c]);
    }
  }
  if (readings.empty()) return kNaN;
  const auto middle = readings.begin() + static_cast<std::ptrdiff_t>(readings.size() / 2);
  std::nth_element(readings.begin(), middle, readings.end());
  return *middle;
}

Criterion CheckDepth(double z, const EmbodiedParameters& p) {
  if (!std::isfinite(z) || z <= 0.0)
    return Make(Verdict::kFail, kNaN, "no depth reading at centre");
  if (z < p.camera_min_range_m) {
    return Make(Verdict::kFail, z, Fmt(z) + " m < CL_min " + Fmt(p.camera_min_range_m) + " m");
  }
  if (z > p.camera_max_range_m) {
    return Make(Verdict::kFail, z, Fmt(z) + " m > CL_max " + Fmt(p.camera_max_range_m) + " m");
  }
  return Make(Verdict::kPass, z,
              Fmt(z) + " m within [" + Fmt(p.camera_min_range_m) + ", " +
                  Fmt(p.camera_max_range_m) + "] m");
}

Criterion CheckWidth(double opening_m, const EmbodiedParameters& p) {
  if (!std::isfinite(opening_m)) return Make(Verdict::kFail, kNaN, "metric width not measurable");
  // docs/method.md §5: the rule names the quantity it bounds, so the reason reads on its own.
  const double w = p.RuleWidth(opening_m);
  const std::string quantity = std::string(ToString(p.width_rule)) + " rule: " +
                               (p.width_rule == WidthRule::kGgcnn ? "half-opening " : "opening ");
  const double lo = p.rule_min_m(), hi = p.rule_max_m();
  const bool gripper = p.width_rule == WidthRule::kGripper;
  if (w < lo) {
    return Make(
        Verdict::kFail, w,
        quantity + Fmt(w, 4) + " m < " + (gripper ? "min " : "W_max/10 ") + Fmt(lo, 4) + " m");
  }
  if (w > hi) {
    return Make(
        Verdict::kFail, w,
        quantity + Fmt(w, 4) + " m > " + (gripper ? "W_max " : "W_max/4 ") + Fmt(hi, 4) + " m");
  }
  return Make(Verdict::kPass, w,
              quantity + Fmt(w, 4) + " m within [" + Fmt(lo, 4) + ", " + Fmt(hi, 4) + "] m");
}

Criterion CheckCentreOnMask(const cv::Mat& mask, const Eigen::Vector2d& centre) {
  if (mask.empty() || cv::countNonZero(mask) == 0) return Make(Verdict::kFail, kNaN, "empty mask");
  if (!NearestPixel(mask.size(), centre)) {
    return Make(Verdict::kFail, 0.0, "centre outside the image");
  }
  return OnMask(mask, centre) ? Make(Verdict::kPass, 1.0, "centre on the object mask")
                              : Make(Verdict::kFail, 0.0, "centre off the object mask");
}

Criterion CheckCornersOffHull(const ObjectHull& hull, const GraspRectangle& rectangle,
                              double* max_inside_px) {
  if (max_inside_px != nullptr) *max_inside_px = kNaN;
  if (hull.empty()) return Make(Verdict::kFail, kNaN, "empty mask");
  int inside = 0;
  double deepest = -std::numeric_limits<double>::infinity();
  std::string which;
  for (int i = 0; i < 4; ++i) {
    const double d = SignedDistanceToHull(hull, rectangle.corners[static_cast<size_t>(i)]);
    deepest = std::max(deepest, d);
    if (d >= 0.0) {  // on the boundary counts as touching the object
      ++inside;
      which += (which.empty() ? "" : ",") + std::to_string(i);
    }
  }
  if (max_inside_px != nullptr) *max_inside_px = deepest;
  if (inside == 0) {
    return Make(Verdict::kPass, 0.0,
                "all corners outside the hull (nearest " + Fmt(-deepest, 1) + " px away)");
  }
  return Make(Verdict::kFail, inside,
              std::to_string(inside) + " corner(s) inside the hull: " + which);
}

ScoreTerms ComputeScore(const Eigen::Vector2d& centre, const ObjectHull& hull, double width_px,
                        const QualitySettings& q) {
  ScoreTerms t;
  if (hull.empty()) {
    t.reason = "empty mask";
    return t;
  }
  if (!centre.allFinite()) {
    t.reason = "non-finite centre";
    return t;
  }
  if (!std::isfinite(width_px) || width_px <= 0.0) {
    t.reason = "width must be a positive number of pixels, got " + Fmt(width_px, 2);
    return t;
  }
  if (width_px < q.min_width_px) {
    t.reason = "width " + Fmt(width_px, 2) + " px below " + Fmt(q.min_width_px, 2) + " px";
    return t;
  }
  t.centroid_distance_px = (centre - hull.centroid).norm();
  t.centre_capped = t.centroid_distance_px < q.min_centroid_distance_px;
  t.centre_term = q.lambda1 / std::max(t.centroid_distance_px, q.min_centroid_distance_px);
  t.width_term = q.lambda2 / width_px;
  t.score = t.centre_term + t.width_term;
  t.valid = std::isfinite(t.score);
  if (!t.valid) t.reason = "score not finite";
  return t;
}

GraspAssessor::GraspAssessor(AssessSettings settings, std::shared_ptr<const Reachability> reach)
    : settings_(std::move(settings)), reachability_(std::move(reach)) {
  settings_.Validate();
}

CandidateRecord GraspAssessor::AssessCandidate(const Frame& frame, const ImageGrasp& g, int index,
                                               const cv::Mat& mask, const ObjectHull& hull) const {
  const EmbodiedParameters& e = settings_.embodied;
  const QualitySettings& q = settings_.quality;
  CandidateRecord r;
  r.index = index;
  r.grasp = g;
  if (!FiniteGrasp(g)) {
    r.depth = r.width = r.reachable = r.centre_on_mask = r.corners_off_hull =
        Make(Verdict::kFail, kNaN, "candidate has non-finite fields");
    r.score.reason = "candidate has non-finite fields";
    r.drop_reason = "invalid candidate: non-finite x, y, width, angle or jaw";
    return r;
  }
  r.rectangle = ToRectangle(g);

  // Embodied constraints.
  const double z = DepthAtPixel(frame.depth, g.centre(), q.depth_window_px);
  r.depth = CheckDepth(z, e);
  if (!(g.width > 0.0)) {
    r.width = Make(Verdict::kFail, kNaN, "width must be positive, got " + Fmt(g.width, 2) + " px");
  } else {
    r.camera_grasp = ToCameraGrasp(g, z, frame.intrinsics);
    r.width = r.camera_grasp ? CheckWidth(r.camera_grasp->metric_width, e)
                             : Make(Verdict::kFail, kNaN, "no depth reading at centre");
  }
  // Primary quality criteria and the score.
  r.centre_on_mask = CheckCentreOnMask(mask, g.centre());
  r.corners_off_hull = CheckCornersOffHull(hull, r.rectangle, &r.corner_max_inside_px);
  r.primary_passed = r.centre_on_mask.passed() && r.corners_off_hull.passed();
  r.score = ComputeScore(g.centre(), hull, e.RuleWidth(g.width), q);

  // Reachability last: inverse kinematics is the one expensive criterion, and with every local
  // maximum assessed (docs/method.md §6) most candidates already fail a cheap one.
  if (!e.check_reachability) {
    r.reachable = Make(Verdict::kSkipped, kNaN, "disabled in settings");
  } else if (!reachability_) {
    r.reachable = Make(Verdict::kSkipped, kNaN, "no reachability model");
  } else if (!r.camera_grasp) {
    r.reachable = Make(Verdict::kFail, kNaN, "no 3D grasp pose (no depth or no width)");
  } else if (!r.depth.passed() || !r.width.passed() || !r.primary_passed) {
    r.reachable = Make(Verdict::kSkipped, kNaN, "not checked: another criterion fails");
  } else {
    // The poses the robot will execute (docs/method.md §1): pre-grasp, grasp and lift.
    const WorldGrasp world =
        ExecutableGrasp(*r.camera_grasp, frame.pose, e.grasp_approach, e.gripper_max_opening_m);
    const auto poses = reachability_->ReachablePoses(world);
    r.tcp_in_world = poses ? poses->grasp : PlanGraspPoses(world, reachability_->motion()).grasp;
    const bool ok = poses.has_value();
    const std::string how =
        std::string(ToString(e.grasp_approach)) + " approach, " + reachability_->name() + ")";
    r.reachable = Make(ok ? Verdict::kPass : Verdict::kFail, ok ? 1.0 : 0.0,
                       ok ? "pre-grasp, grasp and lift within limits (" + how
                          : "pre-grasp, grasp or lift out of reach (" + how);
  }
  r.constraints_passed = r.depth.passed() && r.width.passed() && r.reachable.passed();
  r.kept = r.constraints_passed && r.primary_passed && r.score.valid;

  if (!r.depth.passed()) {
    r.drop_reason = "depth: " + r.depth.detail;
  } else if (!r.width.passed()) {
    r.drop_reason = "width: " + r.width.detail;
  } else if (!r.reachable.passed()) {
    r.drop_reason = "reachability: " + r.reachable.detail;
  } else if (!r.centre_on_mask.passed()) {
    r.drop_reason = "centre: " + r.centre_on_mask.detail;
  } else if (!r.corners_off_hull.passed()) {
    r.drop_reason = "corners: " + r.corners_off_hull.detail;
  } else if (!r.score.valid) {
    r.drop_reason = "score: " + r.score.reason;
  }
  return r;
}

ViewDecision GraspAssessor::Assess(const Frame& frame, const std::vector<ImageGrasp>& candidates,
                                   const cv::Mat& mask_in) const {
  const cv::Mat& depth = frame.depth;
  if (depth.empty() || depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, "GraspAssessor", "frame needs a CV_32FC1 depth image (metres)");
  }
  const Intrinsics& k = frame.intrinsics;
  if (!k.Valid() || k.width != depth.cols || k.height != depth.rows) {
    Fail(ErrorKind::kInvalid, "GraspAssessor", "intrinsics must be valid and match the depth size");
  }
  cv::Mat mask = mask_in;
  if (mask.empty()) {
    mask = cv::Mat::zeros(depth.size(), CV_8UC1);
  } else {
    ValidateMask(mask, "GraspAssessor mask");
    if (mask.size() != depth.size()) {
      Fail(ErrorKind::kInvalid, "GraspAssessor", "mask size must match the depth image");
    }
  }

  ViewDecision d;
  d.epsilon = settings_.quality.epsilon;
  d.hull = ComputeObjectHull(mask, settings_.quality.hull_source);
  d.candidates.reserve(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    d.candidates.push_back(
        AssessCandidate(frame, candidates[i], static_cast<int>(i), mask, d.hull));
    const CandidateRecord& r = d.candidates.back();
    if (r.kept && (d.best < 0 || r.score.score > d.best_score)) {
      d.best = static_cast<int>(i);
      d.best_score = r.score.score;
    }
  }
  if (candidates.empty()) {
    d.reason = "no grasp candidates";
  } else if (d.hull.empty()) {
    d.reason = "empty mask: no object segmented";
  } else if (d.best < 0) {
    d.reason = "every candidate was dropped";
  } else if (d.best_score >= d.epsilon) {
    d.action = ViewAction::kGrasp;
    d.reason = "best S " + Fmt(d.best_score, 2) + " >= epsilon " + Fmt(d.epsilon, 2);
  } else {
    d.reason = "best S " + Fmt(d.best_score, 2) + " < epsilon " + Fmt(d.epsilon, 2);
  }
  return d;
}

nlohmann::json ToJson(const Criterion& c) {
  return {{"verdict", ToString(c.verdict)}, {"value", Number(c.value)}, {"detail", c.detail}};
}

nlohmann::json ToJson(const CandidateRecord& r) {
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& p : r.rectangle.corners) corners.push_back({p.x(), p.y()});
  nlohmann::json j = {{"index", r.index},
                      {"grasp",
                       {{"x", Number(r.grasp.x)},
                        {"y", Number(r.grasp.y)},
                        {"width", Number(r.grasp.width)},
                        {"angle", Number(r.grasp.angle)},
                        {"quality", Number(r.grasp.quality)},
                        {"jaw", Number(r.grasp.JawSize())}}},
                      {"corners", corners},
                      {"depth", ToJson(r.depth)},
                      {"width", ToJson(r.width)},
                      {"reachable", ToJson(r.reachable)},
                      {"centre_on_mask", ToJson(r.centre_on_mask)},
                      {"corners_off_hull", ToJson(r.corners_off_hull)},
                      {"corner_max_inside_px", Number(r.corner_max_inside_px)},
                      {"score",
                       {{"valid", r.score.valid},
                        {"centroid_distance_px", Number(r.score.centroid_distance_px)},
                        {"centre_term", Number(r.score.centre_term)},
                        {"width_term", Number(r.score.width_term)},
                        {"S", Number(r.score.score)},
                        {"centre_capped", r.score.centre_capped},
                        {"reason", r.score.reason}}},
                      {"constraints_passed", r.constraints_passed},
                      {"primary_passed", r.primary_passed},
                      {"kept", r.kept},
                      {"drop_reason", r.drop_reason}};
  if (r.camera_grasp) {
    const CameraGrasp& c = *r.camera_grasp;
    j["camera_grasp"] = {
        {"centre", {c.centre.x(), c.centre.y(), c.centre.z()}},
        {"closing_axis", {c.closing_axis.x(), c.closing_axis.y(), c.closing_axis.z()}},
        {"metric_width_m", c.metric_width}};
  }
  if (r.tcp_in_world) {
    const Eigen::Matrix4d m = r.tcp_in_world->matrix();
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
    j["tcp_in_world"] = rows;
  }
  return j;
}

nlohmann::json ToJson(const ViewDecision& d) {
  nlohmann::json polygon = nlohmann::json::array();
  for (const cv::Point& p : d.hull.polygon) polygon.push_back({p.x, p.y});
  nlohmann::json hull = {{"polygon", polygon},
                         {"hull_area_px", d.hull.hull_area_px},
                         {"mask_area_px", d.hull.mask_area_px},
                         {"components", d.hull.components},
                         {"degenerate", d.hull.degenerate}};
  hull["centroid"] = d.hull.empty() ? nlohmann::json(nullptr)
                                    : nlohmann::json({d.hull.centroid.x(), d.hull.centroid.y()});
  nlohmann::json candidates = nlohmann::json::array();
  for (const CandidateRecord& r : d.candidates) candidates.push_back(ToJson(r));
  return {
      {"action", ToString(d.action)}, {"best", d.best},     {"best_score", Number(d.best_score)},
      {"epsilon", d.epsilon},         {"reason", d.reason}, {"hull", hull},
      {"candidates", candidates}};
}

}  // namespace eta
