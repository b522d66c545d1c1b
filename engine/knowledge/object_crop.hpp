#pragma once
// The encoder's object-centred view of I_t1 (docs/method.md §3, "Encoder input"): what must not
// change the embedding when an object is placed anew is removed before the network sees it.
//
//   position     the crop is centred on the mask's centroid, not on the image centre;
//   yaw          the crop is turned so that the mask's principal axis is horizontal (t_1 looks
//                down at 75 deg elevation, so a yaw is close to an in-plane turn); the axis has
//                two directions, so the encoder averages the crop and its half turn;
//   table        every pixel outside the mask (dilated by 2 px) becomes the normalisation mean,
//                i.e. zero after normalisation: table texture and its light do not reach it.
//
// Scale is kept (the side is a fixed fraction of the image, and t_1 is always 0.40 m away), so
// object size stays a cue. Torch-free.
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace eta {

// The grey that normalises to zero: ImageNet's mean, RGB, 0-255.
cv::Scalar NormalisationMeanRgb();

// Fewer object pixels than this: no usable mask (the central crop, no axis).
inline constexpr int kMinObjectPixels = 30;

struct ObjectCropGeometry {
  cv::Point2d centroid;     // mask centroid, image pixels
  double axis_degrees = 0;  // principal axis angle (OpenCV image coordinates)
  int pixels = 0;           // mask area
};

// Mask moments; nullopt-like `pixels == 0` when the mask is empty or not CV_8UC1 of rgb's size.
ObjectCropGeometry MaskGeometry(const cv::Mat& mask);

// The object-centred crop, `region` in image pixels (wider than tall suits the horizontal axis),
// resized to `output` (CV_8UC3). `half_turn` adds 180 deg, `extra_degrees` a further turn
// (training augmentation). Returns an empty Mat when the mask holds fewer than `min_pixels`
// object pixels.
cv::Mat ObjectCentredCrop(const cv::Mat& rgb, const cv::Mat& mask, cv::Size region, cv::Size output,
                          bool half_turn, double extra_degrees = 0.0,
                          int min_pixels = kMinObjectPixels);

// Equal-sized RGB crops as a grid `columns` wide, written as a PNG (what the encoder sees, for
// looking at it); Error(kIo) naming the file.
void WriteCropMosaic(const std::vector<cv::Mat>& crops, int columns,
                     const std::filesystem::path& png);

}  // namespace eta
