#pragma once
// Turning renders into pictures a person reads: colour-mapped depth with a scale bar, masks,
// viewpoint frusta as line batches. Shared by the GUI panels and the headless commands.
#include <filesystem>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "engine/assess/assessor.hpp"
#include "engine/geometry/camera.hpp"
#include "engine/grasp/grasp.hpp"
#include "sim/render/renderer.hpp"

namespace eta::sim {

// CV_32F metres -> CV_8UC3 RGB (turbo-like colour map, near = warm); holes (0/NaN) black. The range
// is taken from the valid pixels when min_m >= max_m. With `scale_bar`, a bar with the metric range
// is drawn on the right edge.
cv::Mat ColouriseDepth(const cv::Mat& depth, double min_m = 0.0, double max_m = 0.0,
                       bool scale_bar = true);
// 0/non-zero mask -> white on black CV_8UC3.
cv::Mat MaskToRgb(const cv::Mat& mask);
// Writes an RGB (CV_8UC3, RGB order) or single-channel image as PNG; throws Error(kIo) naming it.
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

// The camera's viewing pyramid out to `depth_m`, as line segments.
LineBatch FrustumLines(const Intrinsics& intrinsics, const CameraPose& pose, double depth_m,
                       const Eigen::Vector3f& colour);

}  // namespace eta::sim

namespace eta::sim {

// Draws a grasp rectangle onto an RGB image: the two closing edges (finger ends) thick, the jaw
// edges thin, as the workbench's camera view does.
void DrawRectangle(cv::Mat& rgb, const GraspRectangle& rectangle, const cv::Scalar& colour,
                   int thickness = 2);
// A view's picture for reports: the truth rectangles (thin blue), the hull (cyan) and its
// centroid, every assessed candidate (kept green, dropped dim red), the best candidate (yellow)
// and, when given, extra labelled grasps (e.g. the network's top-1 before / after adapting).
struct LabelledGrasp {
  ImageGrasp grasp;
  cv::Scalar colour;
  std::string label;
};
cv::Mat DrawViewReport(const cv::Mat& rgb, const std::vector<GraspRectangle>& truth,
                       const ViewDecision* decision, const std::vector<LabelledGrasp>& extra);

}  // namespace eta::sim
