#include "rclrc/regressors/regressors.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/inertia.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "../spatial/cpu.hpp"
#include "products_kernel.hpp"
#include "zeros_kept.hpp"

namespace rclrc {

#if !defined(RCLRC_AVX2_KERNELS)
void sl::productsAvx2(const Inputs&, double*, double*, double*) noexcept {}  // never called: cpu::avx2() is false
void sl::momentumSweepAvx2(int, const double*, const double*, const double*, const double*, double*,
                           double*) noexcept {}
#endif

// productsAvx2 reads the workspace's transforms, axes and velocities as plain arrays.
static_assert(std::is_standard_layout_v<Transform> && sizeof(Transform) == 12 * sizeof(double) &&
              offsetof(Transform, r) == 9 * sizeof(double));
static_assert(sizeof(Vec6) == 6 * sizeof(double));

RegressorData::RegressorData(const Model& model)
    : n(model.dof()),
      n_a(model.numArmatureParameters()),
      Y(MatrixX::Zero(n, 10 * n + n_a)),
      Y1(MatrixX::Zero(n, 10 * n + n_a)),
      Y2(MatrixX::Zero(n, 10 * n + n_a)),
      YG(MatrixX::Zero(n, 10 * n + n_a)),
      Yfric(MatrixX::Zero(n, 3 * n)),
      X_up(n),
      S(n),
      v(n),
      u(n),
      ud(n),
      ag(n),
      axes(MatrixX::Zero((n + 3) / 4 * 4, 12)),
      pi(VectorX::Zero(10 * n)),
      pi_arm(VectorX::Zero(n_a)),
      sl_scratch(VectorX::Zero(sl::kScratchPerBody * n + 4)),  // + 4: room to align it to 32 bytes
      rows(VectorX::Zero(sl::kRowStride * n)),
      tau_body(VectorX::Zero(n)),
      z(n),
      f(n) {
  for (int i = 0; i < n; ++i) S[i] = model.joints[i].motionAxis();
}


namespace {
// The rows Φ[k, (i, ·)] of one body i for all k ≤ i at once, one joint k per lane (issue #12): a GCC vector of
// two doubles, compiled to plain SSE2 multiplies and adds (the baseline build has no FMA to contract into), so
// every lane rounds as the scalar expressions (in the same order) would, on any x86-64.
typedef double Lane __attribute__((vector_size(16)));
constexpr int kLanes = 2;

struct Lane3 {
  Lane x, y, z;
};
inline Lane load(const double* p) {
  Lane v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(double* p, Lane v) { std::memcpy(p, &v, sizeof v); }
inline Lane3 operator+(const Lane3& a, const Lane3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Lane3 operator-(const Lane3& a, const Lane3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
// a × b with one side the same in every lane.
inline Lane3 cross(const Vec3& a, const Lane3& b) {
  return {a.y() * b.z - a.z() * b.y, a.z() * b.x - a.x() * b.z, a.x() * b.y - a.y() * b.x};
}
inline Lane3 cross(const Lane3& a, const Vec3& b) {
  return {a.y * b.z() - a.z * b.y(), a.z * b.x() - a.x * b.z(), a.x * b.y() - a.y * b.x()};
}
inline Lane3 times(const Mat3& E, const Lane3& w) {
  return {E(0, 0) * w.x + E(0, 1) * w.y + E(0, 2) * w.z, E(1, 0) * w.x + E(1, 1) * w.y + E(1, 2) * w.z,
          E(2, 0) * w.x + E(2, 1) * w.y + E(2, 2) * w.z};
}

// Row(z, x) = zᵀ K(x) of inertiaRegressorRow for lanes z = (z1, z2) and an x common to all lanes.
inline void row(const Lane3& z1, const Lane3& z2, const Vec6& x, Lane* r) {
  const Vec3 w = x.head<3>(), nu = x.tail<3>();
  const Lane3 hc = cross(nu, z1) + cross(z2, w);
  r[0] = z2.x * nu.x() + z2.y * nu.y() + z2.z * nu.z();
  r[1] = hc.x, r[2] = hc.y, r[3] = hc.z;
  r[4] = z1.x * w.x(), r[5] = z1.y * w.y(), r[6] = z1.z * w.z();
  r[7] = z1.x * w.y() + z1.y * w.x();
  r[8] = z1.x * w.z() + z1.z * w.x();
  r[9] = z1.y * w.z() + z1.z * w.y();
}

// The forward sweep of Φ(q, q̇, ζ, ζ̇): v (q̇), u (ζ; = v when same), u̇ (ζ̇, with the gravity of the base), and the
// pure gravity acceleration a^g when `gravity` (the momentum regressors'). rd.X_up must be current.
void slotineLiSweep(const Model& model, RegressorData& rd, const VecIn& qd, const VecIn& zeta, const VecIn& zetad,
                    bool same, bool gravity) {
  Vec6 a0 = Vec6::Zero();
  a0.tail<3>() = -model.gravity;
  for (int i = 0; i < rd.n; ++i) {
    const Transform& X = rd.X_up[i];
    const Vec6& s = rd.S[i];
    rd.v[i] = (i == 0 ? Vec6::Zero() : X.apply(rd.v[i - 1])) + qd[i] * s;
    rd.u[i] = same ? rd.v[i] : Vec6((i == 0 ? Vec6::Zero() : X.apply(rd.u[i - 1])) + zeta[i] * s);
    rd.ud[i] = X.apply(i == 0 ? a0 : rd.ud[i - 1]) + zetad[i] * s + crossMotion(rd.v[i], zeta[i] * s);
    if (gravity) rd.ag[i] = X.apply(i == 0 ? a0 : rd.ag[i - 1]);
  }
}

// The forward sweep of the momentum regressors alone: v (q̇) and, when `gravity`, the pure gravity acceleration
// a^g, with the expressions of slotineLiSweep (the same rounding). rd.X_up must be current.
void momentumSweep(const Model& model, RegressorData& rd, const VecIn& qd, bool gravity = true) {
  Vec6 ag0 = Vec6::Zero();
  ag0.tail<3>() = -model.gravity;
#if !defined(__FMA__)
  // The same bits in AVX2 registers (sweep_avx2.cpp). Only where this file's Eigen code is unfused as the kernel
  // is: in a build that lets the compiler fuse it (the native one), the other sweeps (slotineLiSweep) would
  // round differently from the kernel, and the one-pass regressors would no longer equal the separate calls.
  if (cpu::avx2() && rd.n > 0 && qd.innerStride() == 1) {
    sl::momentumSweepAvx2(rd.n, rd.X_up[0].E.data(), rd.S[0].data(), qd.data(), ag0.data(), rd.v[0].data(),
                          gravity ? rd.ag[0].data() : nullptr);
    return;
  }
#endif
  for (int i = 0; i < rd.n; ++i) {
    const Transform& X = rd.X_up[i];
    rd.v[i] = (i == 0 ? Vec6::Zero() : X.apply(rd.v[i - 1])) + qd[i] * rd.S[i];
    if (gravity) rd.ag[i] = X.apply(i == 0 ? ag0 : rd.ag[i - 1]);
  }
}

// What bodyRows computes: Φ (Slotine–Li), Φ1 and Φ2 (momentum), Φ_G (gravity).
enum Parts : unsigned { kPhi = 1, kMomentum = 2, kGravity = 4 };

// Where body i's rows go: family h's matrix (0 Φ, 1 Φ1, 2 Φ2, 3 Φ_G; column-major with n rows; null for a
// family the call does not compute) at its column col[l] for parameter l of the body (−1: not written). Set per
// body by the caller: ten indices, not a pointer per column and family.
struct RowsOut {
  double* base[4];
  int col[10];
  long ld;
};

// Lanes r[0..9] of rows k0, k0 + 1 into the columns col[l] of the column-major matrix at base (none when −1),
// rows ≤ i only.
inline void storeRows(const Lane* r, double* base, const int* col, long ld, int k0, int i) {
  for (int l = 0; l < 10; ++l) {
    if (col[l] < 0) continue;
    double* d = base + col[l] * ld;
    if (k0 + 1 <= i) store(d + k0, r[l]);
    else d[k0] = r[l][0];
  }
}

// Carries the axes up to body i (s_k ← X_up[i] s_k, and v_k × s_k likewise when kMomentum, for k < i), sets
// joint i's own, and writes body i's rows for k ≤ i to dst (rows 0…i of each family P asks for, each of which
// must have its matrix there; dst null: no rows). Φ[k, (i, ·)]
// = Row(z̃, u̇ − ½ v × u) − ½ [Row(v × z̃, u) + Row(u × z̃, v)] (the comment in regressor()); when `same` (u = v)
// the cross terms are equal: Row(z̃, u̇) − Row(v × z̃, v). Φ1 = Row(z̃, v), Φ2 = Row(t̃, v), Φ_G = Row(z̃, a^g).
template <unsigned P>
void bodyRows(RegressorData& rd, int i, bool same, const RowsOut* dst) {
  const int ld = static_cast<int>(rd.axes.rows());
  double* ax = rd.axes.data();
  const Transform& X = rd.X_up[i];
  for (int k0 = 0; k0 < i; k0 += kLanes) {  // carry: lanes ≥ i of the last chunk are overwritten or unused
    for (int h = 0; h < ((P & kMomentum) ? 2 : 1); ++h) {
      double* c = ax + 6 * h * ld + k0;
      const Lane3 w{load(c), load(c + ld), load(c + 2 * ld)}, t{load(c + 3 * ld), load(c + 4 * ld), load(c + 5 * ld)};
      const Lane3 o1 = times(X.E, w), o2 = times(X.E, t - cross(X.r, w));
      store(c, o1.x), store(c + ld, o1.y), store(c + 2 * ld, o1.z);
      store(c + 3 * ld, o2.x), store(c + 4 * ld, o2.y), store(c + 5 * ld, o2.z);
    }
  }
  const Vec6& s = rd.S[i];
  const Vec6& v = rd.v[i];
  for (int a = 0; a < 6; ++a) ax[a * ld + i] = s[a];
  if (P & kMomentum) {
    const Vec6 t = crossMotion(v, s);
    for (int a = 0; a < 6; ++a) ax[(6 + a) * ld + i] = t[a];
  }
  if (!dst) return;
  // Every family P asks for has its matrix (the callers'); no test per chunk, so that each instantiation's
  // arithmetic is the same code as the others' (in a build that fuses, a difference in the code around a row's
  // sums can change which products the compiler fuses, and the one-pass results would differ from the separate
  // calls').
  assert(!(P & kPhi) || dst->base[0]);
  assert(!(P & kMomentum) || (dst->base[1] && dst->base[2] && dst->base[3]));
  assert(!(P & kGravity) || dst->base[3]);
  const Vec6& u = rd.u[i];
  const Vec6& ud = rd.ud[i];
  const Vec6 acc = ud - 0.5 * crossMotion(v, u);
  const Vec3 vw = v.head<3>(), vv = v.tail<3>(), uw = u.head<3>(), uv = u.tail<3>();
  for (int k0 = 0; k0 <= i; k0 += kLanes) {
    const double* c = ax + k0;
    const Lane3 z1{load(c), load(c + ld), load(c + 2 * ld)}, z2{load(c + 3 * ld), load(c + 4 * ld), load(c + 5 * ld)};
    Lane r[10];
    if (P & kPhi) {
      Lane ra[10], rb[10];
      // v × z̃ (crossMotion with v common to the lanes)
      const Lane3 vz1 = cross(vw, z1), vz2 = cross(vw, z2) + cross(vv, z1);
      if (same) {
        row(z1, z2, ud, ra);
        row(vz1, vz2, v, rb);
        for (int l = 0; l < 10; ++l) r[l] = ra[l] - rb[l];
      } else {
        const Lane3 uz1 = cross(uw, z1), uz2 = cross(uw, z2) + cross(uv, z1);
        row(z1, z2, acc, ra);
        row(vz1, vz2, u, rb);
        row(uz1, uz2, v, r);
        for (int l = 0; l < 10; ++l) r[l] = ra[l] - 0.5 * (rb[l] + r[l]);
      }
      storeRows(r, dst->base[0], dst->col, dst->ld, k0, i);
    }
    if (P & kMomentum) {
      const double* t = ax + 6 * ld + k0;
      const Lane3 t1{load(t), load(t + ld), load(t + 2 * ld)}, t2{load(t + 3 * ld), load(t + 4 * ld), load(t + 5 * ld)};
      row(z1, z2, v, r);
      storeRows(r, dst->base[1], dst->col, dst->ld, k0, i);
      row(t1, t2, v, r);
      storeRows(r, dst->base[2], dst->col, dst->ld, k0, i);
    }
    if (P & (kMomentum | kGravity)) {
      row(z1, z2, rd.ag[i], r);
      storeRows(r, dst->base[3], dst->col, dst->ld, k0, i);
    }
  }
}
}  // namespace

const MatrixX& regressor(const Model& model, RegressorData& rd, const VecIn& q, const VecIn& qd,
                         const VecIn& zeta, const VecIn& zetad) {
  const int n = rd.n;
  assert(q.size() == n && qd.size() == n && zeta.size() == n && zetad.size() == n);
  computeJointTransforms(model, q, rd.X_up);
  const bool same = (zeta.data() == qd.data()) || zeta == qd;
  slotineLiSweep(model, rd, qd, zeta, zetad, same, false);
  // Φ[k, (i, l)] = s_kᵀ X*_{i→k} F_i(:, l) with the body block
  // F_i = K(u̇) + ½[crf(v) K(u) + crf(u) K(v) − K(v × u)]; as rows, with sᵀ crf(v) = −(v × s)ᵀ and
  // z̃ = X_{k→i} s_k (each axis carried up to body i):
  // Φ[k, (i, ·)] = Row(z̃, u̇ − ½ v × u) − ½ [Row(v × z̃, u) + Row(u × z̃, v)],  Row(z, x) = zᵀ K(x).
  rd.Y.setZero();
  RowsOut out{{rd.Y.data(), nullptr, nullptr, nullptr}, {}, n};
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < 10; ++l) out.col[l] = 10 * i + l;
    bodyRows<kPhi>(rd, i, same, &out);
  }
  for (int j = 0; j < rd.n_a; ++j) rd.Y(j, 10 * n + j) = zetad[j];  // rotor: I_a,j ζ̇_j
  return rd.Y;
}

void momentumRegressors(const Model& model, RegressorData& rd, const VecIn& q, const VecIn& qd) {
  const int n = rd.n;
  assert(q.size() == n && qd.size() == n);
  computeJointTransforms(model, q, rd.X_up);
  momentumSweep(model, rd, qd);
  // Φ1[k,(i,l)] = s_kᵀ X* K(v_i), Φ2[k,(i,l)] = (v_k × s_k)ᵀ X* K(v_i), Φ_G[k,(i,l)] = s_kᵀ X* K(a^g_i)
  // (NOTES §3, E3): carry s_k and v_k × s_k up to body i. Blocks k > i are zero from construction and never
  // written.
  RowsOut out{{nullptr, rd.Y1.data(), rd.Y2.data(), rd.YG.data()}, {}, n};
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < 10; ++l) out.col[l] = 10 * i + l;
    bodyRows<kMomentum>(rd, i, false, &out);
  }
  for (int j = 0; j < rd.n_a; ++j) rd.Y1(j, 10 * n + j) = qd[j];  // rotor momentum I_a,j q̇_j; Φ2, Φ_G: 0
}

