#include "rclrc/control/controller.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "rclrc/dynamics/dynamics.hpp"
#include "../learning/rank_update.hpp"
#include "../regressors/zeros_kept.hpp"

namespace rclrc {

const char* toString(Status s) {
  switch (s) {
    case Status::Ok:
      return "ok";
    case Status::BadSize:
      return "bad size: an input does not have n entries (or cmd.tau is not sized n)";
    case Status::NonFinite:
      return "non-finite input (NaN or Inf)";
    case Status::OutOfRange:
      return "measured joint speed above qd_bound (a sensor fault?); the state is unchanged";
    case Status::NonFiniteResult:
      return "the step computed a non-finite torque, filtered sample or estimate; the last valid command is "
             "returned";
  }
  return "?";
}

namespace {
// x.allFinite() and the sample's bound by the dispatched count (kernels.hpp: Eigen's allFinite and .all() over a
// comparison are scalar loops with an early exit, and GCC does not vectorize a count of comparisons at SSE2).
template <class Vec>
bool finite(const Vec& x) noexcept {
  return kernels::countBeyond(x.size(), x.data(), std::numeric_limits<double>::max()) == 0;
}
}  // namespace

Status validateInput(int n, const Measurement& meas, const Reference& ref, const Command& cmd) noexcept {
  for (const VecIn* v : {&meas.q, &meas.qd, &ref.q_d, &ref.qd_d, &ref.qdd_d})
    if (v->size() != n) return Status::BadSize;
  if (cmd.tau.size() != n) return Status::BadSize;
  for (const VecIn* v : {&meas.q, &meas.qd, &ref.q_d, &ref.qd_d, &ref.qdd_d})
    if (!finite(*v)) return Status::NonFinite;
  return Status::Ok;
}

void applyActuatorLimits(const Model& model, const ControllerConfig& c, const VectorX& tau_prev, VectorX& tau,
                         int& saturated, int& rate_limited) noexcept {
  saturated = rate_limited = 0;
  const Eigen::Index n = tau.size();
  if (c.saturate && model.limits.hasTorque())
    for (Eigen::Index j = 0; j < n; ++j) {
      const double lim = model.limits.tau_max[j];
      if (tau[j] > lim) tau[j] = lim, ++saturated;
      else if (tau[j] < -lim) tau[j] = -lim, ++saturated;
    }
  if (c.torque_rate_limit.size() == n)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double step = c.torque_rate_limit[j] * c.dt, d = tau[j] - tau_prev[j];
      if (d > step) tau[j] = tau_prev[j] + step, ++rate_limited;
      else if (d < -step) tau[j] = tau_prev[j] - step, ++rate_limited;
    }
}

namespace {
// The default measured-speed bound: 10 × the joint's velocity limit, 100 where the model has none.
VectorX speedBoundOf(const Model& model, const ControllerConfig& c) {
  if (c.qd_bound.size() == model.dof()) return c.qd_bound;
  VectorX b = VectorX::Constant(model.dof(), 100.0);
  if (model.limits.hasVelocity())
    for (int j = 0; j < model.dof(); ++j) {
      const double v = model.limits.qd_max[j];
      if (std::isfinite(v) && v > 0.0) b[j] = 10.0 * v;
    }
  return b;
}

bool withinBound(const VecIn& qd, const VectorX& bound) noexcept {
  for (Eigen::Index j = 0; j < qd.size(); ++j)
    if (!(std::abs(qd[j]) <= bound[j])) return false;
  return true;
}

// Finite and at most kMaxFilteredMagnitude (a NaN fails the comparison), by the same count as finite() above.
bool boundedSample(const MatrixX& phi, const VectorX& tau) noexcept {
  return kernels::countBeyond(phi.size(), phi.data(), kMaxFilteredMagnitude) +
             kernels::countBeyond(tau.size(), tau.data(), kMaxFilteredMagnitude) ==
         0;
}

// The config, validated before any member allocates (dt: 1e-7 gave a bare std::bad_alloc from the memory).
const ControllerConfig& checked(const ControllerConfig& c, int n, int N) {
  if (c.kind == ControllerKind::ComputedTorque || c.kind == ControllerKind::Pd)
    throw std::invalid_argument("AdaptiveController: kind must be rclrc, clrc, slotine_li or carc");
  c.validate(n, N);
  return c;
}

ExcitationMemory::Options memoryOptions(const ControllerConfig& c) {
  ExcitationMemory::Options o;
  o.dt = c.dt;
  o.window = c.tau_d;
  o.block_steps = c.block_steps;
  o.sigma = c.sigma;
  o.check_every = c.check_every;
  o.selection_margin = c.selection_margin;
  o.stages = c.spread_steps;
  o.iterations_per_push = c.iterations_per_step;
  o.max_iterations = c.max_iterations;
  o.expiry = {c.expiry_rate, c.restart_threshold, c.restart_settle};  // docs/payload.md
  return o;
}
}  // namespace

