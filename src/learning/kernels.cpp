#include "kernels.hpp"

#include <cmath>

namespace rclrc::kernels {

void compensatedShiftGeneric(int m, double* s, double* e, double* se, double* slot, double* block,
                             bool remove) noexcept {
  auto add = [](double& sk, double& ek, double x) {  // Knuth's branch-free TwoSum: the exact rounding error
    const double t = sk + x;
    const double bp = t - sk;
    ek += (sk - (t - bp)) + (x - bp);
    sk = t;
  };
  for (int k = 0; k < m; ++k) {
    if (remove) add(s[k], e[k], -slot[k]);
    add(s[k], e[k], block[k]);
    slot[k] = block[k];
    block[k] = 0.0;
    se[k] = s[k] + e[k];
  }
}

void blendGeneric(long len, const double* __restrict s, const double* __restrict u, double g,
                  double* __restrict out) noexcept {
  for (long k = 0; k < len; ++k) out[k] = s[k] + g * (u[k] - s[k]);
}

void blendFrictionDiagonals(int n, const double* __restrict s, const double* __restrict u, double g,
                            double* __restrict out) noexcept {
  for (long b = 0; b < 3; ++b)
    for (long j = 0; j < n; ++j) {
      const long k = (b * n + j) * n + j;
      out[k] = s[k] + g * (u[k] - s[k]);
    }
}

void blendMeanFrictionDiagonals(int n, const double* __restrict s, const double* __restrict a,
                                const double* __restrict b, double g, double* __restrict out,
                                double* __restrict copy) noexcept {
  for (long c = 0; c < 3; ++c)
    for (long j = 0; j < n; ++j) {
      const long k = (c * n + j) * n + j;
      const double v = s[k] + g * (0.5 * (a[k] + b[k]) - s[k]);
      out[k] = v;
      copy[k] = v;
    }
}

void blendMeanGeneric(long len, const double* __restrict s, const double* __restrict a, const double* __restrict b,
                      double g, double* __restrict out, double* __restrict copy) noexcept {
  for (long k = 0; k < len; ++k) {
    const double v = s[k] + g * (0.5 * (a[k] + b[k]) - s[k]);
    out[k] = v;
    copy[k] = v;
  }
}

// Restrict pointers, so that GCC vectorizes it (as a member's loop it did not).
void driveAndBlendGeneric(long len, double ad, double g, bool restate, double c, const double* __restrict p1,
                          const double* __restrict p2, const double* __restrict q2, const double* __restrict pg,
                          const double* __restrict qg, const double* __restrict q1, const double* __restrict x,
                          double* __restrict xn, double* __restrict phi) noexcept {
  for (long k = 0; k < len; ++k) {
    const double d = (-ad * p1[k] - 0.5 * (p2[k] + q2[k])) + 0.5 * (pg[k] + qg[k]);
    double v = x[k] + g * (d - x[k]);
    if (restate) v += c * p1[k];  // loop-invariant: GCC unswitches it
    xn[k] = v;
    phi[k] = ad * q1[k] + v;
  }
}

long countBeyondGeneric(long len, const double* x, double bound) noexcept {
  long bad = 0;
  for (long k = 0; k < len; ++k) bad += !(std::fabs(x[k]) <= bound);
  return bad;
}

void gemvColMajorGeneric(int rows, int cols, const double* A, int lda, const double* x, double* y,
                         bool accumulate) noexcept {
  const int bc = gemvBlockCols(rows, cols);
  for (int j2 = 0; j2 < cols; j2 += bc) {
    const int jend = j2 + bc < cols ? j2 + bc : cols;
    for (int i = 0; i < rows; ++i) {
      double c = 0.0;
      for (int j = j2; j < jend; ++j) c += A[static_cast<long>(j) * lda + i] * x[j];
      y[i] = accumulate || j2 > 0 ? y[i] + c : c;
    }
  }
}

#if !defined(RCLRC_AVX2_KERNELS)
// Never called: avx2() is false.
void syrkLowerAvx2(int, int, double, const double*, int, double*, int) noexcept {}
void cholSolveAvx2(int, const double*, int, const double*, double*) noexcept {}
void lowerInverseColumnsAvx2(int, const double*, int, const double*, int, int, double*, int) noexcept {}
void lowerInverseSolveAvx2(int, const double*, int, double*) noexcept {}
void cholPanelUpdateAvx2(int, int, int, double*, int) noexcept {}
void cholPanelSolveAvx2(int, int, int, double*, int) noexcept {}
void compensatedShiftAvx2(int, double*, double*, double*, double*, double*, bool) noexcept {}
void blendAvx2(long, const double*, const double*, double, double*) noexcept {}
long countBeyondAvx2(long, const double*, double) noexcept { return 0; }
void gemvColMajorAvx2(int, int, const double*, int, const double*, double*, bool) noexcept {}
void blendMeanAvx2(long, const double*, const double*, const double*, double, double*, double*) noexcept {}
void driveAndBlendAvx2(long, double, double, bool, double, const double*, const double*, const double*,
                       const double*, const double*, const double*, const double*, double*, double*) noexcept {}
void symvLowerAvx2(int, const double*, int, const double*, double*) noexcept {}
#endif
#if !defined(RCLRC_AVX512_KERNELS)
// Never called: avx512() is false.
void syrkLowerAvx512(int, int, double, const double*, int, double*, int, const double*, double*) noexcept {}
void blendAvx512(long, const double*, const double*, double, double*) noexcept {}
long countBeyondAvx512(long, const double*, double) noexcept { return 0; }
void gemvColMajorAvx512(int, int, const double*, int, const double*, double*, bool) noexcept {}
void blendMeanAvx512(long, const double*, const double*, const double*, double, double*, double*) noexcept {}
void driveAndBlendAvx512(long, double, double, bool, double, const double*, const double*, const double*,
                         const double*, const double*, const double*, const double*, double*, double*) noexcept {}
#endif

}  // namespace rclrc::kernels
