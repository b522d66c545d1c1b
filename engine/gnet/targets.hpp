#pragma once
// Training data for GNet, as GG-CNN builds it (utils/data/grasp_data.py, cornell_data.py,
// jacquard_data.py, utils/dataset_processing/grasp.py): the sample's window (Cornell: the 300x300
// crop centred on the ground-truth centre, clamped to the image; Jacquard: the whole image),
// rotated by a multiple of 90 degrees, zoomed (central crop, factor in [0.5, 1]) and resized to
// 300x300; the target maps drawn from the transformed rectangles.
//
// Deliberate differences from the reference, all of which keep image and labels consistent:
// - rotation is about the window centre on both the image and the rectangles (the reference
//   rotates the image about the object centre but the rectangles about the crop centre, which
//   disagree when the crop is clamped at the image border);
// - rectangles keep sub-pixel coordinates (the reference truncates to int after each transform);
// - the rectangle transforms are the exact inverse of the pixel resampling (OpenCV's pixel-centre
//   convention), not the approximate (p - c) / zoom + c.
#include <opencv2/core.hpp>
#include <vector>

#include "engine/dataset/dataset.hpp"
#include "engine/grasp/grasp.hpp"

namespace eta {

// Target maps, 300x300 CV_32FC1: quality (1 on grasps), cos(2 phi), sin(2 phi) (cos = 1, sin = 0
// where there is no grasp, as np.cos(2 * 0)) and width / 150 clipped to [0, 1].
struct TargetMaps {
  cv::Mat quality, cos2, sin2, width;
};

// Pixels (x = column, y = row) that skimage.draw.polygon returns for a polygon: integer pixels in
// the clipped bounding box whose centre passes the even-odd crossing test (PNPOLY).
std::vector<cv::Point> PolygonPixels(const std::vector<Eigen::Vector2d>& polygon, cv::Size shape);

// The "compact" rectangle GG-CNN draws: same centre, angle and jaw, one third of the length.
GraspRectangle CompactRectangle(const GraspRectangle& rectangle);

// GraspRectangles.draw(shape, position=True, angle=True, width=True) on the compact rectangles
// (later rectangles overwrite earlier ones), then the cos/sin/width encoding of grasp_data.py.
TargetMaps DrawTargetMaps(const std::vector<GraspRectangle>& rectangles, cv::Size size);

struct Augmentation {
  int quarter_turns = 0;  // counter-clockwise as seen in the image, 0..3
  double zoom = 1.0;      // (0, 1]: the central zoom * size is stretched to the full size
};

struct GnetSample {
  std::vector<cv::Mat> input;              // network input planes (PrepareGnetInput's format)
  std::vector<GraspRectangle> rectangles;  // ground truth in the 300x300 input's pixels
  TargetMaps targets;
};

// One (augmented) training or validation sample. `channels` 4 needs sample.rgb.
GnetSample MakeGnetSample(const DatasetSample& sample, DatasetLayout layout, int channels,
                          const Augmentation& augmentation);

// The sample window: Cornell-style 300x300 at the rectangles' centre clamped into the image (or
// the whole image when it is smaller than 300), Jacquard-style the whole image.
cv::Rect SampleWindow(const DatasetSample& sample, DatasetLayout layout);

}  // namespace eta
