#include "rclrc/control/controller.hpp"

#include <stdexcept>
#include <string>

#include "rclrc/dynamics/dynamics.hpp"

namespace rclrc {

const char* toString(Status s) {
  switch (s) {
    case Status::Ok:
      return "ok";
    case Status::BadSize:
      return "bad size: an input does not have n entries (or cmd.tau is not sized n)";
    case Status::NonFinite:
      return "non-finite input (NaN or Inf)";
  }
  return "?";
}

Status validateInput(int n, const Measurement& meas, const Reference& ref, const Command& cmd) noexcept {
  for (const VecIn* v : {&meas.q, &meas.qd, &ref.q_d, &ref.qd_d, &ref.qdd_d})
    if (v->size() != n) return Status::BadSize;
  if (cmd.tau.size() != n) return Status::BadSize;
  for (const VecIn* v : {&meas.q, &meas.qd, &ref.q_d, &ref.qd_d, &ref.qdd_d})
    if (!v->allFinite()) return Status::NonFinite;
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
  return o;
}
}  // namespace

AdaptiveController::AdaptiveController(const Model& model, const ControllerConfig& config)
    : model_(model),
      cfg_(config),
      n_(model.dof()),
      bp_(computeBaseParameters(model, config.base_method)),
      rd_(model),
      memory_(model.dof(), bp_.m + 3 * model.dof(), memoryOptions(config)),
      // Same stage plan for both: they trade places on adoption (finish() runs every stage of active_).
      active_(bp_.m + 3 * model.dof(), config.spread_steps >= 1 ? config.spread_steps : 1),
      pending_(bp_.m + 3 * model.dof(), config.spread_steps >= 1 ? config.spread_steps : 1) {
  m_ = bp_.m;
  N_ = m_ + 3 * n_;
  if (cfg_.kind == ControllerKind::ComputedTorque || cfg_.kind == ControllerKind::Pd)
    throw std::invalid_argument("AdaptiveController: kind must be rclrc, clrc, slotine_li or carc");
  cfg_.validate(n_, N_);
  if (cfg_.kind == ControllerKind::Clrc)
    filt_ = std::make_unique<DdfFilteredRegressor>(model_, bp_, cfg_.alpha, cfg_.lambda_d, cfg_.dt);
  else
    filt_ = std::make_unique<AccelerationFreeFilteredRegressor>(model_, bp_, cfg_.alpha, cfg_.dt);
  if (cfg_.filter_order == 2)
    filt_ = std::make_unique<SecondOrderFilteredRegressor>(std::move(filt_), model_, bp_, cfg_.alpha, cfg_.dt);
  W_ = cfg_.W0;
  rhs_ = xi_ = tmpN_ = b_e_ = pending_b_ = VectorX::Zero(N_);
  Y_ = MatrixX::Zero(n_, N_);
  Ginv_ = cfg_.Gamma.llt().solve(MatrixX::Identity(N_, N_));
  Ginv_ = 0.5 * (Ginv_ + Ginv_.transpose()).eval();
  A_ = Ginv_;
  factorNow();
  e_ = ed_ = es_ = qr_d_ = qr_dd_ = tau_ = tau_prev_ = eps_ = VectorX::Zero(n_);
}

void AdaptiveController::reset() noexcept {
  filt_->reset();
  memory_.reset();
  W_ = cfg_.W0;
  tau_prev_.setZero();
  A_ = Ginv_;
  factorNow();
  factored_version_ = pending_version_ = failed_version_ = -1;
  factored_excited_ = false;
}

void AdaptiveController::factorNow() noexcept {
  active_.start(A_);
  active_.finish();  // Γ⁻¹ + TκQ is SPD (Γ⁻¹ > 0, Q ⪰ 0), so this succeeds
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
  const Status st = validateInput(n_, meas, ref, cmd);
  if (st != Status::Ok) {
    if (cmd.tau.size() == n_) cmd.tau = tau_prev_;
    return st;
  }
  const auto& L = cfg_.Lambda;
  e_ = ref.q_d - meas.q;
  ed_ = ref.qd_d - meas.qd;
  es_ = ed_ + L.cwiseProduct(e_);
  qr_d_ = ref.qd_d + L.cwiseProduct(e_);
  qr_dd_ = ref.qdd_d + L.cwiseProduct(ed_);
  // Control law (10) with [Φ(q, q̇, q̇_r, q̈_r) P_m, Φ_fric(q̇)].
  controlRegressor(model_, rd_, bp_, meas.q, meas.qd, qr_d_, qr_dd_, Y_);
  tau_ = cfg_.K_c.cwiseProduct(es_);
  tau_.noalias() += Y_ * W_;
  tmpN_.noalias() = Y_.transpose() * es_;  // Φᵀ e_s
  adapt(meas, tau_prev_);  // learns from the torque applied over the last period: the limited command
  applyActuatorLimits(model_, cfg_, tau_prev_, tau_, cmd.saturated, cmd.rate_limited);
  tau_prev_ = tau_;
  cmd.tau = tau_;
  return Status::Ok;
}

