#include "engine/gnet/targets.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "engine/core/error.hpp"
#include "engine/gnet/processing.hpp"

namespace eta {
namespace {

// PNPOLY, as skimage's point_in_polygon: even-odd rule on the pixel centre.
bool PointInPolygon(const std::vector<Eigen::Vector2d>& p, double x, double y) {
  bool inside = false;
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    const double xi = p[i].x(), yi = p[i].y(), xj = p[j].x(), yj = p[j].y();
    if (((yi <= y && y < yj) || (yj <= y && y < yi)) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) {
      inside = !inside;
    }
  }
  return inside;
}

// Maps a rectangle through a per-axis affine pixel transform x' = ax * x + bx (and y).
GraspRectangle MapAxes(const GraspRectangle& r, double ax, double bx, double ay, double by) {
  GraspRectangle out;
  for (size_t k = 0; k < 4; ++k) {
    out.corners[k] = Eigen::Vector2d(ax * r.corners[k].x() + bx, ay * r.corners[k].y() + by);
  }
  return out;
}

// One counter-clockwise quarter turn of a w x h image (cv::ROTATE_90_COUNTERCLOCKWISE):
// pixel (x, y) goes to (y, w - 1 - x).
GraspRectangle QuarterTurn(const GraspRectangle& r, int width) {
  GraspRectangle out;
  for (size_t k = 0; k < 4; ++k) {
    out.corners[k] = Eigen::Vector2d(r.corners[k].y(), width - 1 - r.corners[k].x());
  }
  return out;
}

cv::Mat Rotate(const cv::Mat& image, int quarter_turns) {
  cv::Mat out = image;
  for (int k = 0; k < quarter_turns; ++k) {
    cv::Mat next;
    cv::rotate(out, next, cv::ROTATE_90_COUNTERCLOCKWISE);
    out = next;
  }
  return out;
}

// Image.zoom: keep the central (1 - zoom) crop and stretch it back to the full size.
cv::Rect ZoomRect(cv::Size size, double zoom) {
  const int sr = static_cast<int>(size.height * (1.0 - zoom)) / 2;
  const int sc = static_cast<int>(size.width * (1.0 - zoom)) / 2;
  return {sc, sr, size.width - 2 * sc, size.height - 2 * sr};
}

cv::Mat Resize(const cv::Mat& image, cv::Size size) {
  if (image.size() == size) return image;
  cv::Mat out;
  const bool shrinking = size.width < image.cols || size.height < image.rows;
  cv::resize(image, out, size, 0, 0, shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

// Rectangle mapping of cv::resize from `from` to `to` (pixel centres aligned).
GraspRectangle MapResize(const GraspRectangle& r, cv::Size from, cv::Size to) {
  const double sx = static_cast<double>(to.width) / from.width;
  const double sy = static_cast<double>(to.height) / from.height;
  return MapAxes(r, sx, 0.5 * sx - 0.5, sy, 0.5 * sy - 0.5);
}

}  // namespace

std::vector<cv::Point> PolygonPixels(const std::vector<Eigen::Vector2d>& polygon, cv::Size shape) {
  std::vector<cv::Point> pixels;
  if (polygon.size() < 3) return pixels;
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (const auto& v : polygon) {
    if (!v.allFinite()) return pixels;
    min_x = std::min(min_x, v.x());
    min_y = std::min(min_y, v.y());
    max_x = std::max(max_x, v.x());
    max_y = std::max(max_y, v.y());
  }
  // skimage: minr = int(max(0, r.min())), maxr = min(shape - 1, ceil(r.max())).
  const int r0 = static_cast<int>(std::max(0.0, min_y));
  const int c0 = static_cast<int>(std::max(0.0, min_x));
  const int r1 = static_cast<int>(std::min<double>(shape.height - 1, std::ceil(max_y)));
  const int c1 = static_cast<int>(std::min<double>(shape.width - 1, std::ceil(max_x)));
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      if (PointInPolygon(polygon, c, r)) pixels.emplace_back(c, r);
    }
  }
  return pixels;
}

GraspRectangle CompactRectangle(const GraspRectangle& rectangle) {
  ImageGrasp g = FromRectangle(rectangle);
  g.width /= 3.0;
  g.jaw = rectangle.jaw();
  return ToRectangle(g);
}

