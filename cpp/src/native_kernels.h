#pragma once
// The dense kernels of the native sampler engine (native_sampler.cpp). Private to the core.
//
// Built in a translation unit of their own with GCC target clones (AVX-512, AVX2+FMA, baseline),
// chosen at load time by the CPU: the library itself is compiled for baseline x86-64 (wheels run
// anywhere), where Eigen's SSE2 products are 3-5x slower at these sizes. That unit includes no
// Eigen header, so no Eigen template is instantiated with two instruction sets.
#include <cstdint>

namespace simpnet::native {

/// y[r, o] = bias[o] + sum_i x[r, i] * weight_t[i, o] for r < rows, o < out: a linear layer with
/// its weights stored transposed (in x out, row-major). x has row stride ldx, y ldy (floats).
/// Allocates nothing; x and y must not overlap.
void linear(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
            const float* bias, float* y, int ldy);

/// The dropout masks of one sampler call: a counter-based stream (element k is a hash of the
/// seed-derived key and k), so masks are drawn 8-16 at a time; the same seed gives the same
/// masks whatever the instruction set.
struct DropoutRng {
  explicit DropoutRng(std::uint64_t seed);
  std::uint32_t key_lo_ = 0, key_hi_ = 0, counter_ = 0;
};

/// In place over rows x cols (stride ld): v = max(v, 0) + alpha * min(v, 0) (PReLU: alpha has
/// 1 or cols entries; relu: alpha null, slope 0), then, when rng is non-null, inverted dropout:
/// each value is kept with probability `keep` and scaled by 1 / keep, else zeroed (torch's
/// nn.Dropout in training mode).
void activate(int rows, int cols, float* v, int ld, const float* alpha, int alpha_count,
              DropoutRng* rng, float keep);

}  // namespace simpnet::native