const MatrixX& gravityRegressor(const Model& model, RegressorData& rd, const VecIn& q) {
  const int n = rd.n;
  assert(q.size() == n);
  computeJointTransforms(model, q, rd.X_up);
  Vec6 ag0 = Vec6::Zero();
  ag0.tail<3>() = -model.gravity;
  rd.YG.setZero();
  RowsOut out{{nullptr, nullptr, nullptr, rd.YG.data()}, {}, n};
  for (int i = 0; i < n; ++i) {
    rd.ag[i] = rd.X_up[i].apply(i == 0 ? ag0 : rd.ag[i - 1]);
    for (int l = 0; l < 10; ++l) out.col[l] = 10 * i + l;
    bodyRows<kGravity>(rd, i, false, &out);
  }
  return rd.YG;
}

const MatrixX& frictionRegressor(const Model& model, RegressorData& rd, const VecIn& qd) {
  const int n = rd.n;
  assert(qd.size() == n);
  for (int j = 0; j < n; ++j) {
    rd.Yfric(j, j) = qd[j];
    rd.Yfric(j, n + j) = model.coulombShape(j, qd[j]);
    rd.Yfric(j, 2 * n + j) = 1.0;
  }
  return rd.Yfric;
}

namespace {
// controlProducts' O(n) pass after the joint transforms and frictionRegressor (rd.X_up, Yfric current): tau += Y W,
// g = Yᵀ y. The AVX2 pass (products_kernel.hpp, when `vector`) takes v from a sweep before it and sweeps u and u̇
// itself; the portable one runs slotineLiSweep (v, u, u̇).
void slotineLiProducts(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& qd,
                       const VecIn& zeta, const VecIn& zetad, const VecIn& W, const VecIn& y, VectorX& tau,
                       VectorX& g, bool vector) {
  const int n = rd.n, m = bp.m;
  rd.pi.setZero();
  rd.pi_arm.setZero();
  for (int c = 0; c < m; ++c) {  // π = P_m W
    const int col = bp.selected[static_cast<std::size_t>(c)];
    if (col < 10 * n) rd.pi[col] = W[c];
    else rd.pi_arm[col - 10 * n] = W[c];
  }
  if (vector) {
    Vec6 a0 = Vec6::Zero();
    a0.tail<3>() = -model.gravity;
    const sl::Inputs in{n,         rd.X_up[0].E.data(), rd.S[0].data(), rd.v[0].data(), rd.pi.data(),
                        zeta.data(), zetad.data(),        y.data(),       a0.data()};
    const auto p = reinterpret_cast<std::uintptr_t>(rd.sl_scratch.data());
    sl::productsAvx2(in, reinterpret_cast<double*>((p + 31) & ~std::uintptr_t{31}), rd.tau_body.data(),
                     rd.rows.data());
  } else {
    slotineLiSweep(model, rd, qd, zeta, zetad, false, false);  // u, u̇ (v again, the same bits)
    for (int i = 0; i < n; ++i) {
      const Vec6 &v = rd.v[i], &u = rd.u[i];
      const Vec6 acc = rd.ud[i] - 0.5 * crossMotion(v, u);
      const Vec10 p = rd.pi.segment<10>(10 * i);
      // The body block F_i π_i = I(u̇ − ½ v × u) + ½[v ×* (I u) + u ×* (I v)] (E7 with K(x)π = I x).
      rd.f[i] = inertiaTimes(p, acc) + 0.5 * (crossForce(v, inertiaTimes(p, u)) + crossForce(u, inertiaTimes(p, v)));
      rd.z[i] = (i == 0 ? Vec6::Zero() : rd.X_up[i].apply(rd.z[i - 1])) + y[i] * rd.S[i];
      const Vec6& zi = rd.z[i];
      const Eigen::Matrix<double, 1, 10> r =
          inertiaRegressorRow(zi, acc) -
          0.5 * (inertiaRegressorRow(crossMotion(v, zi), u) + inertiaRegressorRow(crossMotion(u, zi), v));
      for (int l = 0; l < 10; ++l) rd.rows[sl::kRowStride * i + sl::rowSlot(l)] = r[l];
    }
    Vec6 F = Vec6::Zero();  // the subtree's force at body i: F_i = f_i + X_{i+1}ᵀ F_{i+1}
    for (int i = n - 1; i >= 0; --i) {
      F = i == n - 1 ? rd.f[i] : Vec6(rd.f[i] + rd.X_up[i + 1].applyTranspose(F));
      rd.tau_body[i] = rd.S[i].dot(F);
    }
  }
  for (int i = 0; i < n; ++i) {
    double t = rd.tau_body[i];
    if (i < rd.n_a) t += rd.pi_arm[i] * zetad[i];  // rotor: I_a,i ζ̇_i in row i
    const double s = rd.Yfric(i, n + i);  // Φ_fric = [diag(q̇), diag(s(q̇)), I], frictionRegressor's
    tau[i] += t + (W[m + i] * qd[i] + W[m + n + i] * s + W[m + 2 * n + i]);
    g[m + i] = y[i] * qd[i];
    g[m + n + i] = y[i] * s;
    g[m + 2 * n + i] = y[i];
  }
  for (int c = 0; c < m; ++c) {
    const int col = bp.selected[static_cast<std::size_t>(c)];
    g[c] = col < 10 * n ? rd.rows[sl::kRowStride * (col / 10) + sl::rowSlot(col % 10)]
                        : y[col - 10 * n] * zetad[col - 10 * n];
  }
}

// controlAndMomentumRegressors (Y and mom: the Slotine–Li rows and the momentum family), controlRegressor (Y
// alone, mom null) and baseMomentumRegressors (mom alone, Y null): the selected base columns written in one pass
// over the bodies, with the expressions of regressor() and momentumRegressors() (hence their rounding).
// q null: rd.X_up already holds the transforms. zeros_kept: the rows below each body's joint and the friction
// columns' entries off their diagonals already hold +0 and are not written (zeros_kept.hpp).
void baseRowsOnePass(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn* q,
                     const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX* Y,
                     BaseMomentumRegressors* mom, bool zeros_kept) {
  const int n = rd.n, m = bp.m;
  if (q) computeJointTransforms(model, *q, rd.X_up);
  const bool same = Y && ((zeta.data() == qd.data()) || zeta == qd);
  if (Y) {
    slotineLiSweep(model, rd, qd, zeta, zetad, same, mom != nullptr);
  } else {
    momentumSweep(model, rd, qd);
  }
  const int h0 = Y ? 0 : 1, h1 = mom ? 4 : 1;  // families [h0, h1): 0 Φ (with Y), 1–3 Φ1, Φ2, Φ_G (with mom)
  RowsOut out{{Y ? Y->data() : nullptr, mom ? mom->P1.data() : nullptr, mom ? mom->P2.data() : nullptr,
               mom ? mom->PG.data() : nullptr},
              {},
              n};
  int p = 0;  // bp.selected is ascending: body i's selected columns are the run [p0, p)
  for (int i = 0; i < n; ++i) {
    // Every body carries the axes; only one with a selected column writes its rows.
    const int p0 = p;
    while (p < m && bp.selected[static_cast<std::size_t>(p)] < 10 * (i + 1)) ++p;
    std::fill(out.col, out.col + 10, -1);
    for (int c = p0; c < p; ++c) {
      out.col[bp.selected[static_cast<std::size_t>(c)] - 10 * i] = c;
      if (zeros_kept) {
        for (int h = h0; h < h1; ++h)
          for (int k = i + 1; k < n; ++k)
            assert(out.base[h][c * n + k] == 0.0 && !std::signbit(out.base[h][c * n + k]));
      } else {
        // Rows below the body's joint (a few: this file is built without GCC's loop-to-memset, CMakeLists.txt).
        for (int h = h0; h < h1; ++h)
          for (int k = i + 1; k < n; ++k) out.base[h][static_cast<long>(c) * n + k] = 0.0;
      }
    }
    const RowsOut* dst = p > p0 ? &out : nullptr;
    if (Y && mom)
      bodyRows<kPhi | kMomentum>(rd, i, same, dst);
    else if (Y)
      bodyRows<kPhi>(rd, i, same, dst);
    else
      bodyRows<kMomentum>(rd, i, false, dst);
  }
  for (; p < m; ++p) {  // armature columns 10n + j: ζ̇_j in Φ, q̇_j in Φ1, both in row j
    const int j = bp.selected[static_cast<std::size_t>(p)] - 10 * n;
    if (mom) {
      mom->P1.col(p).setZero();
      mom->P2.col(p).setZero();
      mom->PG.col(p).setZero();
      mom->P1(j, p) = qd[j];
    }
    if (Y) {
      Y->col(p).setZero();
      (*Y)(j, p) = zetad[j];
    }
  }
  const MatrixX& F = frictionRegressor(model, rd, qd);
  if (zeros_kept) {  // the friction columns' zeros are in place too: their 3n diagonal entries alone
    for (int b = 0; b < 3; ++b)
      for (int j = 0; j < n; ++j) {
        if (Y) (*Y)(j, m + b * n + j) = F(j, b * n + j);
        if (mom) mom->Pfr(j, b * n + j) = F(j, b * n + j);
      }
  } else {
    if (Y) Y->rightCols(3 * n) = F;
    if (mom) mom->Pfr = F;
  }
}
}  // namespace

