#include "native_kernels.h"

#include <cstring>

namespace simpnet::native {

namespace {

// Register block: kRows rows of x times kCols outputs held in accumulators while the input
// dimension streams through. 4 x 32 floats = 8 AVX-512 or 16 AVX2 registers.
constexpr int kRows = 4;
constexpr int kCols = 32;

template <int R>
inline void block(int in, int out, const float* x, int ldx, const float* weight_t, const float* bias,
                  float* y, int ldy, int o, int cols) {
  float acc[R][kCols];
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < kCols; ++c) acc[r][c] = c < cols ? bias[o + c] : 0.0f;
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

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
void linear(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
            const float* bias, float* y, int ldy) {
  int r = 0;
  for (; r + kRows <= rows; r += kRows)
    for (int o = 0; o < out; o += kCols)
      block<kRows>(in, out, x + static_cast<long>(r) * ldx, ldx, weight_t, bias,
                   y + static_cast<long>(r) * ldy, ldy, o, out - o < kCols ? out - o : kCols);
  for (; r < rows; ++r)
    for (int o = 0; o < out; o += kCols)
      block<1>(in, out, x + static_cast<long>(r) * ldx, ldx, weight_t, bias,
               y + static_cast<long>(r) * ldy, ldy, o, out - o < kCols ? out - o : kCols);
}

DropoutRng::DropoutRng(std::uint64_t seed) {
  auto splitmix = [&seed]() {
    std::uint64_t z = (seed += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  s0_ = splitmix();
  s1_ = splitmix();
  if ((s0_ | s1_) == 0) s1_ = 1;
}

// xorshift128+ (Vigna): the upper 32 bits of each 64-bit output.
std::uint32_t DropoutRng::next() {
  std::uint64_t a = s0_;
  const std::uint64_t b = s1_;
  s0_ = b;
  a ^= a << 23;
  s1_ = a ^ b ^ (a >> 17) ^ (b >> 26);
  return static_cast<std::uint32_t>((s1_ + b) >> 32);
}

void activate(int rows, int cols, float* v, int ld, const float* alpha, int alpha_count,
              DropoutRng* rng, float keep) {
  const float scale = 1.0f / keep;
  // keep as a 32-bit threshold: P(u < threshold) = keep for u uniform in [0, 2^32).
  const double t = static_cast<double>(keep) * 4294967296.0;
  const std::uint64_t threshold = t >= 4294967296.0 ? 4294967296ULL : static_cast<std::uint64_t>(t);
  for (int r = 0; r < rows; ++r) {
    float* row = v + static_cast<long>(r) * ld;
    for (int c = 0; c < cols; ++c) {
      const float a = alpha == nullptr ? 0.0f : alpha[alpha_count == 1 ? 0 : c];
      const float x = row[c];
      row[c] = x >= 0.0f ? x : a * x;
    }
    if (rng != nullptr)
      for (int c = 0; c < cols; ++c) row[c] = rng->next() < threshold ? row[c] * scale : 0.0f;
  }
}

}  // namespace simpnet::native
