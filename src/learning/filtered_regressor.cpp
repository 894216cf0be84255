#include "rclrc/learning/filtered_regressor.hpp"

namespace rclrc {

FilteredRegressorBase::FilteredRegressorBase(const Model& model, const BaseParameters& bp, double alpha,
                                             double dt)
    : model_(model),
      bp_(bp),
      lpf_(alpha, dt),
      n_(model.dof()),
      m_(bp.m),
      N_(bp.m + 3 * model.dof()),
      rd_(model),
      phi_f_(MatrixX::Zero(n_, N_)),
      tau_f_(VectorX::Zero(n_)) {}

AccelerationFreeFilteredRegressor::AccelerationFreeFilteredRegressor(const Model& model,
                                                                     const BaseParameters& bp, double alpha,
                                                                     double dt)
    : FilteredRegressorBase(model, bp, alpha, dt),
      X_(n_, m_),
      Xfr_(n_, 3 * n_),
      P1_(n_, m_),
      P2_(n_, m_),
      PG_(n_, m_),
      Pfr_(n_, 3 * n_),
      P1_prev_(n_, m_),
      P2_prev_(n_, m_),
      PG_prev_(n_, m_),
      Pfr_prev_(n_, 3 * n_),
      drive_(n_, m_) {}

void AccelerationFreeFilteredRegressor::update(const Eigen::Ref<const VectorX>& q,
                                               const Eigen::Ref<const VectorX>& qd,
                                               const Eigen::Ref<const VectorX>& tau_prev,
                                               double step) noexcept {
  const double g = lpf_.gainFor(step);
  const double ad = step == lpf_.dt() ? lpf_.alphaDiscrete() : g / step;
  // Φ1, Φ2, Φ_G of the new sample, projected to base parameters (column selection by P_m).
  momentumRegressors(model_, rd_, q, qd);
  selectColumns(bp_, rd_.Y1, P1_);
  selectColumns(bp_, rd_.Y2, P2_);
  selectColumns(bp_, rd_.YG, PG_);
  Pfr_ = frictionRegressor(model_, rd_, qd);
  if (!initialized_) {
    X_ = -ad * P1_;  // carries the −w(t) Φ1(0) term (E1/E2)
    a_rep_ = ad;
    Xfr_.setZero();
    tau_f_.setZero();
    initialized_ = true;
  } else {
    // Drive over the period just measured: −α_d Φ1_{k-1} − ½(Φ2_{k-1}+Φ2_k) + ½(Φ_G,k-1 + Φ_G,k).
    drive_ = -ad * P1_prev_ - 0.5 * (P2_prev_ + P2_) + 0.5 * (PG_prev_ + PG_);
    LowPassFilter::blend(X_, drive_, g);
    if (a_rep_ != ad) {  // a new step length: re-express y = a Φ1 P_m + X with the new α_d (header)
      X_ += ((1.0 - g) * (a_rep_ - ad)) * P1_prev_;
      a_rep_ = ad;
    }
    LowPassFilter::blend(Xfr_, 0.5 * (Pfr_prev_ + Pfr_), g);
    LowPassFilter::blend(tau_f_, tau_prev, g);
  }
  phi_f_.leftCols(m_) = ad * P1_ + X_;
  phi_f_.rightCols(3 * n_) = Xfr_;
  P1_prev_.swap(P1_);
  P2_prev_.swap(P2_);
  PG_prev_.swap(PG_);
  Pfr_prev_.swap(Pfr_);
}

DdfFilteredRegressor::DdfFilteredRegressor(const Model& model, const BaseParameters& bp, double alpha,
                                           double lambda_d, double dt)
    : FilteredRegressorBase(model, bp, alpha, dt),
      ddf_(lambda_d, dt, model.dof()),
      qdd_hat_(VectorX::Zero(model.dof())),
      qd_prev_(VectorX::Zero(model.dof())),
      phi_prev_(MatrixX::Zero(model.dof(), bp.m + 3 * model.dof())) {}

void DdfFilteredRegressor::update(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                                  const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
  if (!initialized_) {
    ddf_.reset(qd);
    phi_f_.setZero();
    tau_f_.setZero();
  } else {
    const double g = lpf_.gainFor(step);
    LowPassFilter::blend(phi_f_, phi_prev_, g);
    LowPassFilter::blend(tau_f_, tau_prev, g);
    ddf_.update(qd_prev_, step);  // z_k = e^{-λ_d Δt} z_k-1 + (1 - e^{-λ_d Δt}) q̇_k-1, once Δt is known
  }
  ddf_.estimate(qd, qdd_hat_);
  qd_prev_ = qd;
  // [Φ(q, q̇, q̇, q̈̂) P_m, Φ_fric(q̇)]: the regressor of M q̈ + C q̇ + G + F with the estimated acceleration.
  controlRegressor(model_, rd_, bp_, q, qd, qd, qdd_hat_, phi_prev_);
  initialized_ = true;
}

SecondOrderFilteredRegressor::SecondOrderFilteredRegressor(std::unique_ptr<FilteredRegressorBase> first,
                                                           const Model& model, const BaseParameters& bp,
                                                           double alpha, double dt)
    : FilteredRegressorBase(model, bp, alpha, dt), first_(std::move(first)) {}

void SecondOrderFilteredRegressor::update(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                                          const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
  first_->update(q, qd, tau_prev, step);
  if (!initialized_) {  // the first stage starts at Φ_f⁽¹⁾ = 0, τ_f⁽¹⁾ = 0 (up to the E1/E2 term): so does this one
    phi_f_ = first_->phiF();
    tau_f_ = first_->tauF();
    initialized_ = true;
    return;
  }
  const double g = lpf_.gainFor(step);
  LowPassFilter::blend(phi_f_, first_->phiF(), g);
  LowPassFilter::blend(tau_f_, first_->tauF(), g);
}

void SecondOrderFilteredRegressor::reset() noexcept {
  first_->reset();
  initialized_ = false;
}

}  // namespace rclrc