void controlRegressor(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                      const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out) {
  assert(q.size() == rd.n && qd.size() == rd.n && zeta.size() == rd.n && zetad.size() == rd.n);
  assert(out.rows() == rd.n && out.cols() == bp.m + 3 * rd.n);
  // Only the selected columns (issue #12): bit for bit selectColumns(regressor()) and the friction regressor.
  baseRowsOnePass(model, rd, bp, &q, qd, zeta, zetad, &out, nullptr, false);
}

void controlRegressorGivenTransforms(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                     const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out) {
  assert(qd.size() == rd.n && zeta.size() == rd.n && zetad.size() == rd.n);
  assert(out.rows() == rd.n && out.cols() == bp.m + 3 * rd.n);
  baseRowsOnePass(model, rd, bp, nullptr, qd, zeta, zetad, &out, nullptr, false);
}

void controlAndMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                                  const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& Y,
                                  BaseMomentumRegressors& mom) {
  assert(q.size() == rd.n && qd.size() == rd.n && zeta.size() == rd.n && zetad.size() == rd.n);
  assert(Y.rows() == rd.n && Y.cols() == bp.m + 3 * rd.n && mom.P1.rows() == rd.n && mom.P1.cols() == bp.m);
  baseRowsOnePass(model, rd, bp, &q, qd, zeta, zetad, &Y, &mom, false);
}

void baseMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                            const VecIn& qd, BaseMomentumRegressors& out) {
  assert(q.size() == rd.n && qd.size() == rd.n && out.P1.rows() == rd.n && out.P1.cols() == bp.m);
  baseRowsOnePass(model, rd, bp, &q, qd, qd, qd, nullptr, &out, false);
}

namespace {
void productsPass(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q, const VecIn& qd,
                  const VecIn& zeta, const VecIn& zetad, const VecIn& W, const VecIn& y, VectorX& tau, VectorX& g,
                  bool vector) {
  assert(q.size() == rd.n && qd.size() == rd.n && zeta.size() == rd.n && zetad.size() == rd.n);
  assert(W.size() == bp.m + 3 * rd.n && y.size() == rd.n && tau.size() == rd.n && g.size() == W.size());
  computeJointTransforms(model, q, rd.X_up);
  if (vector) momentumSweep(model, rd, qd, false);  // v; the portable pass sweeps v with u and u̇ itself
  frictionRegressor(model, rd, qd);
  slotineLiProducts(model, rd, bp, qd, zeta, zetad, W, y, tau, g, vector);
}
}  // namespace

void controlProducts(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                     const VecIn& qd, const VecIn& zeta, const VecIn& zetad, const VecIn& W, const VecIn& y,
                     VectorX& tau, VectorX& g) {
  productsPass(model, rd, bp, q, qd, zeta, zetad, W, y, tau, g, cpu::avx2());
}

