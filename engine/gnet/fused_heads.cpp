#include "engine/gnet/fused_heads.hpp"

#include <cstring>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define ETA_HAVE_X86 1
#endif

namespace eta::gnet_kernels {
namespace {

// Branch-free ReLU: the data's random signs make a compare-and-branch mispredict half the time.
inline float Relu(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits &= ~static_cast<uint32_t>(static_cast<int32_t>(bits) >> 31);
  std::memcpy(&v, &bits, sizeof bits);
  return v;
}

// Rebuilds full-resolution row t of Z (all channels) into z: [C][full_cols].
void BuildRow(const float* y, const SubPixelLayout& l, int64_t t, float* z) {
  const int64_t s = l.stride;
  const int64_t my = (t + l.padding) / s, ry = (t + l.padding) % s;
  const int64_t plane = l.sub_rows * l.sub_cols;
  for (int64_t rx = 0; rx < s; ++rx) {
    // Sub-pixel columns mx whose full column s * mx + rx - padding is inside the crop.
    int64_t begin = 0;
    while (s * begin + rx - l.padding < 0) ++begin;
    int64_t end = begin;
    while (end < l.sub_cols && s * end + rx - l.padding < l.full_cols) ++end;
    for (int64_t c = 0; c < l.channels; ++c) {
      const float* in = y + (c * s * s + ry * s + rx) * plane + my * l.sub_cols;
      float* o = z + c * l.full_cols + rx - l.padding;
      for (int64_t mx = begin; mx < end; ++mx) o[s * mx] = Relu(in[mx]);
    }
  }
}

void HeadsRowScalar(const float* top, const float* bottom, const SubPixelLayout& l, const float* w,
                    const float* bias, int64_t heads, float* const* out_rows) {
  const int64_t width = l.full_cols - 1;
  for (int64_t h = 0; h < heads; ++h) {
    float* o = out_rows[h];
    for (int64_t q = 0; q < width; ++q) o[q] = bias[h];
    for (int64_t c = 0; c < l.channels; ++c) {
      const float* k = w + (h * l.channels + c) * 4;
      const float* z0 = top + c * l.full_cols;
      const float* z1 = bottom + c * l.full_cols;
      for (int64_t q = 0; q < width; ++q) {
        o[q] += k[0] * z0[q] + k[1] * z0[q + 1] + k[2] * z1[q] + k[3] * z1[q + 1];
      }
    }
  }
}

#if ETA_HAVE_X86
// Four heads, 16 output columns per step held in 8 registers; weights broadcast from memory.
__attribute__((target("avx2,fma"))) void HeadsRowAvx2(const float* top, const float* bottom,
                                                      const SubPixelLayout& l, const float* w,
                                                      const float* bias, float* const* out_rows) {
  const int64_t width = l.full_cols - 1;
  const int64_t channels = l.channels;
  for (int64_t q0 = 0; q0 < width; q0 += 16) {
    const int64_t q = q0 + 16 <= width ? q0 : width - 16;  // last block overlaps (idempotent)
    __m256 acc[4][2];
    for (int h = 0; h < 4; ++h) acc[h][0] = acc[h][1] = _mm256_set1_ps(bias[h]);
    for (int64_t c = 0; c < channels; ++c) {
      for (int a = 0; a < 2; ++a) {
        const float* z = (a == 0 ? top : bottom) + c * l.full_cols + q;
        const __m256 v00 = _mm256_loadu_ps(z), v01 = _mm256_loadu_ps(z + 1);
        const __m256 v10 = _mm256_loadu_ps(z + 8), v11 = _mm256_loadu_ps(z + 9);
        for (int h = 0; h < 4; ++h) {
          const float* k = w + (h * channels + c) * 4 + 2 * a;
          const __m256 k0 = _mm256_broadcast_ss(k), k1 = _mm256_broadcast_ss(k + 1);
          acc[h][0] = _mm256_fmadd_ps(k0, v00, acc[h][0]);
          acc[h][0] = _mm256_fmadd_ps(k1, v01, acc[h][0]);
          acc[h][1] = _mm256_fmadd_ps(k0, v10, acc[h][1]);
          acc[h][1] = _mm256_fmadd_ps(k1, v11, acc[h][1]);
        }
      }
    }
    for (int h = 0; h < 4; ++h) {
      _mm256_storeu_ps(out_rows[h] + q, acc[h][0]);
      _mm256_storeu_ps(out_rows[h] + q + 8, acc[h][1]);
    }
  }
}

bool CpuHasAvx2Fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#endif

}  // namespace

void ShuffleReluHeads2x2(const float* y, const SubPixelLayout& l, const float* weights,
                         const float* bias, int64_t heads, float* out, int64_t row_begin,
                         int64_t row_end) {
  const int64_t out_rows = l.full_rows - 1, out_cols = l.full_cols - 1;
  std::vector<float> rows(2 * l.channels * l.full_cols);
  float* top = rows.data();
  float* bottom = rows.data() + l.channels * l.full_cols;
  std::vector<float*> targets(static_cast<size_t>(heads));
  for (int64_t r = row_begin; r < row_end; ++r) {
    if (r == row_begin) {
      BuildRow(y, l, r, top);
    } else {
      std::swap(top, bottom);  // the previous bottom row is this row's top
    }
    BuildRow(y, l, r + 1, bottom);
    for (int64_t h = 0; h < heads; ++h) targets[h] = out + (h * out_rows + r) * out_cols;
#if ETA_HAVE_X86
    if (heads == 4 && out_cols >= 16 && CpuHasAvx2Fma()) {
      HeadsRowAvx2(top, bottom, l, weights, bias, targets.data());
      continue;
    }
#endif
    HeadsRowScalar(top, bottom, l, weights, bias, heads, targets.data());
  }
}

}  // namespace eta::gnet_kernels
