// The control law's regressor products with AVX2 + FMA (products_kernel.hpp). Compiled with -mavx2 -mfma; no
// Eigen. Vectors and transforms as in spatial/avx2_spatial.hpp.
#include <immintrin.h>

#include "../spatial/avx2_spatial.hpp"
#include "products_kernel.hpp"

namespace rclrc::sl {
namespace {

using namespace avx2;

// Offsets in a body's scratch (doubles; every block 32-byte aligned).
constexpr int kEc = 0, kEX = 12, kEr = 24, kRE = 36, kF = 48;
static_assert(kF + 8 <= kScratchPerBody && kScratchPerBody % 4 == 0);

struct M6 {
  V a, l;  // angular, linear (or moment, force)
};
inline M6 add(const M6& x, const M6& y) { return {_mm256_add_pd(x.a, y.a), _mm256_add_pd(x.l, y.l)}; }
inline M6 crossMotion(const M6& v, const M6& m) {
  return {cross(v.a, m.a), _mm256_add_pd(cross(v.a, m.l), cross(v.l, m.a))};
}
inline M6 crossForce(const M6& v, const M6& f) {
  return {_mm256_add_pd(cross(v.a, f.a), cross(v.l, f.l)), cross(v.a, f.l)};
}
inline M6 load6(const double* p) { return {load3(p), load3(p + 3)}; }

// One body's inertia: the columns of its rotational inertia Ī about the frame's origin, h = m c and m.
struct Inertia {
  V c0, c1, c2, h, m;
};
// I x = (Ī x_a + h × x_l, m x_l + x_a × h) (the rows of inertiaRegressorRow, regressors.hpp).
inline M6 times(const Inertia& I, const M6& x) {
  const V Iw =
      _mm256_fmadd_pd(I.c2, lane<2>(x.a), _mm256_fmadd_pd(I.c1, lane<1>(x.a), _mm256_mul_pd(I.c0, lane<0>(x.a))));
  return {_mm256_add_pd(Iw, cross(I.h, x.l)), _mm256_fmadd_pd(I.m, x.l, cross(x.a, I.h))};
}

// The parts of Row(z, x) (inertiaRegressorRow) as vectors: z_l ∘ x_l (summed later: the mass's coefficient),
// x_l × z_a + z_l × x_a (h's), z_a ∘ x_a (the diagonal's) and z_a ∘ yzx(x_a) + yzx(z_a) ∘ x_a (the products',
// in the order xy, yz, zx).
struct RowParts {
  V m, h, d, o;
};
inline RowParts rowParts(const M6& z, const M6& x) {
  return {_mm256_mul_pd(z.l, x.l), _mm256_add_pd(cross(x.l, z.a), cross(z.l, x.a)), _mm256_mul_pd(z.a, x.a),
          _mm256_fmadd_pd(z.a, yzx(x.a), _mm256_mul_pd(yzx(z.a), x.a))};
}

}  // namespace

void productsAvx2(const Inputs& in, double* scratch, double* tau_body, double* rows) noexcept {
  const int n = in.n;
  if (n <= 0) return;
  const V half = bc(0.5);
  M6 u{}, ud{}, z{};
  for (int i = 0; i < n; ++i) {
    double* B = scratch + kScratchPerBody * i;
    transformBlocks(in.X + 12 * i, B + kEc, B + kEX, B + kEr, B + kRE);
    const M6 s = load6(in.S + 6 * i), v = load6(in.v + 6 * i);
    const V zi = bc(in.zeta + i), zdi = bc(in.zetad + i), yi = bc(in.y + i);
    const M6 J{_mm256_mul_pd(zi, s.a), _mm256_mul_pd(zi, s.l)};  // ζ_i s_i
    // u̇_i = X u̇_{i−1} + ζ̇_i s_i + v_i × ζ_i s_i (X a0 at the base); u_i = X u_{i−1} + ζ_i s_i; z likewise with y.
    const M6 vJ = crossMotion(v, J);
    const M6 c{_mm256_fmadd_pd(zdi, s.a, vJ.a), _mm256_fmadd_pd(zdi, s.l, vJ.l)};
    const M6 prev = i == 0 ? load6(in.a0) : ud;
    applyX(B + kEc, B + kEX, prev.a, prev.l, c.a, c.l, ud.a, ud.l);
    const M6 ys{_mm256_mul_pd(yi, s.a), _mm256_mul_pd(yi, s.l)};
    if (i == 0) {
      u = J;
      z = ys;
    } else {
      applyX(B + kEc, B + kEX, u.a, u.l, J.a, J.l, u.a, u.l);
      applyX(B + kEc, B + kEX, z.a, z.l, ys.a, ys.l, z.a, z.l);
    }
    const M6 vu = crossMotion(v, u);
    const M6 acc{_mm256_fnmadd_pd(half, vu.a, ud.a), _mm256_fnmadd_pd(half, vu.l, ud.l)};  // u̇ − ½ v × u
    const double* p = in.pi + 10 * i;
    const Inertia I{_mm256_set_pd(0, p[8], p[7], p[4]), _mm256_set_pd(0, p[9], p[5], p[7]),
                    _mm256_set_pd(0, p[6], p[9], p[8]), load3(p + 1), bc(p)};
    // F π = I acc + ½[v ×* (I u) + u ×* (I v)]
    const M6 Ia = times(I, acc), cs = add(crossForce(v, times(I, u)), crossForce(u, times(I, v)));
    _mm256_store_pd(B + kF, _mm256_fmadd_pd(half, cs.a, Ia.a));
    _mm256_store_pd(B + kF + 4, _mm256_fmadd_pd(half, cs.l, Ia.l));
    // Row(z, acc) − ½[Row(v × z, u) + Row(u × z, v)], part by part.
    const RowParts r0 = rowParts(z, acc), r1 = rowParts(crossMotion(v, z), u), r2 = rowParts(crossMotion(u, z), v);
    double* out = rows + kRowStride * i;
    out[0] = hsum(_mm256_fnmadd_pd(half, _mm256_add_pd(r1.m, r2.m), r0.m));
    _mm256_storeu_pd(out + 4, _mm256_fnmadd_pd(half, _mm256_add_pd(r1.h, r2.h), r0.h));
    _mm256_storeu_pd(out + 8, _mm256_fnmadd_pd(half, _mm256_add_pd(r1.d, r2.d), r0.d));
    const V o = _mm256_fnmadd_pd(half, _mm256_add_pd(r1.o, r2.o), r0.o);
    _mm256_storeu_pd(out + 12, _mm256_permute4x64_pd(o, 0xD8));  // (xy, yz, zx) → (xy, xz, yz)
  }
  // From the tip: F_i = f_i + X_{i+1}ᵀ F_{i+1}, τ_i = s_iᵀ F_i.
  alignas(32) double F[8];
  V Fa = _mm256_load_pd(scratch + kScratchPerBody * (n - 1) + kF);
  V Fl = _mm256_load_pd(scratch + kScratchPerBody * (n - 1) + kF + 4);
  for (int i = n - 1; i >= 0; --i) {
    const M6 s = load6(in.S + 6 * i);
    tau_body[i] = hsum(_mm256_fmadd_pd(s.l, Fl, _mm256_mul_pd(s.a, Fa)));
    if (i == 0) break;
    const double* B = scratch + kScratchPerBody * i;
    _mm256_store_pd(F, Fa);
    _mm256_store_pd(F + 4, Fl);
    Fa = _mm256_load_pd(B - kScratchPerBody + kF);
    Fl = _mm256_load_pd(B - kScratchPerBody + kF + 4);
    addXT(B + kEr, B + kRE, F, Fa, Fl);
  }
}

}  // namespace rclrc::sl