AdaptiveController::AdaptiveController(const Model& model, const ControllerConfig& config)
    : model_(model),
      cfg_(config),
      n_(model.dof()),
      bp_(computeBaseParameters(model, config.base_method)),
      rd_(model),
      memory_(model.dof(), bp_.m + 3 * model.dof(),
              memoryOptions(checked(config, model.dof(), bp_.m + 3 * model.dof()))),
      // Same stage plan for both: they trade places on adoption (finish() runs every stage of active_).
      active_(bp_.m + 3 * model.dof(), config.spread_steps >= 1 ? config.spread_steps : 1, 8, true),
      pending_(bp_.m + 3 * model.dof(), config.spread_steps >= 1 ? config.spread_steps : 1, 8, true),
      rd_y_(model) {
  m_ = bp_.m;
  N_ = m_ + 3 * n_;  // cfg_ was validated in memory_'s initializer
  if (cfg_.kind == ControllerKind::Clrc)
    filt_ = std::make_unique<DdfFilteredRegressor>(model_, bp_, cfg_.alpha, cfg_.lambda_d, cfg_.dt);
  else
    filt_ = std::make_unique<AccelerationFreeFilteredRegressor>(model_, bp_, cfg_.alpha, cfg_.dt);
  if (cfg_.filter_order == 2)
    filt_ = std::make_unique<SecondOrderFilteredRegressor>(std::move(filt_), model_, bp_, cfg_.alpha, cfg_.dt);
  if (usesMemory())
    noise_ = makeQdNoiseCompensation(model_, bp_, cfg_.qd_noise,
                                     cfg_.kind == ControllerKind::Clrc ? NoiseFilterKind::Ddf
                                                                       : NoiseFilterKind::AccelerationFree,
                                     cfg_.filter_order, cfg_.alpha, cfg_.lambda_d, cfg_.dt);
  noise_in_filter_ = filt_->setNoiseCompensation(noise_.get());
  const bool weights = usesMemory() && cfg_.reversalWeightsOn();
  weights_auto_ = weights && cfg_.reversalWeightsAuto();
  tracking_auto_ = cfg_.trackingNoiseAuto();
  if (tracking_auto_ || weights_auto_)
    qd_est_ = std::make_unique<QdNoiseEstimator>(n_, cfg_.dt);
  // A given σ_j > 0 on an exact-sign joint is refused; auto corrects only the viscous entry there (s' = 0).
  for (int j = 0; j < n_; ++j)
    if ((j < cfg_.tracking_qd_noise.size() && cfg_.tracking_qd_noise[j] > 0.0) &&
        !(model_.friction.smoothing[j] > 0.0))
      throw std::invalid_argument("tracking_qd_noise[" + std::to_string(j) + "]: joint " +
                                  std::to_string(j + 1) +
                                  " has an exact-sign Coulomb term, whose noise mean has no bounded "
                                  "correction; give the model a coulomb_smoothing > 0 or set this entry to 0");
  if (weights) {  // with auto the speeds come from σ̂ each step (prepareWeights), the constructor's 1 unused
    const double v0 = weights_auto_ ? 1.0 : cfg_.reversal_weight_speed;
    rev_ = std::make_unique<ReversalWeights>(cfg_.alpha, cfg_.dt, cfg_.filter_order, v0,
                                             cfg_.reversal_weight_power, n_);
    rev_speed_ = VectorX::Zero(n_);
  }
  if (usesMemory() && cfg_.jointWeightsOn()) {
    joint_root_ = (cfg_.joint_weights.size() ? cfg_.joint_weights : autoJointWeights(model_)).cwiseSqrt();
    row_root_ = joint_root_;
  }
  W_ = cfg_.W0;
  rhs_ = xi_ = tmpN_ = b_e_ = pending_b_ = W_next_ = gW_next_ = dW_ = VectorX::Zero(N_);
  Y_ = MatrixX::Zero(n_, N_);
  last_q_ = last_qd_ = last_qr_d_ = last_qr_dd_ = VectorX::Zero(n_);
  Ginv_ = cfg_.Gamma.llt().solve(MatrixX::Identity(N_, N_));
  Ginv_ = 0.5 * (Ginv_ + Ginv_.transpose()).eval();
  // A diagonal Γ (the default, 0.2 I) makes Γ⁻¹W an O(N) product instead of an N × N mat-vec (issue #12); the
  // same numbers, since the mat-vec adds only exact zeros to each G_ii W_i.
  ginv_diagonal_ = (Ginv_ - MatrixX(Ginv_.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0;
  ginv_diag_ = Ginv_.diagonal();
  gW_ = Ginv_ * W_;
  A_ = Ginv_;
  plain_factored_ = factorNow();
  e_ = ed_ = es_ = es_next_ = qr_d_ = qr_dd_ = tau_ = tau_prev_ = eps_ = VectorX::Zero(n_);
  qd_bound_ = speedBoundOf(model_, cfg_);
  // Projection ball around the model's own parameters (docs/safeguards.md).
  W_nom_ = trueParameters(model_);
  g_nom_ = Ginv_ * W_nom_;
  if (cfg_.projection_scale > 0.0) {
    R2_ = cfg_.projection_scale * cfg_.projection_scale * W_nom_.dot(g_nom_);
    if (!(R2_ > 0.0) || !std::isfinite(R2_))
      throw std::invalid_argument("projection_scale: the model's parameters give no projection ball (radius " +
                                  std::to_string(std::sqrt(R2_)) + "); set projection_scale: 0");
    dW_ = W_ - W_nom_;
    if (dW_.dot(gW_ - g_nom_) > R2_)
      throw std::invalid_argument("W0: outside the projection ball ||W0 - W_nom||_Gamma^-1 <= projection_scale * "
                                  "||W_nom||_Gamma^-1 (raise projection_scale or set it to 0)");
  }
}

double AdaptiveController::projectionDistance() const noexcept {
  return std::sqrt(std::max(0.0, (W_ - W_nom_).dot(gW_ - g_nom_)));
}

void AdaptiveController::project(VectorX& W, VectorX& gW) noexcept {
  if (R2_ <= 0.0) return;
  // ‖W − W_nom‖²_Γ⁻¹ from the Γ⁻¹W the law needs anyway (one pass: W − W_nom is stored only for a projection).
  const double d2 = (W - W_nom_).dot(gW - g_nom_);
  if (!(d2 > R2_)) return;
  dW_ = W - W_nom_;
  // The Γ⁻¹-metric projection onto a ball centred at W_nom is the radial one.
  W = W_nom_;
  W.noalias() += std::sqrt(R2_ / d2) * dW_;
  applyGinv(W, gW);
  ++projections_;
}

void AdaptiveController::reset() noexcept {
  filt_->reset();
  if (rev_) rev_->reset();
  if (qd_est_) qd_est_->reset();
  memory_.reset();
  W_ = cfg_.W0;
  applyGinv(W_, gW_);
  projections_ = 0;
  tau_prev_.setZero();
  A_ = Ginv_;
  plain_factored_ = factorNow();
  factored_version_ = pending_version_ = failed_version_ = -1;
  factored_excited_ = false;
}

bool AdaptiveController::factorNow(bool inverse) noexcept {
  active_.start(A_, 0.0, inverse);
  // Γ⁻¹ + TκQ is SPD (Γ⁻¹ > 0, Q ⪰ 0); in floating point it can fail only if TκQ swamps Γ⁻¹ by ~1e16.
  return active_.finish() == StagedCholesky::State::Ready;
}

const MatrixX& AdaptiveController::regressorMatrix() const noexcept {
  if (stepped_) controlRegressor(model_, rd_y_, bp_, last_q_, last_qd_, last_qr_d_, last_qr_dd_, Y_);
  return Y_;
}

const MatrixX& AdaptiveController::filteredRegressor() const noexcept {
  return filt_->phiF();
}
const VectorX& AdaptiveController::filteredTorque() const noexcept {
  return filt_->tauF();
}

VectorX AdaptiveController::trueParameters(const Model& plant) const {
  // P_p is m x 10n: a model with another joint count would be multiplied out of bounds.
  if (plant.dof() != n_)
    throw std::invalid_argument("trueParameters: expected " + std::to_string(n_) + " joints, got " +
                                std::to_string(plant.dof()));
  VectorX W(N_);
  W << bp_.P_p * plant.inertialParameters(), plant.frictionParameters();
  return W;
}

Status AdaptiveController::step(const Measurement& meas, const Reference& ref, Command& cmd) noexcept {
  Status st = validateInput(n_, meas, ref, cmd);
  if (st == Status::Ok && !withinBound(meas.qd, qd_bound_)) st = Status::OutOfRange;
  if (st != Status::Ok) {
    if (cmd.tau.size() == n_) cmd.tau = tau_prev_;
    return st;
  }
  const auto& L = cfg_.Lambda;
  e_ = ref.q_d - meas.q;
  ed_ = ref.qd_d - meas.qd;
  es_next_ = ed_ + L.cwiseProduct(e_);
  qr_d_ = ref.qd_d + L.cwiseProduct(e_);
  qr_dd_ = ref.qdd_d + L.cwiseProduct(ed_);
  // Control law (10) τ = K_c e_s + Y Ŵ with Y = [Φ(q, q̇, q̇_r, q̈_r) P_m, Φ_fric(q̇)], and the tracking term Yᵀe_s,
  // both without forming Y (O(n), issue #12); in the same pass the filter's Φ1, Φ2, Φ_G of this (q, q̇) when it
  // takes them (RCLRC's filters), else the joint transforms of this q when it takes those (CLRC's DDF filter, for
  // its regressor with q̈̂).
  const bool filtered = cfg_.kind != ControllerKind::SlotineLi;
  BaseMomentumRegressors* mom = filtered ? filt_->momentumInput() : nullptr;
  std::vector<Transform>* xs = filtered && !mom ? filt_->transformsInput() : nullptr;
  tau_ = cfg_.K_c.cwiseProduct(es_next_);
  if (mom)  // the acceleration-free filter's own buffer, whose zeros below each joint stay in place (zeros_kept.hpp)
    zeros_kept::controlProductsAndMomentumRegressors(model_, rd_, bp_, meas.q, meas.qd, qr_d_, qr_dd_, W_,
                                                     es_next_, tau_, tmpN_, *mom);
  else
    controlProducts(model_, rd_, bp_, meas.q, meas.qd, qr_d_, qr_dd_, W_, es_next_, tau_, tmpN_);
  if (xs) std::copy(rd_.X_up.begin(), rd_.X_up.end(), xs->begin());  // n transforms, no allocation
  if (qd_est_) qd_est_->prepare(meas.qd);  // σ̂ from this and the last two q̇
  if (tracking_auto_) {  // the noise mean of Yᵀe_s, with σ̂
    addTrackingNoiseMean(model_, qd_est_->candidateSigma(), m_, meas.qd, tmpN_);
  } else if (cfg_.tracking_qd_noise.size()) {  // the same with σ given (all-zero σ adds exact zeros)
    addTrackingNoiseMean(model_, cfg_.tracking_qd_noise, m_, meas.qd, tmpN_);
  }
  // Learns from the torque applied over the last period (the limited command); nothing is committed unless
  // the torque and everything adapt() computes are finite.
  if (!finite(tau_) || !finite(tmpN_) || !adapt(meas, tau_prev_, mom != nullptr || xs != nullptr)) {
    cmd.tau = tau_prev_;
    return Status::NonFiniteResult;
  }
  if (qd_est_) qd_est_->commit();
  es_.swap(es_next_);
  last_q_ = meas.q;
  last_qd_ = meas.qd;
  last_qr_d_.swap(qr_d_);
  last_qr_dd_.swap(qr_dd_);
  stepped_ = true;
  applyActuatorLimits(model_, cfg_, tau_prev_, tau_, cmd.saturated, cmd.rate_limited);
  tau_prev_ = tau_;
  cmd.tau = tau_;
  return Status::Ok;
}

Status AdaptiveController::learn(const Measurement& meas, const Eigen::Ref<const VectorX>& tau_applied,
                                 LearnMode mode) noexcept {
  if (meas.q.size() != n_ || meas.qd.size() != n_ || tau_applied.size() != n_) return Status::BadSize;
  if (!meas.q.allFinite() || !meas.qd.allFinite() || !tau_applied.allFinite()) return Status::NonFinite;
  if (!withinBound(meas.qd, qd_bound_)) return Status::OutOfRange;
  if (qd_est_) qd_est_->prepare(meas.qd);  // σ̂ follows every sample taken, in either mode
  if (mode == LearnMode::FiltersOnly) {
    if (cfg_.kind != ControllerKind::SlotineLi) {
      filt_->prepare(meas.q, meas.qd, tau_applied, cfg_.dt);
      if (!boundedSample(filt_->candidatePhiF(), filt_->candidateTauF())) return Status::NonFiniteResult;
      filt_->commit();
      if (rev_) {  // the weights' filter stays in step with the regressor's
        prepareWeights(meas.qd);
        rev_->commit();
      }
    }
    if (qd_est_) qd_est_->commit();
    return Status::Ok;
  }
  tmpN_.setZero();  // no reference: the tracking term is off
  if (!adapt(meas, tau_applied, false)) return Status::NonFiniteResult;
  if (qd_est_) qd_est_->commit();
  return Status::Ok;
}

void AdaptiveController::prepareWeights(const Eigen::Ref<const VectorX>& qd) noexcept {
  if (weights_auto_) {  // v_0,j = k σ̂_j, σ̂ prepared for this sample (step, learn)
    rev_speed_ = cfg_.reversal_weight_noise_factor * qd_est_->candidateSigma();
    rev_->prepare(qd, cfg_.dt, rev_speed_);
  } else {
    rev_->prepare(qd, cfg_.dt);
  }
}

bool AdaptiveController::adapt(const Measurement& meas, const Eigen::Ref<const VectorX>& tau_applied,
                               bool input_given) noexcept {
  // Filtered regressor of the period just measured, with the torque applied over it: prepared, checked, and
  // committed at the end with the new estimate.
  const bool filtered = cfg_.kind != ControllerKind::SlotineLi;
  if (filtered) {
    if (input_given)  // step() filled momentumInput() or transformsInput() for this (q, q̇)
      filt_->prepareGiven(meas.q, meas.qd, tau_applied, cfg_.dt);
    else
      filt_->prepare(meas.q, meas.qd, tau_applied, cfg_.dt);
    if (!boundedSample(filt_->candidatePhiF(), filt_->candidateTauF())) return false;
  }
  const MatrixX& phiF = filt_->candidatePhiF();
  const VectorX& tauF = filt_->candidateTauF();
  const double T = cfg_.dt, kappa = cfg_.kappa;
  if (!cfg_.explicit_update) {  // the part of the law's right-hand side known before the memory takes the sample
    rhs_ = gW_ + T * tmpN_;  // Γ⁻¹ Ŵ_k (computed when Ŵ_k was) + T(…): one pass, the bits of = and +=
    if (!finite(rhs_)) return false;
  }
  const bool accept = meas.qd.norm() >= cfg_.accept_min_speed;
  // With the q̇-noise compensation each sample brings its bias correction Z (C += T(Φ_fᵀΦ_f − ZᵀZ)).
  if (noise_ && !noise_in_filter_) noise_->evaluate(meas.q, memory_.pushes());  // else prepare() did
  // Rows near a reversal weighted down (ReversalWeights) and each joint's rows by its weight ω_j
  // (joint_weights): the memory takes D^½ Φ_f, D^½ τ_f, weighted inside its rank update (no copy); with every
  // weight exactly 1 the rows go unweighted (the same bits).
  if (rev_) prepareWeights(meas.qd);
  const VectorX* rows = rev_ && !rev_->unit() ? &rev_->rootWeights() : nullptr;
  if (joint_root_.size()) {
    if (rows) {
      row_root_ = rows->cwiseProduct(joint_root_);  // sized at construction: no allocation
      rows = &row_root_;
    } else {
      rows = &joint_root_;
    }
  }
  const bool selected = usesMemory() && memory_.push(phiF, tauF, accept,
                                                     noise_ ? &noise_->lastRows() : nullptr, rows);
  // PD guard: a compensated Θ_k can be indefinite, so before IE (no certified Θ_e) the law uses no window data.
  const bool guarded = noise_ && !memory_.excited();

  if (cfg_.explicit_update) {
    if (guarded) {
      xi_.setZero();
    } else if (usesMemory()) {
      memory_.xi(W_, xi_);
    } else if (cfg_.kind == ControllerKind::Carc) {
      eps_ = tauF;
      eps_.noalias() -= phiF * W_;  // ε of eq. (8)
      xi_.noalias() = phiF.transpose() * eps_;
    } else {
      xi_.setZero();
    }
    tmpN_ += kappa * xi_;
    W_next_ = W_;
    W_next_.noalias() += T * cfg_.Gamma * tmpN_;
  } else {
    // Semi-implicit law (NOTES §7): refactor Γ⁻¹ + TκQ only when Q changes.
    const VectorX* b = nullptr;
    bool refactor = false, refactor_inverse = false;
    if (usesMemory()) {
      const bool ex = memory_.excited();
      if (guarded) {  // before IE with the compensation: Γ⁻¹ alone (the Slotine–Li step), factored once
        if (!plain_factored_) {
          A_ = Ginv_;
          refactor = true;
        }
        factored_excited_ = false;
      } else if (!ex) {  // before IE: ξ = N_k − Θ_k Ŵ, a new matrix every step
        A_ = Ginv_;
        A_.noalias() += (T * kappa) * memory_.theta();
        b = &memory_.n();
        refactor = true;
        factored_excited_ = false;
      } else if (!factored_excited_) {  // first step after IE: factor in full (L⁻¹ follows, as for staged ones)
        // The lower triangle only: all the Cholesky reads (and all of Θ_e a selection leaves).
        A_.triangularView<Eigen::Lower>() = Ginv_ + (T * kappa) * memory_.thetaELower();
        b_e_ = memory_.nE();
        refactor = true;
        refactor_inverse = true;
        factored_excited_ = true;
        factored_version_ = memory_.selectionVersion();
        b = &b_e_;
      } else {
        // A newer (Θ_e, N_e): factor Γ⁻¹ + TκΘ_e in stages from the step after its selection on (the
        // selecting step already ran the check's last inverse iterations), then switch; the pair in use
        // stays consistent (b_e_ is the N_e of the factored Θ_e).
        const std::int64_t v = memory_.selectionVersion();
        if (pending_version_ < 0 && !selected && factored_version_ != v && failed_version_ != v) {
          A_.triangularView<Eigen::Lower>() = Ginv_ + (T * kappa) * memory_.thetaELower();  // lower: as above
          pending_.start(A_, 0.0, true);  // L⁻¹ after adoption: this factor serves many steps
          pending_b_ = memory_.nE();
          pending_version_ = v;
        }
        if (pending_version_ >= 0) {
          const StagedCholesky::State ps = pending_.advance();
          if (ps == StagedCholesky::State::Ready) {
            std::swap(active_, pending_);  // moves of the buffers: no allocation
            b_e_.swap(pending_b_);
            factored_version_ = pending_version_;
            pending_version_ = -1;
          } else if (ps == StagedCholesky::State::Failed) {  // not reachable: Γ⁻¹ + TκΘ_e is SPD
            failed_version_ = pending_version_;              // keep the current pair; do not retry this Θ_e
            pending_version_ = -1;
          }
        } else if (!memory_.evaluating()) {
          // Neither a newer factor nor a spread check in progress (the periods that do the least): the factor
          // in use forms its L⁻¹, a stage a period. The solve then takes two mat-vecs (it changes rounding
          // only). A newer selection starts its factor without waiting. In the selecting period (its check's
          // last inverse iterations, the heaviest of the filling, docs/speed.md) the stage is deferred: the
          // next period starts the new Θ_e's factor, which replaces this one before it takes another stage,
          // so the stage would be wasted unless it completes L⁻¹ (then it runs; the same bits either way).
          active_.advanceInverse(selected);
        }
        b = &b_e_;
      }
    } else if (cfg_.kind == ControllerKind::Carc) {
      // Q = Φ_fᵀ Φ_f as a rank-n update of the lower triangle (all the Cholesky reads).
      xi_.noalias() = phiF.transpose() * tauF;
      b = &xi_;
      A_ = Ginv_;
      kernels::rankUpdateLower(A_, phiF, T * kappa);
      refactor = true;
    }
    if (refactor && !factorNow(refactor_inverse)) {
      plain_factored_ = false;
      return false;
    }
    if (refactor) plain_factored_ = guarded;
    else if (usesMemory() && !guarded) plain_factored_ = false;  // a staged factor may have been adopted
    if (b) W_next_ = rhs_ + (T * kappa) * *b;  // one pass, the bits of = and +=
    else W_next_ = rhs_;
    active_.solveInPlace(W_next_);
  }
  if (!finite(W_next_)) return false;
  applyGinv(W_next_, gW_next_);  // the next step's Γ⁻¹Ŵ, and the projection's metric
  if (!finite(gW_next_)) return false;
  project(W_next_, gW_next_);
  // Commit: the filters' prepared sample and the new estimate.
  if (filtered) filt_->commit();
  if (rev_) rev_->commit();
  W_.swap(W_next_);
  gW_.swap(gW_next_);
  return true;
}

ModelBasedController::ModelBasedController(const Model& model, const ControllerConfig& config)
    : model_(model), cfg_(config), data_(model) {
  const int n = model.dof();
  if (cfg_.kind != ControllerKind::ComputedTorque && cfg_.kind != ControllerKind::Pd)
    throw std::invalid_argument("ModelBasedController: kind must be computed_torque or pd");
  if (cfg_.Lambda.size() != n || cfg_.K_c.size() != n)
    throw std::invalid_argument("ModelBasedController: Lambda and K_c need " + std::to_string(n) +
                                " entries");
  e_ = ed_ = es_ = a_ = tau_prev_ = VectorX::Zero(n);
  if (cfg_.qd_bound.size() != 0 && cfg_.qd_bound.size() != n)
    throw std::invalid_argument("ModelBasedController: qd_bound needs " + std::to_string(n) + " entries");
  qd_bound_ = speedBoundOf(model, cfg_);
}

Status ModelBasedController::step(const Measurement& meas, const Reference& ref, Command& cmd) noexcept {
  Status st = validateInput(model_.dof(), meas, ref, cmd);
  if (st == Status::Ok && !withinBound(meas.qd, qd_bound_)) st = Status::OutOfRange;
  if (st != Status::Ok) {
    if (cmd.tau.size() == model_.dof()) cmd.tau = tau_prev_;
    return st;
  }
  const auto& L = cfg_.Lambda;
  e_ = ref.q_d - meas.q;
  ed_ = ref.qd_d - meas.qd;
  if (cfg_.kind == ControllerKind::Pd) {
    es_ = ed_ + L.cwiseProduct(e_);
    cmd.tau = cfg_.K_c.cwiseProduct(es_);
  } else {
    a_ = ref.qdd_d + 2.0 * L.cwiseProduct(ed_) + L.cwiseProduct(L).cwiseProduct(e_);
    cmd.tau = inverseDynamics(model_, data_, meas.q, meas.qd, a_);
  }
  if (!a_.allFinite() || !cmd.tau.allFinite()) {
    cmd.tau = tau_prev_;
    return Status::NonFiniteResult;
  }
  applyActuatorLimits(model_, cfg_, tau_prev_, cmd.tau, cmd.saturated, cmd.rate_limited);
  tau_prev_ = cmd.tau;
  return Status::Ok;
}

std::unique_ptr<Controller> makeController(const Model& model, const ControllerConfig& config) {
  if (config.kind == ControllerKind::ComputedTorque || config.kind == ControllerKind::Pd)
    return std::make_unique<ModelBasedController>(model, config);
  return std::make_unique<AdaptiveController>(model, config);
}

}  // namespace rclrc
