// AVX-512F kernels (kernels.hpp): the excitation memory's rank update, the learning filters' element-wise
// passes, the step's bound check and the column-major mat-vec, 8 doubles per vector. Compiled with -mavx512f
// -mfma -ffp-contract=off (CMakeLists.txt), chosen at load time where the CPU has AVX-512F; no Eigen here, as in
// kernels_avx2.cpp. Each element of the rank update is the same fused chain as in syrkLowerAvx2 (explicit fused
// multiply-adds); the other kernels are the generic loops' multiplies and adds, unfused. So each gives the same
// bits as its other variants.
#include <immintrin.h>

#include "kernels.hpp"

namespace rclrc::kernels {

namespace {
// Lanes i + k with lo <= i + k < hi, as a write mask.
inline __mmask8 lanes8(int i, int lo, int hi) noexcept {
  const int a = lo - i, b = hi - i;
  const unsigned above = a <= 0 ? 0xFFu : a >= 8 ? 0u : (0xFFu << a) & 0xFFu;
  const unsigned below = b >= 8 ? 0xFFu : b <= 0 ? 0u : (1u << b) - 1u;
  return static_cast<__mmask8>(above & below);
}

// Columns j … j + CW − 1 of one 8-column block (j % CW == 0, CW ≤ 8), rows i0 … i0 + 8V − 1: CW × V independent
// chains over r, so that the fused multiply-adds of different elements overlap (an element's chain is n deep,
// 4 cycles a link; 8 to 16 chains keep both FMA pipes busy, where one column pair of the last rows had 2).
// Vector 0 is masked to the lower triangle, vector V − 1 to the rows < N; a column ≥ N has empty masks, which
// the caller only lets happen with V = 1 (the last block of 8 columns, one vector), so that no unmasked access
// of such a column exists.
template <int CW, int V>
inline void group(int N, int n, int j, int i0, const double* PT, int ldt, const double* s, double* C,
                  long ldc) noexcept {
  __m512d acc[CW][V];
  double* c[CW];
  __mmask8 first[CW], last[CW];  // masks of vectors 0 and V − 1 (the diagonal block, the rows ≥ N)
  for (int t = 0; t < CW; ++t) {
    c[t] = C + static_cast<long>(j + t < N ? j + t : j) * ldc + i0;
    first[t] = j + t < N ? lanes8(i0, j + t, N) : __mmask8(0);
    last[t] = V == 1 ? first[t] : j + t < N ? lanes8(i0 + 8 * (V - 1), 0, N) : __mmask8(0);
  }
  for (int t = 0; t < CW; ++t)
    for (int v = 0; v < V; ++v)
      acc[t][v] = v == 0 ? _mm512_maskz_loadu_pd(first[t], c[t])
                  : v == V - 1 ? _mm512_maskz_loadu_pd(last[t], c[t] + 8 * v)
                               : _mm512_loadu_pd(c[t] + 8 * v);
  for (int r = 0; r < n; ++r) {
    __m512d p[V];
    for (int v = 0; v < V; ++v) p[v] = _mm512_load_pd(PT + r * ldt + i0 + 8 * v);
    for (int t = 0; t < CW; ++t) {
      const __m512d x = _mm512_set1_pd(s[r * ldt + t]);
      for (int v = 0; v < V; ++v) acc[t][v] = _mm512_fmadd_pd(x, p[v], acc[t][v]);
    }
  }
  for (int t = 0; t < CW; ++t)
    for (int v = 0; v < V; ++v) {
      if (v == 0) _mm512_mask_storeu_pd(c[t], first[t], acc[t][v]);
      else if (v == V - 1) _mm512_mask_storeu_pd(c[t] + 8 * v, last[t], acc[t][v]);
      else _mm512_storeu_pd(c[t] + 8 * v, acc[t][v]);
    }
}

// V vectors of CW columns, V = 1 … VMAX chosen at run time.
template <int CW, int VMAX>
inline void groupUpTo(int V, int N, int n, int j, int i0, const double* PT, int ldt, const double* s, double* C,
                      long ldc) noexcept {
  if constexpr (VMAX >= 1) {
    if (V == VMAX) group<CW, VMAX>(N, n, j, i0, PT, ldt, s, C, ldc);
    else groupUpTo<CW, VMAX - 1>(V, N, n, j, i0, PT, ldt, s, C, ldc);
  }
}
}  // namespace

void syrkLowerAvx512(int N, int n, double alpha, const double* Phi, int ldp, double* C, int ldc, const double* tau,
                     double* c, const double* row_scale) noexcept {
  // The columns of C go in groups that share every load of Φᵀ: pairs while the columns are long (in chunks of
  // up to 8 vectors), 4 and 8 columns in the last blocks, so that a group has 8 to 16 independent accumulators.
  // Each element is the same fused chain as in syrkLowerAvx2 (the same bits).
  // Φᵀ and αΦᵀ on the stack, row r = row r of Φ (contiguous, padded with zeros to a multiple of 8: aligned,
  // unmasked loads), gathered 8 columns at a time.
  alignas(64) double PT[kSyrkMaxScratch + 8 * kMaxRows], SA[kSyrkMaxScratch + 8 * kMaxRows];
  const int ldt = (N + 7) & ~7;
  const __m256i idx = _mm256_mullo_epi32(_mm256_set1_epi32(ldp), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  const __m512d va = _mm512_set1_pd(alpha);
  for (int i = 0; i < N; i += 8) {
    const __mmask8 m = lanes8(i, 0, N);
    const double* base = Phi + static_cast<long>(i) * ldp;
    for (int r = 0; r < n; ++r) {
      __m512d p = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, idx, base + r, 8);
      if (row_scale) p = _mm512_mul_pd(p, _mm512_set1_pd(row_scale[r]));  // s_r Φ(r, i), as a scalar one
      _mm512_store_pd(PT + r * ldt + i, p);
      _mm512_store_pd(SA + r * ldt + i, _mm512_mul_pd(va, p));  // α Φ(r, i), rounded as the scalar product
    }
  }
  if (tau && n > 0) {  // c += α Φᵀτ from the rows of Φᵀ, 8 outputs at a time, in Eigen's order (kernels.hpp)
    const int ne = n & ~1;
    auto term = [&](int r, int i) {
      const double t = row_scale ? row_scale[r] * tau[r] : tau[r];  // s_r τ(r): the scaled row's torque
      return _mm512_mul_pd(_mm512_load_pd(PT + r * ldt + i), _mm512_set1_pd(t));
    };
    for (int i = 0; i < N; i += 8) {
      __m512d sum;
      if (ne >= 2) {
        __m512d even = term(0, i), odd = term(1, i);
        for (int r = 2; r < ne; r += 2) {
          even = _mm512_add_pd(even, term(r, i));
          odd = _mm512_add_pd(odd, term(r + 1, i));
        }
        sum = _mm512_add_pd(even, odd);
        if (ne < n) sum = _mm512_add_pd(sum, term(ne, i));
      } else {
        sum = term(0, i);
      }
      const __mmask8 m = lanes8(i, 0, N);
      _mm512_mask_storeu_pd(c + i, m, _mm512_add_pd(_mm512_maskz_loadu_pd(m, c + i), _mm512_mul_pd(va, sum)));
    }
  }
  for (int j = 0; j < N;) {
    const int i0 = j & ~7;
    const int nv = (N - i0 + 7) / 8;  // vectors from the diagonal block down
    const int cw = nv >= 4 ? 2 : nv >= 2 ? 4 : 8;
    const double* s = SA + j;
    if (cw == 2) {  // rows in chunks of up to 8 vectors: 16 accumulators
      for (int i = i0, left = nv; left > 0;) {
        const int V = left < 8 ? left : 8;
        groupUpTo<2, 8>(V, N, n, j, i, PT, ldt, s, C, ldc);
        i += 8 * V;
        left -= V;
      }
    } else if (cw == 4) {
      groupUpTo<4, 3>(nv, N, n, j, i0, PT, ldt, s, C, ldc);
    } else {
      group<8, 1>(N, n, j, i0, PT, ldt, s, C, ldc);
    }
    j += cw;
  }
}

// The unfused kernels: tails under a mask (their other lanes are loaded as zeros, and not stored). Element by
// element the operations of the generic loops in kernels.cpp.
namespace {
inline __mmask8 tail8(long k, long len) noexcept {
  return len - k >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << (len - k)) - 1u);
}
}  // namespace

