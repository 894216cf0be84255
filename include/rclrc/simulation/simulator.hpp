#pragma once
// Plant simulator: the forward dynamics of a Model (with its friction) integrated by classical RK4.
//
// State x = (q, q̇), ẋ = (q̇, FD(q, q̇, τ)) with FD = M⁻¹(τ - C q̇ - G - F(q̇)) (rclrc::forwardDynamics).
// One call of step(τ) advances one control period dt with `substeps` RK4 sub-steps, τ held constant
// (zero-order hold). Exact sign(q̇) Coulomb friction makes RK4 chatter in stick phases (NOTES §10): give the
// plant model a smooth Coulomb term (`friction.smoothing`, e.g. 0.01 rad/s; Model::coulombShape).
#include <chrono>
#include <cstdint>
#include <random>

#include "rclrc/dynamics/data.hpp"

namespace rclrc {

/// RK4 sub-steps per 1 ms control period for a plant with smooth Coulomb friction eps = 0.01 rad/s on the
/// Panda: the smallest of {2, 5, 10, 20, 40} whose q after 1 s of PD-plus-gravity tracking (moving reference,
/// then a stick phase) is within 1e-9 rad of the 4x finer integration (tests/test_simulator.cpp,
/// SubstepConvergenceWithSmoothCoulomb: 3.7e-7, 5.7e-7, 1.0e-7, 1.0e-8, 2.1e-10 rad). The stick phase
/// decides: the tanh slope f_c/eps over the wrist inertia is a ~5e3 1/s mode. A smaller eps needs more
/// sub-steps.
inline constexpr int kRecommendedSubsteps = 40;

struct SimulatorOptions {
  double dt = 1e-3;                     ///< control period [s]
  int substeps = kRecommendedSubsteps;  ///< RK4 sub-steps per control period (h = dt / substeps)
  double noise_q = 0.0;                 ///< std dev of the Gaussian noise added by measure() to q [rad or m]
  double noise_qd = 0.0;                ///< std dev of the noise on q̇ [rad/s or m/s]
  std::uint64_t seed = 1;               ///< seed of the measurement-noise generator (std::mt19937_64)
};

/// A simulated robot: state (q, q̇), one control period per step(τ) with τ held (zero-order hold), measurements
/// with optional Gaussian noise, the wall time spent stepping. Implementations: Simulator (rclrc's own forward
/// dynamics and RK4) and MujocoPlant (MuJoCo's, simulation/mujoco_plant.hpp).
class Plant {
 public:
  virtual ~Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// Sets the state and the time; resets the wall-time counter. Throws std::invalid_argument on size
  /// mismatch.
  void reset(const VectorX& q0, const VectorX& qd0, double t0 = 0.0);

  /// Advances one control period with τ held constant (n). No allocation.
  void step(const VectorX& tau) noexcept;

  /// Measured state: the true state plus Gaussian noise (n each, pre-sized). No allocation.
  void measure(VectorX& q_out, VectorX& qd_out) noexcept;

  const VectorX& q() const { return q_; }    ///< true joint positions (n)
  const VectorX& qd() const { return qd_; }  ///< true joint velocities (n)
  double time() const { return t_; }         ///< simulated time [s]
  long steps() const { return steps_; }      ///< control periods since reset
  const Model& model() const { return model_; }
  const SimulatorOptions& options() const { return options_; }

  /// Wall time spent inside step() since reset [s].
  double wallSeconds() const { return wall_seconds_; }
  /// Simulated time per wall time spent in step() since reset (> 1: faster than real time).
  double realTimeFactor() const;

 protected:
  /// Copies the plant model. State starts at (model.home, 0), t = 0. Throws std::invalid_argument on
  /// dt <= 0, substeps < 1 or negative noise.
  Plant(Model model, const SimulatorOptions& options);
  /// One control period from (q_, qd_) with τ held: updates q_ and qd_.
  virtual void advance(const VectorX& tau) noexcept = 0;
  /// Called after reset() has set q_ and qd_ (an implementation with its own state copies them in).
  virtual void onReset() {}

  Model model_;
  SimulatorOptions options_;
  VectorX q_, qd_;

 private:
  double t_ = 0.0;
  double t0_ = 0.0;
  long steps_ = 0;
  double wall_seconds_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// The model's forward dynamics (rclrc::forwardDynamics) integrated by classical RK4 with `substeps` sub-steps.
class Simulator final : public Plant {
 public:
  explicit Simulator(Model model, const SimulatorOptions& options = {});

  /// True acceleration FD(q, q̇, τ) at the current state for torque τ (qdd_out pre-sized, n).
  void acceleration(const VectorX& tau, VectorX& qdd_out) noexcept;

  static int recommendedSubsteps() { return kRecommendedSubsteps; }

 private:
  void advance(const VectorX& tau) noexcept override;
  // dqd = FD(q, qd, tau) (dq is qd itself).
  void derivative(const VectorX& q, const VectorX& qd, const VectorX& tau, VectorX& dqd) noexcept;

  Data data_;
  VectorX q_tmp_, qd_tmp_, k1q_, k2q_, k3q_, k4q_, k1v_, k2v_, k3v_, k4v_;
};

}  // namespace rclrc
