// AVX2 + FMA kernels (kernels.hpp). Compiled with -mavx2 -mfma (CMakeLists.txt): no Eigen here, see the header.
#include <immintrin.h>

#include <cmath>

#include "kernels.hpp"

namespace rclrc::kernels {

namespace {
// Lanes i + k with lo <= i + k < hi.
__m256i lanes(int i, int lo, int hi) noexcept {
  auto on = [&](int k) { return (i + k >= lo && i + k < hi) ? -1LL : 0LL; };
  return _mm256_setr_epi64x(on(0), on(1), on(2), on(3));
}
}  // namespace

void syrkLowerAvx2(int N, int n, double alpha, const double* Phi, int ldp, double* C, int ldc) noexcept {
  // Φᵀ (N × n, column-major): column r is row r of Φ, contiguous, so each column of C is updated by n
  // contiguous fused axpys, 4 rows per instruction, four independent accumulators for the FMA latency. The
  // first rows of a column (from the diagonal to a multiple of 4) and the last ones go through masked lanes,
  // so every element gets the same fused chain over r = 0…n−1 and nothing above the diagonal is touched.
  alignas(32) double PT[kSyrkMaxScratch];
  for (int r = 0; r < n; ++r)
    for (int i = 0; i < N; ++i) PT[r * N + i] = Phi[i * ldp + r];
  __m256d bs[kMaxRows];  // α Φ(r, j) of the current column, broadcast
  auto masked = [&](double* c, int i, __m256i m) {
    __m256d a = _mm256_maskload_pd(c + i, m);
    for (int r = 0; r < n; ++r) a = _mm256_fmadd_pd(bs[r], _mm256_maskload_pd(PT + r * N + i, m), a);
    _mm256_maskstore_pd(c + i, m, a);
  };
  for (int j = 0; j < N; ++j) {
    double* c = C + static_cast<long>(j) * ldc;
    const double* s = Phi + static_cast<long>(j) * ldp;  // Φ(:, j)
    for (int r = 0; r < n; ++r) bs[r] = _mm256_set1_pd(alpha * s[r]);
    int i = j & ~3;
    if (i != j || i + 4 > N) {  // the head block: rows j … i + 3 (and < N)
      masked(c, i, lanes(i, j, N));
      i += 4;
    }
    for (; i + 16 <= N; i += 16) {
      __m256d a0 = _mm256_loadu_pd(c + i), a1 = _mm256_loadu_pd(c + i + 4), a2 = _mm256_loadu_pd(c + i + 8),
              a3 = _mm256_loadu_pd(c + i + 12);
      for (int r = 0; r < n; ++r) {
        const __m256d b = bs[r];
        const double* p = PT + r * N + i;
        a0 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p), a0);
        a1 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p + 4), a1);
        a2 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p + 8), a2);
        a3 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p + 12), a3);
      }
      _mm256_storeu_pd(c + i, a0);
      _mm256_storeu_pd(c + i + 4, a1);
      _mm256_storeu_pd(c + i + 8, a2);
      _mm256_storeu_pd(c + i + 12, a3);
    }
    for (; i + 4 <= N; i += 4) {
      __m256d a = _mm256_loadu_pd(c + i);
      for (int r = 0; r < n; ++r) a = _mm256_fmadd_pd(bs[r], _mm256_loadu_pd(PT + r * N + i), a);
      _mm256_storeu_pd(c + i, a);
    }
    if (i < N) masked(c, i, lanes(i, j, N));  // the last rows
  }
}

void cholSolveAvx2(int N, const double* L, int ldl, double* b) noexcept {
  // Forward, L y = b: y_j = b_j / L_jj, then b_i −= y_j L_ij for i > j (contiguous in column j).
  for (int j = 0; j < N; ++j) {
    const double* l = L + static_cast<long>(j) * ldl;
    const double y = b[j] / l[j];
    b[j] = y;
    const __m256d vy = _mm256_set1_pd(-y);
    int i = j + 1;
    for (; i + 4 <= N; i += 4)
      _mm256_storeu_pd(b + i, _mm256_fmadd_pd(vy, _mm256_loadu_pd(l + i), _mm256_loadu_pd(b + i)));
    for (; i < N; ++i) b[i] = std::fma(-y, l[i], b[i]);
  }
  // Backward, Lᵀ x = y: x_j = (y_j − Σ_{i>j} L_ij x_i) / L_jj, for j = N−1 … 0.
  for (int j = N - 1; j >= 0; --j) {
    const double* l = L + static_cast<long>(j) * ldl;
    __m256d acc = _mm256_setzero_pd();
    int i = j + 1;
    for (; i + 4 <= N; i += 4) acc = _mm256_fmadd_pd(_mm256_loadu_pd(l + i), _mm256_loadu_pd(b + i), acc);
    alignas(32) double part[4];
    _mm256_store_pd(part, acc);
    double dot = (part[0] + part[1]) + (part[2] + part[3]);
    for (; i < N; ++i) dot = std::fma(l[i], b[i], dot);
    b[j] = (b[j] - dot) / l[j];
  }
}

}  // namespace rclrc::kernels
