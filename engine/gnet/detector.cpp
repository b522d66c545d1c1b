#include "engine/gnet/detector.hpp"

#include "engine/core/error.hpp"

namespace eta {

GraspDetector::GraspDetector(GraspNetwork network, PeakSettings peaks)
    : network_(std::move(network)), peaks_(peaks) {}

GraspDetector GraspDetector::Load(const std::filesystem::path& weights, PeakSettings peaks) {
  GraspDetector detector(GraspNetwork::Load(weights), peaks);
  // One throw-away pass: the first forward pays for oneDNN's kernel selection and for the heap
  // growing to its working size (~0.1-0.3 s); afterwards every Predict runs at its steady cost.
  const int channels = detector.network_.info().input_channels;
  detector.network_.Forward(
      std::vector<cv::Mat>(channels, cv::Mat::zeros(kGnetCropSize, kGnetCropSize, CV_32FC1)));
  return detector;
}

Detection GraspDetector::Detect(const cv::Mat& depth, std::optional<cv::Point> crop_origin,
                                const cv::Mat& rgb, int top_n,
                                const std::optional<PeakSettings>& peaks) {
  if (top_n < 1) Fail(ErrorKind::kInvalid, "GraspDetector", "top_n must be >= 1");
  if (depth.empty() || depth.type() != CV_32FC1) {
    Fail(ErrorKind::kInvalid, "GraspDetector depth",
         "expected a non-empty CV_32FC1 image (metres)");
  }
  Detection detection;
  detection.crop_origin = crop_origin.value_or(CentredCropOrigin(depth.size()));
  const int channels = network_.info().input_channels;
  detection.input =
      PrepareGnetInput(depth, detection.crop_origin, channels == 4 ? rgb : cv::Mat(), channels);
  detection.raw = network_.Forward(detection.input);
  detection.maps = PostProcessMaps(detection.raw);
  detection.grasps =
      DetectGrasps(detection.maps, top_n, detection.crop_origin, peaks.value_or(peaks_));
  return detection;
}

std::vector<ImageGrasp> GraspDetector::Predict(const cv::Mat& depth,
                                               std::optional<cv::Point> crop_origin,
                                               const cv::Mat& rgb, int top_n,
                                               const std::optional<PeakSettings>& peaks) {
  return Detect(depth, crop_origin, rgb, top_n, peaks).grasps;
}

}  // namespace eta
