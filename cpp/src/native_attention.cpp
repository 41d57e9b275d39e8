// The cross-attention kernel of the native SIMPNet (native_kernels.h): scores, masked softmax,
// the weighted sum of the values, residual and LayerNorm, per node. AVX-512 intrinsics where the
// CPU has them (all of a node's scores at once, one accumulator per token); elsewhere target
// clones of portable loops whose reductions keep 16 partial sums so they vectorise. Multiply-adds
// may fuse (built like native_kernels.cpp).
#include <immintrin.h>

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

// External linkage on purpose: a clone resolver of an internal function runs while the
// library is relocated, before a sanitizer's runtime is up (ThreadSanitizer builds crashed).
namespace detail {
SIMPNET_CLONES("arch=x86-64-v3", "default")
void attend_portable(int nodes, int tokens, int d, const float* query, int ldq, const float* keys, const float* values,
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
}  // namespace detail

namespace {

#define SIMPNET_AVX512 __attribute__((target("avx512f,fma")))
// GCC 12's _mm512_reduce_add_ps starts from an _mm256_undefined_pd() and warns about it.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

SIMPNET_AVX512 inline __mmask16 lanes(int n) {
  return n >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << n) - 1u);
}

// Tokens scored together: one accumulator each.
constexpr int kTokenBlock = 8;

SIMPNET_AVX512 void attend_avx512(int nodes, int tokens, int d, const float* query, int ldq, const float* keys,
                                  const float* values, const std::uint8_t* mask, float* f, int ldf,
                                  const float* ln_weight, const float* ln_bias, float* scores) {
  for (int i = 0; i < nodes; ++i) {
    const float* qi = query + static_cast<long>(i) * ldq;
    float* fi = f + static_cast<long>(i) * ldf;
    float top = -INFINITY;
    for (int j0 = 0; j0 < tokens; j0 += kTokenBlock) {
      const int nj = tokens - j0 < kTokenBlock ? tokens - j0 : kTokenBlock;
      __m512 acc[kTokenBlock];
#pragma GCC unroll 8
      for (int j = 0; j < kTokenBlock; ++j) acc[j] = _mm512_setzero_ps();
      for (int c = 0; c < d; c += 16) {
        const __mmask16 m = lanes(d - c);
        const __m512 qv = _mm512_maskz_loadu_ps(m, qi + c);
#pragma GCC unroll 8
        for (int j = 0; j < kTokenBlock; ++j)
          if (j < nj)
            acc[j] = _mm512_fmadd_ps(qv, _mm512_maskz_loadu_ps(m, keys + static_cast<long>(j0 + j) * d + c), acc[j]);
      }
#pragma GCC unroll 8
      for (int j = 0; j < kTokenBlock; ++j)
        if (j < nj) {
          const bool real = mask == nullptr || mask[j0 + j] != 0;
          const float sc = real ? _mm512_reduce_add_ps(acc[j]) : -1e9f;
          scores[j0 + j] = sc;
          top = sc > top ? sc : top;
        }
    }
    float total = 0.0f;
    for (int j = 0; j < tokens; ++j) total += (scores[j] = std::exp(scores[j] - top));
    for (int c = 0; c < d; c += 16) {
      const __mmask16 m = lanes(d - c);
      __m512 v = _mm512_maskz_loadu_ps(m, fi + c);
      for (int j = 0; j < tokens; ++j) {
        if (mask != nullptr && mask[j] == 0) continue;
        v = _mm512_fmadd_ps(_mm512_set1_ps(scores[j] / total),
                            _mm512_maskz_loadu_ps(m, values + static_cast<long>(j) * d + c), v);
      }
      _mm512_mask_storeu_ps(fi + c, m, v);
    }
    __m512 sum = _mm512_setzero_ps();
    for (int c = 0; c < d; c += 16) sum = _mm512_add_ps(sum, _mm512_maskz_loadu_ps(lanes(d - c), fi + c));
    const __m512 mean = _mm512_set1_ps(_mm512_reduce_add_ps(sum) / static_cast<float>(d));
    __m512 sq = _mm512_setzero_ps();
    for (int c = 0; c < d; c += 16) {
      const __mmask16 m = lanes(d - c);
      const __m512 x = _mm512_maskz_sub_ps(m, _mm512_maskz_loadu_ps(m, fi + c), mean);
      sq = _mm512_fmadd_ps(x, x, sq);
    }
    const __m512 inv = _mm512_set1_ps(1.0f / std::sqrt(_mm512_reduce_add_ps(sq) / static_cast<float>(d) + 1e-5f));
    for (int c = 0; c < d; c += 16) {
      const __mmask16 m = lanes(d - c);
      const __m512 x = _mm512_sub_ps(_mm512_maskz_loadu_ps(m, fi + c), mean);
      const __m512 y = _mm512_fmadd_ps(_mm512_mul_ps(x, inv), _mm512_maskz_loadu_ps(m, ln_weight + c),
                                       _mm512_maskz_loadu_ps(m, ln_bias + c));
      _mm512_mask_storeu_ps(fi + c, m, y);
    }
  }
}

#pragma GCC diagnostic pop

}  // namespace

void attend(int nodes, int tokens, int d, const float* query, int ldq, const float* keys, const float* values,
            const std::uint8_t* mask, float* f, int ldf, const float* ln_weight, const float* ln_bias,
            float* scores) {
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  // Called, never taken by address: the address of a clone dispatcher is resolved while the
  // library loads, before a sanitizer's runtime is up (ThreadSanitizer builds crashed).
  if (avx512)
    attend_avx512(nodes, tokens, d, query, ldq, keys, values, mask, f, ldf, ln_weight, ln_bias, scores);
  else
    detail::attend_portable(nodes, tokens, d, query, ldq, keys, values, mask, f, ldf, ln_weight, ln_bias,
                            scores);
}

}  // namespace simpnet::native
