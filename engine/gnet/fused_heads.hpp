#pragma once
// GG-CNN's last two inference steps fused into one streaming pass (torch-free, plain C++):
//   Z = relu(crop(pixel_shuffle(Y)))     (the sub-pixel form of convt3 + its ReLU)
//   out = conv2d(Z, heads_weight, heads_bias)   (the four 2x2 heads, stride 1, no padding)
// without materialising Z: two full-resolution rows of Z are rebuilt at a time and the heads
// computed from them (AVX2/FMA when the CPU has it, portable scalar code otherwise). Used for
// inference only; training keeps the autograd ops.
#include <cstdint>

namespace eta::gnet_kernels {

struct SubPixelLayout {
  int64_t channels = 0;   // C: channels of Z (Y has C * stride^2)
  int64_t stride = 1;     // s
  int64_t padding = 0;    // crop offset p: Z row t is shuffled row t + p
  int64_t sub_rows = 0;   // Y height
  int64_t sub_cols = 0;   // Y width
  int64_t full_rows = 0;  // Z height (crop)
  int64_t full_cols = 0;  // Z width (crop)
};

// y: [C * s * s][sub_rows][sub_cols] (one sample, contiguous); weights: [heads][C][2][2]; bias:
// [heads]; out: [heads][full_rows - 1][full_cols - 1]. Computes output rows [row_begin, row_end)
// (callers split rows across threads).
void ShuffleReluHeads2x2(const float* y, const SubPixelLayout& layout, const float* weights,
                         const float* bias, int64_t heads, float* out, int64_t row_begin,
                         int64_t row_end);

}  // namespace eta::gnet_kernels
