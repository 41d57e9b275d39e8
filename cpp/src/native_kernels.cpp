#include "native_kernels.h"

#include <algorithm>
#include <cstring>

namespace simpnet::native {

namespace {

// Register block: kRows rows of x times kCols outputs held in accumulators while the input
// dimension streams through.
constexpr int kRows = 4;
constexpr int kCols = 32;
// One row alone: 128 outputs so the multiply-add chains overlap.
constexpr int kWideCols = 128;

template <int R, int kCols>
__attribute__((always_inline)) inline void block(int in, int out, const float* x, int ldx, const float* weight_t,
                                                 const float* const* bias, float* y, int ldy, int o, int cols) {
  float acc[R][kCols];
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < kCols; ++c) acc[r][c] = c < cols ? bias[r][o + c] : 0.0f;
  if (cols == kCols) {
    for (int i = 0; i < in; ++i) {
      const float* w = weight_t + static_cast<long>(i) * out + o;
      for (int r = 0; r < R; ++r) {
        const float xv = x[static_cast<long>(r) * ldx + i];
        for (int c = 0; c < kCols; ++c) acc[r][c] += xv * w[c];
      }
    }
  } else {
    for (int i = 0; i < in; ++i) {
      const float* w = weight_t + static_cast<long>(i) * out + o;
      for (int r = 0; r < R; ++r) {
        const float xv = x[static_cast<long>(r) * ldx + i];
        for (int c = 0; c < cols; ++c) acc[r][c] += xv * w[c];
      }
    }
  }
  for (int r = 0; r < R; ++r) std::memcpy(y + static_cast<long>(r) * ldy + o, acc[r], sizeof(float) * cols);
}


}  // namespace

// The portable path, for a CPU with neither AVX-512 nor AVX2 + FMA (linear() sends every other
// CPU to the intrinsics; an AVX2 clone here would never be picked), compiled for the library's
// own target.
namespace detail {
void linear_portable(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
                     const float* bias, int bias_period, float* y, int ldy) {
  auto bias_row = [&](int r) { return bias + static_cast<long>(r % bias_period) * out; };
  int r = 0;
  for (; r + kRows <= rows; r += kRows) {
    const float* b[kRows];
    for (int k = 0; k < kRows; ++k) b[k] = bias_row(r + k);
    for (int o = 0; o < out; o += kCols)
      block<kRows, kCols>(in, out, x + static_cast<long>(r) * ldx, ldx, weight_t, b,
                          y + static_cast<long>(r) * ldy, ldy, o, out - o < kCols ? out - o : kCols);
  }
  for (; r < rows; ++r) {
    const float* b[1] = {bias_row(r)};
    for (int o = 0; o < out; o += kWideCols)
      block<1, kWideCols>(in, out, x + static_cast<long>(r) * ldx, ldx, weight_t, b,
                          y + static_cast<long>(r) * ldy, ldy, o, out - o < kWideCols ? out - o : kWideCols);
  }
}
}  // namespace detail

void linear(int rows, int in, int out, const float* x, int ldx, const float* weight_t, const float* bias,
            float* y, int ldy, int bias_period, bool sparse_x) {
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx512)
    detail::linear_avx512(rows, in, out, x, ldx, weight_t, bias, bias_period, y, ldy, sparse_x);
  else if (avx2)
    detail::linear_avx2(rows, in, out, x, ldx, weight_t, bias, bias_period, y, ldy, sparse_x);
  else
    detail::linear_portable(rows, in, out, x, ldx, weight_t, bias, bias_period, y, ldy);
}

DropoutRng::DropoutRng(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  key_lo_ = static_cast<std::uint32_t>(z);
  key_hi_ = static_cast<std::uint32_t>(z >> 32);
}

