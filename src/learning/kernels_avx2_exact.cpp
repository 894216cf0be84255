// AVX2 variants of the unfused kernels (kernels.hpp): the learning filters' element-wise passes, the step's
// bound check and the column-major mat-vec, 4 doubles per vector, for CPUs with AVX2 but not AVX-512F. Compiled
// with -mavx2 and -ffp-contract=off, without -mfma (CMakeLists.txt), so that no multiply and add is fused: element
// by element the operations of the generic loops in kernels.cpp, hence their bits. Tails are those loops.
#include <immintrin.h>

#include "kernels.hpp"

namespace rclrc::kernels {

void blendAvx2(long len, const double* s, const double* u, double g, double* out) noexcept {
  const __m256d vg = _mm256_set1_pd(g);
  long k = 0;
  for (; k + 4 <= len; k += 4) {
    const __m256d sv = _mm256_loadu_pd(s + k);
    const __m256d d = _mm256_sub_pd(_mm256_loadu_pd(u + k), sv);
    _mm256_storeu_pd(out + k, _mm256_add_pd(sv, _mm256_mul_pd(vg, d)));
  }
  if (k < len) blendGeneric(len - k, s + k, u + k, g, out + k);
}

void blendMeanAvx2(long len, const double* s, const double* a, const double* b, double g, double* out,
                   double* copy) noexcept {
  const __m256d vg = _mm256_set1_pd(g), half = _mm256_set1_pd(0.5);
  long k = 0;
  for (; k + 4 <= len; k += 4) {
    const __m256d sv = _mm256_loadu_pd(s + k);
    const __m256d mean = _mm256_mul_pd(half, _mm256_add_pd(_mm256_loadu_pd(a + k), _mm256_loadu_pd(b + k)));
    const __m256d v = _mm256_add_pd(sv, _mm256_mul_pd(vg, _mm256_sub_pd(mean, sv)));
    _mm256_storeu_pd(out + k, v);
    _mm256_storeu_pd(copy + k, v);
  }
  if (k < len) blendMeanGeneric(len - k, s + k, a + k, b + k, g, out + k, copy + k);
}

void driveAndBlendAvx2(long len, double ad, double g, bool restate, double c, const double* p1, const double* p2,
                       const double* q2, const double* pg, const double* qg, const double* q1, const double* x,
                       double* xn, double* phi) noexcept {
  const __m256d vad = _mm256_set1_pd(ad), vnad = _mm256_set1_pd(-ad), vg = _mm256_set1_pd(g),
                vc = _mm256_set1_pd(c), half = _mm256_set1_pd(0.5);
  long k = 0;
  for (; k + 4 <= len; k += 4) {
    const __m256d a1 = _mm256_loadu_pd(p1 + k);
    const __m256d t2 = _mm256_mul_pd(half, _mm256_add_pd(_mm256_loadu_pd(p2 + k), _mm256_loadu_pd(q2 + k)));
    const __m256d tg = _mm256_mul_pd(half, _mm256_add_pd(_mm256_loadu_pd(pg + k), _mm256_loadu_pd(qg + k)));
    const __m256d d = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(vnad, a1), t2), tg);
    const __m256d xv = _mm256_loadu_pd(x + k);
    __m256d v = _mm256_add_pd(xv, _mm256_mul_pd(vg, _mm256_sub_pd(d, xv)));
    if (restate) v = _mm256_add_pd(v, _mm256_mul_pd(vc, a1));
    _mm256_storeu_pd(xn + k, v);
    _mm256_storeu_pd(phi + k, _mm256_add_pd(_mm256_mul_pd(vad, _mm256_loadu_pd(q1 + k)), v));
  }
  if (k < len)
    driveAndBlendGeneric(len - k, ad, g, restate, c, p1 + k, p2 + k, q2 + k, pg + k, qg + k, q1 + k, x + k, xn + k,
                         phi + k);
}

long countBeyondAvx2(long len, const double* x, double bound) noexcept {
  // Whether any lane fails, in one mask (the check passes nearly always); only then the count, by the generic loop.
  const __m256d vb = _mm256_set1_pd(bound), sign = _mm256_set1_pd(-0.0);
  __m256d ok = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  long k = 0;
  for (; k + 4 <= len; k += 4)  // ordered ≤: a NaN compares false, as in the generic loop
    ok = _mm256_and_pd(ok, _mm256_cmp_pd(_mm256_andnot_pd(sign, _mm256_loadu_pd(x + k)), vb, _CMP_LE_OQ));
  const bool fail = _mm256_movemask_pd(ok) != 0xF || (k < len && countBeyondGeneric(len - k, x + k, bound) != 0);
  return fail ? countBeyondGeneric(len, x, bound) : 0;
}

void gemvColMajorAvx2(int rows, int cols, const double* A, int lda, const double* x, double* y,
                      bool accumulate) noexcept {
  // Four rows per vector, the columns in order: each lane is the generic loop's chain for its row.
  const int bc = gemvBlockCols(rows, cols);
  for (int j2 = 0; j2 < cols; j2 += bc) {
    const int jend = j2 + bc < cols ? j2 + bc : cols;
    const bool acc = accumulate || j2 > 0;
    int i = 0;
    for (; i + 4 <= rows; i += 4) {
      __m256d c = _mm256_setzero_pd();
      for (int j = j2; j < jend; ++j)
        c = _mm256_add_pd(c, _mm256_mul_pd(_mm256_loadu_pd(A + static_cast<long>(j) * lda + i), _mm256_set1_pd(x[j])));
      _mm256_storeu_pd(y + i, acc ? _mm256_add_pd(_mm256_loadu_pd(y + i), c) : c);
    }
    if (i < rows)  // the last rows by the generic loop (one block of these columns: jend − j2 ≤ its blocking)
      gemvColMajorGeneric(rows - i, jend - j2, A + static_cast<long>(j2) * lda + i, lda, x + j2, y + i, acc);
  }
}

}  // namespace rclrc::kernels
