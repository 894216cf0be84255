// AVX-512F kernel (kernels.hpp): the excitation memory's rank update, 8 doubles per vector. Compiled with
// -mavx512f -mfma (CMakeLists.txt), chosen at load time where the CPU has AVX-512F; no Eigen here, as in
// kernels_avx2.cpp. Each element is the same fused chain as in syrkLowerAvx2, so the two give the same bits.
#include <immintrin.h>

#include "kernels.hpp"

namespace rclrc::kernels {

namespace {
// Lanes i + k with lo <= i + k < hi.
__mmask8 lanes8(int i, int lo, int hi) noexcept {
  unsigned m = 0;
  for (int k = 0; k < 8; ++k)
    if (i + k >= lo && i + k < hi) m |= 1u << k;
  return static_cast<__mmask8>(m);
}
}  // namespace

void syrkLowerAvx512(int N, int n, double alpha, const double* Phi, int ldp, double* C, int ldc) noexcept {
  // As syrkLowerAvx2: Φᵀ on the stack (column r = row r of Φ, contiguous), columns of C in pairs sharing every
  // load of Φᵀ, 32 rows × 2 columns = 8 accumulators; the pair's first vector (across the diagonal) and the last
  // rows go through write masks, which AVX-512 makes as cheap as plain loads and stores.
  alignas(64) double PT[kSyrkMaxScratch];
  for (int r = 0; r < n; ++r)
    for (int i = 0; i < N; ++i) PT[r * N + i] = Phi[i * ldp + r];
  double s0[kMaxRows], s1[kMaxRows];  // α Φ(r, j), α Φ(r, j + 1)
  auto masked2 = [&](double* c0, double* c1, int i, __mmask8 m0, __mmask8 m1) {
    __m512d a = _mm512_maskz_loadu_pd(m0, c0 + i), b = _mm512_maskz_loadu_pd(m1, c1 + i);
    for (int r = 0; r < n; ++r) {
      const __m512d p = _mm512_maskz_loadu_pd(m0, PT + r * N + i);  // m1 ⊆ m0
      a = _mm512_fmadd_pd(_mm512_set1_pd(s0[r]), p, a);
      b = _mm512_fmadd_pd(_mm512_set1_pd(s1[r]), p, b);
    }
    _mm512_mask_storeu_pd(c0 + i, m0, a);
    _mm512_mask_storeu_pd(c1 + i, m1, b);
  };
  int j = 0;
  for (; j + 1 < N; j += 2) {
    double* c0 = C + static_cast<long>(j) * ldc;
    double* c1 = c0 + ldc;
    for (int r = 0; r < n; ++r) {
      s0[r] = alpha * Phi[static_cast<long>(j) * ldp + r];
      s1[r] = alpha * Phi[static_cast<long>(j + 1) * ldp + r];
    }
    int i = j & ~7;
    masked2(c0, c1, i, lanes8(i, j, N), lanes8(i, j + 1, N));  // the head vector, across the diagonal
    i += 8;
    for (; i + 32 <= N; i += 32) {
      __m512d a0 = _mm512_loadu_pd(c0 + i), a1 = _mm512_loadu_pd(c0 + i + 8), a2 = _mm512_loadu_pd(c0 + i + 16),
              a3 = _mm512_loadu_pd(c0 + i + 24);
      __m512d b0 = _mm512_loadu_pd(c1 + i), b1 = _mm512_loadu_pd(c1 + i + 8), b2 = _mm512_loadu_pd(c1 + i + 16),
              b3 = _mm512_loadu_pd(c1 + i + 24);
      for (int r = 0; r < n; ++r) {
        const double* p = PT + r * N + i;
        const __m512d x0 = _mm512_set1_pd(s0[r]), x1 = _mm512_set1_pd(s1[r]);
        const __m512d p0 = _mm512_loadu_pd(p), p1 = _mm512_loadu_pd(p + 8), p2 = _mm512_loadu_pd(p + 16),
                      p3 = _mm512_loadu_pd(p + 24);
        a0 = _mm512_fmadd_pd(x0, p0, a0);
        a1 = _mm512_fmadd_pd(x0, p1, a1);
        a2 = _mm512_fmadd_pd(x0, p2, a2);
        a3 = _mm512_fmadd_pd(x0, p3, a3);
        b0 = _mm512_fmadd_pd(x1, p0, b0);
        b1 = _mm512_fmadd_pd(x1, p1, b1);
        b2 = _mm512_fmadd_pd(x1, p2, b2);
        b3 = _mm512_fmadd_pd(x1, p3, b3);
      }
      _mm512_storeu_pd(c0 + i, a0);
      _mm512_storeu_pd(c0 + i + 8, a1);
      _mm512_storeu_pd(c0 + i + 16, a2);
      _mm512_storeu_pd(c0 + i + 24, a3);
      _mm512_storeu_pd(c1 + i, b0);
      _mm512_storeu_pd(c1 + i + 8, b1);
      _mm512_storeu_pd(c1 + i + 16, b2);
      _mm512_storeu_pd(c1 + i + 24, b3);
    }
    for (; i + 8 <= N; i += 8) {
      __m512d a = _mm512_loadu_pd(c0 + i), b = _mm512_loadu_pd(c1 + i);
      for (int r = 0; r < n; ++r) {
        const __m512d p = _mm512_loadu_pd(PT + r * N + i);
        a = _mm512_fmadd_pd(_mm512_set1_pd(s0[r]), p, a);
        b = _mm512_fmadd_pd(_mm512_set1_pd(s1[r]), p, b);
      }
      _mm512_storeu_pd(c0 + i, a);
      _mm512_storeu_pd(c1 + i, b);
    }
    if (i < N) {  // the last rows
      const __mmask8 m = lanes8(i, i, N);
      masked2(c0, c1, i, m, m);
    }
  }
  if (j < N) {  // the last column of an odd N: from its diagonal on
    double* c0 = C + static_cast<long>(j) * ldc;
    for (int r = 0; r < n; ++r) s0[r] = alpha * Phi[static_cast<long>(j) * ldp + r];
    for (int i = j & ~7; i < N; i += 8) {
      const __mmask8 m = lanes8(i, j, N);
      __m512d a = _mm512_maskz_loadu_pd(m, c0 + i);
      for (int r = 0; r < n; ++r)
        a = _mm512_fmadd_pd(_mm512_set1_pd(s0[r]), _mm512_maskz_loadu_pd(m, PT + r * N + i), a);
      _mm512_mask_storeu_pd(c0 + i, m, a);
    }
  }
}

}  // namespace rclrc::kernels
