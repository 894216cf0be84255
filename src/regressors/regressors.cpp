#include "rclrc/regressors/regressors.hpp"

#include <cassert>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/base_parameters.hpp"

namespace rclrc {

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
      Sk(n),
      Tk(n) {
  for (int i = 0; i < n; ++i) S[i] = model.joints[i].motionAxis();
}


namespace {
using Row = Eigen::Matrix<double, 1, 10>;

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

// Φ[k, (i, ·)] for the carried axis z of joint k, body i's v, u, u̇ and a = u̇ − ½ v × u (the comment in regressor()).
Row slotineLiRow(const Vec6& z, const Vec6& v, const Vec6& u, const Vec6& ud, const Vec6& a, bool same) {
  if (same)  // u = v: the two cross terms are equal
    return inertiaRegressorRow(z, ud) - inertiaRegressorRow(crossMotion(v, z), v);
  return inertiaRegressorRow(z, a) -
         0.5 * (inertiaRegressorRow(crossMotion(v, z), u) + inertiaRegressorRow(crossMotion(u, z), v));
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
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < i; ++k) rd.Sk[k] = rd.X_up[i].apply(rd.Sk[k]);
    rd.Sk[i] = rd.S[i];
    const Vec6& v = rd.v[i];
    const Vec6& u = rd.u[i];
    const Vec6 a = rd.ud[i] - 0.5 * crossMotion(v, u);
    for (int k = 0; k <= i; ++k) rd.Y.block<1, 10>(k, 10 * i) = slotineLiRow(rd.Sk[k], v, u, rd.ud[i], a, same);
  }
  for (int j = 0; j < rd.n_a; ++j) rd.Y(j, 10 * n + j) = zetad[j];  // rotor: I_a,j ζ̇_j
  return rd.Y;
}

void momentumRegressors(const Model& model, RegressorData& rd, const VecIn& q, const VecIn& qd) {
  const int n = rd.n;
  assert(q.size() == n && qd.size() == n);
  computeJointTransforms(model, q, rd.X_up);
  Vec6 ag0 = Vec6::Zero();
  ag0.tail<3>() = -model.gravity;
  for (int i = 0; i < n; ++i) {
    const Transform& X = rd.X_up[i];
    rd.v[i] = (i == 0 ? Vec6::Zero() : X.apply(rd.v[i - 1])) + qd[i] * rd.S[i];
    rd.ag[i] = X.apply(i == 0 ? ag0 : rd.ag[i - 1]);
  }
  // Φ1[k,(i,l)] = s_kᵀ X* K(v_i), Φ2[k,(i,l)] = (v_k × s_k)ᵀ X* K(v_i), Φ_G[k,(i,l)] = s_kᵀ X* K(a^g_i)
  // (NOTES §3, E3): carry s_k and v_k × s_k up to body i. Blocks k > i are zero from construction and never
  // written.
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < i; ++k) {
      rd.Sk[k] = rd.X_up[i].apply(rd.Sk[k]);
      rd.Tk[k] = rd.X_up[i].apply(rd.Tk[k]);
    }
    rd.Sk[i] = rd.S[i];
    rd.Tk[i] = crossMotion(rd.v[i], rd.S[i]);
    for (int k = 0; k <= i; ++k) {
      rd.Y1.block<1, 10>(k, 10 * i) = inertiaRegressorRow(rd.Sk[k], rd.v[i]);
      rd.Y2.block<1, 10>(k, 10 * i) = inertiaRegressorRow(rd.Tk[k], rd.v[i]);
      rd.YG.block<1, 10>(k, 10 * i) = inertiaRegressorRow(rd.Sk[k], rd.ag[i]);
    }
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
  for (int i = 0; i < n; ++i) {
    rd.ag[i] = rd.X_up[i].apply(i == 0 ? ag0 : rd.ag[i - 1]);
    for (int k = 0; k < i; ++k) rd.Sk[k] = rd.X_up[i].apply(rd.Sk[k]);
    rd.Sk[i] = rd.S[i];
    for (int k = 0; k <= i; ++k) rd.YG.block<1, 10>(k, 10 * i) = inertiaRegressorRow(rd.Sk[k], rd.ag[i]);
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

void controlAndMomentumRegressors(const Model& model, RegressorData& rd, const BaseParameters& bp, const VecIn& q,
                                  const VecIn& qd, const VecIn& zeta, const VecIn& zetad, MatrixX& Y,
                                  BaseMomentumRegressors& mom) {
  const int n = rd.n, m = bp.m;
  assert(q.size() == n && qd.size() == n && zeta.size() == n && zetad.size() == n);
  assert(Y.rows() == n && Y.cols() == m + 3 * n && mom.P1.rows() == n && mom.P1.cols() == m);
  computeJointTransforms(model, q, rd.X_up);
  const bool same = (zeta.data() == qd.data()) || zeta == qd;
  // The sweeps of regressor() and momentumRegressors(), with the same expressions (hence the same rounding).
  slotineLiSweep(model, rd, qd, zeta, zetad, same, true);
  int p = 0;  // bp.selected is ascending: body i's selected columns are the run [p0, p)
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < i; ++k) {
      rd.Sk[k] = rd.X_up[i].apply(rd.Sk[k]);
      rd.Tk[k] = rd.X_up[i].apply(rd.Tk[k]);
    }
    rd.Sk[i] = rd.S[i];
    rd.Tk[i] = crossMotion(rd.v[i], rd.S[i]);
    const int p0 = p;
    while (p < m && bp.selected[static_cast<std::size_t>(p)] < 10 * (i + 1)) ++p;
    if (p == p0) continue;
    const Vec6& v = rd.v[i];
    const Vec6& u = rd.u[i];
    const Vec6 a = rd.ud[i] - 0.5 * crossMotion(v, u);
    for (int k = 0; k <= i; ++k) {
      const Vec6& z = rd.Sk[k];
      const Row y = slotineLiRow(z, v, u, rd.ud[i], a, same);
      const Row y1 = inertiaRegressorRow(z, v), y2 = inertiaRegressorRow(rd.Tk[k], v),
                yg = inertiaRegressorRow(z, rd.ag[i]);
      for (int c = p0; c < p; ++c) {
        const int l = bp.selected[static_cast<std::size_t>(c)] - 10 * i;
        Y(k, c) = y[l];
        mom.P1(k, c) = y1[l];
        mom.P2(k, c) = y2[l];
        mom.PG(k, c) = yg[l];
      }
    }
    for (int c = p0; c < p; ++c)  // rows below the body's joint: zero (a loop: a few entries, not a memset call)
      for (int k = i + 1; k < n; ++k) Y(k, c) = mom.P1(k, c) = mom.P2(k, c) = mom.PG(k, c) = 0.0;
  }
  for (; p < m; ++p) {  // armature columns 10n + j: ζ̇_j in Φ, q̇_j in Φ1, both in row j
    const int j = bp.selected[static_cast<std::size_t>(p)] - 10 * n;
    Y.col(p).setZero();
    mom.P1.col(p).setZero();
    mom.P2.col(p).setZero();
    mom.PG.col(p).setZero();
    Y(j, p) = zetad[j];
    mom.P1(j, p) = qd[j];
  }
  const MatrixX& F = frictionRegressor(model, rd, qd);
  Y.rightCols(3 * n) = F;
  mom.Pfr = F;
}

}  // namespace rclrc
