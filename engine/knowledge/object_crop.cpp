#include "engine/knowledge/object_crop.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"

namespace eta {

cv::Scalar NormalisationMeanRgb() { return cv::Scalar(0.485 * 255, 0.456 * 255, 0.406 * 255); }

ObjectCropGeometry MaskGeometry(const cv::Mat& mask) {
  ObjectCropGeometry g;
  if (mask.empty() || mask.type() != CV_8UC1) return g;
  const cv::Moments m = cv::moments(mask, /*binaryImage=*/true);
  if (m.m00 < 1.0) return g;
  g.pixels = static_cast<int>(std::lround(m.m00));
  g.centroid = {m.m10 / m.m00, m.m01 / m.m00};
  g.axis_degrees = 0.5 * std::atan2(2.0 * m.mu11, m.mu20 - m.mu02) * 180.0 / CV_PI;
  return g;
}

cv::Mat ObjectCentredCrop(const cv::Mat& rgb, const cv::Mat& mask, cv::Size region, cv::Size output,
                          bool half_turn, double extra_degrees, int min_pixels) {
  if (rgb.empty() || mask.size() != rgb.size()) return {};
  const ObjectCropGeometry g = MaskGeometry(mask);
  if (g.pixels < min_pixels) return {};
  // Rotating by the axis angle makes the axis horizontal; the translation puts the centroid at
  // the crop's centre.
  const double angle = g.axis_degrees + (half_turn ? 180.0 : 0.0) + extra_degrees;
  cv::Mat m = cv::getRotationMatrix2D(g.centroid, angle, 1.0);
  m.at<double>(0, 2) += region.width / 2.0 - g.centroid.x;
  m.at<double>(1, 2) += region.height / 2.0 - g.centroid.y;
  const cv::Scalar grey = NormalisationMeanRgb();
  cv::Mat turned, turned_mask;
  cv::warpAffine(rgb, turned, m, region, cv::INTER_LINEAR, cv::BORDER_CONSTANT, grey);
  cv::warpAffine(mask, turned_mask, m, region, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                 cv::Scalar(0));
  cv::dilate(turned_mask, turned_mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::Mat crop(turned.size(), CV_8UC3, grey);
  turned.copyTo(crop, turned_mask);
  cv::Mat out;
  cv::resize(crop, out, output, 0, 0,
             region.width > output.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

void WriteCropMosaic(const std::vector<cv::Mat>& crops, int columns,
                     const std::filesystem::path& png) {
  if (crops.empty() || columns < 1) return;
  const cv::Size size = crops.front().size();
  const int rows = (static_cast<int>(crops.size()) + columns - 1) / columns;
  cv::Mat mosaic(rows * size.height, columns * size.width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < crops.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    if (crops[i].size() == size && crops[i].type() == CV_8UC3)
      crops[i].copyTo(mosaic(cv::Rect(c * size.width, r * size.height, size.width, size.height)));
  }
  cv::Mat bgr;
  cv::cvtColor(mosaic, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", bgr, bytes)) Fail(ErrorKind::kIo, png.string(), "PNG encoding failed");
  WriteFileAtomic(png, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace eta
