#include "engine/perception/instance_segmenter.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "engine/core/error.hpp"

namespace eta {

InstanceMaskSegmenter::InstanceMaskSegmenter(std::optional<int32_t> object_id,
                                             std::vector<int32_t> ignored_ids)
    : object_id_(object_id), ignored_ids_(std::move(ignored_ids)) {}

cv::Mat InstanceMaskSegmenter::Segment(const Frame& frame) {
  const cv::Mat& ids = frame.instance_ids;
  if (ids.empty()) {
    Fail(ErrorKind::kInvalid, "InstanceMaskSegmenter",
         "frame has no instance ids (real camera?): use the depth-plane or ONNX segmenter");
  }
  if (ids.type() != CV_32SC1) {
    Fail(ErrorKind::kInvalid, "InstanceMaskSegmenter",
         "instance ids must be CV_32SC1, got type " + std::to_string(ids.type()));
  }
  std::optional<int32_t> target = object_id_;
  if (!target) {
    // Few distinct ids per image: a small linear table beats a hash map here.
    std::vector<std::pair<int32_t, int>> counts;
    for (int r = 0; r < ids.rows; ++r) {
      const int32_t* row = ids.ptr<int32_t>(r);
      int32_t last = 0;
      size_t last_slot = 0;
      for (int c = 0; c < ids.cols; ++c) {
        const int32_t id = row[c];
        if (id == 0) continue;
        if (!counts.empty() && id == last) {
          ++counts[last_slot].second;
          continue;
        }
        auto it = std::find_if(counts.begin(), counts.end(),
                               [id](const auto& entry) { return entry.first == id; });
        if (it == counts.end()) {
          counts.emplace_back(id, 0);
          it = counts.end() - 1;
        }
        ++it->second;
        last = id;
        last_slot = static_cast<size_t>(it - counts.begin());
      }
    }
    int best = 0;
    for (const auto& [id, count] : counts) {
      const bool ignored =
          std::find(ignored_ids_.begin(), ignored_ids_.end(), id) != ignored_ids_.end();
      if (!ignored && count > best) {
        best = count;
        target = id;
      }
    }
    if (!target) return cv::Mat::zeros(ids.size(), CV_8UC1);
  }
  cv::Mat mask;
  cv::compare(ids, cv::Scalar(*target), mask, cv::CMP_EQ);  // 255 where equal
  return mask;
}

}  // namespace eta
