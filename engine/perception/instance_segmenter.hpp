#pragma once
// Simulation backend: the renderer's exact instance ids. Either a given object id, or (when none
// is given) the non-background id covering the most pixels, skipping `ignored_ids` (e.g. the
// table or the robot, which the simulator may also label).
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/perception/segmenter.hpp"

namespace eta {

class InstanceMaskSegmenter : public Segmenter {
 public:
  explicit InstanceMaskSegmenter(std::optional<int32_t> object_id = std::nullopt,
                                 std::vector<int32_t> ignored_ids = {});

  // Throws Error(kInvalid) when the frame has no CV_32SC1 instance ids. A given id that is not
  // visible yields an all-zero mask (the object is out of view), not an error.
  cv::Mat Segment(const Frame& frame) override;
  std::string name() const override { return "instance-ids"; }

  std::optional<int32_t> object_id() const { return object_id_; }
  void set_object_id(std::optional<int32_t> id) { object_id_ = id; }

 private:
  std::optional<int32_t> object_id_;
  std::vector<int32_t> ignored_ids_;
};

}  // namespace eta
