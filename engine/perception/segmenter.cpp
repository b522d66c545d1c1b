#include "engine/perception/segmenter.hpp"

#include <string>

#include "engine/core/error.hpp"

namespace eta {

void ValidateMask(const cv::Mat& mask, const char* where) {
  if (mask.empty()) Fail(ErrorKind::kInvalid, where, "mask is empty (no pixels)");
  if (mask.type() != CV_8UC1) {
    Fail(ErrorKind::kInvalid, where,
         "mask must be CV_8UC1 (0 = background, non-zero = object), got type " +
             std::to_string(mask.type()));
  }
}

}  // namespace eta
