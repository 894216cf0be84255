// Batch identification from logs and its scorer (identification/identify.hpp).
#include "rclrc/identification/identify.hpp"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "rclrc/learning/filtered_regressor.hpp"
#include "rclrc/regressors/regressors.hpp"

namespace rclrc {

const char* toString(IdentificationMethod method) {
  switch (method) {
    case IdentificationMethod::Af:
      return "af";
    case IdentificationMethod::Ddf:
      return "ddf";
    case IdentificationMethod::Idim:
      return "idim";
  }
  return "?";
}

IdentificationMethod identificationMethodFromString(const std::string& name) {
  for (auto m : {IdentificationMethod::Af, IdentificationMethod::Ddf, IdentificationMethod::Idim})
    if (name == toString(m)) return m;
  throw std::invalid_argument("unknown identification method '" + name + "' (valid: af, ddf, idim)");
}

const char* toString(TorqueHold hold) {
  return hold == TorqueHold::Previous ? "previous" : "trapezoid";
}

void heldTorque(const MatrixX& tau, int k, TorqueHold hold, VectorX& out) {
  if (k == 0) out = tau.row(0).transpose();
  else if (hold == TorqueHold::Previous) out = tau.row(k - 1).transpose();
  else out = 0.5 * (tau.row(k - 1) + tau.row(k)).transpose();
}

TorqueHold torqueHoldFromString(const std::string& name) {
  if (name == "previous") return TorqueHold::Previous;
  if (name == "trapezoid") return TorqueHold::Trapezoid;
  throw std::invalid_argument("unknown torque hold '" + name + "' (valid: previous, trapezoid)");
}

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

void IdentificationOptions::check() const {
  require(finitePositive(alpha), "alpha: must be positive and finite");
  require(finitePositive(lambda_d), "lambda_d: must be positive and finite");
  require(filter_order == 1 || filter_order == 2, "filter_order: must be 1 or 2");
  require(std::isfinite(skip) && skip >= 0.0, "skip: must be >= 0 and finite");
  for (const auto& [name, r] : {std::pair<const char*, const double*>{"train", train}, {"validate", validate}})
    require(std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] >= 0.0 && r[1] <= 1.0 && r[0] < r[1],
            std::string(name) + ": need 0 <= a < b <= 1 (fractions of the log after the skip), got " +
                std::to_string(r[0]) + ":" + std::to_string(r[1]));
  require(std::isfinite(ridge) && ridge >= 0.0, "ridge: must be >= 0 and finite");
  require(finitePositive(grid_dt), "grid_dt: must be positive and finite");
  require(smooth_order >= 1 && smooth_window % 2 == 1 && smooth_window > smooth_order,
          "smoothing: need an odd window > order >= 1");
  require(idim_decimation >= 1, "idim_decimation: must be >= 1");
  require(finitePositive(max_gap), "max_gap: must be positive and finite");
  checkQdNoise(qd_noise);  // the count is the model's, checked where the model is known
}

LogSplit splitLog(const JointLog& log, const IdentificationOptions& o) {
  o.check();
  const double t0 = log.t[0], t1 = log.t[log.samples() - 1];
  const double len = t1 - t0 - o.skip;
  if (!(len > 0.0))
    throw std::invalid_argument(log.source + ": the log (" + std::to_string(t1 - t0) +
                                " s) is not longer than the skip (" + std::to_string(o.skip) + " s)");
  const double base = t0 + o.skip;
  LogSplit s;
  s.train = {base + o.train[0] * len, base + o.train[1] * len};
  s.validate = {base + o.validate[0] * len, base + o.validate[1] * len};
  if (o.validate[1] >= 1.0) s.validate.end = std::nextafter(t1, t1 + 1.0);  // the last sample belongs to it
  if (o.train[1] >= 1.0) s.train.end = std::nextafter(t1, t1 + 1.0);
  return s;
}

