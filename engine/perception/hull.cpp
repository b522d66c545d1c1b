#include "engine/perception/hull.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "engine/perception/segmenter.hpp"

namespace eta {

ObjectHull ComputeObjectHull(const cv::Mat& mask, HullSource source) {
  ValidateMask(mask, "ComputeObjectHull");
  ObjectHull out;
  // Work inside the mask's bounding box: objects cover a small part of the image.
  const cv::Rect box = cv::boundingRect(mask);
  if (box.area() == 0) return out;
  cv::Mat binary;
  cv::compare(mask(box), cv::Scalar(0), binary, cv::CMP_NE);

  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  out.components = count - 1;
  cv::Mat chosen = binary;
  if (source == HullSource::kLargestComponent && out.components > 1) {
    int best = 1;
    for (int i = 2; i < count; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
    }
    cv::compare(labels, cv::Scalar(best), chosen, cv::CMP_EQ);
  }
  out.mask_area_px = cv::countNonZero(chosen);

  // The outer contours carry every hull vertex; no need to pass all interior pixels.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(chosen, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, box.tl());
  std::vector<cv::Point> points;
  for (const auto& c : contours) points.insert(points.end(), c.begin(), c.end());
  cv::convexHull(points, out.polygon);
  out.hull_area_px = cv::contourArea(out.polygon);

  const cv::Moments polygon_moments = cv::moments(out.polygon);
  if (out.hull_area_px >= 0.5 && std::abs(polygon_moments.m00) > 1e-9) {
    out.centroid = {polygon_moments.m10 / polygon_moments.m00,
                    polygon_moments.m01 / polygon_moments.m00};
  } else {
    // A line or a single pixel: the polygon has no area, use the pixels' own centroid.
    out.degenerate = true;
    const cv::Moments pixel_moments = cv::moments(chosen, /*binaryImage=*/true);
    out.centroid = {box.x + pixel_moments.m10 / pixel_moments.m00,
                    box.y + pixel_moments.m01 / pixel_moments.m00};
  }
  return out;
}

double SignedDistanceToHull(const ObjectHull& hull, const Eigen::Vector2d& point) {
  if (hull.empty() || !point.allFinite()) return -std::numeric_limits<double>::infinity();
  if (hull.polygon.size() == 1) {
    const cv::Point& p = hull.polygon[0];
    return -std::hypot(point.x() - p.x, point.y() - p.y);
  }
  return cv::pointPolygonTest(
      hull.polygon, cv::Point2f(static_cast<float>(point.x()), static_cast<float>(point.y())),
      /*measureDist=*/true);
}

bool InsideHull(const ObjectHull& hull, const Eigen::Vector2d& point, double tolerance_px) {
  return SignedDistanceToHull(hull, point) >= -tolerance_px;
}

std::optional<cv::Point> NearestPixel(const cv::Size& size, const Eigen::Vector2d& point) {
  // Range check in doubles first: converting a huge coordinate to an integer is undefined.
  if (!point.allFinite() || point.x() < -0.5 || point.y() < -0.5 || point.x() >= size.width - 0.5 ||
      point.y() >= size.height - 0.5) {
    return std::nullopt;
  }
  return cv::Point(static_cast<int>(std::floor(point.x() + 0.5)),
                   static_cast<int>(std::floor(point.y() + 0.5)));
}

bool OnMask(const cv::Mat& mask, const Eigen::Vector2d& point) {
  if (mask.empty() || mask.type() != CV_8UC1) return false;
  const auto pixel = NearestPixel(mask.size(), point);
  return pixel && mask.at<uint8_t>(*pixel) != 0;
}

}  // namespace eta
