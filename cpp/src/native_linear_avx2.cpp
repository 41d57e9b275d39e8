// The AVX2 + FMA linear layer of the native sampler engine (native_kernels.h), in intrinsics,
// for CPUs without AVX-512 (most AMD ones before Zen 4, most laptops): the library is built for
// baseline x86-64, so each function here carries its target attribute and native_kernels.cpp
// calls it only on a CPU that has AVX2 and FMA.
//
// Register tiles as in native_linear_avx512.cpp (MR rows x NV vectors of 8 outputs held in
// accumulators while the input dimension streams through, each weight vector loaded once per MR
// rows), sized for AVX2's 16 vector registers: MR * NV accumulators, NV weight vectors and a
// broadcast. (GCC's own vectorisation of the portable loops spilled 4 x 32 accumulators, or at
// 4 x 16 vectorised the wrong loop: 2-8x slower.)
#include <immintrin.h>

#include <algorithm>

#include "native_kernels.h"

#define SIMPNET_AVX2 __attribute__((target("avx2,fma")))

namespace simpnet::native::detail {

namespace {

constexpr int kLanes = 8;
// Weight rows the tiles prefetch ahead.
constexpr int kPrefetchRows = 8;
// Inputs gathered per pass of the sparse row kernel (its index buffer lives on the stack).
constexpr int kSparseChunk = 1024;
// Up to this many rows the sparse kernel runs instead of the tiles (as on AVX-512).
constexpr int kSparseRows = 2;

/// Lanes [0, cols) of a vector (cols <= 8), as the sign bits maskload and maskstore read.
SIMPNET_AVX2 inline __m256i tail_mask(int cols) {
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(std::min(cols, kLanes)), iota);
}

// y[r, o + c] for r < MR, c < 8 * NV (the last vector masked by `last`) = bias row + x W.
template <int MR, int NV>
SIMPNET_AVX2 inline void tile(int in, int ldw, const float* x, int ldx, const float* w, const float* const* bias,
                              float* y, int ldy, __m256i last) {
  __m256 acc[MR][NV];
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r) {
#pragma GCC unroll 8
    for (int v = 0; v < NV - 1; ++v) acc[r][v] = _mm256_loadu_ps(bias[r] + kLanes * v);
    acc[r][NV - 1] = _mm256_maskload_ps(bias[r] + kLanes * (NV - 1), last);
  }
  for (int i = 0; i < in; ++i) {
    const float* wi = w + static_cast<long>(i) * ldw;
    // The block's weights a few rows ahead: a column block walks the weights a row's width
    // apart, a stride the hardware prefetchers do not follow across pages (MPNet's 5 MB then
    // came from DRAM one miss at a time). A prefetch never faults, past the end included.
#pragma GCC unroll 4
    for (int v = 0; v < NV; v += 2) _mm_prefetch(reinterpret_cast<const char*>(wi + kPrefetchRows * ldw + kLanes * v), _MM_HINT_T0);
    __m256 wv[NV];
#pragma GCC unroll 8
    for (int v = 0; v < NV - 1; ++v) wv[v] = _mm256_loadu_ps(wi + kLanes * v);
    wv[NV - 1] = _mm256_maskload_ps(wi + kLanes * (NV - 1), last);
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r) {
      const __m256 xb = _mm256_broadcast_ss(x + static_cast<long>(r) * ldx + i);
#pragma GCC unroll 8
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_fmadd_ps(xb, wv[v], acc[r][v]);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r) {
    float* dst = y + static_cast<long>(r) * ldy;
#pragma GCC unroll 8
    for (int v = 0; v < NV - 1; ++v) _mm256_storeu_ps(dst + kLanes * v, acc[r][v]);
    _mm256_maskstore_ps(dst + kLanes * (NV - 1), last, acc[r][NV - 1]);
  }
}

// The last column block of MR rows: nv <= NV vectors.
template <int MR, int NV>
SIMPNET_AVX2 inline void tail_block(int nv, int in, int ldw, const float* x, int ldx, const float* w,
                                    const float* const* bias, float* y, int ldy, __m256i last) {
  if constexpr (NV >= 1) {
    if (nv == NV) return tile<MR, NV>(in, ldw, x, ldx, w, bias, y, ldy, last);
    tail_block<MR, NV - 1>(nv, in, ldw, x, ldx, w, bias, y, ldy, last);
  }
}

// MR rows: full column blocks of kMaxVectors vectors, then one narrower block, over the inputs
// in chunks of kChunk: a chunk's weight rows are contiguous (a column block alone walks the
// weights with a stride of a whole row, which defeats the prefetcher on large layers: MPNet's
// 5 MB ran from DRAM at a few GB/s). The first chunk starts from the bias, each later one from
// the partial sums it left in y: the same multiply-adds in the same order.
template <int MR>
SIMPNET_AVX2 void rows_block(int in, int out, const float* x, int ldx, const float* w, const float* const* bias,
                             float* y, int ldy) {
  // MR * NV accumulators + NV weight vectors + 1 broadcast <= 16 registers.
  constexpr int kMaxVectors = MR == 1 ? 8 : MR == 2 ? 5 : MR == 3 ? 3 : 2;
  constexpr int kBlock = kMaxVectors * kLanes;
  constexpr int kChunk = 64;
  const __m256i full = tail_mask(kLanes);
  for (int i0 = 0; i0 < in || i0 == 0; i0 += kChunk) {
    const int n = std::min(in - i0, kChunk);
    const float* xi = x + i0;
    const float* wi = w + static_cast<long>(i0) * out;
    const auto start = [&](int o, const float** b) {
      for (int r = 0; r < MR; ++r) b[r] = i0 == 0 ? bias[r] + o : y + static_cast<long>(r) * ldy + o;
    };
    int o = 0;
    for (; o + kBlock <= out; o += kBlock) {
      const float* b[MR];
      start(o, b);
      tile<MR, kMaxVectors>(n, out, xi, ldx, wi + o, b, y + o, ldy, full);
    }
    if (o < out) {
      const int cols = out - o, nv = (cols + kLanes - 1) / kLanes;
      const float* b[MR];
      start(o, b);
      tail_block<MR, kMaxVectors>(nv, n, out, xi, ldx, wi + o, b, y + o, ldy, tail_mask(cols - (nv - 1) * kLanes));
    }
  }
}

