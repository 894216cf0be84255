#include "rclrc/learning/noise_compensation.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rclrc {

NoiseChannelGains noiseChannelGains(NoiseFilterKind kind, int order, double alpha, double lambda_d, double dt) {
  if (order != 1 && order != 2)
    throw std::invalid_argument("noiseChannelGains: filter order must be 1 or 2, got " + std::to_string(order));
  if (!(alpha > 0.0) || !(dt > 0.0) || !std::isfinite(alpha) || !std::isfinite(dt) ||
      (kind == NoiseFilterKind::Ddf && (!(lambda_d > 0.0) || !std::isfinite(lambda_d))))
    throw std::invalid_argument("noiseChannelGains: alpha, lambda_d and dt must be finite and > 0");
  // The filters' own recursions (filtered_regressor.cpp, a uniform step) driven by one unit sample at k = 0 on
  // each channel: u (the Φ1 input), v (the viscous column), w (the torque of the step's measurement).
  const double g = -std::expm1(-alpha * dt), ad = g / dt;
  const double gd = kind == NoiseFilterKind::Ddf ? -std::expm1(-lambda_d * dt) : 0.0;
  const double slowest = kind == NoiseFilterKind::Ddf ? std::min(alpha, lambda_d) : alpha;
  const long steps = static_cast<long>(std::ceil(80.0 / (slowest * dt))) + 16;  // e^{-80}: below rounding
  double X = 0.0, Xv = 0.0, T1 = 0.0, z1 = 0.0, zv = 0.0, zt = 0.0;  // states (first stage, second stage)
  double u_prev = 0.0, v_prev = 0.0, w_prev = 0.0, ph_prev = 0.0, dd = 0.0;
  NoiseChannelGains out;
  for (long k = 0; k < steps; ++k) {
    const double u = k == 0 ? 1.0 : 0.0, v = u, w = u;
    double y1 = 0.0, yv = 0.0;
    if (kind == NoiseFilterKind::AccelerationFree) {
      X += g * (-ad * u_prev - X);  // X_k = X_k-1 + g(−α_d Φ1_k-1 − X_k-1)
      Xv += g * (0.5 * (v_prev + v) - Xv);
      y1 = ad * u + X;
      yv = Xv;
    } else {  // Φ_f,k = Φ_f,k-1 + g(ph_k-1 − Φ_f,k-1), ph_k = λ_d(u_k − z_k), z_k = z_k-1 + g_d(u_k-1 − z_k-1)
      X += g * (ph_prev - X);
      Xv += g * (v_prev - Xv);
      dd += gd * (u_prev - dd);
      ph_prev = lambda_d * (u - dd);
      y1 = X;
      yv = Xv;
    }
    T1 += g * (w_prev - T1);  // τ_f,k = τ_f,k-1 + g(τ_k-1 − τ_f,k-1)
    double yt = T1;
    if (order == 2) {
      z1 += g * (y1 - z1);
      zv += g * (yv - zv);
      zt += g * (yt - zt);
      y1 = z1;
      yv = zv;
      yt = zt;
    }
    out.s11 += y1 * y1;
    out.s12 += y1 * yv;
    out.s22 += yv * yv;
    out.cross += y1 * yt;
    u_prev = u;
    v_prev = v;
    w_prev = w;
  }
  return out;
}

void checkQdNoise(const VectorX& sigma, int n, const char* name) {
  if (n >= 0 && sigma.size() != n)
    throw std::invalid_argument(std::string(name) + ": expected " + std::to_string(n) + " entries, got " +
                                std::to_string(sigma.size()));
  for (Eigen::Index j = 0; j < sigma.size(); ++j)
    if (!std::isfinite(sigma[j]) || sigma[j] < 0.0 || sigma[j] > 1e3)
      throw std::invalid_argument(std::string(name) + "[" + std::to_string(j) +
                                  "]: must be a finite number in [0, 1e3]");
}

