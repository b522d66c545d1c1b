#include "engine/dataset/dataset.hpp"

#include <algorithm>

#include "engine/core/error.hpp"
#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"

namespace eta {
namespace fs = std::filesystem;

namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string ReplaceSuffix(const std::string& s, const std::string& suffix,
                          const std::string& replacement) {
  return s.substr(0, s.size() - suffix.size()) + replacement;
}

}  // namespace

const char* ToString(DatasetLayout layout) {
  return layout == DatasetLayout::kCornell ? "cornell" : "jacquard";
}

GraspDataset GraspDataset::Open(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    Fail(ErrorKind::kNotFound, folder.string(), "dataset folder does not exist");
  }
  std::vector<fs::path> cornell, jacquard;
  for (auto it = fs::recursive_directory_iterator(
           folder, fs::directory_options::follow_directory_symlink, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string name = it->path().filename().string();
    if (name.rfind("pcd", 0) == 0 && EndsWith(name, "cpos.txt")) cornell.push_back(it->path());
    if (EndsWith(name, "_grasps.txt")) jacquard.push_back(it->path());
  }
  if (ec) Fail(ErrorKind::kIo, folder.string(), "cannot list dataset folder: " + ec.message());

  GraspDataset dataset;
  dataset.folder_ = folder;
  if (!cornell.empty()) {
    dataset.layout_ = DatasetLayout::kCornell;
  } else if (!jacquard.empty()) {
    dataset.layout_ = DatasetLayout::kJacquard;
  } else {
    Fail(ErrorKind::kNotFound, folder.string(),
         "no grasp files found (expected Cornell pcdNNNNcpos.txt or Jacquard *_grasps.txt)");
  }
  std::vector<fs::path>& files = dataset.layout_ == DatasetLayout::kCornell ? cornell : jacquard;
  std::sort(files.begin(), files.end());
  for (const fs::path& grasps : files) {
    const std::string stem = grasps.filename().string();
    DatasetEntry entry;
    entry.grasps = grasps;
    if (dataset.layout_ == DatasetLayout::kCornell) {
      entry.name = ReplaceSuffix(stem, "cpos.txt", "");
      entry.depth = grasps.parent_path() / ReplaceSuffix(stem, "cpos.txt", "d.tiff");
      entry.rgb = grasps.parent_path() / ReplaceSuffix(stem, "cpos.txt", "r.png");
    } else {
      entry.name = ReplaceSuffix(stem, "_grasps.txt", "");
      entry.depth = grasps.parent_path() / ReplaceSuffix(stem, "grasps.txt", "perfect_depth.tiff");
      entry.rgb = grasps.parent_path() / ReplaceSuffix(stem, "grasps.txt", "RGB.png");
    }
    if (!fs::exists(entry.depth, ec)) {
      Fail(ErrorKind::kNotFound, entry.depth.string(),
           "depth image for " + grasps.filename().string() + " does not exist");
    }
    dataset.entries_.push_back(std::move(entry));
  }
  return dataset;
}

GraspDataset GraspDataset::Subset(size_t begin, size_t end) const {
  if (begin >= end || end > entries_.size()) {
    Fail(ErrorKind::kInvalid, folder_.string(),
         "sample range [" + std::to_string(begin) + ", " + std::to_string(end) +
             ") is empty or beyond the " + std::to_string(entries_.size()) + " samples");
  }
  GraspDataset subset = *this;
  subset.entries_.assign(entries_.begin() + static_cast<std::ptrdiff_t>(begin),
                         entries_.begin() + static_cast<std::ptrdiff_t>(end));
  return subset;
}

DatasetSample GraspDataset::Load(size_t index, bool with_rgb) const {
  if (index >= entries_.size()) {
    Fail(ErrorKind::kInvalid, folder_.string(),
         "sample index " + std::to_string(index) + " out of range (" +
             std::to_string(entries_.size()) + " samples)");
  }
  const DatasetEntry& entry = entries_[index];
  DatasetSample sample;
  sample.name = entry.name;
  sample.depth = ReadDepthImage(entry.depth);
  if (with_rgb) {
    sample.rgb = ReadRgbImage(entry.rgb);
    if (sample.rgb.size() != sample.depth.size()) {
      Fail(ErrorKind::kInvalid, entry.rgb.string(), "colour and depth image sizes differ");
    }
  }
  if (layout_ == DatasetLayout::kCornell) {
    sample.rectangles = ReadCornellRectangles(entry.grasps);
  } else {
    for (const JacquardGrasp& g : ReadJacquardGrasps(entry.grasps)) {
      sample.rectangles.push_back(ToRectangle(ToImageGrasp(g)));
    }
  }
  return sample;
}

}  // namespace eta
