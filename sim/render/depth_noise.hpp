#pragma once
// A consumer RGB-D depth model (D435-like) for the target domain: Gaussian noise whose standard
// deviation grows with distance squared, dropout holes at depth discontinuities and a few random
// ones, and 1 mm quantisation. Seeded: the same seed and input give the same output.
#include <cstdint>
#include <opencv2/core.hpp>

namespace eta::sim {

struct DepthNoiseSettings {
  bool enabled = false;
  double sigma_base_m = 0.0005;       // at 0 m
  double sigma_per_m2 = 0.0025;       // added per squared metre (D435: ~2.5 mm at 1 m)
  double edge_threshold_m = 0.008;    // a neighbour this much nearer/farther marks an edge
  double edge_dropout_probability = 0.6;
  double random_dropout_probability = 0.002;
  double quantisation_m = 0.001;      // 16-bit millimetre depth
};

// Returns a noisy copy of `depth` (CV_32FC1 metres, 0 = no reading); holes are 0.
cv::Mat ApplyDepthNoise(const cv::Mat& depth, const DepthNoiseSettings& settings, uint64_t seed);

}  // namespace eta::sim
