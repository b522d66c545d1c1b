#pragma once
// The rectangle metric of the grasp-detection literature (docs/method.md §8): a predicted grasp is
// correct when some ground-truth rectangle differs in angle by less than 30 degrees (angles are
// pi-periodic) and overlaps it with Jaccard index (IoU) above 0.25.
//
// GG-CNN computes the IoU by rasterising both rectangles with skimage.draw.polygon; here it is
// computed exactly as the area of the intersection of two convex polygons (Sutherland-Hodgman
// clipping), which the rasterised value approaches as the pixel grid gets finer.
#include <Eigen/Core>
#include <numbers>
#include <vector>

#include "engine/grasp/grasp.hpp"

namespace eta {

// Area of a simple polygon (absolute value of the shoelace sum). Fewer than 3 points -> 0.
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);

// Intersection of two convex polygons (either orientation). Degenerate inputs give an empty or
// zero-area result.
std::vector<Eigen::Vector2d> IntersectConvexPolygons(const std::vector<Eigen::Vector2d>& subject,
                                                     const std::vector<Eigen::Vector2d>& clip);

// Exact IoU of two rectangles (any corner order that traces the outline). 0 when the union has
// zero area (two degenerate rectangles) or when either rectangle has non-finite corners.
double RectangleIoU(const GraspRectangle& a, const GraspRectangle& b);

// IoU by sampling a regular grid of `samples_per_pixel`^2 points inside each unit pixel (points
// inside a rectangle, boundary excluded). The exact value's reference for tests and a check of
// what a rasterising implementation would report.
double RasterRectangleIoU(const GraspRectangle& a, const GraspRectangle& b, int samples_per_pixel);

struct GraspMatchSettings {
  double max_angle_difference = std::numbers::pi / 6.0;  // strictly below, radians
  double min_iou = 0.25;                                 // strictly above
};

struct GraspMatch {
  bool correct = false;
  int matched_index = -1;              // best-overlap ground-truth rectangle when correct, else -1
  double best_iou = 0.0;               // best IoU over rectangles within the angle limit
  double best_angle_difference = 0.0;  // angle difference of that best-IoU rectangle
};

GraspMatch MatchGrasp(const GraspRectangle& prediction, const std::vector<GraspRectangle>& truth,
                      const GraspMatchSettings& settings = {});
GraspMatch MatchGrasp(const ImageGrasp& prediction, const std::vector<GraspRectangle>& truth,
                      const GraspMatchSettings& settings = {});

// GG-CNN's evaluation: the image counts as correct if any of the predicted grasps (its top-N)
// matches. An empty prediction list is incorrect.
bool AnyGraspCorrect(const std::vector<ImageGrasp>& predictions,
                     const std::vector<GraspRectangle>& truth,
                     const GraspMatchSettings& settings = {});

}  // namespace eta
