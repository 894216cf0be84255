#pragma once
// Batch identification from joint logs and its scoring (docs/identification.md).
//
// Each method maps (model, base parameters, log, options) to an estimate W = [W_base; f_v; f_c; f_o] (N) in the
// controllers' ordering; one scorer, apart from every method, judges each estimate the same way.
//  - af:   least squares of Φ_f W = τ_f over the training range with the controllers' acceleration-free
//          filtered regressor (learning/filtered_regressor.hpp), each update over the sample's own Δt;
//  - ddf:  the same with the CLRC baseline's DDF filtered regressor;
//  - idim: Gautier's inverse dynamic identification model (IDIM-LS): the log resampled on a uniform grid,
//          q̇ and τ smoothed and q̈ differentiated by a zero-phase Savitzky–Golay filter, decimated, and least
//          squares on [Φ(q, q̇, q̇, q̈) P_m, Φ_fric(q̇)] W = τ.
// The filters of af and ddf run from the log's first sample; only samples inside the training range enter
// the sums Θ = Σ Δt_k Φ_fᵀΦ_f, N = Σ Δt_k Φ_fᵀτ_f. Optional ridge toward a prior W_p:
// (Θ + ρI) W = N + ρ W_p with ρ = ridge · tr(Θ)/N.
#include <string>
#include <vector>

#include "rclrc/identification/log.hpp"
#include "rclrc/identification/smoothing.hpp"
#include "rclrc/regressors/base_parameters.hpp"

namespace rclrc {

enum class IdentificationMethod { Af, Ddf, Idim };
const char* toString(IdentificationMethod method);  ///< "af", "ddf", "idim"
/// Inverse of toString; throws std::invalid_argument listing the valid names.
IdentificationMethod identificationMethodFromString(const std::string& name);

/// How the torque acts between two samples, for the filters of af and ddf.
enum class TorqueHold {
  Previous,   ///< τ_k−1 over [t_k−1, t_k] (zero-order hold: commanded torques, e.g. rclrc reproduce's logs)
  Trapezoid,  ///< ½(τ_k−1 + τ_k) (samples of a continuous torque, e.g. a robot's joint-torque sensors)
};
const char* toString(TorqueHold hold);  ///< "previous", "trapezoid"
/// The torque over [t_k−1, t_k] from the samples (rows) of `tau` as `hold` says; row 0 for k = 0 (the filters
/// ignore it there). One definition for the batch methods and the replay.
void heldTorque(const MatrixX& tau, int k, TorqueHold hold, VectorX& out);
TorqueHold torqueHoldFromString(const std::string& name);

struct IdentificationOptions {
  double alpha = 50.0;     ///< af/ddf filter bandwidth [rad/s]
  double lambda_d = 50.0;  ///< ddf bandwidth [rad/s]
  int filter_order = 1;    ///< af/ddf filter L (1) or L² (2, SecondOrderFilteredRegressor, as the controllers)
  double skip = 2.0;       ///< start-up left out of both ranges [s]
  /// Training and validation ranges as fractions [a, b) of the log after the skip.
  double train[2] = {0.0, 0.7}, validate[2] = {0.7, 1.0};
  double ridge = 0.0;      ///< relative ridge weight toward the prior (0: plain least squares)
  TorqueHold tau_hold = TorqueHold::Trapezoid;
  double grid_dt = 1e-3;   ///< uniform grid of idim and of the scorer [s]
  int smooth_window = 51;  ///< Savitzky–Golay window [grid samples] (idim and scorer)
  int smooth_order = 3;
  int idim_decimation = 10;  ///< idim keeps every this-many grid samples
  double max_gap = 5e-3;     ///< steps longer than this are reported as gaps [s]
  /// af/ddf: q̇-noise compensation of Θ (QdNoiseCompensation, docs/robustness.md) for white noise of this
  /// standard deviation per joint (n, e.g. estimateQdNoise(log)); empty or all zero: off.
  VectorX qd_noise;

  /// Throws std::invalid_argument naming the option and the reason.
  void check() const;
};

struct TimeRange {
  double begin = 0.0, end = 0.0;  ///< [begin, end) in the log's time [s]
  bool contains(double t) const { return t >= begin && t < end; }
};
struct LogSplit {
  TimeRange train, validate;
};
/// The ranges in seconds: t_0 + skip + fraction · (t_end − t_0 − skip). Throws std::invalid_argument when the
/// log is shorter than the skip or a range is empty.
LogSplit splitLog(const JointLog& log, const IdentificationOptions& options);

struct IdentificationResult {
  IdentificationMethod method = IdentificationMethod::Af;
  VectorX W;                 ///< the estimate (N)
  double lambda_min = 0.0;   ///< λ_min of the training normal matrix (Θ, or AᵀA Δt for idim)
  double condition = 0.0;    ///< its λ_max/λ_min
  int samples = 0;           ///< samples that entered the sums
  double wall_s = 0.0;
};

/// One method over one log. `prior` (N) is used with options.ridge > 0 (else ignored; may be empty). Throws
/// std::invalid_argument for a log whose joint count differs from the model's, bad options, or a training
/// range whose normal matrix is singular (names the method and λ_min).
IdentificationResult identify(const Model& model, const BaseParameters& bp, const JointLog& log,
                              IdentificationMethod method, const IdentificationOptions& options,
                              const VectorX& prior = VectorX());

/// The solution of (Θ + ρI) W = N + ρ W_p with ρ = ridge·tr(Θ)/N, and λ_min/cond of Θ. Throws
/// std::invalid_argument if Θ + ρI is not positive definite (`what` names the method).
void solveNormalEquations(const MatrixX& Theta, const VectorX& Nvec, double ridge, const VectorX& prior,
                          const std::string& what, IdentificationResult& out);

/// The scorer: every estimate predicts τ̂ = [Φ(q, q̇, q̇, q̈) P_m, Φ_fric(q̇)] W on the uniform grid inside
/// `range`, with q interpolated from the log and q̇, q̈ from one zero-phase Savitzky–Golay smoothing (the
/// options' grid and window), against the equally smoothed measured τ. Built once per log and range.
class TorqueScorer {
 public:
  TorqueScorer(const Model& model, const BaseParameters& bp, const UniformLog& smoothed, TimeRange range);
  struct Score {
    double rel_rms = 0.0;  ///< ‖τ̂ − τ‖ / ‖τ‖ over all joints and samples of the range
    VectorX rms;           ///< RMS of τ̂_j − τ_j per joint [N m]
  };
  Score score(const VectorX& W) const;
  /// τ̂ (K × n) on the range's grid points.
  MatrixX predict(const VectorX& W) const;
  const VectorX& time() const { return t_; }        ///< grid times in the range (K)
  const MatrixX& measured() const { return tau_; }  ///< smoothed measured τ (K × n)

 private:
  int n_ = 0;
  VectorX t_;
  MatrixX A_;    // stacked regressor, row k·n + j = joint j of sample k (nK × N)
  MatrixX tau_;  // K × n
};

}  // namespace rclrc
