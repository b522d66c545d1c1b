#pragma once
// Convex hull and centroid of an object mask (paper: "construct a convex hull M^v by OpenCV
// tools ... object centroid m^v"). Pixel coordinates follow the grasp convention: (x = column,
// y = row), pixel centres at integers.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace eta {

enum class HullSource {
  kLargestComponent,  // the 8-connected component with most pixels (default: one object)
  kAllPoints,         // every mask pixel (an object split by an occluder)
};

struct ObjectHull {
  std::vector<cv::Point> polygon;  // convex hull vertices, OpenCV order; empty = no hull
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // m^v (valid only when !empty())
  double hull_area_px = 0.0;
  double mask_area_px = 0.0;  // pixels of the mask the hull was built from
  int components = 0;         // 8-connected components in the whole mask
  // True when the hull polygon has no area (a line or a single pixel): the centroid then comes
  // from the pixels' moments instead of the polygon's.
  bool degenerate = false;

  bool empty() const { return polygon.empty(); }
};

// Throws Error(kInvalid) for a non-CV_8UC1 or zero-sized mask. An all-zero mask gives an empty
// hull (no centroid), never an exception: callers record "empty mask".
ObjectHull ComputeObjectHull(const cv::Mat& mask,
                             HullSource source = HullSource::kLargestComponent);

// Signed distance of a point to the hull boundary in pixels: > 0 inside, 0 on the edge, < 0
// outside. -infinity for an empty hull.
double SignedDistanceToHull(const ObjectHull& hull, const Eigen::Vector2d& point);
// Inside or on the boundary (within `tolerance_px`).
bool InsideHull(const ObjectHull& hull, const Eigen::Vector2d& point, double tolerance_px = 0.0);

// The pixel whose centre is nearest `point` (halves round up); empty outside the image or for
// non-finite coordinates.
std::optional<cv::Point> NearestPixel(const cv::Size& size, const Eigen::Vector2d& point);

// The mask value at the pixel nearest `point`; false outside the image or for NaN coordinates.
bool OnMask(const cv::Mat& mask, const Eigen::Vector2d& point);

}  // namespace eta
