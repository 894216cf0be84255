#pragma once
// Spatial algebra in AVX2 + FMA registers, for the Eigen-free kernels compiled with -mavx2 -mfma (the plant's
// articulated-body pass, dynamics/aba_avx2.cpp; the control step's regressor products,
// regressors/products_avx2.cpp). Include only from such translation units, or from one compiled with -mavx2 alone that
// calls none of the fused helpers (the momentum sweep, regressors/sweep_avx2.cpp, which must round as Eigen does).
// Internal header (not installed).
// A 3-vector sits in lanes 0–2 of a 4-double register, lane 3 kept 0; a spatial 6-vector is two of them
// ([angular; linear] or [moment; force]), stored as 8 doubles. A joint transform X = [E 0; −E r× E] (Transform's
// E column-major, then r: 12 doubles) is used through four padded 3 × 3 blocks of 12 doubles each:
//   X m = Σ_j Ec_j m_j ⊕ (Σ_j EX_j m_j + Σ_j Ec_j m_{3+j}),  Ec_j column j of E, EX_j = column j of −E r×;
//   Xᵀ f = (Σ_m Er_m f_m + Σ_m RE_m f_{3+m}) ⊕ Σ_m Er_m f_{3+m},  Er_m = row m of E, RE_m = r × Er_m;
// every sum a chain of fused multiply-adds over broadcast scalars.
#include <immintrin.h>

namespace rclrc::avx2 {
namespace {

using V = __m256d;

/// Index of entry j (0…5) of a stored 6-vector (two padded 3-vectors).
constexpr int idx(int j) { return j < 3 ? j : j + 1; }

/// The mask of lanes 0 … k − 1.
inline __m256i firstLanes(int k) { return _mm256_cmpgt_epi64(_mm256_set1_epi64x(k), _mm256_setr_epi64x(0, 1, 2, 3)); }
inline V load3(const double* p) { return _mm256_maskload_pd(p, firstLanes(3)); }
inline V bc(const double* p) { return _mm256_broadcast_sd(p); }
inline V bc(double x) { return _mm256_set1_pd(x); }
inline V yzx(V a) { return _mm256_permute4x64_pd(a, 0xC9); }  // (a1, a2, a0, a3)
/// a × b = yzx(a ∘ yzx(b) − yzx(a) ∘ b); lane 3 stays 0.
inline V cross(V a, V b) { return yzx(_mm256_fmsub_pd(a, yzx(b), _mm256_mul_pd(yzx(a), b))); }
inline double hsum(V x) {
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd(x, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

template <int j>
inline V lane(V x) { return _mm256_permute4x64_pd(x, j * 0x55); }  // lane j in every lane

/// The blocks Ec, EX, Er, RE (12 doubles each, 32-byte aligned) of the transform X (12 doubles, Transform's).
inline void transformBlocks(const double* X, double* Ec, double* EX, double* Er, double* RE) {
  const V Ec0 = load3(X), Ec1 = load3(X + 3), Ec2 = load3(X + 6), r = load3(X + 9);
  const V r0 = bc(X + 9), r1 = bc(X + 10), r2 = bc(X + 11);
  _mm256_store_pd(Ec, Ec0);
  _mm256_store_pd(Ec + 4, Ec1);
  _mm256_store_pd(Ec + 8, Ec2);
  _mm256_store_pd(EX, _mm256_fmsub_pd(Ec2, r1, _mm256_mul_pd(Ec1, r2)));
  _mm256_store_pd(EX + 4, _mm256_fmsub_pd(Ec0, r2, _mm256_mul_pd(Ec2, r0)));
  _mm256_store_pd(EX + 8, _mm256_fmsub_pd(Ec1, r0, _mm256_mul_pd(Ec0, r1)));
  for (int m = 0; m < 3; ++m) {
    const V e = _mm256_set_pd(0.0, X[m + 6], X[m + 3], X[m]);
    _mm256_store_pd(Er + 4 * m, e);
    _mm256_store_pd(RE + 4 * m, cross(r, e));
  }
}

/// (oa, ol) = X m + (ca, cl) for a 6-vector m in registers.
inline void applyX(const double* Ec, const double* EX, V ma, V ml, V ca, V cl, V& oa, V& ol) {
  const V Ec0 = _mm256_load_pd(Ec), Ec1 = _mm256_load_pd(Ec + 4), Ec2 = _mm256_load_pd(Ec + 8);
  const V m0 = lane<0>(ma), m1 = lane<1>(ma), m2 = lane<2>(ma);
  const V m3 = lane<0>(ml), m4 = lane<1>(ml), m5 = lane<2>(ml);
  oa = _mm256_fmadd_pd(Ec2, m2, _mm256_fmadd_pd(Ec1, m1, _mm256_fmadd_pd(Ec0, m0, ca)));
  const V l1 = _mm256_fmadd_pd(_mm256_load_pd(EX + 8), m2,
                               _mm256_fmadd_pd(_mm256_load_pd(EX + 4), m1, _mm256_fmadd_pd(_mm256_load_pd(EX), m0, cl)));
  const V l2 = _mm256_fmadd_pd(Ec2, m5, _mm256_fmadd_pd(Ec1, m4, _mm256_mul_pd(Ec0, m3)));
  ol = _mm256_add_pd(l1, l2);
}

/// (na, nl) = Xᵀ f + (na, nl) for a stored 6-vector f: two chains of three per half.
inline void addXT(const double* Er, const double* RE, const double* f, V& na, V& nl) {
  const V Er0 = _mm256_load_pd(Er), Er1 = _mm256_load_pd(Er + 4), Er2 = _mm256_load_pd(Er + 8);
  const V f3 = bc(f + 4), f4 = bc(f + 5), f5 = bc(f + 6);
  const V n1 = _mm256_fmadd_pd(Er2, bc(f + 2), _mm256_fmadd_pd(Er1, bc(f + 1), _mm256_fmadd_pd(Er0, bc(f), na)));
  const V n2 = _mm256_fmadd_pd(_mm256_load_pd(RE + 8), f5,
                               _mm256_fmadd_pd(_mm256_load_pd(RE + 4), f4, _mm256_mul_pd(_mm256_load_pd(RE), f3)));
  na = _mm256_add_pd(n1, n2);
  nl = _mm256_fmadd_pd(Er2, f5, _mm256_fmadd_pd(Er1, f4, _mm256_fmadd_pd(Er0, f3, nl)));
}

}  // namespace
}  // namespace rclrc::avx2