void addTrackingNoiseMean(const Model& model, const VectorX& sigma, int m, const Eigen::Ref<const VectorX>& qd,
                          VectorX& tracking) noexcept {
  const int n = model.dof();
  for (int j = 0; j < n; ++j) {
    const double s2 = sigma[j] * sigma[j];
    tracking[m + j] += s2;                                      // viscous column q̇_j
    tracking[m + n + j] += s2 * model.coulombSlope(j, qd[j]);   // Coulomb column s(q̇_j), Stein
  }
}

std::unique_ptr<QdNoiseCompensation> makeQdNoiseCompensation(const Model& model, const BaseParameters& bp,
                                                             const VectorX& sigma, NoiseFilterKind kind, int order,
                                                             double alpha, double lambda_d, double dt) {
  if (sigma.size() == 0) return nullptr;
  checkQdNoise(sigma, model.dof());
  if (!(sigma.maxCoeff() > 0.0)) return nullptr;
  return std::make_unique<QdNoiseCompensation>(model, bp, sigma, noiseChannelGains(kind, order, alpha, lambda_d, dt));
}

QdNoiseCompensation::QdNoiseCompensation(const Model& model, const BaseParameters& bp, const VectorX& sigma,
                                         const NoiseChannelGains& gains)
    : model_(model),
      bp_(bp),
      sigma_(sigma),
      e_(VectorX::Zero(model.dof())),
      g_(gains),
      n_(model.dof()),
      m_(bp.m),
      N_(bp.m + 3 * model.dof()),
      rd_(model),
      a_(MatrixX::Zero(model.dof(), bp.m)),
      Z_(MatrixX::Zero(model.dof() + 1, bp.m + 3 * model.dof())),
      D2_(MatrixX::Zero(model.dof(), bp.m)) {
  checkQdNoise(sigma_, n_);
  if (!(g_.s11 > 0.0) || !std::isfinite(g_.s11) || !std::isfinite(g_.s12) || !std::isfinite(g_.s22))
    throw std::invalid_argument("QdNoiseCompensation: channel gains must be finite with s11 > 0");
  r11_ = std::sqrt(g_.s11);
  r12_ = g_.s12 / r11_;
  r22_ = std::sqrt(std::max(0.0, g_.s22 - r12_ * r12_));  // Cauchy–Schwarz: s12² ≤ s11 s22
}

void QdNoiseCompensation::fillJoint(const Eigen::Ref<const VectorX>& q, int j, double scale) noexcept {
  e_.setZero();
  e_[j] = 1.0;
  momentumRegressors(model_, rd_, q, e_);  // Φ1 is linear in q̇: Φ1(q, e_j) is the channel's direction a_j
  selectColumns(bp_, rd_.Y1, a_);
  Z_.setZero();
  Z_.topLeftCorner(n_, m_) = (scale * r11_) * a_;
  Z_(j, m_ + j) = scale * r12_;   // f_v,j column: the viscous channel, correlated with Φ1's
  Z_(n_, m_ + j) = scale * r22_;  // and its own part
  selectColumns(bp_, rd_.Y2, D2_);   // Φ2(q, e_j) P_m, from the same sweep
  D2_ *= scale * scale;
}

void QdNoiseCompensation::evaluate(const Eigen::Ref<const VectorX>& q, std::int64_t k) noexcept {
  const int j = static_cast<int>(k % n_);
  fillJoint(q, j, std::sqrt(static_cast<double>(n_)) * sigma_[j]);  // one joint per sample, weight n
}

MatrixX QdNoiseCompensation::bias(const Eigen::Ref<const VectorX>& q) {
  MatrixX B = MatrixX::Zero(N_, N_);
  for (int j = 0; j < n_; ++j) {
    fillJoint(q, j, sigma_[j]);
    B.noalias() += Z_.transpose() * Z_;
  }
  return B;
}

}  // namespace rclrc