void controlProductsGeneric(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                            const VecIn& qd, const VecIn& zeta, const VecIn& zetad, const VecIn& W, const VecIn& y,
                            VectorX& tau, VectorX& g) {
  productsPass(model, rd, bp, q, qd, zeta, zetad, W, y, tau, g, false);
}

namespace {
void productsAndMomentum(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                         const VecIn& qd, const VecIn& zeta, const VecIn& zetad, const VecIn& W, const VecIn& y,
                         VectorX& tau, VectorX& g, BaseMomentumRegressors& mom, bool zeros_kept) {
  assert(q.size() == rd.n && qd.size() == rd.n && zeta.size() == rd.n && zetad.size() == rd.n);
  assert(W.size() == bp.m + 3 * rd.n && y.size() == rd.n && tau.size() == rd.n && g.size() == W.size());
  assert(mom.P1.rows() == rd.n && mom.P1.cols() == bp.m);
  baseRowsOnePass(model, rd, bp, &q, qd, qd, qd, nullptr, &mom, zeros_kept);  // its sweep gives v; Yfric: mom.Pfr's
  slotineLiProducts(model, rd, bp, qd, zeta, zetad, W, y, tau, g, cpu::avx2());
}
}  // namespace

void controlProductsAndMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                          const VecIn& q, const VecIn& qd, const VecIn& zeta, const VecIn& zetad,
                                          const VecIn& W, const VecIn& y, VectorX& tau, VectorX& g,
                                          BaseMomentumRegressors& mom) {
  productsAndMomentum(model, rd, bp, q, qd, zeta, zetad, W, y, tau, g, mom, false);
}