void solveNormalEquations(const MatrixX& Theta, const VectorX& Nvec, double ridge, const VectorX& prior,
                          const std::string& what, IdentificationResult& out) {
  const int N = static_cast<int>(Theta.rows());
  const MatrixX S = Theta.selfadjointView<Eigen::Lower>();
  Eigen::SelfAdjointEigenSolver<MatrixX> es(S);
  const VectorX& ev = es.eigenvalues();
  out.lambda_min = ev[0];
  out.condition = ev[0] > 0.0 ? ev[N - 1] / ev[0] : std::numeric_limits<double>::infinity();
  const double rho = ridge > 0.0 ? ridge * S.trace() / N : 0.0;
  if (!(ev[0] + rho > 1e-14 * std::abs(ev[N - 1])))
    throw std::invalid_argument(what + ": the training data do not excite every parameter (lambda_min = " +
                                std::to_string(ev[0]) + ", lambda_max = " + std::to_string(ev[N - 1]) +
                                "); use a longer training range or --ridge");
  VectorX rhs = Nvec;
  if (rho > 0.0) {
    if (prior.size() != N) throw std::invalid_argument(what + ": ridge needs a prior of " + std::to_string(N) + " entries");
    rhs += rho * prior;
  }
  // W = V (Λ + ρ)⁻¹ Vᵀ rhs: exact for this symmetric matrix, and stable at cond ~1e8.
  out.W = es.eigenvectors() * ((es.eigenvectors().transpose() * rhs).array() / (ev.array() + rho)).matrix();
}

namespace {

using Clock = std::chrono::steady_clock;

void checkDof(const Model& model, const JointLog& log) {
  if (log.dof() != model.dof())
    throw std::invalid_argument(log.source + ": the log has " + std::to_string(log.dof()) + " joints, the robot " +
                                model.name + " " + std::to_string(model.dof()));
}

// af / ddf: the controllers' filtered regressors over the raw log, each update over its own Δt.
void filteredLeastSquares(const Model& model, const BaseParameters& bp, const JointLog& log,
                          IdentificationMethod method, const IdentificationOptions& o, const TimeRange& range,
                          MatrixX& Theta, VectorX& Nv, int& used) {
  const double nominal = log.medianStep();
  std::unique_ptr<FilteredRegressorBase> f;
  if (method == IdentificationMethod::Af)
    f = std::make_unique<AccelerationFreeFilteredRegressor>(model, bp, o.alpha, nominal);
  else
    f = std::make_unique<DdfFilteredRegressor>(model, bp, o.alpha, o.lambda_d, nominal);
  if (o.filter_order == 2)
    f = std::make_unique<SecondOrderFilteredRegressor>(std::move(f), model, bp, o.alpha, nominal);
  const int n = model.dof();
  // At the nominal step: the log's jitter is a small change of the gains.
  const std::unique_ptr<QdNoiseCompensation> noise = makeQdNoiseCompensation(
      model, bp, o.qd_noise,
      method == IdentificationMethod::Af ? NoiseFilterKind::AccelerationFree : NoiseFilterKind::Ddf, o.filter_order,
      o.alpha, o.lambda_d, nominal);
  const bool in_filter = f->setNoiseCompensation(noise.get());
  VectorX q(n), qd(n), tau(n);
  used = 0;
  for (int k = 0; k < log.samples(); ++k) {
    q = log.q.row(k).transpose();
    qd = log.qd.row(k).transpose();
    const double step = k > 0 ? log.t[k] - log.t[k - 1] : nominal;
    heldTorque(log.tau, k, o.tau_hold, tau);
    f->update(q, qd, tau, step);
    if (noise && !in_filter) noise->evaluate(q, k);
    if (k == 0 || !range.contains(log.t[k])) continue;
    // Θ += Δt Φ_fᵀΦ_f (lower triangle), N += Δt Φ_fᵀτ_f: the time integral over irregular samples.
    Theta.selfadjointView<Eigen::Lower>().rankUpdate(f->phiF().transpose(), step);
    if (noise) Theta.selfadjointView<Eigen::Lower>().rankUpdate(noise->lastRows().transpose(), -step);
    Nv.noalias() += step * (f->phiF().transpose() * f->tauF());
    ++used;
  }
}

void idimLeastSquares(const Model& model, const BaseParameters& bp, const JointLog& log,
                      const IdentificationOptions& o, const TimeRange& range, MatrixX& Theta, VectorX& Nv,
                      int& used) {
  const UniformLog u = smoothJointLog(log, o.grid_dt, o.smooth_window, o.smooth_order);
  const int n = model.dof(), N = bp.m + 3 * n;
  RegressorData rd(model);
  MatrixX Y(n, N);
  VectorX q(n), qd(n), qdd(n), tau(n);
  const double w = o.idim_decimation * o.grid_dt;  // each kept sample stands for this much time
  used = 0;
  for (int i = 0; i < u.samples(); i += o.idim_decimation) {
    if (!range.contains(u.time(i))) continue;
    q = u.q.row(i).transpose();
    qd = u.qd.row(i).transpose();
    qdd = u.qdd.row(i).transpose();
    tau = u.tau.row(i).transpose();
    controlRegressor(model, rd, bp, q, qd, qd, qdd, Y);
    Theta.selfadjointView<Eigen::Lower>().rankUpdate(Y.transpose(), w);
    Nv.noalias() += w * (Y.transpose() * tau);
    ++used;
  }
}

}  // namespace

