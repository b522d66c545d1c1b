#pragma once
// Depth and colour image files as grasp datasets store them: float32 TIFF depth in metres
// (Cornell pcdNNNNd.tiff, Jacquard *_perfect_depth.tiff) and 8-bit colour PNG.
#include <filesystem>
#include <opencv2/core.hpp>

namespace eta {

// Single-channel float depth (CV_32FC1). Throws Error(kNotFound) for a missing file and
// Error(kParse) when the file is not a readable single-channel float or 16-bit image (a 16-bit
// image is read as millimetres and converted to metres).
cv::Mat ReadDepthImage(const std::filesystem::path& path);
// Writes CV_32FC1 depth as a float32 TIFF (atomically).
void WriteDepthTiff(const std::filesystem::path& path, const cv::Mat& depth);

// 8-bit colour image in RGB order (CV_8UC3). Grey images are expanded to three channels; an alpha
// channel is dropped. Errors as for ReadDepthImage.
cv::Mat ReadRgbImage(const std::filesystem::path& path);
// Writes a CV_8UC3 RGB-order image (PNG, or any format OpenCV infers from the extension).
void WriteRgbImage(const std::filesystem::path& path, const cv::Mat& rgb);

}  // namespace eta
