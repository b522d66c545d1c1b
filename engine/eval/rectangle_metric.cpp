#include "engine/eval/rectangle_metric.hpp"

#include <algorithm>
#include <cmath>

namespace eta {
namespace {

using Polygon = std::vector<Eigen::Vector2d>;

double SignedArea(const Polygon& p) {
  double twice = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
}

Polygon Counterclockwise(Polygon p) {
  if (SignedArea(p) < 0.0) std::reverse(p.begin(), p.end());
  return p;
}

Polygon Corners(const GraspRectangle& r) { return {r.corners.begin(), r.corners.end()}; }

bool Finite(const GraspRectangle& r) {
  return std::all_of(r.corners.begin(), r.corners.end(),
                     [](const Eigen::Vector2d& c) { return c.allFinite(); });
}

// Point strictly inside a counter-clockwise convex polygon.
bool StrictlyInside(const Polygon& ccw, const Eigen::Vector2d& p) {
  for (size_t i = 0; i < ccw.size(); ++i) {
    if (Cross(ccw[i], ccw[(i + 1) % ccw.size()], p) <= 0.0) return false;
  }
  return true;
}

}  // namespace

double PolygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  if (polygon.size() < 3) return 0.0;
  return std::abs(SignedArea(polygon));
}

std::vector<Eigen::Vector2d> IntersectConvexPolygons(const std::vector<Eigen::Vector2d>& subject,
                                                     const std::vector<Eigen::Vector2d>& clip) {
  if (subject.size() < 3 || clip.size() < 3) return {};
  if (PolygonArea(subject) <= 0.0 || PolygonArea(clip) <= 0.0) return {};
  Polygon output = Counterclockwise(subject);
  const Polygon edges = Counterclockwise(clip);
  // Sutherland-Hodgman: clip the subject by each edge's inner half-plane in turn.
  for (size_t e = 0; e < edges.size() && !output.empty(); ++e) {
    const Eigen::Vector2d& a = edges[e];
    const Eigen::Vector2d& b = edges[(e + 1) % edges.size()];
    const Polygon input = std::move(output);
    output.clear();
    for (size_t i = 0; i < input.size(); ++i) {
      const Eigen::Vector2d& current = input[i];
      const Eigen::Vector2d& previous = input[(i + input.size() - 1) % input.size()];
      const double c_side = Cross(a, b, current);
      const double p_side = Cross(a, b, previous);
      if (c_side >= 0.0) {
        if (p_side < 0.0) {
          const double t = p_side / (p_side - c_side);
          output.push_back(previous + t * (current - previous));
        }
        output.push_back(current);
      } else if (p_side >= 0.0) {
        const double t = p_side / (p_side - c_side);
        output.push_back(previous + t * (current - previous));
      }
    }
  }
  return output;
}

double RectangleIoU(const GraspRectangle& a, const GraspRectangle& b) {
  if (!Finite(a) || !Finite(b)) return 0.0;
  const Polygon pa = Corners(a), pb = Corners(b);
  const double area_a = PolygonArea(pa), area_b = PolygonArea(pb);
  const double intersection = PolygonArea(IntersectConvexPolygons(pa, pb));
  const double union_area = area_a + area_b - intersection;
  if (!(union_area > 0.0)) return 0.0;
  return std::clamp(intersection / union_area, 0.0, 1.0);
}

double RasterRectangleIoU(const GraspRectangle& a, const GraspRectangle& b, int samples_per_pixel) {
  if (!Finite(a) || !Finite(b) || samples_per_pixel < 1) return 0.0;
  const Polygon pa = Counterclockwise(Corners(a)), pb = Counterclockwise(Corners(b));
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (const Polygon* p : {&pa, &pb}) {
    for (const auto& c : *p) {
      min_x = std::min(min_x, c.x());
      min_y = std::min(min_y, c.y());
      max_x = std::max(max_x, c.x());
      max_y = std::max(max_y, c.y());
    }
  }
  const double step = 1.0 / samples_per_pixel;
  long long in_a_and_b = 0, in_a_or_b = 0;
  for (double y = std::floor(min_y) + step / 2; y <= max_y; y += step) {
    for (double x = std::floor(min_x) + step / 2; x <= max_x; x += step) {
      const Eigen::Vector2d p(x, y);
      const bool in_a = StrictlyInside(pa, p), in_b = StrictlyInside(pb, p);
      in_a_and_b += in_a && in_b;
      in_a_or_b += in_a || in_b;
    }
  }
  return in_a_or_b == 0 ? 0.0 : static_cast<double>(in_a_and_b) / static_cast<double>(in_a_or_b);
}

GraspMatch MatchGrasp(const GraspRectangle& prediction, const std::vector<GraspRectangle>& truth,
                      const GraspMatchSettings& settings) {
  GraspMatch match;
  int best_index = -1;
  const double predicted_angle = prediction.angle();
  for (size_t i = 0; i < truth.size(); ++i) {
    const double angle_difference = GraspAngleDistance(predicted_angle, truth[i].angle());
    if (!(angle_difference < settings.max_angle_difference)) continue;
    const double iou = RectangleIoU(prediction, truth[i]);
    if (best_index < 0 || iou > match.best_iou) {
      best_index = static_cast<int>(i);
      match.best_iou = iou;
      match.best_angle_difference = angle_difference;
    }
  }
  match.correct = best_index >= 0 && match.best_iou > settings.min_iou;
  match.matched_index = match.correct ? best_index : -1;
  return match;
}

GraspMatch MatchGrasp(const ImageGrasp& prediction, const std::vector<GraspRectangle>& truth,
                      const GraspMatchSettings& settings) {
  return MatchGrasp(ToRectangle(prediction), truth, settings);
}

bool AnyGraspCorrect(const std::vector<ImageGrasp>& predictions,
                     const std::vector<GraspRectangle>& truth, const GraspMatchSettings& settings) {
  return std::any_of(predictions.begin(), predictions.end(),
                     [&](const ImageGrasp& g) { return MatchGrasp(g, truth, settings).correct; });
}

}  // namespace eta