void blendAvx512(long len, const double* s, const double* u, double g, double* out) noexcept {
  const __m512d vg = _mm512_set1_pd(g);
  for (long k = 0; k < len; k += 8) {
    const __mmask8 m = tail8(k, len);
    const __m512d sv = _mm512_maskz_loadu_pd(m, s + k);
    const __m512d d = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, u + k), sv);
    _mm512_mask_storeu_pd(out + k, m, _mm512_add_pd(sv, _mm512_mul_pd(vg, d)));
  }
}

void blendMeanAvx512(long len, const double* s, const double* a, const double* b, double g, double* out,
                     double* copy) noexcept {
  const __m512d vg = _mm512_set1_pd(g), half = _mm512_set1_pd(0.5);
  for (long k = 0; k < len; k += 8) {
    const __mmask8 m = tail8(k, len);
    const __m512d sv = _mm512_maskz_loadu_pd(m, s + k);
    const __m512d mean = _mm512_mul_pd(half, _mm512_add_pd(_mm512_maskz_loadu_pd(m, a + k),
                                                           _mm512_maskz_loadu_pd(m, b + k)));
    const __m512d v = _mm512_add_pd(sv, _mm512_mul_pd(vg, _mm512_sub_pd(mean, sv)));
    _mm512_mask_storeu_pd(out + k, m, v);
    _mm512_mask_storeu_pd(copy + k, m, v);
  }
}

