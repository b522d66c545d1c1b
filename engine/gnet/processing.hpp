#pragma once
// GG-CNN's pre- and post-processing, reproduced from the published code (ggcnn: utils/
// dataset_processing/image.py, models/common.py post_process_output, utils/dataset_processing/
// grasp.py detect_grasps) with the SciPy / scikit-image primitives it calls re-implemented:
//
//   crop 300x300 at the crop origin -> inpaint NaN/0 depth (DepthImage.inpaint) ->
//   clip(depth - mean, -1, 1) [+ RGB / 255 - mean] -> network ->
//   q = gaussian(pos, 2); angle = gaussian(atan2(sin, cos) / 2, 2); width = gaussian(150 w, 1) ->
//   peak_local_max(q, min_distance=20, threshold_abs=0.2, num_peaks=N) -> grasps (length = width,
//   jaw = length / 2).
//
// Pure OpenCV, no torch.
#include <opencv2/core.hpp>
#include <vector>

#include "engine/gnet/network.hpp"
#include "engine/grasp/grasp.hpp"

namespace eta {

constexpr int kGnetCropSize = GraspNetwork::kInputSize;

// Top-left corner of the centred 300x300 crop ((640-300)/2, (480-300)/2) = (170, 90) for 640x480.
cv::Point CentredCropOrigin(cv::Size image);
// Error(kInvalid) unless the 300x300 window at `origin` lies inside `image`.
void CheckCropWindow(cv::Size image, cv::Point origin, const char* what);

// DepthImage.inpaint as GG-CNN does it: add a 1 px BORDER_DEFAULT (reflect-101) border, mark
// NaN/inf/0 pixels missing (and set them to 0), divide by the maximum absolute value, run
// cv::inpaint(INPAINT_NS, radius 1), remove the border and scale back. Float32 throughout, as the
// reference. Error(kInvalid) when no pixel holds a reading.
// Known quirk, kept on purpose: OpenCV 4.6's INPAINT_NS fills a hole at row or column index 1 with
// ~0, and the 1 px border puts the crop's first row and column there — so holes touching the
// crop's top or left edge come out near 0 m, exactly as the reference pipeline gives with this
// OpenCV. Callers with such holes may prefer a crop origin that keeps them off those edges.
cv::Mat InpaintDepth(const cv::Mat& depth);

// DepthImage.normalise: clip(depth - mean(depth), -1, 1).
cv::Mat NormaliseDepth(const cv::Mat& depth);

// Image.normalise for the RGB channels: rgb / 255 - mean over all pixels and channels; returns the
// three planes R, G, B (CV_32FC1).
std::vector<cv::Mat> NormaliseRgb(const cv::Mat& rgb);

// The network input for a full frame: crop, inpaint, normalise; channels 4 adds the RGB planes of
// the same window (rgb must then be a CV_8UC3 image of the depth's size).
std::vector<cv::Mat> PrepareGnetInput(const cv::Mat& depth, cv::Point crop_origin,
                                      const cv::Mat& rgb, int channels);

// scipy.ndimage.gaussian_filter(image, sigma, mode='nearest', truncate=4.0), which is what
// skimage.filters.gaussian calls: kernel radius int(4 sigma + 0.5), exp(-x^2 / 2 sigma^2)
// normalised to sum 1, edge pixels replicated. Computed in double, returned as CV_32FC1.
cv::Mat GaussianFilterNearest(const cv::Mat& image, double sigma);

// Post-processed maps, 300x300 CV_32FC1: quality, angle (radians), width (pixels).
struct GraspMaps {
  cv::Mat quality, angle, width;
};
GraspMaps PostProcessMaps(const GnetRawMaps& raw);

struct PeakSettings {
  int min_distance = 20;       // peak_local_max min_distance (also the excluded border)
  double threshold_abs = 0.2;  // strictly above
};

// skimage.feature.peak_local_max(image, min_distance, threshold_abs, num_peaks), scikit-image
// >= 0.18 semantics, which every version agrees with here except for ties:
// - a peak equals the maximum of its (2 min_distance + 1)^2 window and exceeds threshold_abs;
// - peaks closer than min_distance to the border are excluded (exclude_border=True default),
//   which also makes the filter's border mode irrelevant;
// - an image that is its own local maximum everywhere (constant) has no peaks;
// - peaks are ordered by value, highest first (ties in raster order, a stable sort), and a peak
//   within Chebyshev distance < min_distance of an already accepted one is dropped
//   (ensure_spacing, p_norm=inf) — this only removes plateau duplicates;
// - at most num_peaks are returned.
// Returned as (x = column, y = row).
std::vector<cv::Point> PeakLocalMax(const cv::Mat& image, const PeakSettings& settings,
                                    int num_peaks);

// detect_grasps: one grasp per peak, angle / width read at the peak, length = width, jaw =
// length / 2, quality = q at the peak; coordinates shifted by `crop_origin` to full-image pixels.
std::vector<ImageGrasp> DetectGrasps(const GraspMaps& maps, int top_n, cv::Point crop_origin,
                                     const PeakSettings& settings = {});

}  // namespace eta
