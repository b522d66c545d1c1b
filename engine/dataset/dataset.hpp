#pragma once
// A grasp dataset folder in the Cornell or the Jacquard layout, as GG-CNN's loaders find them:
// - Cornell: pcdNNNNcpos.txt anywhere below the folder, with pcdNNNNd.tiff (float depth, metres)
//   and pcdNNNNr.png next to it;
// - Jacquard: <name>_grasps.txt with <name>_perfect_depth.tiff and <name>_RGB.png.
// Entries are sorted by path (GG-CNN sorts too, and splits train/validation by that order).
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/grasp/grasp.hpp"

namespace eta {

enum class DatasetLayout { kCornell, kJacquard };
const char* ToString(DatasetLayout layout);

struct DatasetEntry {
  std::string name;  // e.g. "pcd0100" or "1a2b3c_0"
  std::filesystem::path grasps;
  std::filesystem::path depth;
  std::filesystem::path rgb;
};

struct DatasetSample {
  std::string name;
  cv::Mat depth;                           // CV_32FC1 metres, full image
  cv::Mat rgb;                             // CV_8UC3 RGB order, full image; empty unless requested
  std::vector<GraspRectangle> rectangles;  // positive ground truth, full-image pixels
};

class GraspDataset {
 public:
  // Scans `folder` recursively. Throws Error(kNotFound) when it holds no grasp files or when a
  // grasp file has no matching depth image.
  static GraspDataset Open(const std::filesystem::path& folder);

  DatasetLayout layout() const { return layout_; }
  const std::filesystem::path& folder() const { return folder_; }
  const std::vector<DatasetEntry>& entries() const { return entries_; }
  size_t size() const { return entries_.size(); }

  // Samples [begin, end) of this one (in its sorted order) as a dataset of their own, e.g. the
  // first N of a folder that was generated larger. Error(kInvalid) when the range is empty or out
  // of bounds.
  GraspDataset Subset(size_t begin, size_t end) const;

  // Reads one sample; `with_rgb` also reads the colour image (Error(kNotFound) if it is missing).
  DatasetSample Load(size_t index, bool with_rgb) const;

 private:
  std::filesystem::path folder_;
  DatasetLayout layout_ = DatasetLayout::kCornell;
  std::vector<DatasetEntry> entries_;
};

}  // namespace eta