void driveAndBlendAvx512(long len, double ad, double g, bool restate, double c, const double* p1,
                         const double* p2, const double* q2, const double* pg, const double* qg, const double* q1,
                         const double* x, double* xn, double* phi) noexcept {
  const __m512d vad = _mm512_set1_pd(ad), vnad = _mm512_set1_pd(-ad), vg = _mm512_set1_pd(g),
                vc = _mm512_set1_pd(c), half = _mm512_set1_pd(0.5);
  for (long k = 0; k < len; k += 8) {
    const __mmask8 m = tail8(k, len);
    const __m512d a1 = _mm512_maskz_loadu_pd(m, p1 + k);
    const __m512d t2 = _mm512_mul_pd(half, _mm512_add_pd(_mm512_maskz_loadu_pd(m, p2 + k),
                                                         _mm512_maskz_loadu_pd(m, q2 + k)));
    const __m512d tg = _mm512_mul_pd(half, _mm512_add_pd(_mm512_maskz_loadu_pd(m, pg + k),
                                                         _mm512_maskz_loadu_pd(m, qg + k)));
    const __m512d d = _mm512_add_pd(_mm512_sub_pd(_mm512_mul_pd(vnad, a1), t2), tg);
    const __m512d xv = _mm512_maskz_loadu_pd(m, x + k);
    __m512d v = _mm512_add_pd(xv, _mm512_mul_pd(vg, _mm512_sub_pd(d, xv)));
    if (restate) v = _mm512_add_pd(v, _mm512_mul_pd(vc, a1));
    _mm512_mask_storeu_pd(xn + k, m, v);
    _mm512_mask_storeu_pd(phi + k, m, _mm512_add_pd(_mm512_mul_pd(vad, _mm512_maskz_loadu_pd(m, q1 + k)), v));
  }
}

long countBeyondAvx512(long len, const double* x, double bound) noexcept {
  // Whether any entry fails, by the largest |x| as an integer (the check passes nearly always); only then the
  // count, by the generic loop. For a bound ≥ 0 (+Inf included) the bits of non-negative doubles order as their
  // values, and a NaN's lie above +Inf's, so |x| ≤ bound ⟺ bits(|x|) ≤ bits(bound), a NaN failing as in the
  // generic loop. Four running maxima, no mask moved to a general register per vector (twice as fast as that).
  if (!(bound >= 0.0)) return countBeyondGeneric(len, x, bound);
  const __m512i magnitude = _mm512_set1_epi64(0x7FFFFFFFFFFFFFFF);
  auto bits = [&](const __m512i v) { return _mm512_and_si512(v, magnitude); };
  // The masked form: the plain _mm512_max_epu64 passes GCC 12's own uninitialized value through (bug 105593).
  auto maxu = [](const __m512i a, const __m512i v) { return _mm512_mask_max_epu64(a, 0xFF, a, v); };
  __m512i m0 = _mm512_setzero_si512(), m1 = m0, m2 = m0, m3 = m0;
  long k = 0;
  for (; k + 32 <= len; k += 32) {
    m0 = maxu(m0, bits(_mm512_loadu_si512(x + k)));
    m1 = maxu(m1, bits(_mm512_loadu_si512(x + k + 8)));
    m2 = maxu(m2, bits(_mm512_loadu_si512(x + k + 16)));
    m3 = maxu(m3, bits(_mm512_loadu_si512(x + k + 24)));
  }
  for (; k < len; k += 8) m0 = maxu(m0, bits(_mm512_maskz_loadu_epi64(tail8(k, len), x + k)));
  const __m512i m = maxu(maxu(m0, m1), maxu(m2, m3));
  return _mm512_cmpgt_epu64_mask(m, _mm512_castpd_si512(_mm512_set1_pd(bound))) == 0 ? 0
                                                                                  : countBeyondGeneric(len, x, bound);
}

void gemvColMajorAvx512(int rows, int cols, const double* A, int lda, const double* x, double* y,
                        bool accumulate) noexcept {
  // Eight rows per vector (the last ones under a mask), the columns in order: each lane is the generic loop's
  // chain for its row.
  const int bc = gemvBlockCols(rows, cols);
  for (int j2 = 0; j2 < cols; j2 += bc) {
    const int jend = j2 + bc < cols ? j2 + bc : cols;
    const bool acc = accumulate || j2 > 0;
    for (int i = 0; i < rows; i += 8) {
      const __mmask8 m = tail8(i, rows);
      __m512d c = _mm512_setzero_pd();
      for (int j = j2; j < jend; ++j)
        c = _mm512_add_pd(
            c, _mm512_mul_pd(_mm512_maskz_loadu_pd(m, A + static_cast<long>(j) * lda + i), _mm512_set1_pd(x[j])));
      _mm512_mask_storeu_pd(y + i, m, acc ? _mm512_add_pd(_mm512_maskz_loadu_pd(m, y + i), c) : c);
    }
  }
}

}  // namespace rclrc::kernels
