#include "sim/render/depth_noise.hpp"

#include <cmath>
#include <random>

#include "engine/core/error.hpp"

namespace eta::sim {

cv::Mat ApplyDepthNoise(const cv::Mat& depth, const DepthNoiseSettings& s, uint64_t seed) {
  if (depth.type() != CV_32FC1) Fail(ErrorKind::kInvalid, "depth noise", "expects CV_32FC1 depth");
  cv::Mat out = depth.clone();
  if (!s.enabled) return out;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int rows = depth.rows, cols = depth.cols;
  for (int r = 0; r < rows; ++r) {
    const float* src = depth.ptr<float>(r);
    float* dst = out.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const double z = src[c];
      // Draw every random number for every pixel so the stream never depends on the scene.
      const double noise = gaussian(rng);
      const double edge_draw = uniform(rng);
      const double random_draw = uniform(rng);
      if (!(z > 0.0)) {
        dst[c] = 0.0f;
        continue;
      }
      bool edge = false;
      for (const auto& [dr, dc] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
        const double neighbour = depth.at<float>(rr, cc);
        if (!(neighbour > 0.0) || std::abs(neighbour - z) > s.edge_threshold_m) edge = true;
      }
      if ((edge && edge_draw < s.edge_dropout_probability) ||
          random_draw < s.random_dropout_probability) {
        dst[c] = 0.0f;
        continue;
      }
      double noisy = z + noise * (s.sigma_base_m + s.sigma_per_m2 * z * z);
      if (s.quantisation_m > 0.0) noisy = std::round(noisy / s.quantisation_m) * s.quantisation_m;
      dst[c] = static_cast<float>(std::max(noisy, 0.0));
    }
  }
  return out;
}

}  // namespace eta::sim
