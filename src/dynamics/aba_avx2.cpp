// The articulated-body algorithm with AVX2 + FMA (aba_kernel.hpp). Compiled with -mavx2 -mfma; no Eigen.
// Vectors and transforms as in spatial/avx2_spatial.hpp; a 6 × 6 matrix is 6 stored 6-vector columns (48
// doubles). The passes are those of forwardDynamicsAbaGeneric (dynamics.cpp), with
//   Xᵀ A X = Xᵀ Y with Y = A X = [A_L E − (A_R E) r×, A_R E] (A_L, A_R its first and last 3 columns),
// every sum a chain of fused multiply-adds over broadcast scalars; pass 2 hands the parent the same terms with
// the rank-1 part subtracted after the congruence (below).
#include <immintrin.h>

#include "../spatial/avx2_spatial.hpp"
#include "aba_kernel.hpp"

// glibc's vector math library (libmvec, part of libc6): sin, cos and tanh of four doubles, AVX2 variants.
extern "C" __m256d _ZGVdN4v_sin(__m256d);
extern "C" __m256d _ZGVdN4v_cos(__m256d);
extern "C" __m256d _ZGVdN4v_tanh(__m256d);

namespace rclrc::aba {
namespace {

using namespace avx2;

// Offsets in a body's scratch (doubles; every block 32-byte aligned).
constexpr int kIA = 0, kPA = 48, kC = 56, kU = 64, kEc = 72, kEX = 84, kEr = 96, kRE = 108, kScalars = 120;
static_assert(kScalars + 2 <= kScratchPerBody && kScratchPerBody % 4 == 0);

/// (oa, ol) = X m + (ca, cl) for body scratch B and a 6-vector m in registers.
inline void applyXreg(const double* B, V ma, V ml, V ca, V cl, V& oa, V& ol) {
  applyX(B + kEc, B + kEX, ma, ml, ca, cl, oa, ol);
}
/// (na, nl) = Xᵀ f + (na, nl) for body scratch B and a stored 6-vector f.
inline void addXT(const double* B, const double* f, V& na, V& nl) { avx2::addXT(B + kEr, B + kRE, f, na, nl); }

}  // namespace

void forwardDynamicsAvx2(const Inputs& in, double* scratch, double* qdd) noexcept {
  const int n = in.n;
  // Pass 1 (base to tip): the joint transforms' vectors, v_i, c_i = v_i × s_i q̇_i, I_i and v_i ×* I_i v_i.
  V va_prev = _mm256_setzero_pd(), vl_prev = _mm256_setzero_pd();
  for (int i = 0; i < n; ++i) {
    double* B = scratch + kScratchPerBody * i;
    transformBlocks(in.X + 12 * i, B + kEc, B + kEX, B + kEr, B + kRE);
    const V q = bc(in.qd + i);
    const V vJa = _mm256_mul_pd(q, load3(in.S + 6 * i)), vJl = _mm256_mul_pd(q, load3(in.S + 6 * i + 3));
    V va = vJa, vl = vJl;
    if (i > 0) applyXreg(B, va_prev, vl_prev, vJa, vJl, va, vl);
    va_prev = va;
    vl_prev = vl;
    _mm256_store_pd(B + kC, cross(va, vJa));
    _mm256_store_pd(B + kC + 4, _mm256_add_pd(cross(va, vJl), cross(vl, vJa)));
    // The rigid-body inertia [J h×; −h× m1] by columns (inertia.hpp's spatialInertia), and I v.
    const double* w = in.W + 10 * i;
    const double m = w[0], hx = w[1], hy = w[2], hz = w[3];
    const V cols[12] = {_mm256_set_pd(0, w[8], w[7], w[4]), _mm256_set_pd(0, hy, -hz, 0),
                        _mm256_set_pd(0, w[9], w[5], w[7]), _mm256_set_pd(0, -hx, 0, hz),
                        _mm256_set_pd(0, w[6], w[9], w[8]), _mm256_set_pd(0, 0, hx, -hy),
                        _mm256_set_pd(0, -hy, hz, 0),       _mm256_set_pd(0, 0, 0, m),
                        _mm256_set_pd(0, hx, 0, -hz),       _mm256_set_pd(0, 0, m, 0),
                        _mm256_set_pd(0, 0, -hx, hy),       _mm256_set_pd(0, m, 0, 0)};
    const V vs[6] = {lane<0>(va), lane<1>(va), lane<2>(va), lane<0>(vl), lane<1>(vl), lane<2>(vl)};
    V Iva = _mm256_mul_pd(cols[0], vs[0]), Ivl = _mm256_mul_pd(cols[1], vs[0]);
    for (int j = 0; j < 6; ++j) {
      _mm256_store_pd(B + kIA + 8 * j, cols[2 * j]);
      _mm256_store_pd(B + kIA + 8 * j + 4, cols[2 * j + 1]);
      if (j == 0) continue;
      Iva = _mm256_fmadd_pd(cols[2 * j], vs[j], Iva);
      Ivl = _mm256_fmadd_pd(cols[2 * j + 1], vs[j], Ivl);
    }
    _mm256_store_pd(B + kPA, _mm256_add_pd(cross(va, Iva), cross(vl, Ivl)));
    _mm256_store_pd(B + kPA + 4, cross(va, Ivl));
  }
  // Pass 2 (tip to base): U = IA s, D, u = τ − F − sᵀ pA. The parent receives Xᵀ Ia X and Xᵀ pa with
  // Ia = IA − U Uᵀ / D and pa = pA + Ia c + (u / D) U, here as Xᵀ IA X − Ut Utᵀ / D and Xᵀ (pA + IA c) + (ũ / D) Ut,
  // Ut = Xᵀ U and ũ = u − Uᵀc (the same sums, reordered): the products with X need not wait for the division.
  alignas(32) double Y[48], pf[8];
  for (int i = n - 1; i >= 0; --i) {
    double* B = scratch + kScratchPerBody * i;
    V Ca[6], Cl[6];
    for (int j = 0; j < 6; ++j) {
      Ca[j] = _mm256_load_pd(B + kIA + 8 * j);
      Cl[j] = _mm256_load_pd(B + kIA + 8 * j + 4);
    }
    const int k = in.S_unit[i];
    const double* s = in.S + 6 * i;
    V Ua, Ul;
    double D, sp;
    if (k >= 0) {
      Ua = Ca[k];
      Ul = Cl[k];
      D = B[kIA + 8 * k + idx(k)];
      sp = B[kPA + idx(k)];
    } else {
      Ua = _mm256_mul_pd(Ca[0], bc(s));
      Ul = _mm256_mul_pd(Cl[0], bc(s));
      for (int j = 1; j < 6; ++j) {
        Ua = _mm256_fmadd_pd(Ca[j], bc(s + j), Ua);
        Ul = _mm256_fmadd_pd(Cl[j], bc(s + j), Ul);
      }
    }
    alignas(32) double U[8];
    _mm256_store_pd(U, Ua);
    _mm256_store_pd(U + 4, Ul);
    if (k < 0) {
      D = 0.0;
      sp = 0.0;
      for (int j = 0; j < 6; ++j) {
        D += s[j] * U[idx(j)];
        sp += s[j] * B[kPA + idx(j)];
      }
    }
    if (in.armature) D += in.armature[i];
    const V ca = _mm256_load_pd(B + kC), cl = _mm256_load_pd(B + kC + 4);
    const double D_inv = 1.0 / D;
    const double ut = (in.tau[i] - in.friction[i] - sp) - hsum(_mm256_fmadd_pd(Ul, cl, _mm256_mul_pd(Ua, ca)));
    V Uta = _mm256_setzero_pd(), Utl = _mm256_setzero_pd();
    addXT(B, U, Uta, Utl);
    _mm256_store_pd(B + kU, Uta);
    _mm256_store_pd(B + kU + 4, Utl);
    B[kScalars] = ut;
    B[kScalars + 1] = D_inv;
    if (i == 0) break;
    // Y = IA X: G_j = IA_R E_j, H_j = IA_L E_j (E_j column j of E), Y_j = H_j − (G r×)_j, Y_{3+j} = G_j;
    // pf = pA + IA c.
    const double* X = in.X + 12 * i;
    const V r0 = bc(X + 9), r1 = bc(X + 10), r2 = bc(X + 11);
    V Ga[3], Gl[3], Ha[3], Hl[3];
    for (int j = 0; j < 3; ++j) {
      const V e0 = bc(X + 3 * j), e1 = bc(X + 3 * j + 1), e2 = bc(X + 3 * j + 2);
      Ga[j] = _mm256_fmadd_pd(Ca[5], e2, _mm256_fmadd_pd(Ca[4], e1, _mm256_mul_pd(Ca[3], e0)));
      Gl[j] = _mm256_fmadd_pd(Cl[5], e2, _mm256_fmadd_pd(Cl[4], e1, _mm256_mul_pd(Cl[3], e0)));
      Ha[j] = _mm256_fmadd_pd(Ca[2], e2, _mm256_fmadd_pd(Ca[1], e1, _mm256_mul_pd(Ca[0], e0)));
      Hl[j] = _mm256_fmadd_pd(Cl[2], e2, _mm256_fmadd_pd(Cl[1], e1, _mm256_mul_pd(Cl[0], e0)));
      _mm256_store_pd(Y + 8 * (3 + j), Ga[j]);
      _mm256_store_pd(Y + 8 * (3 + j) + 4, Gl[j]);
    }
    // (G r×) columns: G_1 r2 − G_2 r1, G_2 r0 − G_0 r2, G_0 r1 − G_1 r0.
    _mm256_store_pd(Y, _mm256_fmadd_pd(Ga[2], r1, _mm256_fnmadd_pd(Ga[1], r2, Ha[0])));
    _mm256_store_pd(Y + 4, _mm256_fmadd_pd(Gl[2], r1, _mm256_fnmadd_pd(Gl[1], r2, Hl[0])));
    _mm256_store_pd(Y + 8, _mm256_fmadd_pd(Ga[0], r2, _mm256_fnmadd_pd(Ga[2], r0, Ha[1])));
    _mm256_store_pd(Y + 12, _mm256_fmadd_pd(Gl[0], r2, _mm256_fnmadd_pd(Gl[2], r0, Hl[1])));
    _mm256_store_pd(Y + 16, _mm256_fmadd_pd(Ga[1], r0, _mm256_fnmadd_pd(Ga[0], r1, Ha[2])));
    _mm256_store_pd(Y + 20, _mm256_fmadd_pd(Gl[1], r0, _mm256_fnmadd_pd(Gl[0], r1, Hl[2])));
    V pfa = _mm256_load_pd(B + kPA), pfl = _mm256_load_pd(B + kPA + 4);
    for (int j = 0; j < 6; ++j) {
      const V cj = bc(B + kC + idx(j));
      pfa = _mm256_fmadd_pd(Ca[j], cj, pfa);
      pfl = _mm256_fmadd_pd(Cl[j], cj, pfl);
    }
    _mm256_store_pd(pf, pfa);
    _mm256_store_pd(pf + 4, pfl);
    // The parent's IA += Xᵀ Y − Ut (Ut / D)ᵀ, column by column; its pA += Xᵀ pf + (ũ / D) Ut.
    double* P = B - kScratchPerBody;
    const V Wa = _mm256_mul_pd(bc(D_inv), Uta), Wl = _mm256_mul_pd(bc(D_inv), Utl);
    for (int j = 0; j < 6; ++j) {
      V za = _mm256_load_pd(P + kIA + 8 * j), zl = _mm256_load_pd(P + kIA + 8 * j + 4);
      addXT(B, Y + 8 * j, za, zl);
      const V Utj = bc(B + kU + idx(j));
      _mm256_store_pd(P + kIA + 8 * j, _mm256_fnmadd_pd(Wa, Utj, za));
      _mm256_store_pd(P + kIA + 8 * j + 4, _mm256_fnmadd_pd(Wl, Utj, zl));
    }
    V za = _mm256_load_pd(P + kPA), zl = _mm256_load_pd(P + kPA + 4);
    addXT(B, pf, za, zl);
    const V uD = bc(ut * D_inv);
    _mm256_store_pd(P + kPA, _mm256_fmadd_pd(Uta, uD, za));
    _mm256_store_pd(P + kPA + 4, _mm256_fmadd_pd(Utl, uD, zl));
  }
  // Pass 3 (base to tip): q̈_i = (u_i − U_i · (X a_{i−1} + c_i)) / D_i = (ũ_i − Ut_i · a_{i−1}) / D_i and
  // a_i = X a_{i−1} + c_i + s_i q̈_i; the base "accelerates up" against gravity (NOTES E5).
  V aa = _mm256_setzero_pd(), al = _mm256_set_pd(0.0, -in.gravity[2], -in.gravity[1], -in.gravity[0]);
  for (int i = 0; i < n; ++i) {
    const double* B = scratch + kScratchPerBody * i;
    const double dot =
        hsum(_mm256_fmadd_pd(_mm256_load_pd(B + kU + 4), al, _mm256_mul_pd(_mm256_load_pd(B + kU), aa)));
    const double qddi = (B[kScalars] - dot) * B[kScalars + 1];
    qdd[i] = qddi;
    const V qv = bc(qddi);
    V na, nl;
    applyXreg(B, aa, al, _mm256_load_pd(B + kC), _mm256_load_pd(B + kC + 4), na, nl);
    aa = _mm256_fmadd_pd(load3(in.S + 6 * i), qv, na);
    al = _mm256_fmadd_pd(load3(in.S + 6 * i + 3), qv, nl);
  }
}

// The vector math in groups of four, the last group's missing lanes read as 0 and not written.
void tanhAvx2(int n, const double* x, double* y) noexcept {
  for (int i = 0; i < n; i += 4) {
    const __m256i m = firstLanes(n - i);
    _mm256_maskstore_pd(y + i, m, _ZGVdN4v_tanh(_mm256_maskload_pd(x + i, m)));
  }
}

void sinCosAvx2(int n, const double* q, double* s, double* c) noexcept {
  for (int i = 0; i < n; i += 4) {
    const __m256i m = firstLanes(n - i);
    const V x = _mm256_maskload_pd(q + i, m);
    _mm256_maskstore_pd(s + i, m, _ZGVdN4v_sin(x));
    _mm256_maskstore_pd(c + i, m, _ZGVdN4v_cos(x));
  }
}

}  // namespace rclrc::aba
