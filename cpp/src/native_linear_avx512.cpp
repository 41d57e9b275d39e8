// The AVX-512 linear layer of the native sampler engine (native_kernels.h), in intrinsics: the
// library is built for baseline x86-64, so each function here carries its target attribute and
// native_kernels.cpp calls it only on a CPU that has AVX-512F.
//
// Two kernels:
// - register tiles (MR rows x NV vectors of 16 outputs in accumulators, MR * NV <= 24, the
//   input dimension streaming through): a GEMM over all rows of the batch, each weight vector
//   loaded once per MR rows;
// - a sparse row kernel for an input row with exact zeros (what dropout and ReLU leave): only
//   the nonzero inputs' weight rows are read and multiplied. Skipping x_i = 0 is exact (weights
//   are finite, checked at load): 0 * w adds nothing. Used for one or two rows, where the layer
//   is bound by streaming its weights from L2 and dropout 0.5 halves what is read.
#include <immintrin.h>

#include <algorithm>
#include <cstdint>

#include "native_kernels.h"

#define SIMPNET_AVX512 __attribute__((target("avx512f,fma")))

namespace simpnet::native::detail {

namespace {

constexpr int kLanes = 16;
// Inputs gathered per pass of the sparse kernel (its index buffer lives on the stack).
constexpr int kSparseChunk = 1024;
// Up to this many rows the sparse kernel beats the tiles (measured on AVX-512, 64 x 64 to
// 256 x 384 layers at half the inputs zero: one row 2.1x faster; 96 rows 0.7x, the tiles
// sharing each weight load between 6 rows).
constexpr int kSparseRows = 2;

SIMPNET_AVX512 inline __mmask16 tail_mask(int cols) {
  return cols >= kLanes ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << cols) - 1u);
}

// y[r, o + c] for r < MR, c < 16 * NV (the last vector masked by `last`) = bias row + x W.
// The unroll pragmas keep the accumulators in registers (without them GCC 12 stores the array
// to the stack every step).
template <int MR, int NV>
SIMPNET_AVX512 inline void tile(int in, int ldw, const float* x, int ldx, const float* w,
                                const float* const* bias, float* y, int ldy, __mmask16 last) {
  __m512 acc[MR][NV];
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r) {
#pragma GCC unroll 16
    for (int v = 0; v < NV - 1; ++v) acc[r][v] = _mm512_loadu_ps(bias[r] + kLanes * v);
    acc[r][NV - 1] = _mm512_maskz_loadu_ps(last, bias[r] + kLanes * (NV - 1));
  }
  for (int i = 0; i < in; ++i) {
    const float* wi = w + static_cast<long>(i) * ldw;
    __m512 wv[NV];
#pragma GCC unroll 16
    for (int v = 0; v < NV - 1; ++v) wv[v] = _mm512_loadu_ps(wi + kLanes * v);
    wv[NV - 1] = _mm512_maskz_loadu_ps(last, wi + kLanes * (NV - 1));
#pragma GCC unroll 8
    for (int r = 0; r < MR; ++r) {
      const __m512 xb = _mm512_set1_ps(x[static_cast<long>(r) * ldx + i]);
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_fmadd_ps(xb, wv[v], acc[r][v]);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < MR; ++r) {
    float* dst = y + static_cast<long>(r) * ldy;
#pragma GCC unroll 16
    for (int v = 0; v < NV - 1; ++v) _mm512_storeu_ps(dst + kLanes * v, acc[r][v]);
    _mm512_mask_storeu_ps(dst + kLanes * (NV - 1), last, acc[r][NV - 1]);
  }
}

// The last column block of MR rows: nv <= NV vectors.
template <int MR, int NV>
SIMPNET_AVX512 inline void tail_block(int nv, int in, int ldw, const float* x, int ldx, const float* w,
                                      const float* const* bias, float* y, int ldy, __mmask16 last) {
  if constexpr (NV >= 1) {
    if (nv == NV) return tile<MR, NV>(in, ldw, x, ldx, w, bias, y, ldy, last);
    tail_block<MR, NV - 1>(nv, in, ldw, x, ldx, w, bias, y, ldy, last);
  }
}

// MR rows: full column blocks of kMaxVectors vectors, then one narrower block.
template <int MR>
SIMPNET_AVX512 void rows_block(int in, int out, const float* x, int ldx, const float* w, const float* const* bias,
                               float* y, int ldy) {
  constexpr int kMaxVectors = MR == 1 ? 16 : MR == 2 ? 12 : MR == 3 ? 8 : MR == 4 ? 6 : 4;
  constexpr int kBlock = kMaxVectors * kLanes;
  int o = 0;
  for (; o + kBlock <= out; o += kBlock) {
    const float* b[MR];
    for (int r = 0; r < MR; ++r) b[r] = bias[r] + o;
    tile<MR, kMaxVectors>(in, out, x, ldx, w + o, b, y + o, ldy, tail_mask(kLanes));
  }
  if (o < out) {
    const int cols = out - o, nv = (cols + kLanes - 1) / kLanes;
    const float* b[MR];
    for (int r = 0; r < MR; ++r) b[r] = bias[r] + o;
    tail_block<MR, kMaxVectors>(nv, in, out, x, ldx, w + o, b, y + o, ldy, tail_mask(cols - (nv - 1) * kLanes));
  }
}