Status AdaptiveController::learn(const Measurement& meas, const Eigen::Ref<const VectorX>& tau_applied,
                                 LearnMode mode) noexcept {
  if (meas.q.size() != n_ || meas.qd.size() != n_ || tau_applied.size() != n_) return Status::BadSize;
  if (!meas.q.allFinite() || !meas.qd.allFinite() || !tau_applied.allFinite()) return Status::NonFinite;
  if (mode == LearnMode::FiltersOnly) {
    if (cfg_.kind != ControllerKind::SlotineLi) filt_->update(meas.q, meas.qd, tau_applied);
    return Status::Ok;
  }
  tmpN_.setZero();  // no reference: the tracking term is off
  adapt(meas, tau_applied);
  return Status::Ok;
}

void AdaptiveController::adapt(const Measurement& meas, const Eigen::Ref<const VectorX>& tau_applied) noexcept {
  // Filtered regressor of the period just measured, with the torque applied over it.
  if (cfg_.kind != ControllerKind::SlotineLi) filt_->update(meas.q, meas.qd, tau_applied);
  // Expiry of the stored data (docs/payload.md): memoryOptions() predates it, so its settings come here.
  if (usesMemory()) memory_.setExpiry({cfg_.expiry_rate, cfg_.restart_threshold});
  const bool selected =
      usesMemory() && memory_.push(filt_->phiF(), filt_->tauF(), meas.qd.norm() >= cfg_.accept_min_speed);

  const double T = cfg_.dt, kappa = cfg_.kappa;
  if (cfg_.explicit_update) {
    if (usesMemory()) {
      memory_.xi(W_, xi_);
    } else if (cfg_.kind == ControllerKind::Carc) {
      eps_ = filt_->tauF();
      eps_.noalias() -= filt_->phiF() * W_;  // ε of eq. (8)
      xi_.noalias() = filt_->phiF().transpose() * eps_;
    } else {
      xi_.setZero();
    }
    tmpN_ += kappa * xi_;
    W_.noalias() += T * cfg_.Gamma * tmpN_;
  } else {
    // Semi-implicit law (NOTES §7): refactor Γ⁻¹ + TκQ only when Q changes.
    const VectorX* b = nullptr;
    bool refactor = false;
    if (usesMemory()) {
      const bool ex = memory_.excited();
      if (!ex) {  // before IE: ξ = N_k − Θ_k Ŵ, a new matrix every step
        A_ = Ginv_;
        A_.noalias() += (T * kappa) * memory_.theta();
        b = &memory_.n();
        refactor = true;
        factored_excited_ = false;
      } else if (!factored_excited_) {  // first step after IE: factor in full, as every step before IE did
        A_ = Ginv_;
        A_.noalias() += (T * kappa) * memory_.thetaE();
        b_e_ = memory_.nE();
        refactor = true;
        factored_excited_ = true;
        factored_version_ = memory_.selectionVersion();
        b = &b_e_;
      } else {
        // A newer (Θ_e, N_e): factor Γ⁻¹ + TκΘ_e in stages from the step after its selection on (the
        // selecting step already ran the check's last inverse iterations), then switch; the pair in use
        // stays consistent (b_e_ is the N_e of the factored Θ_e).
        const std::int64_t v = memory_.selectionVersion();
        if (pending_version_ < 0 && !selected && factored_version_ != v && failed_version_ != v) {
          A_ = Ginv_;
          A_.noalias() += (T * kappa) * memory_.thetaE();
          pending_.start(A_);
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
        }
        b = &b_e_;
      }
    } else if (cfg_.kind == ControllerKind::Carc) {
      // Q = Φ_fᵀ Φ_f as a rank-n update of the lower triangle (all the Cholesky reads).
      xi_.noalias() = filt_->phiF().transpose() * filt_->tauF();
      b = &xi_;
      A_ = Ginv_;
      A_.selfadjointView<Eigen::Lower>().rankUpdate(filt_->phiF().transpose(), T * kappa);
      refactor = true;
    }
    if (refactor) factorNow();
    rhs_.noalias() = Ginv_ * W_;
    rhs_ += T * tmpN_;
    if (b) rhs_ += (T * kappa) * *b;
    W_ = rhs_;
    active_.solveInPlace(W_);
  }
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
}

Status ModelBasedController::step(const Measurement& meas, const Reference& ref, Command& cmd) noexcept {
  const Status st = validateInput(model_.dof(), meas, ref, cmd);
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
