#include "engine/experiment/bar_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"

namespace eta {
namespace {

// A colour-blind-safe palette (Okabe-Ito), BGR.
const std::vector<cv::Scalar> kPalette = {{178, 114, 0},   {0, 159, 230}, {115, 158, 0},
                                          {167, 121, 204}, {0, 94, 213},  {233, 180, 86},
                                          {66, 228, 240},  {0, 0, 0}};

void Text(cv::Mat& image, const std::string& text, cv::Point at, double scale,
          const cv::Scalar& colour, bool centred = false, int thickness = 1) {
  int baseline = 0;
  const cv::Size size =
      cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
  if (centred) at.x -= size.width / 2;
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

std::string Label(double value, bool percent) {
  char buffer[32];
  if (percent) {
    std::snprintf(buffer, sizeof(buffer), "%.0f%%", 100.0 * value);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.2f", value);
  }
  return buffer;
}

// Title, horizontal grid lines every fifth of [0, y_max] with their labels, the y axis and its
// label (rotated: drawn horizontally into a strip, then turned) around the plot area `plot`.
void DrawFrame(cv::Mat& image, const std::string& title, const std::string& y_label, double y_max,
               bool percent, const cv::Rect& plot) {
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  Text(image, title, {image.cols / 2, 30}, 0.7, black, true, 2);
  for (int i = 0; i <= 5; ++i) {
    const int y = plot.y + plot.height - static_cast<int>(std::lround(plot.height * i / 5.0));
    cv::line(image, {plot.x, y}, {plot.x + plot.width, y}, i == 0 ? black : grey, 1);
    Text(image, Label(y_max * i / 5.0, percent), {plot.x - 58, y + 5}, 0.45, black);
  }
  cv::line(image, {plot.x, plot.y}, {plot.x, plot.y + plot.height}, black, 1);
  if (!y_label.empty()) {
    cv::Mat strip(24, plot.height, CV_8UC3, cv::Scalar(255, 255, 255));
    Text(strip, y_label, {plot.height / 2, 17}, 0.5, black, true);
    cv::Mat rotated;
    cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    rotated.copyTo(image(cv::Rect(2, plot.y, rotated.cols, rotated.rows)));
  }
}

}  // namespace

cv::Mat DrawBarChart(const BarChart& chart) {
  if (chart.values.size() != chart.series.size()) {
    Fail(ErrorKind::kInvalid, chart.title, "bar chart: one value row per series expected");
  }
  for (const auto& row : chart.values) {
    if (row.size() != chart.groups.size()) {
      Fail(ErrorKind::kInvalid, chart.title, "bar chart: one value per group expected");
    }
  }
  if (!chart.errors.empty() && chart.errors.size() != chart.values.size()) {
    Fail(ErrorKind::kInvalid, chart.title, "bar chart: errors must match values");
  }
  if (!(chart.y_max > 0.0) || chart.groups.empty() || chart.series.empty()) {
    Fail(ErrorKind::kInvalid, chart.title, "bar chart: needs groups, series and y_max > 0");
  }
  cv::Mat image(chart.size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 95, right = 20, top = 50, bottom = 90;  // left: y label + tick labels
  const int width = chart.size.width - left - right;
  const int height = chart.size.height - top - bottom;
  const cv::Scalar black(0, 0, 0);
  DrawFrame(image, chart.title, chart.y_label, chart.y_max, chart.percent,
            cv::Rect(left, top, width, height));
  const int groups = static_cast<int>(chart.groups.size());
  const int series = static_cast<int>(chart.series.size());
  const double group_width = static_cast<double>(width) / groups;
  const double bar_width = group_width * 0.8 / series;
  for (int g = 0; g < groups; ++g) {
    const double x0 = left + g * group_width + group_width * 0.1;
    for (int s = 0; s < series; ++s) {
      const double value = chart.values[s][g];
      if (!std::isfinite(value)) continue;
      const double clipped = std::clamp(value, 0.0, chart.y_max);
      const int bar_top =
          top + height - static_cast<int>(std::lround(height * clipped / chart.y_max));
      const int xa = static_cast<int>(std::lround(x0 + s * bar_width));
      const int xb = static_cast<int>(std::lround(x0 + (s + 1) * bar_width)) - 2;
      cv::rectangle(image, {xa, bar_top}, {xb, top + height - 1}, kPalette[s % kPalette.size()],
                    cv::FILLED);
      if (!chart.errors.empty() && std::isfinite(chart.errors[s][g]) && chart.errors[s][g] > 0) {
        const int e = static_cast<int>(std::lround(height * chart.errors[s][g] / chart.y_max));
        const int xc = (xa + xb) / 2;
        cv::line(image, {xc, bar_top - e}, {xc, bar_top + e}, black, 1);
        cv::line(image, {xc - 4, bar_top - e}, {xc + 4, bar_top - e}, black, 1);
        cv::line(image, {xc - 4, bar_top + e}, {xc + 4, bar_top + e}, black, 1);
      }
      Text(image, Label(value, chart.percent), {(xa + xb) / 2, bar_top - 4}, 0.38, black, true);
    }
    Text(image, chart.groups[g], {static_cast<int>(x0 + group_width * 0.4), top + height + 20}, 0.5,
         black, true);
  }
  // Legend under the axis.
  int x = left;
  for (int s = 0; s < series; ++s) {
    const int y = chart.size.height - 30;
    cv::rectangle(image, {x, y - 12}, {x + 14, y + 2}, kPalette[s % kPalette.size()], cv::FILLED);
    Text(image, chart.series[s], {x + 20, y}, 0.5, black);
    int baseline = 0;
    x += 40 + cv::getTextSize(chart.series[s], cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline).width;
  }
  return image;
}

namespace {

void WritePng(const cv::Mat& image, const std::filesystem::path& png) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes)) {
    Fail(ErrorKind::kIo, png.string(), "could not encode the chart as PNG");
  }
  WriteFileAtomic(png, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

void WriteBarChart(const BarChart& chart, const std::filesystem::path& png) {
  WritePng(DrawBarChart(chart), png);
}

cv::Mat DrawLineChart(const LineChart& chart) {
  if (chart.x.size() < 2 || chart.values.size() != chart.series.size() || !(chart.y_max > 0)) {
    Fail(ErrorKind::kInvalid, chart.title, "line chart: needs >= 2 x values, one row per series");
  }
  for (const auto& row : chart.values) {
    if (row.size() != chart.x.size())
      Fail(ErrorKind::kInvalid, chart.title, "line chart: one value per x expected");
  }
  cv::Mat image(chart.size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 95, right = 30, top = 50, bottom = 100;
  const int width = chart.size.width - left - right;
  const int height = chart.size.height - top - bottom;
  const cv::Scalar black(0, 0, 0);
  const double x0 = chart.x.front(), x1 = chart.x.back();
  auto px = [&](double x) {
    return left + static_cast<int>(std::lround(width * (x - x0) / (x1 - x0)));
  };
  auto py = [&](double y) {
    return top + height -
           static_cast<int>(std::lround(height * std::clamp(y, 0.0, chart.y_max) / chart.y_max));
  };
  DrawFrame(image, chart.title, chart.y_label, chart.y_max, chart.percent,
            cv::Rect(left, top, width, height));
  for (int i = 0; i <= 5; ++i) {
    const double x = x0 + (x1 - x0) * i / 5.0;
    cv::line(image, {px(x), top + height}, {px(x), top + height + 5}, black, 1);
    Text(image, Label(x, false), {px(x), top + height + 22}, 0.45, black, true);
  }
  Text(image, chart.x_label, {left + width / 2, top + height + 45}, 0.5, black, true);
  if (std::isfinite(chart.marker_x)) {
    const int x = px(chart.marker_x);
    for (int y = top; y < top + height; y += 10) cv::line(image, {x, y}, {x, y + 5}, black, 1);
    Text(image, chart.marker_label, {x, top - 4}, 0.45, black, true);
  }
  for (size_t s = 0; s < chart.series.size(); ++s) {
    const cv::Scalar colour = kPalette[s % kPalette.size()];
    for (size_t i = 1; i < chart.x.size(); ++i) {
      cv::line(image, {px(chart.x[i - 1]), py(chart.values[s][i - 1])},
               {px(chart.x[i]), py(chart.values[s][i])}, colour, 2, cv::LINE_AA);
    }
  }
  int x = left;
  for (size_t s = 0; s < chart.series.size(); ++s) {
    const int y = chart.size.height - 25;
    cv::line(image, {x, y - 5}, {x + 20, y - 5}, kPalette[s % kPalette.size()], 3);
    Text(image, chart.series[s], {x + 26, y}, 0.5, black);
    int baseline = 0;
    x += 50 + cv::getTextSize(chart.series[s], cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline).width;
  }
  return image;
}

void WriteLineChart(const LineChart& chart, const std::filesystem::path& png) {
  WritePng(DrawLineChart(chart), png);
}

}  // namespace eta
