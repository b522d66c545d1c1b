#pragma once
// Grouped bar charts drawn with OpenCV, for the benchmark's PNG plots (no plotting library exists
// in Debian's C++ packages that the project uses, and the figures are simple).
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace eta {

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> groups;  // x-axis categories
  std::vector<std::string> series;  // legend entries, one bar per group each
  // values[s][g]: series s in group g; NaN leaves the bar out.
  std::vector<std::vector<double>> values;
  std::vector<std::vector<double>> errors;  // optional, same shape: +- error bars
  double y_max = 1.0;                       // axis top; values are clipped to it
  bool percent = true;                      // label values as percentages of y_max = 1
  cv::Size size{900, 520};
};

// Throws Error(kInvalid) when the shapes disagree.
cv::Mat DrawBarChart(const BarChart& chart);
// Draws and writes a PNG atomically; throws Error(kIo) naming the file.
void WriteBarChart(const BarChart& chart, const std::filesystem::path& png);

}  // namespace eta
