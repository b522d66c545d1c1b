#pragma once
// Tolerant golden-image comparison for composite renders (exact checks belong on ids and depth).
// On mismatch, writes <name>.actual.png, <name>.expected.png and <name>.diff.png into
// $ETA_TEST_OUTPUT (default: the current directory) so a human can look.
// Refresh: ETA_UPDATE_GOLDENS=1 ctest -R <test>   (then review and commit the PNGs).
#include <opencv2/core.hpp>
#include <string>

namespace eta::testing {

struct GoldenTolerance {
  int max_channel_difference = 3;      // levels, per channel
  double max_fraction_beyond = 0.005;  // of pixels allowed to exceed that
};

struct GoldenResult {
  bool matched = false;
  bool updated = false;
  std::string message;
};

// `rgb` is CV_8UC3 in RGB order.
GoldenResult CompareWithGolden(const cv::Mat& rgb, const std::string& golden_path,
                               const GoldenTolerance& tolerance = {});

// The shared reference folder (../shared), or empty when absent.
std::string SharedDir();

// GG-CNN weights for tests that run the `eta` binary: the shipped assets/models/ggcnn_source.pt,
// else the Cornell reference weights below SharedDir(); empty when neither exists (skip then).
std::string TestGgcnnWeights();

}  // namespace eta::testing
