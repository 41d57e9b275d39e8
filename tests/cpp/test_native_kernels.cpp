// The native engine's kernels (cpp/src/native_kernels.h) against plain double-precision loops:
// the linear layer on every path (register tiles of 1-6 rows, masked column tails, per-joint
// bias rows, the sparse pass over zeros incl. more inputs than one gather chunk), the CSR
// gather, the attention, and the dropout streams (fair, reproducible, split-invariant).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "native_kernels.h"

namespace {

using simpnet::native::DropoutRng;

std::vector<float> random_vector(std::size_t n, std::mt19937& g, double zero_fraction = 0.0) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_real_distribution<double> p(0.0, 1.0);
  std::vector<float> v(n);
  for (float& x : v) x = p(g) < zero_fraction ? 0.0f : u(g);
  return v;
}

/// linear()'s signature: the dispatcher, and each instruction-set path below.
using Linear = void (*)(int rows, int in, int out, const float* x, int ldx, const float* weight_t, const float* bias,
                        float* y, int ldy, int bias_period, bool sparse_x);

void expect_linear_matches_reference(Linear linear, const char* path) {
  std::mt19937 g(7);
  for (int rows : {1, 2, 3, 4, 5, 6, 7, 13})
    for (int in : {1, 3, 64, 1500})
      for (int out : {1, 2, 7, 8, 9, 15, 16, 17, 64, 200, 385})
        for (int period : {1, 3})
          for (bool sparse : {false, true}) {
            if (in == 1500 && (rows > 2 || out > 64)) continue;  // the chunked sparse pass is for few rows
            const int ldx = in + 3, ldy = out + 5;
            const auto x = random_vector(static_cast<std::size_t>(rows) * ldx, g, sparse ? 0.5 : 0.0);
            const auto w = random_vector(static_cast<std::size_t>(in) * out, g);
            const auto bias = random_vector(static_cast<std::size_t>(period) * out, g);
            std::vector<float> y(static_cast<std::size_t>(rows) * ldy, 123.0f);
            linear(rows, in, out, x.data(), ldx, w.data(), bias.data(), y.data(), ldy, period, sparse);
            for (int r = 0; r < rows; ++r) {
              for (int o = 0; o < out; ++o) {
                double want = bias[static_cast<std::size_t>(r % period) * out + o];
                for (int i = 0; i < in; ++i) want += double{x[r * ldx + i]} * w[static_cast<std::size_t>(i) * out + o];
                ASSERT_NEAR(y[r * ldy + o], want, 1e-5 * std::sqrt(static_cast<double>(in)) + 1e-6)
                    << path << ": " << rows << "x" << in << "->" << out << " period " << period << " sparse " << sparse;
              }
              for (int o = out; o < ldy; ++o) ASSERT_EQ(y[r * ldy + o], 123.0f) << path << ": wrote past the row";
            }
          }
}

TEST(NativeKernels, LinearMatchesAReferenceOnEveryPath) {
  // The dispatcher (this CPU's path), then each instruction set's path this CPU can run, so a
  // machine with AVX-512 still tests the AVX2 kernels and the portable loops.
  expect_linear_matches_reference(&simpnet::native::linear, "dispatched");
  namespace detail = simpnet::native::detail;
  if (__builtin_cpu_supports("avx512f"))
    expect_linear_matches_reference(
        [](int rows, int in, int out, const float* x, int ldx, const float* w, const float* bias, float* y, int ldy,
           int period, bool sparse) { detail::linear_avx512(rows, in, out, x, ldx, w, bias, period, y, ldy, sparse); },
        "avx512");
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    expect_linear_matches_reference(
        [](int rows, int in, int out, const float* x, int ldx, const float* w, const float* bias, float* y, int ldy,
           int period, bool sparse) { detail::linear_avx2(rows, in, out, x, ldx, w, bias, period, y, ldy, sparse); },
        "avx2");
  expect_linear_matches_reference(
      [](int rows, int in, int out, const float* x, int ldx, const float* w, const float* bias, float* y, int ldy,
         int period, bool) { detail::linear_portable(rows, in, out, x, ldx, w, bias, period, y, ldy); },
      "portable");
}

TEST(NativeKernels, GatherIsTheSparseProduct) {
  std::mt19937 g(3);
  const int nodes = 9, width = 37;
  const auto src = random_vector(static_cast<std::size_t>(nodes) * width, g);
  const std::vector<int> start = {0, 2, 2, 5}, col = {0, 8, 1, 4, 4};
  const std::vector<float> weight = {0.5f, -2.0f, 1.0f, 0.25f, 0.75f};
  std::vector<float> dst(3 * width, 9.0f);
  simpnet::native::gather(3, width, start.data(), col.data(), weight.data(), src.data(), width, dst.data(), width);
  for (int c = 0; c < width; ++c) {
    EXPECT_NEAR(dst[c], 0.5f * src[c] - 2.0f * src[8 * width + c], 1e-6);
    EXPECT_EQ(dst[width + c], 0.0f);  // an empty row is zero
    EXPECT_NEAR(dst[2 * width + c], src[width + c] + src[4 * width + c], 1e-6);
  }
}

