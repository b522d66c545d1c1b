#pragma once
// Grouped bar charts and line charts drawn with OpenCV, for the benchmark's PNG plots (no plotting
// library exists in Debian's C++ packages that the project uses, and the figures are simple).
#include <filesystem>
#include <limits>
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

// Lines over a shared x axis (e.g. rates against a threshold), with an optional vertical marker.
struct LineChart {
  std::string title, x_label, y_label;
  std::vector<double> x;                    // increasing
  std::vector<std::string> series;          // legend entries
  std::vector<std::vector<double>> values;  // values[s][i] at x[i]; in [0, y_max]
  double y_max = 1.0;
  bool percent = true;
  double marker_x = std::numeric_limits<double>::quiet_NaN();  // drawn dashed when finite
  std::string marker_label;
  cv::Size size{900, 520};
};
cv::Mat DrawLineChart(const LineChart& chart);
void WriteLineChart(const LineChart& chart, const std::filesystem::path& png);
// Draws and writes a PNG atomically; throws Error(kIo) naming the file.
void WriteBarChart(const BarChart& chart, const std::filesystem::path& png);

}  // namespace eta
