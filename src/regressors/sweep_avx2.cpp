// The momentum family's forward sweep (regressors.cpp, momentumSweep: v_i = X_i v_{i−1} + q̇_i s_i and
// a^g_i = X_i a^g_{i−1}) in AVX2 registers, unfused: compiled with -mavx2 -ffp-contract=off and no -mfma, each
// lane takes the multiplies and adds of Transform::apply's Eigen expressions in the portable build, in their
// order, so the bits are the same (tests/test_regressors.cpp, Regressors.SweepAvx2IsTheEigenSweepBitForBit).
// Eigen-free, as products_avx2.cpp; chosen by cpu::avx2().
#include "../spatial/avx2_spatial.hpp"
#include "products_kernel.hpp"

namespace rclrc::sl {
namespace {
using avx2::V;
using avx2::lane;
using avx2::load3;
using avx2::yzx;
inline void store3(double* p, V x) { _mm256_maskstore_pd(p, avx2::firstLanes(3), x); }

// r × w as Eigen writes it: (r1 w2 − r2 w1, r2 w0 − r0 w2, r0 w1 − r1 w0), each a product, a product, a difference
// (avx2::cross fuses them).
inline V crossUnfused(V r, V w) { return yzx(_mm256_sub_pd(_mm256_mul_pd(r, yzx(w)), _mm256_mul_pd(yzx(r), w))); }

// E w for E column-major at e (a Transform's), as Eigen's fixed 3 × 3 product rounds it in the SSE2 build: rows 0
// and 1 (one packet) ((E_0 w_0 + E_1 w_1) + E_2 w_2), row 2 (a scalar reduction) E_0 w_0 + (E_1 w_1 + E_2 w_2).
inline V rotate(const double* e, V w) {
  const V p0 = _mm256_mul_pd(load3(e), lane<0>(w)), p1 = _mm256_mul_pd(load3(e + 3), lane<1>(w)),
          p2 = _mm256_mul_pd(load3(e + 6), lane<2>(w));
  const V packet = _mm256_add_pd(_mm256_add_pd(p0, p1), p2), scalar = _mm256_add_pd(p0, _mm256_add_pd(p1, p2));
  return _mm256_blend_pd(packet, scalar, 0x4);
}

// (oa, ol) = X (ma, ml): Transform::apply, E w ⊕ E(l − r × w).
inline void apply(const double* X, V ma, V ml, V& oa, V& ol) {
  oa = rotate(X, ma);
  ol = rotate(X, _mm256_sub_pd(ml, crossUnfused(load3(X + 9), ma)));
}
}  // namespace

void momentumSweepAvx2(int n, const double* X, const double* S, const double* qd, const double* ag0, double* v,
                       double* ag) noexcept {
  V va = _mm256_setzero_pd(), vl = _mm256_setzero_pd();  // v_{i−1} (v_{−1} = 0: Vec6::Zero() + q̇_0 s_0)
  V ga = ag ? load3(ag0) : va, gl = ag ? load3(ag0 + 3) : va;
  for (int i = 0; i < n; ++i) {
    const double* Xi = X + 12 * i;
    V oa = va, ol = vl;
    if (i > 0) apply(Xi, va, vl, oa, ol);
    const V q = _mm256_set1_pd(qd[i]);
    va = _mm256_add_pd(oa, _mm256_mul_pd(q, load3(S + 6 * i)));
    vl = _mm256_add_pd(ol, _mm256_mul_pd(q, load3(S + 6 * i + 3)));
    store3(v + 6 * i, va);
    store3(v + 6 * i + 3, vl);
    if (ag) {
      apply(Xi, ga, gl, ga, gl);
      store3(ag + 6 * i, ga);
      store3(ag + 6 * i + 3, gl);
    }
  }
}

}  // namespace rclrc::sl