namespace {
// murmur3's 32-bit finaliser: a bijective avalanche mix.
__attribute__((always_inline)) inline std::uint32_t mix(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x85ebca6bu;
  x ^= x >> 13;
  x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}

__attribute__((always_inline)) inline std::uint32_t draw(const DropoutRng& rng, std::uint32_t k) {
  return mix(mix(k * 0x9E3779B9u ^ rng.key_lo_) ^ rng.key_hi_);
}

// One row: PReLU (slope(c)), then dropout 0.5 in the same pass. One hash gives the keep bits of
// 32 units (bit c % 32 of word c / 32): exact Bernoulli(1/2) draws at a 32nd of the hashing.
template <class Slope>
__attribute__((always_inline)) inline void activate_half(float* row, int cols, Slope slope, std::uint32_t first_word,
                                                         const DropoutRng& rng) {
  for (int c0 = 0; c0 < cols; c0 += 32) {
    const std::uint32_t word = draw(rng, first_word + static_cast<std::uint32_t>(c0 / 32));
    float* part = row + c0;
    const int n = cols - c0 < 32 ? cols - c0 : 32;
    // Branch-free (a compare-and-branch per unit mispredicts half the time on random keep bits
    // and signs, and GCC's AVX2 clone kept the branches): PReLU as max + slope * min, dropout as
    // a multiplication by 0 or 2.
    for (int c = 0; c < n; ++c) {
      const float x = part[c];
      const float v = std::max(x, 0.0f) + slope(c0 + c) * std::min(x, 0.0f);
      part[c] = v * static_cast<float>(((word >> c) & 1u) << 1);
    }
  }
}

// One row: PReLU, then (rng non-null) dropout with any keep: unit k of the call's stream is
// kept when its hash's top 24 bits fall below keep * 2^24 (keep to 2^-24).
template <class Slope>
__attribute__((always_inline)) inline void activate_any(float* row, int cols, Slope slope, const DropoutRng* rng,
                                                        std::uint32_t first, float keep) {
  // Branch-free, as activate_half.
  for (int c = 0; c < cols; ++c) row[c] = std::max(row[c], 0.0f) + slope(c) * std::min(row[c], 0.0f);
  if (rng == nullptr) return;
  const float scale = 1.0f / keep;
  const std::uint32_t threshold = static_cast<std::uint32_t>(static_cast<double>(keep) * 16777216.0);
  for (int c = 0; c < cols; ++c)
    row[c] *= static_cast<float>((draw(*rng, first + static_cast<std::uint32_t>(c)) >> 8) < threshold) * scale;
}

template <class Slope>
__attribute__((always_inline)) inline void activate_rows(int rows, int cols, float* v, int ld, Slope slope,
                                                         DropoutRng* rng, float keep) {
  const bool half = rng != nullptr && keep == 0.5f;
  const std::uint32_t per_row = half ? static_cast<std::uint32_t>((cols + 31) / 32) : static_cast<std::uint32_t>(cols);
  for (int r = 0; r < rows; ++r) {
    float* row = v + static_cast<long>(r) * ld;
    const std::uint32_t first = rng != nullptr ? rng->counter_ + static_cast<std::uint32_t>(r) * per_row : 0;
    if (half)
      activate_half(row, cols, slope, first, *rng);
    else
      activate_any(row, cols, slope, rng, first, keep);
  }
  if (rng != nullptr) rng->counter_ += static_cast<std::uint32_t>(rows) * per_row;
}

}  // namespace

SIMPNET_CLONES("arch=x86-64-v4", "arch=x86-64-v3", "default")
void activate(int rows, int cols, float* v, int ld, const float* alpha, int alpha_count,
              DropoutRng* rng, float keep) {
  if (alpha == nullptr)
    activate_rows(rows, cols, v, ld, [](int) { return 0.0f; }, rng, keep);
  else if (alpha_count == 1)
    activate_rows(rows, cols, v, ld, [a = alpha[0]](int) { return a; }, rng, keep);
  else
    activate_rows(rows, cols, v, ld, [alpha](int c) { return alpha[c]; }, rng, keep);
}

SIMPNET_CLONES("arch=x86-64-v4", "arch=x86-64-v3", "default")
void gather(int rows, int width, const int* start, const int* col, const float* weight, const float* src, int lds,
            float* dst, int ldd) {
  for (int i = 0; i < rows; ++i) {
    float* d = dst + static_cast<long>(i) * ldd;
    for (int c = 0; c < width; ++c) d[c] = 0.0f;
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const float w = weight[e];
      const float* s = src + static_cast<long>(col[e]) * lds;
      for (int c = 0; c < width; ++c) d[c] += w * s[c];
    }
  }
}

}  // namespace simpnet::native
