#pragma once
// Embodied labels (docs/method.md §7): the robot knows where each accepted grasp is in the world,
// so it can label every other view it captured of the object with it, wherever the grasp is
// visible from there. Torch-free.
//
// An accepted candidate of view A is lifted to the world at the depth its centre reads in A (the
// finger ends at the same camera depth, as ToCameraGrasp places them) and projected into view B:
// centre, finger ends (width, angle), the jaw in proportion. It labels B only when
//   - the centre falls inside B's image and on B's object mask (when B has one), and
//   - B's depth at the projected centre is within `visibility_tolerance_m` of the point's
//     camera-z in B: nearer means something occludes it, farther means B's ray misses it.
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "engine/grasp/grasp.hpp"
#include "engine/perception/frame.hpp"

namespace eta {

inline constexpr double kLabelVisibilityToleranceM = 0.015;

// The accepted candidate `grasp` of the view `from` (its depth) as seen in the view `to`; empty
// when it is not visible there (see above) or its depth in `from` has no reading.
std::optional<ImageGrasp> ProjectLabel(const ImageGrasp& grasp, const Frame& from, const Frame& to,
                                       const cv::Mat& to_mask,
                                       double visibility_tolerance_m = kLabelVisibilityToleranceM);

}  // namespace eta