TargetMaps DrawTargetMaps(const std::vector<GraspRectangle>& rectangles, cv::Size size) {
  cv::Mat position = cv::Mat::zeros(size, CV_32FC1);
  cv::Mat angle = cv::Mat::zeros(size, CV_32FC1);
  cv::Mat width = cv::Mat::zeros(size, CV_32FC1);
  for (const GraspRectangle& r : rectangles) {
    const GraspRectangle compact = CompactRectangle(r);
    const std::vector<Eigen::Vector2d> polygon(compact.corners.begin(), compact.corners.end());
    const float a = static_cast<float>(r.angle());
    const float length = static_cast<float>(r.length());
    for (const cv::Point& p : PolygonPixels(polygon, size)) {
      position.at<float>(p) = 1.0f;
      angle.at<float>(p) = a;
      width.at<float>(p) = length;
    }
  }
  TargetMaps maps;
  maps.quality = position;
  maps.cos2 = cv::Mat(size, CV_32FC1);
  maps.sin2 = cv::Mat(size, CV_32FC1);
  for (int r = 0; r < size.height; ++r) {
    const float* a = angle.ptr<float>(r);
    float* c = maps.cos2.ptr<float>(r);
    float* s = maps.sin2.ptr<float>(r);
    for (int k = 0; k < size.width; ++k) {
      c[k] = std::cos(2.0f * a[k]);
      s[k] = std::sin(2.0f * a[k]);
    }
  }
  cv::min(width, 150.0f, width);
  cv::max(width, 0.0f, width);
  maps.width = width / 150.0f;
  return maps;
}

cv::Rect SampleWindow(const DatasetSample& sample, DatasetLayout layout) {
  const cv::Size size = sample.depth.size();
  if (layout == DatasetLayout::kJacquard || size.width < kGnetCropSize ||
      size.height < kGnetCropSize) {
    if (layout == DatasetLayout::kCornell) {
      return {0, 0, std::min(size.width, kGnetCropSize), std::min(size.height, kGnetCropSize)};
    }
    return {0, 0, size.width, size.height};
  }
  // GraspRectangles.center: the mean of every corner, truncated to int.
  Eigen::Vector2d centre(size.width / 2.0, size.height / 2.0);
  if (!sample.rectangles.empty()) {
    centre.setZero();
    for (const auto& r : sample.rectangles) {
      for (const auto& c : r.corners) centre += c;
    }
    centre /= 4.0 * static_cast<double>(sample.rectangles.size());
  }
  const int cx = static_cast<int>(centre.x()), cy = static_cast<int>(centre.y());
  const int left = std::max(0, std::min(cx - kGnetCropSize / 2, size.width - kGnetCropSize));
  const int top = std::max(0, std::min(cy - kGnetCropSize / 2, size.height - kGnetCropSize));
  return {left, top, kGnetCropSize, kGnetCropSize};
}

GnetSample MakeGnetSample(const DatasetSample& sample, DatasetLayout layout, int channels,
                          const Augmentation& augmentation) {
  if (sample.depth.empty() || sample.depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, sample.name, "depth must be a non-empty CV_32FC1 image");
  }
  if (augmentation.quarter_turns < 0 || augmentation.quarter_turns > 3 ||
      !(augmentation.zoom > 0.0 && augmentation.zoom <= 1.0)) {
    Fail(ErrorKind::kInvalid, sample.name, "augmentation: quarter turns 0..3, zoom in (0, 1]");
  }
  if (channels == 4 && (sample.rgb.empty() || sample.rgb.size() != sample.depth.size())) {
    Fail(ErrorKind::kInvalid, sample.name, "RGB-D sample needs an RGB image of the depth's size");
  }
  const cv::Rect window = SampleWindow(sample, layout);
  const cv::Size output(kGnetCropSize, kGnetCropSize);

  // Rectangles: into window pixels, then through the same steps as the pixels.
  std::vector<GraspRectangle> rectangles;
  for (const auto& r : sample.rectangles)
    rectangles.push_back(MapAxes(r, 1, -window.x, 1, -window.y));

  // Depth: crop -> inpaint -> rotate -> normalise -> zoom -> resize (GG-CNN's order).
  cv::Mat depth = Rotate(InpaintDepth(sample.depth(window)), augmentation.quarter_turns);
  cv::Size size = window.size();
  for (int k = 0; k < augmentation.quarter_turns; ++k) {
    for (auto& r : rectangles) r = QuarterTurn(r, size.width);
    size = cv::Size(size.height, size.width);
  }
  depth = NormaliseDepth(depth);
  const cv::Rect zoom = ZoomRect(size, augmentation.zoom);
  depth = Resize(depth(zoom).clone(), size);
  for (auto& r : rectangles) {
    r = MapResize(MapAxes(r, 1, -zoom.x, 1, -zoom.y), zoom.size(), size);
    r = MapResize(r, size, output);
  }
  depth = Resize(depth, output);

  GnetSample out;
  out.input.push_back(depth);
  if (channels == 4) {
    cv::Mat rgb = Rotate(sample.rgb(window).clone(), augmentation.quarter_turns);
    rgb = Resize(Resize(rgb(zoom).clone(), size), output);
    for (cv::Mat& plane : NormaliseRgb(rgb)) out.input.push_back(plane);
  }
  out.rectangles = std::move(rectangles);
  out.targets = DrawTargetMaps(out.rectangles, output);
  return out;
}

}  // namespace eta
