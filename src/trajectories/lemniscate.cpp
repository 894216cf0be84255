#include "rclrc/trajectories/lemniscate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/trajectories/common.hpp"

namespace rclrc {

namespace {

// Pose error e_x = [e_o; p_d - p] of the flange (after forwardKinematics / flangeJacobian).
Vec6 poseError(const Data& d, const Vec3& p_d, const Mat3& R_d) {
  const Eigen::Quaterniond dq(R_d * d.X_0f.rotation().transpose());
  Vec6 e;
  e.head<3>() = (dq.w() >= 0.0 ? 2.0 : -2.0) * dq.vec();
  e.tail<3>() = p_d - d.X_0f.translation();
  return e;
}

// J⁺ and the nullspace projector applied to vectors, from one factor of JJᵀ + λ²I.
struct PseudoInverse {
  Eigen::LDLT<Mat6> ldlt;
  void factor(const Data& d, double damping) {
    Mat6 A = d.J * d.J.transpose();
    A.diagonal().array() += damping * damping;
    ldlt.compute(A);
  }
  void solve(const Data& d, const Vec6& x, VectorX& out) const { out = d.J.transpose() * ldlt.solve(x); }
  // out += (I - J⁺J) z
  void addNull(const Data& d, const VectorX& z, VectorX& out) const {
    const Vec6 Jz = d.J * z;
    out += z - d.J.transpose() * ldlt.solve(Jz);
  }
};

}  // namespace

LemniscateTrajectory::LemniscateTrajectory(const Model& model, const LemniscateOptions& o) : options_(o) {
  const int n = model.dof();
  if (n < 6)
    throw std::invalid_argument("LemniscateTrajectory: a 6-D task needs n >= 6 joints, model '" + model.name +
                                "' has " + std::to_string(n));
  if (!(o.slow_period > 0.0) || !(o.fast_period > 0.0) || o.ramp_time < 0.0 || o.switch_time < 0.0 ||
      !(o.table_dt > 0.0) || o.substeps < 1 || !(o.amplitude > 0.0))
    throw std::invalid_argument(
        "LemniscateTrajectory: periods, amplitude, table_dt must be > 0, substeps >= 1");
  // Phase segments: ramp up, slow, switch, fast, ramp down (see the header).
  const double two_pi = 2.0 * std::numbers::pi;
  w_slow_ = two_pi / o.slow_period;
  w_fast_ = two_pi / o.fast_period;
  const double T1 = 3.0 * o.slow_period - 0.5 * o.ramp_time - 0.5 * o.switch_time;
  const double T2 = 2.0 * o.fast_period - 0.5 * o.switch_time - 0.5 * o.ramp_time;
  if (T1 < 0.0 || T2 < 0.0)
    throw std::invalid_argument("LemniscateTrajectory: ramp/switch times too long for the loop periods");
  const double len[5] = {o.ramp_time, T1, o.switch_time, T2, o.ramp_time};
  for (int i = 0; i < 5; ++i) t_seg_[i + 1] = t_seg_[i] + len[i];
  if (t_seg_[5] > o.duration + 1e-12)
    throw std::invalid_argument("LemniscateTrajectory: motion needs " + std::to_string(t_seg_[5]) +
                                " s, more than the duration " + std::to_string(o.duration) + " s");
  phi_seg_[1] = 0.5 * w_slow_ * o.ramp_time;
  phi_seg_[2] = phi_seg_[1] + w_slow_ * T1;
  phi_seg_[3] = phi_seg_[2] + 0.5 * (w_slow_ + w_fast_) * o.switch_time;
  phi_seg_[4] = phi_seg_[3] + w_fast_ * T2;
  phi_seg_[5] = phi_seg_[4] + 0.5 * w_fast_ * o.ramp_time;  // = 10π

  // Centre and orientation from the home posture.
  Data d(model);
  forwardKinematics(model, d, model.home);
  p_c_ = d.X_0f.translation() + o.center_offset;
  R_d_ = d.X_0f.rotation();

  // Static IK from home: Newton on the task with the nullspace part of q - q_home removed at each step, so
  // the solution has e_x = 0 and (I - J⁺J)(q - q_home) = 0 (the CLIK then starts with q̈ = 0).
  PseudoInverse pinv;
  VectorX q = model.home, dq(n), z(n), zero = VectorX::Zero(n);
  bool converged = false;
  for (int it = 0; it < 200 && !converged; ++it) {
    flangeJacobian(model, d, q, zero);
    const Vec6 e = poseError(d, p_c_, R_d_);
    pinv.factor(d, 0.0);
    pinv.solve(d, e, dq);
    z = model.home - q;
    const double null_norm = (z - d.J.transpose() * pinv.ldlt.solve(Vec6(d.J * z))).norm();
    converged = e.norm() < 1e-14 && null_norm < 1e-13;
    pinv.addNull(d, z, dq);
    q += dq;
  }
  if (!converged)
    throw std::invalid_argument("LemniscateTrajectory: static IK to the path start did not converge");
  q_start_ = q;

  // CLIK right-hand side.
  VectorX qdd_out(n), tmp(n);
  auto clik = [&](double t, const VectorX& qq, const VectorX& qqd, VectorX& qdd) {
    Vec3 p, v, a;
    path(t, p, v, a);
    flangeJacobian(model, d, qq, qqd);
    Vec6 xd_d = Vec6::Zero(), xdd_d = Vec6::Zero();
    xd_d.tail<3>() = v;
    xdd_d.tail<3>() = a;
    const Vec6 acc = xdd_d - d.Jdot_qd + o.kd * (xd_d - d.J * qqd) + o.kp * poseError(d, p, R_d_);
    pinv.factor(d, o.damping);
    pinv.solve(d, acc, qdd);
    tmp = -o.kn * (qq - model.home) - o.dn * qqd;
    pinv.addNull(d, tmp, qdd);
  };

  const long K = std::lround(o.duration / o.table_dt) + 1;
  Q_.resize(n, K);
  Qd_.resize(n, K);
  Qdd_.resize(n, K);
  VectorX qd = VectorX::Zero(n), qt(n), vt(n), k1v(n), k2v(n), k3v(n), k4v(n), k2q(n), k3q(n), k4q(n);
  const double h = o.table_dt / o.substeps;
  for (long k = 0; k < K; ++k) {
    const double tk = static_cast<double>(k) * o.table_dt;
    clik(tk, q, qd, qdd_out);
    Q_.col(k) = q;
    Qd_.col(k) = qd;
    Qdd_.col(k) = qdd_out;
    if (k + 1 == K) break;
    for (int s = 0; s < o.substeps; ++s) {
      const double t = tk + s * h;
      if (s == 0)
        k1v = qdd_out;
      else
        clik(t, q, qd, k1v);
      qt = q + (0.5 * h) * qd;
      k2q = qd + (0.5 * h) * k1v;
      clik(t + 0.5 * h, qt, k2q, k2v);
      qt = q + (0.5 * h) * k2q;
      k3q = qd + (0.5 * h) * k2v;
      clik(t + 0.5 * h, qt, k3q, k3v);
      qt = q + h * k3q;
      k4q = qd + h * k3v;
      clik(t + h, qt, k4q, k4v);
      q += (h / 6.0) * (qd + 2.0 * k2q + 2.0 * k3q + k4q);
      qd += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
  }
}

double LemniscateTrajectory::endResidual() const {
  if (Q_.cols() == 0) return 0.0;
  return std::max(Qd_.col(Q_.cols() - 1).lpNorm<Eigen::Infinity>(),
                  Qdd_.col(Q_.cols() - 1).lpNorm<Eigen::Infinity>());
}

void LemniscateTrajectory::phase(double t, double& phi, double& dphi, double& ddphi) const noexcept {
  // φ̇ on segment i: w0 + (w1 - w0) s(u); φ = φ_i + T_i [w0 u + (w1 - w0) ∫s].
  const double w_begin[5] = {0.0, w_slow_, w_slow_, w_fast_, w_fast_};
  const double w_end[5] = {w_slow_, w_slow_, w_fast_, w_fast_, 0.0};
  if (t <= 0.0) {
    phi = dphi = ddphi = 0.0;
    return;
  }
  for (int i = 0; i < 5; ++i) {
    if (t < t_seg_[i + 1]) {
      const double T = t_seg_[i + 1] - t_seg_[i];
      const double u = (t - t_seg_[i]) / T;
      const Smoothstep s = smoothstep5(u);
      const double w0 = w_begin[i], w1 = w_end[i];
      phi = phi_seg_[i] + T * (w0 * u + (w1 - w0) * smoothstep5Integral(u));
      dphi = w0 + (w1 - w0) * s.s;
      ddphi = (w1 - w0) * s.ds / T;
      return;
    }
  }
  phi = phi_seg_[5];
  dphi = ddphi = 0.0;
}

void LemniscateTrajectory::path(double t, Vec3& p, Vec3& v, Vec3& a) const noexcept {
  double phi, dphi, ddphi;
  phase(t, phi, dphi, ddphi);
  const double A = options_.amplitude;
  const double s1 = std::sin(phi), c1 = std::cos(phi), s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  p = p_c_ + Vec3(A * s1, 0.5 * A * s2, 0.0);
  v = Vec3(A * c1 * dphi, A * c2 * dphi, 0.0);
  a = Vec3(-A * s1 * dphi * dphi + A * c1 * ddphi, -2.0 * A * s2 * dphi * dphi + A * c2 * ddphi, 0.0);
}

void LemniscateTrajectory::evaluate(double t, VectorX& q, VectorX& qd, VectorX& qdd) const noexcept {
  const Eigen::Index K = Q_.cols();
  const double h = options_.table_dt;
  if (K == 0) return;
  if (t <= 0.0) {
    q = Q_.col(0);
    qd = Qd_.col(0);
    qdd = Qdd_.col(0);
    return;
  }
  const double x = t / h;
  if (x >= static_cast<double>(K - 1)) {  // clamped: rest at the last posture
    q = Q_.col(K - 1);
    qd.setZero();
    qdd.setZero();
    return;
  }
  const auto k = static_cast<Eigen::Index>(x);
  const double u = x - static_cast<double>(k);
  // Quintic Hermite through (q, h q̇, h² q̈) at both ends: C² across samples, q̇ = dq/dt, q̈ = dq̇/dt exactly.
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double H0 = 1 - 10 * u3 + 15 * u4 - 6 * u5, H1 = u - 6 * u3 + 8 * u4 - 3 * u5,
               H2 = 0.5 * (u2 - 3 * u3 + 3 * u4 - u5), H3 = 10 * u3 - 15 * u4 + 6 * u5,
               H4 = -4 * u3 + 7 * u4 - 3 * u5, H5 = 0.5 * (u3 - 2 * u4 + u5);
  const double D0 = -30 * u2 + 60 * u3 - 30 * u4, D1 = 1 - 18 * u2 + 32 * u3 - 15 * u4,
               D2 = 0.5 * (2 * u - 9 * u2 + 12 * u3 - 5 * u4), D3 = -D0, D4 = -12 * u2 + 28 * u3 - 15 * u4,
               D5 = 0.5 * (3 * u2 - 8 * u3 + 5 * u4);
  const double E0 = -60 * u + 180 * u2 - 120 * u3, E1 = -36 * u + 96 * u2 - 60 * u3,
               E2 = 0.5 * (2 - 18 * u + 36 * u2 - 20 * u3), E3 = -E0, E4 = -24 * u + 84 * u2 - 60 * u3,
               E5 = 0.5 * (6 * u - 24 * u2 + 20 * u3);
  const auto p0 = Q_.col(k), p1 = Q_.col(k + 1), v0 = Qd_.col(k), v1 = Qd_.col(k + 1), a0 = Qdd_.col(k),
             a1 = Qdd_.col(k + 1);
  const double h2 = h * h;
  q = H0 * p0 + (H1 * h) * v0 + (H2 * h2) * a0 + H3 * p1 + (H4 * h) * v1 + (H5 * h2) * a1;
  qd = (D0 / h) * p0 + D1 * v0 + (D2 * h) * a0 + (D3 / h) * p1 + D4 * v1 + (D5 * h) * a1;
  qdd = (E0 / h2) * p0 + (E1 / h) * v0 + E2 * a0 + (E3 / h2) * p1 + (E4 / h) * v1 + E5 * a1;
}

}  // namespace rclrc
