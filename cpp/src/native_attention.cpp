// The cross-attention kernel of the native SIMPNet (native_kernels.h): scores, masked softmax,
// the weighted sum of the values, residual and LayerNorm, per node. Built like native_kernels.cpp
// (target clones, multiply-adds may fuse); the reductions keep 16 partial sums so they vectorise.
#include <cmath>
#include <cstdint>

#include "native_kernels.h"

namespace simpnet::native {

namespace {

constexpr int kParts = 16;

// The 16 partial sums added as a tree (vector shuffles), not one after another.
__attribute__((always_inline)) inline float reduce(float* part) {
  for (int w = kParts / 2; w >= 1; w /= 2)
    for (int l = 0; l < w; ++l) part[l] += part[l + w];
  return part[0];
}

__attribute__((always_inline)) inline float dot(const float* a, const float* b, int n) {
  float part[kParts] = {};
  int c = 0;
  for (; c + kParts <= n; c += kParts)
    for (int l = 0; l < kParts; ++l) part[l] += a[c + l] * b[c + l];
  for (int l = 0; c < n; ++c, ++l) part[l] += a[c] * b[c];
  return reduce(part);
}

__attribute__((always_inline)) inline float sum(const float* a, int n) {
  float part[kParts] = {};
  int c = 0;
  for (; c + kParts <= n; c += kParts)
    for (int l = 0; l < kParts; ++l) part[l] += a[c + l];
  for (int l = 0; c < n; ++c, ++l) part[l] += a[c];
  return reduce(part);
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void attend(int nodes, int tokens, int d, const float* query, int ldq, const float* keys, const float* values,
            const std::uint8_t* mask, float* f, int ldf, const float* ln_weight, const float* ln_bias,
            float* scores) {
  for (int i = 0; i < nodes; ++i) {
    const float* qi = query + static_cast<long>(i) * ldq;
    float* fi = f + static_cast<long>(i) * ldf;
    float top = -INFINITY;
    for (int j = 0; j < tokens; ++j) {
      const bool real = mask == nullptr || mask[j] != 0;
      scores[j] = real ? dot(qi, keys + static_cast<long>(j) * d, d) : -1e9f;
      top = scores[j] > top ? scores[j] : top;
    }
    float total = 0.0f;
    for (int j = 0; j < tokens; ++j) total += (scores[j] = std::exp(scores[j] - top));
    for (int j = 0; j < tokens; ++j) {
      const bool real = mask == nullptr || mask[j] != 0;
      const float w = real ? scores[j] / total : 0.0f;
      if (w == 0.0f) continue;
      const float* vj = values + static_cast<long>(j) * d;
      for (int c = 0; c < d; ++c) fi[c] += w * vj[c];
    }
    const float mean = sum(fi, d) / static_cast<float>(d);
    for (int c = 0; c < d; ++c) fi[c] -= mean;
    const float var = dot(fi, fi, d) / static_cast<float>(d);
    const float inv = 1.0f / std::sqrt(var + 1e-5f);
    for (int c = 0; c < d; ++c) fi[c] = fi[c] * inv * ln_weight[c] + ln_bias[c];
  }
}

}  // namespace simpnet::native