TEST(NativeKernels, AttendIsMaskedSoftmaxAttentionThenLayerNorm) {
  std::mt19937 g(5);
  const int nodes = 3, tokens = 4, d = 40;
  const auto query = random_vector(nodes * d, g), keys = random_vector(tokens * d, g), values = random_vector(tokens * d, g);
  const auto weight = random_vector(d, g), bias = random_vector(d, g);
  const std::uint8_t mask[tokens] = {1, 0, 1, 1};
  for (const std::uint8_t* m : {static_cast<const std::uint8_t*>(nullptr), mask}) {
    auto f = random_vector(nodes * d, g);
    const auto before = f;
    std::vector<float> scores(tokens);
    simpnet::native::attend(nodes, tokens, d, query.data(), d, keys.data(), values.data(), m, f.data(), d,
                            weight.data(), bias.data(), scores.data());
    for (int i = 0; i < nodes; ++i) {
      std::vector<double> s(tokens), v(d);
      double top = -1e300, total = 0.0;
      for (int j = 0; j < tokens; ++j) {
        s[j] = 0.0;
        for (int c = 0; c < d; ++c) s[j] += double{query[i * d + c]} * keys[j * d + c];
        if (m && !m[j]) s[j] = -1e9;
        top = std::max(top, s[j]);
      }
      for (int j = 0; j < tokens; ++j) total += (s[j] = std::exp(s[j] - top));
      for (int c = 0; c < d; ++c) {
        v[c] = before[i * d + c];
        for (int j = 0; j < tokens; ++j) v[c] += (m && !m[j] ? 0.0 : s[j] / total) * values[j * d + c];
      }
      double mean = 0.0, var = 0.0;
      for (double x : v) mean += x / d;
      for (double x : v) var += (x - mean) * (x - mean) / d;
      for (int c = 0; c < d; ++c)
        EXPECT_NEAR(f[i * d + c], (v[c] - mean) / std::sqrt(var + 1e-5) * weight[c] + bias[c], 2e-5);
    }
  }
}

TEST(NativeKernels, DropoutIsFairReproducibleAndSplitInvariant) {
  for (float keep : {0.5f, 0.8f}) {
    const int rows = 50, cols = 70;  // 70: not a multiple of the 32 keep bits per word
    std::vector<float> ones(rows * cols, 1.0f), again = ones, split = ones;
    DropoutRng rng(42), same(42), parts(42);
    simpnet::native::activate(rows, cols, ones.data(), cols, nullptr, 0, &rng, keep);
    simpnet::native::activate(rows, cols, again.data(), cols, nullptr, 0, &same, keep);
    EXPECT_EQ(ones, again);
    // Two calls over the rows continue one stream: the same masks as one call.
    simpnet::native::activate(20, cols, split.data(), cols, nullptr, 0, &parts, keep);
    simpnet::native::activate(rows - 20, cols, split.data() + 20 * cols, cols, nullptr, 0, &parts, keep);
    EXPECT_EQ(ones, split);
    int kept = 0;
    for (float v : ones) {
      ASSERT_TRUE(v == 0.0f || std::abs(v - 1.0f / keep) < 1e-6f) << v;
      kept += v != 0.0f;
    }
    const double n = rows * cols, sd = std::sqrt(n * keep * (1 - keep));
    EXPECT_NEAR(kept, n * keep, 5 * sd) << "keep " << keep;
    std::vector<float> other(rows * cols, 1.0f);
    DropoutRng rng2(43);
    simpnet::native::activate(rows, cols, other.data(), cols, nullptr, 0, &rng2, keep);
    EXPECT_NE(ones, other);
  }
  // PReLU with one slope or one per column; ReLU without slopes; no dropout without a generator.
  std::vector<float> v = {-2.0f, 3.0f, -1.0f, 0.5f};
  const float one[1] = {0.25f}, each[2] = {0.5f, 2.0f};
  auto a = v;
  simpnet::native::activate(2, 2, a.data(), 2, one, 1, nullptr, 1.0f);
  EXPECT_EQ(a, (std::vector<float>{-0.5f, 3.0f, -0.25f, 0.5f}));
  a = v;
  simpnet::native::activate(2, 2, a.data(), 2, each, 2, nullptr, 1.0f);
  EXPECT_EQ(a, (std::vector<float>{-1.0f, 3.0f, -0.5f, 0.5f}));
  a = v;
  simpnet::native::activate(2, 2, a.data(), 2, nullptr, 0, nullptr, 1.0f);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(a[i], std::max(v[i], 0.0f));
}

}  // namespace
