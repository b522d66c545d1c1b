#include "sim/render/depth_noise.hpp"

#include <cmath>
#include <opencv2/core/utility.hpp>

#include "engine/core/error.hpp"

namespace eta::sim {

namespace {

// Counter-based randomness (splitmix64 of seed and pixel index): every pixel's draws depend only
// on (seed, pixel), never on what other pixels did, and cost a few integer operations.
inline uint64_t Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

cv::Mat ApplyDepthNoise(const cv::Mat& depth, const DepthNoiseSettings& s, uint64_t seed) {
  if (depth.type() != CV_32FC1) Fail(ErrorKind::kInvalid, "depth noise", "expects CV_32FC1 depth");
  cv::Mat out = depth.clone();
  if (!s.enabled) return out;
  const int rows = depth.rows, cols = depth.cols;
  const uint64_t base = Mix(seed + 0x9E3779B97F4A7C15ull);
  const float edge_threshold = static_cast<float>(s.edge_threshold_m);
  // Rows in parallel: every pixel's draws depend only on (seed, pixel), so the image is the same
  // for any split.
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      const float* src = depth.ptr<float>(r);
      const float* above = r > 0 ? depth.ptr<float>(r - 1) : nullptr;
      const float* below = r + 1 < rows ? depth.ptr<float>(r + 1) : nullptr;
      float* dst = out.ptr<float>(r);
      for (int c = 0; c < cols; ++c) {
        const float z = src[c];
        if (!(z > 0.0f)) {
          dst[c] = 0.0f;
          continue;
        }
        const uint64_t pixel =
            static_cast<uint64_t>(r) * static_cast<uint64_t>(cols) + static_cast<uint64_t>(c);
        const uint64_t h1 = Mix(base ^ (pixel * 0xD6E8FEB86659FD93ull));
        const uint64_t h2 = Mix(h1 + 0x9E3779B97F4A7C15ull);
        // Irwin-Hall: the sum of four 16-bit uniforms, centred and scaled to unit variance.
        const double sum = static_cast<double>((h1 & 0xFFFF) + ((h1 >> 16) & 0xFFFF) +
                                               ((h1 >> 32) & 0xFFFF) + ((h1 >> 48) & 0xFFFF)) /
                           65535.0;
        const double gaussian = (sum - 2.0) * 1.7320508075688772;
        const double edge_draw = static_cast<double>(h2 & 0xFFFFFFFF) / 4294967296.0;
        const double random_draw = static_cast<double>(h2 >> 32) / 4294967296.0;
        const auto differs = [&](float n) {
          return !(n > 0.0f) || std::abs(n - z) > edge_threshold;
        };
        const bool edge = (c > 0 && differs(src[c - 1])) || (c + 1 < cols && differs(src[c + 1])) ||
                          (above && differs(above[c])) || (below && differs(below[c]));
        if ((edge && edge_draw < s.edge_dropout_probability) ||
            random_draw < s.random_dropout_probability) {
          dst[c] = 0.0f;
          continue;
        }
        double noisy = z + gaussian * (s.sigma_base_m + s.sigma_per_m2 * z * z);
        if (s.quantisation_m > 0.0) noisy = std::round(noisy / s.quantisation_m) * s.quantisation_m;
        dst[c] = static_cast<float>(std::max(noisy, 0.0));
      }
    }
  });
  return out;
}

}  // namespace eta::sim