namespace zeros_kept {
void baseMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                            const VecIn& qd, BaseMomentumRegressors& out) {
  assert(q.size() == rd.n && qd.size() == rd.n && out.P1.rows() == rd.n && out.P1.cols() == bp.m);
  baseRowsOnePass(model, rd, bp, &q, qd, qd, qd, nullptr, &out, true);
}

void controlRegressor(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                      const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out) {
  assert(q.size() == rd.n && qd.size() == rd.n && zeta.size() == rd.n && zetad.size() == rd.n);
  assert(out.rows() == rd.n && out.cols() == bp.m + 3 * rd.n);
  baseRowsOnePass(model, rd, bp, &q, qd, zeta, zetad, &out, nullptr, true);
}

void controlRegressorGivenTransforms(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                     const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& out) {
  assert(qd.size() == rd.n && zeta.size() == rd.n && zetad.size() == rd.n);
  assert(out.rows() == rd.n && out.cols() == bp.m + 3 * rd.n);
  baseRowsOnePass(model, rd, bp, nullptr, qd, zeta, zetad, &out, nullptr, true);
}

void controlProductsAndMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp,
                                          const VecIn& q, const VecIn& qd, const VecIn& zeta, const VecIn& zetad,
                                          const VecIn& W, const VecIn& y, VectorX& tau, VectorX& g,
                                          BaseMomentumRegressors& mom) {
  productsAndMomentum(model, rd, bp, q, qd, zeta, zetad, W, y, tau, g, mom, true);
}
}  // namespace zeros_kept

}  // namespace rclrc
