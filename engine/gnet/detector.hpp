#pragma once
// GraspDetector: the GNet baseline as the exploration loop and the GUI call it (torch-free).
//
//   GraspDetector detector = GraspDetector::Load("assets/models/ggcnn_source.pt");
//   std::vector<ImageGrasp> grasps = detector.Predict(frame.depth, {}, frame.rgb, 5);
//
// Thread-compatible: one instance per thread (Predict reuses internal buffers); instances do not
// share state, so several threads may each run their own. Cheap to call repeatedly.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "engine/gnet/network.hpp"
#include "engine/gnet/processing.hpp"
#include "engine/grasp/grasp.hpp"

namespace eta {

struct Detection {
  std::vector<ImageGrasp> grasps;  // best first, full-image pixels
  cv::Point crop_origin;           // top-left of the 300x300 window in the full image
  std::vector<cv::Mat> input;      // the preprocessed network input planes
  GnetRawMaps raw;                 // network outputs (crop pixels)
  GraspMaps maps;                  // post-processed quality / angle / width (crop pixels)
};

class GraspDetector {
 public:
  explicit GraspDetector(GraspNetwork network, PeakSettings peaks = {});
  // Loads a project checkpoint or a reference PyTorch state dict and runs one warm-up pass.
  static GraspDetector Load(const std::filesystem::path& weights, PeakSettings peaks = {});

  // `depth`: CV_32FC1 metres, a full frame (>= 300x300) or a 300x300 crop; NaN/0 = no reading.
  // `crop_origin`: top-left of the 300x300 window; empty = centred. `rgb`: CV_8UC3 RGB of the
  // same size, required by RGB-D networks and ignored by depth-only ones.
  // `peaks` overrides the detector's peak settings for this call (the loop assesses every local
  // maximum at a small spacing, docs/method.md §6; `eta predict` keeps the reference ones).
  Detection Detect(const cv::Mat& depth, std::optional<cv::Point> crop_origin = std::nullopt,
                   const cv::Mat& rgb = cv::Mat(), int top_n = 1,
                   const std::optional<PeakSettings>& peaks = std::nullopt);
  std::vector<ImageGrasp> Predict(const cv::Mat& depth,
                                  std::optional<cv::Point> crop_origin = std::nullopt,
                                  const cv::Mat& rgb = cv::Mat(), int top_n = 1,
                                  const std::optional<PeakSettings>& peaks = std::nullopt);

  // An independent detector with a copy of the weights (for another thread).
  GraspDetector Clone() const { return GraspDetector(network_.Clone(), peaks_); }

  GraspNetwork& network() { return network_; }
  const GraspNetwork& network() const { return network_; }
  const PeakSettings& peak_settings() const { return peaks_; }

 private:
  GraspNetwork network_;
  PeakSettings peaks_;
};

}  // namespace eta