IdentificationResult identify(const Model& model, const BaseParameters& bp, const JointLog& log,
                              IdentificationMethod method, const IdentificationOptions& o, const VectorX& prior) {
  const auto c0 = Clock::now();
  checkDof(model, log);
  const LogSplit split = splitLog(log, o);
  const int N = bp.m + 3 * model.dof();
  MatrixX Theta = MatrixX::Zero(N, N);
  VectorX Nv = VectorX::Zero(N);
  IdentificationResult r;
  r.method = method;
  if (method == IdentificationMethod::Idim) idimLeastSquares(model, bp, log, o, split.train, Theta, Nv, r.samples);
  else filteredLeastSquares(model, bp, log, method, o, split.train, Theta, Nv, r.samples);
  if (r.samples == 0) throw std::invalid_argument(log.source + ": no sample in the training range");
  solveNormalEquations(Theta, Nv, o.ridge, prior, std::string(toString(method)), r);
  r.wall_s = std::chrono::duration<double>(Clock::now() - c0).count();
  return r;
}

TorqueScorer::TorqueScorer(const Model& model, const BaseParameters& bp, const UniformLog& u, TimeRange range)
    : n_(model.dof()) {
  if (u.q.cols() != n_) throw std::invalid_argument("scorer: the log's joint count differs from the robot's");
  const int N = bp.m + 3 * n_;
  std::vector<int> idx;
  for (int i = 0; i < u.samples(); ++i)
    if (range.contains(u.time(i))) idx.push_back(i);
  if (idx.empty()) throw std::invalid_argument("scorer: no grid sample in the range");
  const int K = static_cast<int>(idx.size());
  t_.resize(K);
  A_.resize(static_cast<Eigen::Index>(K) * n_, N);
  tau_.resize(K, n_);
  RegressorData rd(model);
  MatrixX Y(n_, N);
  VectorX q(n_), qd(n_), qdd(n_);
  for (int k = 0; k < K; ++k) {
    const int i = idx[static_cast<std::size_t>(k)];
    t_[k] = u.time(i);
    q = u.q.row(i).transpose();
    qd = u.qd.row(i).transpose();
    qdd = u.qdd.row(i).transpose();
    controlRegressor(model, rd, bp, q, qd, qd, qdd, Y);
    A_.middleRows(static_cast<Eigen::Index>(k) * n_, n_) = Y;
    tau_.row(k) = u.tau.row(i);
  }
}

MatrixX TorqueScorer::predict(const VectorX& W) const {
  const VectorX flat = A_ * W;
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      flat.data(), tau_.rows(), n_);
}

TorqueScorer::Score TorqueScorer::score(const VectorX& W) const {
  const MatrixX e = predict(W) - tau_;
  Score s;
  s.rel_rms = e.norm() / tau_.norm();
  s.rms = (e.colwise().squaredNorm() / static_cast<double>(e.rows())).cwiseSqrt().transpose();
  return s;
}

}  // namespace rclrc
