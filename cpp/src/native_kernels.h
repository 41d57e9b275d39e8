#pragma once
// The dense kernels of the native sampler engine (native_sampler.cpp). Private to the core.
//
// The linear layer is chosen at load time by the CPU: AVX-512 intrinsics
// (native_linear_avx512.cpp) where the CPU has AVX-512F, AVX2 intrinsics (native_linear_avx2.cpp)
// where it has AVX2 and FMA, else portable loops; the other kernels are GCC target clones of
// portable loops. The library itself is compiled for baseline x86-64 (wheels run anywhere),
// where Eigen's SSE2 products are 3-5x slower at these sizes. These units include no Eigen header, so no Eigen template is
// instantiated with two instruction sets.
#include <cstdint>

// CPU-dispatched clones of a kernel (GCC/clang target_clones: an IFUNC resolver picks one at
// load). Sanitizer builds get the baseline version only: their runtimes start after the loader
// has run IFUNC resolvers of a statically linked or address-taken clone, and the resolvers
// then crash (the TSan test binary and the libFuzzer targets did).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SIMPNET_NO_CLONES 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SIMPNET_NO_CLONES 1
#endif
#endif
#ifdef SIMPNET_NO_CLONES
#define SIMPNET_CLONES(...)
#else
#define SIMPNET_CLONES(...) __attribute__((target_clones(__VA_ARGS__)))
#endif

namespace simpnet::native {

/// y[r, o] = bias[r % bias_period][o] + sum_i x[r, i] * weight_t[i, o] for r < rows, o < out: a
/// linear layer with its weights stored transposed (in x out, row-major) and bias_period rows of
/// biases (out each; 1 = the usual layer, dof = a per-joint bias). x has row stride ldx, y ldy
/// (floats). `sparse_x` says x's rows hold many exact zeros (after dropout or ReLU): the AVX-512
/// and AVX2 paths then skip them where that pays. Allocates nothing; x and y must not overlap;
/// bias must not be null.
void linear(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
            const float* bias, float* y, int ldy, int bias_period = 1, bool sparse_x = false);

namespace detail {
/// The AVX-512 path of linear(); only on a CPU with AVX-512F.
void linear_avx512(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
                   const float* bias, int bias_period, float* y, int ldy, bool sparse_x);
/// The AVX2 path of linear() (native_linear_avx2.cpp); only on a CPU with AVX2 and FMA.
void linear_avx2(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
                 const float* bias, int bias_period, float* y, int ldy, bool sparse_x);
/// The portable path (plain loops); linear() takes it only on a CPU with neither of the above.
void linear_portable(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
                     const float* bias, int bias_period, float* y, int ldy);
}  // namespace detail

/// The dropout masks of one sampler call: a counter-based stream (word k is a hash of the
/// seed-derived key and k), so masks are drawn 8-16 at a time; the same seed gives the same
/// masks whatever the instruction set. Dropout 0.5 takes 32 keep bits from each word, any other
/// probability one word per unit (a 24-bit threshold).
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

/// dst row i (stride ldd, width floats) = sum over e in [start[i], start[i + 1]) of
/// weight[e] * src row col[e] (stride lds): a sparse (CSR) matrix times dense rows. dst must not
/// overlap the source rows it reads.
void gather(int rows, int width, const int* start, const int* col, const float* weight, const float* src, int lds,
            float* dst, int ldd);

/// Cross-attention of `nodes` node rows to `tokens` token rows (width d), in place on f (stride
/// ldf): score_j = query_i . keys_j (query already scaled and projected onto the keys; masked
/// tokens -1e9), w = softmax(score) * mask, f_i = LayerNorm(f_i + sum_j w_j values_j) (eps 1e-5).
/// mask: `tokens` bytes, null = every token real. `scores` holds `tokens` floats of scratch.
void attend(int nodes, int tokens, int d, const float* query, int ldq, const float* keys, const float* values,
            const std::uint8_t* mask, float* f, int ldf, const float* ln_weight, const float* ln_bias,
            float* scores);

}  // namespace simpnet::native
