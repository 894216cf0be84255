#include "rclrc/learning/filtered_regressor.hpp"

#include "kernels.hpp"
#include "../regressors/zeros_kept.hpp"

namespace rclrc {

namespace {
// out = s + g (u − s) over Φ_f (n × N, N = m + 3n): its n × m link part in one pass, and of its friction columns
// the diagonals alone, their other entries being +0 in s, u and out (the buffers are zero-initialized and no pass
// writes there; kernels::blendFrictionDiagonals).
void blendPhi(int n, int m, const MatrixX& s, const MatrixX& u, double g, MatrixX& out) noexcept {
  const long link = static_cast<long>(n) * m;
  kernels::blend(link, s.data(), u.data(), g, out.data());
  kernels::blendFrictionDiagonals(n, s.data() + link, u.data() + link, g, out.data() + link);
}
}  // namespace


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
      phi_next_(MatrixX::Zero(n_, N_)),
      tau_f_(VectorX::Zero(n_)),
      tau_next_(VectorX::Zero(n_)) {}

AccelerationFreeFilteredRegressor::AccelerationFreeFilteredRegressor(const Model& model,
                                                                     const BaseParameters& bp, double alpha,
                                                                     double dt)
    : FilteredRegressorBase(model, bp, alpha, dt),
      X_(n_, m_),
      Xfr_(MatrixX::Zero(n_, 3 * n_)),  // zeros off the diagonals, which the friction pass never writes
      X_next_(n_, m_),
      Xfr_next_(MatrixX::Zero(n_, 3 * n_)),
      cur_(n_, m_),
      prev_(n_, m_) {}

void AccelerationFreeFilteredRegressor::prepare(const Eigen::Ref<const VectorX>& q,
                                                const Eigen::Ref<const VectorX>& qd,
                                                const Eigen::Ref<const VectorX>& tau_prev,
                                                double step) noexcept {
  // Φ1, Φ2, Φ_G of the new sample, projected to base parameters (column selection by P_m). cur_ and prev_ are
  // zero-initialized and written only by these passes (and by the Φ2 noise mean's subtraction, of the same
  // structure): their zeros below each joint stay in place (zeros_kept.hpp).
  zeros_kept::baseMomentumRegressors(model_, rd_, bp_, q, qd, cur_);
  prepareGiven(q, qd, tau_prev, step);
}

void AccelerationFreeFilteredRegressor::prepareGiven(const Eigen::Ref<const VectorX>& q,
                                                     const Eigen::Ref<const VectorX>& /*qd*/,
                                                     const Eigen::Ref<const VectorX>& tau_prev,
                                                     double step) noexcept {
  const double g = lpf_.gainFor(step);
  const double ad = step == lpf_.dt() ? lpf_.alphaDiscrete() : g / step;
  if (noise_) {  // q̇ noise: E[Φ2(q, q̇ + ν)] = Φ2(q, q̇) + Σ σ_j² Φ2(q, e_j) (noise_compensation.hpp)
    noise_->evaluate(q, samples_);
    cur_.P2 -= noise_->phi2Mean();
  }
  if (!initialized_) {
    X_next_ = -ad * cur_.P1;  // carries the −w(t) Φ1(0) term (E1/E2)
    Xfr_next_.setZero();
    tau_next_.setZero();
    phi_next_.leftCols(m_) = ad * cur_.P1 + X_next_;
    phi_next_.rightCols(3 * n_).setZero();  // = Xfr_next_
  } else {
    // Drive over the period just measured, blended into X, and the new Φ_f columns in one pass over the n × m
    // elements (−α_d Φ1_{k-1} − ½(Φ2_{k-1}+Φ2_k) + ½(Φ_G,k-1 + Φ_G,k), then α_d Φ1_k + X); a new step length
    // re-expresses y = a Φ1 P_m + X with the new α_d (header). Then the friction columns' trapezoid, written
    // into the last 3n columns of Φ_f too: on their diagonals, the only nonzeros (the rest stays +0).
    const bool restate = a_rep_ != ad;
    kernels::driveAndBlend(static_cast<long>(n_) * m_, ad, g, restate, (1.0 - g) * (a_rep_ - ad), prev_.P1.data(),
                           prev_.P2.data(), cur_.P2.data(), prev_.PG.data(), cur_.PG.data(), cur_.P1.data(),
                           X_.data(), X_next_.data(), phi_next_.data());
    kernels::blendMeanFrictionDiagonals(n_, Xfr_.data(), prev_.Pfr.data(), cur_.Pfr.data(), g, Xfr_next_.data(),
                                        phi_next_.data() + static_cast<long>(n_) * m_);
    blendInto(tau_next_, tau_f_, tau_prev, g);
  }
  a_next_ = ad;
}

void AccelerationFreeFilteredRegressor::commit() noexcept {
  X_.swap(X_next_);
  Xfr_.swap(Xfr_next_);
  a_rep_ = a_next_;
  prev_.swap(cur_);
  ++samples_;
  commitBase();
}

void AccelerationFreeFilteredRegressor::reset() noexcept {
  samples_ = 0;
  initialized_ = false;
}

DdfFilteredRegressor::DdfFilteredRegressor(const Model& model, const BaseParameters& bp, double alpha,
                                           double lambda_d, double dt)
    : FilteredRegressorBase(model, bp, alpha, dt),
      ddf_(lambda_d, dt, model.dof()),
      ddf_next_(lambda_d, dt, model.dof()),
      qdd_hat_(VectorX::Zero(model.dof())),
      qdd_next_(VectorX::Zero(model.dof())),
      qd_prev_(VectorX::Zero(model.dof())),
      qd_next_(VectorX::Zero(model.dof())),
      phi_prev_(MatrixX::Zero(model.dof(), bp.m + 3 * model.dof())),
      phi_prev_next_(MatrixX::Zero(model.dof(), bp.m + 3 * model.dof())) {}

void DdfFilteredRegressor::prepare(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                                   const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
  prepareWith(q, qd, tau_prev, step, false);
}

void DdfFilteredRegressor::prepareGiven(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                                        const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
  prepareWith(q, qd, tau_prev, step, true);
}

void DdfFilteredRegressor::prepareWith(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                                       const Eigen::Ref<const VectorX>& tau_prev, double step,
                                       bool transforms_given) noexcept {
  ddf_next_ = ddf_;  // n doubles, equal sizes: no allocation
  if (!initialized_) {
    ddf_next_.reset(qd);
    phi_next_.setZero();
    tau_next_.setZero();
  } else {
    const double g = lpf_.gainFor(step);
    blendPhi(n_, m_, phi_f_, phi_prev_, g, phi_next_);
    blendInto(tau_next_, tau_f_, tau_prev, g);
    ddf_next_.update(qd_prev_, step);  // z_k = e^{-λ_d Δt} z_k-1 + (1 - e^{-λ_d Δt}) q̇_k-1, once Δt is known
  }
  ddf_next_.estimate(qd, qdd_next_);
  qd_next_ = qd;
  // [Φ(q, q̇, q̇, q̈̂) P_m, Φ_fric(q̇)]: the regressor of M q̈ + C q̇ + G + F with the estimated acceleration, into
  // a buffer zero-initialized and written only by these passes (zeros_kept.hpp).
  if (transforms_given)  // rd_.X_up: the caller's transforms of this q (transformsInput())
    zeros_kept::controlRegressorGivenTransforms(model_, rd_, bp_, qd, qd, qdd_next_, phi_prev_next_);
  else
    zeros_kept::controlRegressor(model_, rd_, bp_, q, qd, qd, qdd_next_, phi_prev_next_);
}

void DdfFilteredRegressor::commit() noexcept {
  ddf_ = ddf_next_;  // n doubles, equal sizes: no allocation
  qdd_hat_.swap(qdd_next_);
  qd_prev_.swap(qd_next_);
  phi_prev_.swap(phi_prev_next_);
  commitBase();
}

SecondOrderFilteredRegressor::SecondOrderFilteredRegressor(std::unique_ptr<FilteredRegressorBase> first,
                                                           const Model& model, const BaseParameters& bp,
                                                           double alpha, double dt)
    : FilteredRegressorBase(model, bp, alpha, dt), first_(std::move(first)) {}

void SecondOrderFilteredRegressor::prepare(const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& qd,
                                           const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
  first_->prepare(q, qd, tau_prev, step);
  blendFirst(step);
}

void SecondOrderFilteredRegressor::prepareGiven(const Eigen::Ref<const VectorX>& q,
                                                const Eigen::Ref<const VectorX>& qd,
                                                const Eigen::Ref<const VectorX>& tau_prev, double step) noexcept {
  first_->prepareGiven(q, qd, tau_prev, step);
  blendFirst(step);
}

void SecondOrderFilteredRegressor::blendFirst(double step) noexcept {
  if (!initialized_) {  // the first stage starts at Φ_f⁽¹⁾ = 0, τ_f⁽¹⁾ = 0 (up to the E1/E2 term): so does this one
    phi_next_ = first_->candidatePhiF();
    tau_next_ = first_->candidateTauF();
    return;
  }
  const double g = lpf_.gainFor(step);
  blendPhi(n_, m_, phi_f_, first_->candidatePhiF(), g, phi_next_);
  blendInto(tau_next_, tau_f_, first_->candidateTauF(), g);
}

void SecondOrderFilteredRegressor::commit() noexcept {
  first_->commit();
  commitBase();
}

void SecondOrderFilteredRegressor::reset() noexcept {
  first_->reset();
  initialized_ = false;
}

}  // namespace rclrc
