#include "tests/support/golden.hpp"

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/paths.hpp"

namespace eta::testing {
namespace fs = std::filesystem;

namespace {
void WriteRgb(const fs::path& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(path.string(), bgr);
}
}  // namespace

GoldenResult CompareWithGolden(const cv::Mat& rgb, const std::string& golden_path,
                               const GoldenTolerance& tolerance) {
  GoldenResult result;
  const char* update = std::getenv("ETA_UPDATE_GOLDENS");
  if (update != nullptr && std::string(update) == "1") {
    fs::create_directories(fs::path(golden_path).parent_path());
    WriteRgb(golden_path, rgb);
    result.matched = result.updated = true;
    result.message = "golden refreshed: " + golden_path;
    return result;
  }
  const cv::Mat expected_bgr = cv::imread(golden_path, cv::IMREAD_COLOR);
  const char* out_env = std::getenv("ETA_TEST_OUTPUT");
  const fs::path out_dir = out_env ? fs::path(out_env) : fs::current_path();
  const std::string stem = fs::path(golden_path).stem().string();
  if (expected_bgr.empty()) {
    fs::create_directories(out_dir);
    WriteRgb(out_dir / (stem + ".actual.png"), rgb);
    result.message = "golden " + golden_path + " is missing or unreadable; actual written to " +
                     (out_dir / (stem + ".actual.png")).string() +
                     " (refresh with ETA_UPDATE_GOLDENS=1)";
    return result;
  }
  cv::Mat expected;
  cv::cvtColor(expected_bgr, expected, cv::COLOR_BGR2RGB);
  if (expected.size() != rgb.size()) {
    result.message = "size differs: golden " + std::to_string(expected.cols) + "x" +
                     std::to_string(expected.rows) + ", actual " + std::to_string(rgb.cols) + "x" +
                     std::to_string(rgb.rows);
    return result;
  }
  cv::Mat diff;
  cv::absdiff(rgb, expected, diff);
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat worst = cv::max(channels[0], cv::max(channels[1], channels[2]));
  double max_difference = 0.0;
  cv::minMaxLoc(worst, nullptr, &max_difference);
  const int beyond = cv::countNonZero(worst > tolerance.max_channel_difference);
  const double fraction = static_cast<double>(beyond) / static_cast<double>(worst.total());
  result.matched = fraction <= tolerance.max_fraction_beyond;
  result.message = "max channel difference " + std::to_string(static_cast<int>(max_difference)) +
                   ", " + std::to_string(beyond) + " pixels (" + std::to_string(fraction * 100.0) +
                   " %) beyond " + std::to_string(tolerance.max_channel_difference) + " levels";
  if (!result.matched) {
    fs::create_directories(out_dir);
    WriteRgb(out_dir / (stem + ".actual.png"), rgb);
    WriteRgb(out_dir / (stem + ".expected.png"), expected);
    cv::Mat amplified;
    diff.convertTo(amplified, CV_8UC3, 10.0);
    WriteRgb(out_dir / (stem + ".diff.png"), amplified);
    result.message += "; wrote actual/expected/diff PNGs to " + out_dir.string();
  }
  return result;
}

std::string SharedDir() {
  const char* env = std::getenv("ETA_SHARED_DIR");
  const fs::path dir = env ? fs::path(env) : eta::SourceDir() / ".." / "shared";
  std::error_code ec;
  return fs::is_directory(dir / "reference", ec) ? fs::canonical(dir).string() : std::string();
}

std::string TestGgcnnWeights() {
  std::error_code ec;
  const fs::path shipped = eta::DefaultModelPath("ggcnn_source.pt");
  if (fs::is_regular_file(shipped, ec)) return shipped.string();
  const std::string shared = SharedDir();
  if (shared.empty()) return "";
  const fs::path reference =
      fs::path(shared) / "reference/ggcnn-cornell/ggcnn_epoch_23_cornell_statedict.pt";
  return fs::is_regular_file(reference, ec) ? reference.string() : std::string();
}

}  // namespace eta::testing