// One output block of the sparse row kernel: acc over the gathered inputs idx[0, count),
// `Sets` interleaved accumulator sets so the multiply-add chains overlap.
template <int NV, int Sets>
SIMPNET_AVX512 inline void sparse_step(int i, const float* x, const float* w, int ldw, __m512* part, __mmask16 last) {
  const float* wi = w + static_cast<long>(i) * ldw;
  const __m512 xb = _mm512_set1_ps(x[i]);
#pragma GCC unroll 16
  for (int v = 0; v < NV - 1; ++v) part[v] = _mm512_fmadd_ps(xb, _mm512_loadu_ps(wi + kLanes * v), part[v]);
  part[NV - 1] = _mm512_fmadd_ps(xb, _mm512_maskz_loadu_ps(last, wi + kLanes * (NV - 1)), part[NV - 1]);
}

// y[0, 16 NV) = init + sum over the gathered inputs idx[0, count) of x_i W[i] (the last vector
// masked by `last`), `Sets` interleaved accumulator sets so the multiply-add chains overlap.
template <int NV, int Sets>
SIMPNET_AVX512 inline void sparse_block(const int* idx, int count, const float* x, const float* w, int ldw,
                                        const float* init, float* y, __mmask16 last) {
  __m512 part[Sets][NV];
#pragma GCC unroll 16
  for (int v = 0; v < NV - 1; ++v) part[0][v] = _mm512_loadu_ps(init + kLanes * v);
  part[0][NV - 1] = _mm512_maskz_loadu_ps(last, init + kLanes * (NV - 1));
#pragma GCC unroll 4
  for (int s = 1; s < Sets; ++s)
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) part[s][v] = _mm512_setzero_ps();
  int k = 0;
  for (; k + Sets <= count; k += Sets)
#pragma GCC unroll 4
    for (int s = 0; s < Sets; ++s) sparse_step<NV, Sets>(idx[k + s], x, w, ldw, part[s], last);
  for (; k < count; ++k) sparse_step<NV, Sets>(idx[k], x, w, ldw, part[0], last);
#pragma GCC unroll 16
  for (int v = 0; v < NV; ++v) {
#pragma GCC unroll 4
    for (int s = 1; s < Sets; ++s) part[0][v] = _mm512_add_ps(part[0][v], part[s][v]);
  }
#pragma GCC unroll 16
  for (int v = 0; v < NV - 1; ++v) _mm512_storeu_ps(y + kLanes * v, part[0][v]);
  _mm512_mask_storeu_ps(y + kLanes * (NV - 1), last, part[0][NV - 1]);
}

template <int NV = 16>
SIMPNET_AVX512 inline void sparse_dispatch(int nv, const int* idx, int count, const float* x, const float* w,
                                           int ldw, const float* init, float* y, __mmask16 last) {
  if constexpr (NV >= 1) {
    constexpr int kSets = NV <= 4 ? 4 : NV <= 8 ? 2 : 1;
    if (nv == NV) return sparse_block<NV, kSets>(idx, count, x, w, ldw, init, y, last);
    sparse_dispatch<NV - 1>(nv, idx, count, x, w, ldw, init, y, last);
  }
}

// y = bias + x W for one row, reading only the weight rows of x's nonzero entries.
SIMPNET_AVX512 void sparse_row(int in, int out, const float* x, const float* w, const float* bias, float* y) {
  alignas(64) int idx[kSparseChunk + kLanes];
  const __m512i step = _mm512_set1_epi32(kLanes);
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (int i0 = 0; i0 < in || i0 == 0; i0 += kSparseChunk) {
    const int n = std::min(in - i0, kSparseChunk);
    int count = 0;
    __m512i lane = _mm512_add_epi32(_mm512_set1_epi32(i0), iota);
    for (int i = 0; i < n; i += kLanes, lane = _mm512_add_epi32(lane, step)) {
      const __mmask16 valid = tail_mask(n - i);
      const __m512 xv = _mm512_maskz_loadu_ps(valid, x + i0 + i);
      const __mmask16 nonzero = _mm512_mask_cmp_ps_mask(valid, xv, _mm512_setzero_ps(), _CMP_NEQ_UQ);
      _mm512_mask_compressstoreu_epi32(idx + count, nonzero, lane);
      count += __builtin_popcount(nonzero);
    }
    for (int o = 0; o < out; o += 16 * kLanes) {
      const int cols = std::min(out - o, 16 * kLanes), nv = (cols + kLanes - 1) / kLanes;
      sparse_dispatch(nv, idx, count, x, w + o, out, (i0 == 0 ? bias : y) + o, y + o,
                      tail_mask(cols - (nv - 1) * kLanes));
    }
  }
}

}  // namespace

SIMPNET_AVX512 void linear_avx512(int rows, int in, int out, const float* x, int ldx, const float* weight_t,
                                  const float* bias, int bias_period, float* y, int ldy, bool sparse_x) {
  auto bias_row = [&](int r) { return bias + static_cast<long>(r % bias_period) * out; };
  if (sparse_x && rows <= kSparseRows) {
    for (int r = 0; r < rows; ++r)
      sparse_row(in, out, x + static_cast<long>(r) * ldx, weight_t, bias_row(r), y + static_cast<long>(r) * ldy);
    return;
  }
  constexpr int kMr = 6;
  int r = 0;
  for (; r < rows; r += kMr) {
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
