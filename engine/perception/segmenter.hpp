#pragma once
// Object segmentation per view (docs/method.md §6, paper Eq. 11): one binary mask of the object to
// grasp. Backends: the simulator's exact instance ids, a model-free depth segmentation for real
// images (table plane + connected components), and a SAM-family ONNX model.
#include <opencv2/core.hpp>
#include <string>

#include "engine/perception/frame.hpp"

namespace eta {

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  // CV_8UC1 mask of the frame's size, 255 = object, 0 = not. An empty result (all zeros) means
  // "no object found"; malformed frames throw eta::Error naming what is wrong.
  virtual cv::Mat Segment(const Frame& frame) = 0;
  virtual std::string name() const = 0;
};

// Checks that a mask is CV_8UC1 and non-empty; throws Error(kInvalid) naming `where`.
void ValidateMask(const cv::Mat& mask, const char* where);

}  // namespace eta