// y[0, 8 NV) = init + sum over the inputs idx[0, count) of x_i W[i] (the last vector masked).
template <int NV>
SIMPNET_AVX2 inline void sparse_block(const int* idx, int count, const float* x, const float* w, int ldw,
                                      const float* init, float* y, __m256i last) {
  __m256 acc[NV];
#pragma GCC unroll 8
  for (int v = 0; v < NV - 1; ++v) acc[v] = _mm256_loadu_ps(init + kLanes * v);
  acc[NV - 1] = _mm256_maskload_ps(init + kLanes * (NV - 1), last);
  for (int k = 0; k < count; ++k) {
    const int i = idx[k];
    const float* wi = w + static_cast<long>(i) * ldw;
    const __m256 xb = _mm256_broadcast_ss(x + i);
#pragma GCC unroll 8
    for (int v = 0; v < NV - 1; ++v) acc[v] = _mm256_fmadd_ps(xb, _mm256_loadu_ps(wi + kLanes * v), acc[v]);
    acc[NV - 1] = _mm256_fmadd_ps(xb, _mm256_maskload_ps(wi + kLanes * (NV - 1), last), acc[NV - 1]);
  }
#pragma GCC unroll 8
  for (int v = 0; v < NV - 1; ++v) _mm256_storeu_ps(y + kLanes * v, acc[v]);
  _mm256_maskstore_ps(y + kLanes * (NV - 1), last, acc[NV - 1]);
}

template <int NV = 8>
SIMPNET_AVX2 inline void sparse_dispatch(int nv, const int* idx, int count, const float* x, const float* w,
                                         int ldw, const float* init, float* y, __m256i last) {
  if constexpr (NV >= 1) {
    if (nv == NV) return sparse_block<NV>(idx, count, x, w, ldw, init, y, last);
    sparse_dispatch<NV - 1>(nv, idx, count, x, w, ldw, init, y, last);
  }
}

// y = bias + x W for one row, reading only the weight rows of x's nonzero entries (as the
// AVX-512 path's sparse row: exact, since the weights are finite).
SIMPNET_AVX2 void sparse_row(int in, int out, const float* x, const float* w, const float* bias, float* y) {
  int idx[kSparseChunk];
  for (int i0 = 0; i0 < in || i0 == 0; i0 += kSparseChunk) {
    const int n = std::min(in - i0, kSparseChunk);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      idx[count] = i0 + i;
      count += x[i0 + i] != 0.0f;
    }
    for (int o = 0; o < out; o += 8 * kLanes) {
      const int cols = std::min(out - o, 8 * kLanes), nv = (cols + kLanes - 1) / kLanes;
      sparse_dispatch(nv, idx, count, x, w + o, out, (i0 == 0 ? bias : y) + o, y + o,
                      tail_mask(cols - (nv - 1) * kLanes));
    }
  }
}

}  // namespace

SIMPNET_AVX2 void linear_avx2(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
                              const float* bias, int bias_period, float* y, int ldy, bool sparse_x) {
  auto bias_row = [&](int r) { return bias + static_cast<long>(r % bias_period) * out; };
  if (sparse_x && rows <= kSparseRows) {
    for (int r = 0; r < rows; ++r)
      sparse_row(in, out, x + static_cast<long>(r) * ldx, weight_t, bias_row(r), y + static_cast<long>(r) * ldy);
    return;
  }
  constexpr int kMr = 6;
  for (int r = 0; r < rows; r += kMr) {
    const int mr = std::min(kMr, rows - r);
    const float* b[kMr];
    for (int k = 0; k < mr; ++k) b[k] = bias_row(r + k);
    const float* xr = x + static_cast<long>(r) * ldx;
    float* yr = y + static_cast<long>(r) * ldy;
    switch (mr) {
      case 6: rows_block<6>(in, out, xr, ldx, weight_t, b, yr, ldy); break;
      case 5: rows_block<5>(in, out, xr, ldx, weight_t, b, yr, ldy); break;
      case 4: rows_block<4>(in, out, xr, ldx, weight_t, b, yr, ldy); break;
      case 3: rows_block<3>(in, out, xr, ldx, weight_t, b, yr, ldy); break;
      case 2: rows_block<2>(in, out, xr, ldx, weight_t, b, yr, ldy); break;
      default: rows_block<1>(in, out, xr, ldx, weight_t, b, yr, ldy); break;
    }
  }
}

}  // namespace simpnet::native::detail
