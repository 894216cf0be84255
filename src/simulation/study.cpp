#include "rclrc/simulation/study.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <future>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>

#include "rclrc/control/controller.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/regressors/regressors.hpp"
#include "rclrc/simulation/mujoco_plant.hpp"
#include "rclrc/trajectories/study.hpp"
#include "../learning/rank_update.hpp"

namespace rclrc {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

/// Θ = Σ T_s Φᵀ Φ of the ideal (unfiltered) regressor [Φ(q, q̇, q̇, q̈) P_m, Φ_fric] along Task 1.
MatrixX idealExcitation(const Model& model, const BaseParameters& bp, const FourierTrajectory& traj, double ts) {
  const int n = model.dof(), N = bp.m + 3 * n;
  RegressorData rd(model);
  MatrixX Y(n, N), Theta = MatrixX::Zero(N, N);
  VectorX q(n), qd(n), qdd(n);
  for (double t = 0.0; t <= traj.duration(); t += ts) {
    traj.evaluate(t, q, qd, qdd);
    controlRegressor(model, rd, bp, q, qd, qd, qdd, Y);
    // The memory's rank-n kernel (Eigen's general product costs 3 µs for a 7 × 64 update; it was 45 % of the design)
    kernels::rankUpdateLower(Theta, Y, ts);
  }
  return Theta.selfadjointView<Eigen::Lower>();
}

struct Shared {
  std::atomic<long> done{0};     // control steps completed (all controllers, in chunks of 1024)
  std::atomic<int> finished{0};  // controller runs ended (normally or not)
};

/// The reference: the study's schedule, or with a payload change Task 1, hold, Task 1 again from t_c, hold
/// (Task 1 starts and ends at rest at its rest posture, so the junctions are at rest).
struct Schedule {
  const StudyTrajectory& study;
  bool payload;
  double t_c;
  void evaluate(double t, VectorX& q, VectorX& qd, VectorX& qdd) const noexcept {
    if (!payload)
      study.evaluate(t, q, qd, qdd);
    else
      study.task1().evaluate(t < t_c ? t : t - t_c, q, qd, qdd);
  }
};

void runOne(const Model& plant, const Model& plant_after, const Model& ctrl_model, const Schedule& traj,
            const StudyConfig& cfg, const ControllerConfig& ccfg, const std::string& csv_path,
            ControllerResult& res, Shared& shared) {
  const auto wall0 = Clock::now();
  const int n = plant.dof();
  AdaptiveController ctrl(ctrl_model, ccfg);
  const VectorX W_before = ctrl.trueParameters(plant), W_after = ctrl.trueParameters(plant_after);
  const VectorX* Wp = &W_before;  // the parameters of the plant now: errors and residuals are against them
  const int m = ctrl.baseParameters().m, N = ctrl.numParameters();
  const double nl0_before = (W_before.head(m) - ccfg.W0.head(m)).norm();
  const double nl0_after = (W_after.head(m) - ccfg.W0.head(m)).norm();
  double nl0 = nl0_before;
  // A plant without friction: the friction error is reported absolute (‖Ŵ_fric‖), not relative.
  const double nf0_raw = (W_before.tail(3 * n) - ccfg.W0.tail(3 * n)).norm(),
               nf0 = nf0_raw > 0.0 ? nf0_raw : 1.0;
  SimulatorOptions so;
  so.dt = ccfg.dt;
  so.substeps = cfg.substeps;
  so.noise_q = cfg.noise_q;
  so.noise_qd = cfg.noise_qd;
  so.seed = cfg.noise_seed >= 0 ? static_cast<unsigned>(cfg.noise_seed) : cfg.seed;
  auto makePlant = [&](const Model& model) -> std::unique_ptr<Plant> {
    if (cfg.plant == "mujoco") return std::make_unique<MujocoPlant>(model, so);
    return std::make_unique<Simulator>(model, so);
  };
  const bool payload = traj.payload;
  std::unique_ptr<Plant> sim_ptr = makePlant(plant), sim_after;
  if (payload) {
    so.seed += 1;  // the payload plant's own noise stream (it continues the state, not the noise)
    sim_after = makePlant(plant_after);
  }
  Plant* simp = sim_ptr.get();
  const long k_c = payload ? std::lround(traj.t_c / ccfg.dt) : -1;
  long pmark[3] = {-1, -1, -1};
  for (int i = 0; i < 3; ++i)
    if (payload) pmark[i] = std::lround((traj.t_c + kPayloadMarks[i]) / ccfg.dt);
  VectorX qd_(n), qdd_(n), qddd_(n), qm(n), qdm(n), res_v(n);
  traj.evaluate(0.0, qd_, qdd_, qddd_);
  simp->reset(qd_, VectorX::Zero(n));
  Command cmd(n);
  const long steps = std::lround(cfg.duration / ccfg.dt);
  // Step times: streamed into a bounded reservoir instead of one float per step of the run (1e5 s was 0.4 GB).
  std::vector<float> step_us;
  step_us.reserve(static_cast<std::size_t>(std::min(steps, kStepTimeReservoir)));
  std::mt19937_64 reservoir_rng(0x5eed);
  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (!csv) throw std::runtime_error(csv_path + ": cannot write");
  std::fprintf(csv, "t");
  for (const char* p : {"q", "qd", "q_d", "e", "tau"})
    for (int j = 1; j <= n; ++j) std::fprintf(csv, ",%s%d", p, j);
  std::fprintf(csv, ",w_link_err,w_fric_err,sigma_e\n");
  const long mark[3] = {std::lround(30.0 / ccfg.dt), std::lround(100.0 / ccfg.dt), steps - 1};
  const double t1_end = traj.study.task1End(), t2_start = traj.study.task2Start();
  double s1 = 0, s2 = 0, emax2 = 0;
  long c1 = 0, c2 = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * ccfg.dt;
    if (k == k_c) {  // the payload is attached: the same state, the plant with the new last link from now on
      sim_after->reset(simp->q(), simp->qd(), simp->time());
      simp = sim_after.get();
      Wp = &W_after;
      nl0 = nl0_after;
    }
    Plant& sim = *simp;
    const VectorX& W = *Wp;
    traj.evaluate(t, qd_, qdd_, qddd_);
    sim.measure(qm, qdm);
    const auto c0 = Clock::now();
    const Status st = ctrl.step({qm, qdm}, {qd_, qdd_, qddd_}, cmd);
    const float us = static_cast<float>(seconds(c0, Clock::now()) * 1e6);
    if (k < kStepTimeReservoir) {
      step_us.push_back(us);
    } else {  // Algorithm R: step k replaces a random entry with probability kStepTimeReservoir / (k + 1)
      const auto r = static_cast<long>(reservoir_rng() % static_cast<std::uint64_t>(k + 1));
      if (r < kStepTimeReservoir) step_us[static_cast<std::size_t>(r)] = us;
    }
    if (st != Status::Ok) {
      res.finite = false;
      res.diverged_at = t;
      res.stopped_by = toString(st);
      break;
    }
    if (cmd.saturated) ++res.saturated_steps;
    for (int j = 0; j < n; ++j) {  // limits: commanded torque and plant joint position
      if (plant.limits.hasTorque())
        res.max_torque_ratio = std::max(res.max_torque_ratio, std::abs(cmd.tau[j]) / plant.limits.tau_max[j]);
      if (plant.limits.hasPosition() && std::isfinite(plant.limits.q_max[j] - plant.limits.q_min[j])) {
        const double mid = 0.5 * (plant.limits.q_max[j] + plant.limits.q_min[j]);
        const double half = 0.5 * (plant.limits.q_max[j] - plant.limits.q_min[j]);
        res.max_joint_ratio = std::max(res.max_joint_ratio, std::abs(sim.q()[j] - mid) / half);
      }
    }
    const double e = (qd_ - sim.q()).norm();
    if (t <= t1_end) s1 += e * e, ++c1;
    if (!payload && t >= t2_start) s2 += e * e, ++c2, emax2 = std::max(emax2, e);
    if (k > 0) {
      res_v = ctrl.filteredTorque();
      res_v.noalias() -= ctrl.filteredRegressor() * W;
      res.identity_residual_max = std::max(res.identity_residual_max, res_v.cwiseAbs().maxCoeff());
    }
    const VectorX& Wh = ctrl.estimate();
    const double el = (W.head(m) - Wh.head(m)).norm(), ef = (W.tail(3 * n) - Wh.tail(3 * n)).norm();
    for (int i = 0; i < 3; ++i)
      if (k == mark[i]) res.link_error_rel[i] = el / nl0, res.fric_error_rel[i] = ef / nf0;
    for (int i = 0; i < 3; ++i)
      if (k == pmark[i]) res.payload_link_error_rel[i] = el / nl0_after;
    if (k % cfg.csv_decimation == 0) {
      std::fprintf(csv, "%.3f", t);
      for (int j = 0; j < n; ++j) std::fprintf(csv, ",%.9g", sim.q()[j]);
      for (int j = 0; j < n; ++j) std::fprintf(csv, ",%.9g", sim.qd()[j]);
      for (int j = 0; j < n; ++j) std::fprintf(csv, ",%.9g", qd_[j]);
      for (int j = 0; j < n; ++j) std::fprintf(csv, ",%.6g", qd_[j] - sim.q()[j]);
      for (int j = 0; j < n; ++j) std::fprintf(csv, ",%.9g", cmd.tau[j]);
      std::fprintf(csv, ",%.6g,%.6g,%.6g\n", el, ef, ctrl.memory().sigmaE());
    }
    if (!cmd.tau.allFinite() || !Wh.allFinite()) {
      res.finite = false;
      res.diverged_at = t;
      res.stopped_by = "non-finite torque or estimate";
      break;
    }
    sim.step(cmd.tau);
    if ((k & 1023) == 0) shared.done.fetch_add(1024, std::memory_order_relaxed);
  }
  if (std::fclose(csv) != 0) throw std::runtime_error(csv_path + ": cannot write");
  // Not reached stays NaN (null in the JSON), unlike 0, which would read as perfect tracking.
  if (c1) res.task1_rms_error = std::sqrt(s1 / static_cast<double>(c1));
  if (c2) res.task2_rms_error = std::sqrt(s2 / static_cast<double>(c2)), res.task2_max_error = emax2;
  res.sigma_e = ctrl.memory().sigmaE();
  res.expiry_on = ccfg.restart_threshold > 0.0 || ccfg.expiry_rate > 0.0;
  res.restarts = static_cast<long>(ctrl.memory().restarts());
  res.residual_statistic_max = ctrl.memory().maxResidualStatistic();
  if (ctrl.memory().selectionVersion() > 0) {
    VectorX ls(N);
    ctrl.memory().leastSquaresEstimate(ls, 1e-12);
    const VectorX& W = *Wp;
    res.ls_link_error_rel = (ls.head(m) - W.head(m)).norm() / W.head(m).norm();
    res.W_e = ls;
  }
  res.W = *Wp;
  res.W_hat = ctrl.estimate();
  if (const QdNoiseEstimator* est = ctrl.qdNoiseEstimator()) res.qd_noise_estimate = est->sigma();
  std::vector<float>& sorted = step_us;
  std::sort(sorted.begin(), sorted.end());
  if (!sorted.empty()) {
    res.step_us_median = sorted[sorted.size() / 2];
    res.step_us_p99 = sorted[static_cast<std::size_t>(0.99 * static_cast<double>(sorted.size() - 1))];
  }
  res.wall_s = seconds(wall0, Clock::now());
}

/// A JSON number, or null when not finite (printf's "nan"/"-nan" is not JSON) or not reached.
/// 6 significant digits, or 3 decimals with `fixed3`.
std::string num(double x, bool fixed3 = false) {
  if (!std::isfinite(x)) return "null";
  char buf[64];
  if (fixed3) std::snprintf(buf, sizeof buf, "%.3f", x);
  else std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

/// A JSON array of 17-significant-digit numbers (round-trips a double), null entries where not finite.
std::string numArray(const VectorX& v) {
  std::string out = "[";
  char buf[32];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i])) std::snprintf(buf, sizeof buf, "%.17g", v[i]);
    else std::snprintf(buf, sizeof buf, "null");
    if (i) out += ", ";
    out += buf;
  }
  return out + "]";
}

void writeSummary(const StudyResult& r, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write");
  std::fprintf(f, "{\"robot\": \"%s\", \"N\": %d, \"m\": %d, \"dt\": %s, \"wall_s\": %s, \"plant\": \"%s\",\n",
               r.robot.c_str(), r.N, r.m, num(r.dt).c_str(), num(r.wall_s, true).c_str(), r.plant.c_str());
  std::fprintf(f, " \"task1\": {\"lambda_min\": %s, \"cond\": %s, \"design_s\": %s},\n",
               num(r.task1_lambda_min).c_str(), num(r.task1_cond).c_str(), num(r.design_s, true).c_str());
  std::fprintf(f, " \"controllers\": {");
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const ControllerResult& c = r.controllers[i];
    std::fprintf(f, "%s\n  \"%s\": {", i ? "," : "", c.name.c_str());
    std::fprintf(f, "\"link_error_rel\": {\"30\": %s, \"100\": %s, \"150\": %s}, ", num(c.link_error_rel[0]).c_str(),
                 num(c.link_error_rel[1]).c_str(), num(c.link_error_rel[2]).c_str());
    std::fprintf(f, "\"fric_error_rel\": {\"30\": %s, \"100\": %s, \"150\": %s},\n   ", num(c.fric_error_rel[0]).c_str(),
                 num(c.fric_error_rel[1]).c_str(), num(c.fric_error_rel[2]).c_str());
    std::fprintf(f, "\"task1_rms_error\": %s, \"task2_rms_error\": %s, \"task2_max_error\": %s, ",
                 num(c.task1_rms_error).c_str(), num(c.task2_rms_error).c_str(), num(c.task2_max_error).c_str());
    std::fprintf(f, "\"identity_residual_max\": %s, \"sigma_e\": %s, \"ls_link_error_rel\": %s,\n   ",
                 num(c.identity_residual_max).c_str(), num(c.sigma_e).c_str(), num(c.ls_link_error_rel).c_str());
    std::fprintf(f, "\"max_torque_ratio\": %s, \"max_joint_ratio\": %s, \"saturated_steps\": %ld,\n   ",
                 num(c.max_torque_ratio).c_str(), num(c.max_joint_ratio).c_str(), c.saturated_steps);
    std::fprintf(f,
                 "\"step_us_median\": %s, \"step_us_p99\": %s, \"wall_s\": %s, \"finite\": %s, "
                 "\"diverged_at_s\": %s",
                 num(c.step_us_median, true).c_str(), num(c.step_us_p99, true).c_str(),
                 num(c.wall_s, true).c_str(), c.finite ? "true" : "false", num(c.diverged_at, true).c_str());
    if (r.payload) {  // errors against the plant's parameters after the change (docs/payload.md)
      std::fprintf(f, ",\n   \"payload\": {\"t_c\": %s, \"mass\": %s, \"com\": [%s, %s, %s], ",
                   num(r.payload_time).c_str(), num(r.payload_mass).c_str(), num(r.payload_com.x()).c_str(),
                   num(r.payload_com.y()).c_str(), num(r.payload_com.z()).c_str());
      std::fprintf(f, "\"link_error_rel\": {\"+10\": %s, \"+40\": %s, \"+80\": %s}}",
                   num(c.payload_link_error_rel[0]).c_str(), num(c.payload_link_error_rel[1]).c_str(),
                   num(c.payload_link_error_rel[2]).c_str());
    }
    std::fprintf(f, ",\n   \"parameters\": {\"W\": %s,\n    \"W_hat\": %s,\n    \"W_e\": %s}",
                 numArray(c.W).c_str(), numArray(c.W_hat).c_str(),
                 c.W_e.size() ? numArray(c.W_e).c_str() : "null");
    if (c.qd_noise_estimate.size())  // only with tracking_qd_noise: auto or reversal_weight_speed: auto
      std::fprintf(f, ",\n   \"qd_noise_estimate\": %s", numArray(c.qd_noise_estimate).c_str());
    if (c.expiry_on)  // only with expiry_rate or restart_threshold set: the default schema is unchanged
      std::fprintf(f, ",\n   \"expiry\": {\"restarts\": %ld, \"residual_statistic_max\": %s}", c.restarts,
                   num(c.residual_statistic_max).c_str());
    std::fprintf(f, "}");
  }
  std::fprintf(f, "}}\n");
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": cannot write");
}

/// flock on DIR/.rclrc.lock for the life of the object: a second run into DIR fails instead of interleaving.
class DirLock {
 public:
  explicit DirLock(const std::string& dir) : path_(dir + "/.rclrc.lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(path_ + ": cannot create the lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw std::runtime_error("reproduce: " + dir + " is in use by another run (" + path_ +
                               " is locked); use another --out");
    }
  }
  ~DirLock() { ::close(fd_); }  // closing releases the lock
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

void renameInto(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot rename " + tmp + ": " + ec.message());
}

}  // namespace

Model withPayload(const Model& model, double mass, const Vec3& com) {
  if (model.dof() < 1) throw std::invalid_argument("withPayload: the model has no links");
  if (!(mass >= 0.0) || !std::isfinite(mass) || !com.allFinite())
    throw std::invalid_argument("withPayload: mass must be finite and >= 0 and the CoM finite");
  Model out = model;
  RigidBodyInertia point;  // a point mass: J_c = 0, so J_o = m (cᵀc I − c cᵀ)
  point.mass = mass;
  point.com = com;
  out.joints.back().W += point.toParameters();  // W is linear in the bodies: link + payload
  return out;
}

void validateStudyConfig(const StudyConfig& cfg) {
  auto bad = [](const std::string& option, const std::string& why) {
    throw std::invalid_argument("reproduce: " + option + ": " + why);
  };
  auto g = [](double x) { return std::to_string(x); };
  if (!(cfg.duration > 0.0 && cfg.duration <= kMaxStudyDuration))  // also NaN
    bad("--duration", "must be a finite number in (0, 1e5] s, got " + g(cfg.duration));
  static_assert(kMaxStudyDuration == 1e5, "the message above states the bound");
  if (!(cfg.coulomb_smoothing >= 0.0) || !std::isfinite(cfg.coulomb_smoothing))
    bad("--coulomb-smoothing", "must be a finite number >= 0 (0: exact sign), got " + g(cfg.coulomb_smoothing));
  if (!(cfg.noise_q >= 0.0) || !std::isfinite(cfg.noise_q))
    bad("--noise-q", "must be a finite number >= 0, got " + g(cfg.noise_q));
  if (!(cfg.noise_qd >= 0.0) || !std::isfinite(cfg.noise_qd))
    bad("--noise-qd", "must be a finite number >= 0, got " + g(cfg.noise_qd));
  if (cfg.noise_seed < -1 || cfg.noise_seed > 4294967295LL)
    bad("--noise-seed", "must be in [0, 4294967295], got " + std::to_string(cfg.noise_seed));
  if (cfg.substeps < 1 || cfg.substeps > 1000)
    bad("--substeps", "must be in [1, 1000], got " + std::to_string(cfg.substeps));
  if (cfg.candidates < 1 || cfg.candidates > 100000)
    bad("--candidates", "must be in [1, 100000], got " + std::to_string(cfg.candidates));
  if (cfg.csv_decimation < 1) bad("--csv-decimation", "must be >= 1, got " + std::to_string(cfg.csv_decimation));
  if (cfg.plant != "rk4" && cfg.plant != "mujoco") bad("--plant", "'" + cfg.plant + "' (expected rk4 or mujoco)");
  if (!(cfg.payload_mass >= 0.0) || !std::isfinite(cfg.payload_mass))
    bad("--payload", "the mass must be a finite number >= 0 [kg], got " + g(cfg.payload_mass));
  if (!cfg.payload_com.allFinite()) bad("--payload", "the CoM must be finite [m]");
  if (cfg.payload_mass > 0.0 && !(cfg.payload_time > 0.0 && cfg.payload_time < cfg.duration))
    bad("--payload-time",
        "must be given with --payload, finite, in (0, --duration) s, got " + g(cfg.payload_time));
  if (cfg.payload_mass == 0.0 && std::isfinite(cfg.payload_time))
    bad("--payload-time", "needs --payload M,CX,CY,CZ with M > 0");
  if (cfg.controllers.empty()) bad("--controllers", "no controller given");
  for (std::size_t i = 0; i < cfg.controllers.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)  // two threads would write one CSV
      if (cfg.controllers[i] == cfg.controllers[j]) bad("--controllers", "'" + cfg.controllers[i] + "' given twice");
}

StudyResult runStudy(const Model& robot, const StudyConfig& cfg, const std::string& out_dir) {
  const auto wall0 = Clock::now();
  validateStudyConfig(cfg);
  std::filesystem::create_directories(out_dir);
  const DirLock lock(out_dir);
  Model plant = robot;
  plant.friction.smoothing.setConstant(cfg.coulomb_smoothing);  // 0: exact sign
  Model ctrl_model = plant;
  if (cfg.stribeck_ratio > 0.0) {  // the plant gets a Stribeck peak that the controllers' friction model lacks
    if (!(cfg.stribeck_velocity > 0.0)) throw std::invalid_argument("stribeck velocity must be > 0");
    plant.friction.stribeck = (cfg.stribeck_ratio - 1.0) * plant.friction.coulomb;
    plant.friction.stribeck_velocity = cfg.stribeck_velocity;
  }
  if (cfg.regressor_exact_sign) ctrl_model.friction.smoothing.setZero();
  if (cfg.tau_scale != 1.0) {  // saturation study: the controllers clamp their commands to scaled limits
    if (!(cfg.tau_scale > 0.0) || !std::isfinite(cfg.tau_scale)) throw std::invalid_argument("tau_scale must be > 0");
    if (!ctrl_model.limits.hasTorque()) throw std::invalid_argument("tau_scale: the model has no torque limits");
    ctrl_model.limits.tau_max *= cfg.tau_scale;
  }
  const BaseParameters bp = computeBaseParameters(ctrl_model);
  const int n = robot.dof(), N = bp.m + 3 * n;

  // Task 1: best of `candidates` Fourier trajectories by λ_min of the ideal Θ (NOTES §8, §10).
  ExcitationOptions eo;
  eo.candidates = cfg.candidates;
  eo.seed = cfg.seed;
  // The candidates scaled, checked and scored on the machine's cores (the scorer below is thread-safe: its data
  // are local); the design is the same for any count.
  eo.threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
  const double ts = 0.05;
  auto scorer = [&](const FourierTrajectory& tr) {
    return Eigen::SelfAdjointEigenSolver<MatrixX>(idealExcitation(ctrl_model, bp, tr, ts), Eigen::EigenvaluesOnly)
        .eigenvalues()[0];
  };
  // Task 2 (its CLIK table, a quarter second) does not depend on Task 1: built beside the design (issue #12).
  std::future<LemniscateTrajectory> task2 =
      std::async(std::launch::async, [&plant] { return LemniscateTrajectory(plant, LemniscateOptions{}); });
  const ExcitationDesign design = designExcitingTrajectory(plant, eo, scorer);
  const auto ev = Eigen::SelfAdjointEigenSolver<MatrixX>(idealExcitation(ctrl_model, bp, design.trajectory, ts),
                                                         Eigen::EigenvaluesOnly)
                      .eigenvalues();
  const StudyTrajectory traj(design.trajectory, task2.get());
  const bool payload = cfg.payload_mass > 0.0;
  if (payload && cfg.payload_time < design.trajectory.duration())
    throw std::invalid_argument("reproduce: --payload-time: must be >= the end of Task 1 (" +
                                std::to_string(design.trajectory.duration()) +
                                " s: the arm is at rest), got " + std::to_string(cfg.payload_time));
  const Model plant_after = payload ? withPayload(plant, cfg.payload_mass, cfg.payload_com) : plant;
  const Schedule schedule{traj, payload, payload ? cfg.payload_time : 0.0};
  {  // Task 2 flange path FK(q_d(t)) for Fig. 2.
    std::FILE* f = std::fopen((out_dir + "/task2_path.csv.tmp").c_str(), "w");
    if (!f) throw std::runtime_error(out_dir + "/task2_path.csv.tmp: cannot write");
    std::fprintf(f, "t,x,y,z\n");
    Data data(plant);
    VectorX q(n), qd(n), qdd(n);
    for (double t = traj.task2Start(); t <= traj.duration(); t += 0.01) {
      traj.evaluate(t, q, qd, qdd);
      forwardKinematics(plant, data, q);
      const Vec3 p = data.X_0f.translation();
      std::fprintf(f, "%.3f,%.9g,%.9g,%.9g\n", t, p.x(), p.y(), p.z());
    }
    if (std::fclose(f) != 0) throw std::runtime_error(out_dir + "/task2_path.csv.tmp: cannot write");
  }

  StudyResult result;
  result.robot = robot.name;
  result.plant = cfg.plant;
  result.N = N;
  result.m = bp.m;
  result.task1_lambda_min = ev[0];
  result.task1_cond = ev[N - 1] / ev[0];
  result.design_s = seconds(wall0, Clock::now());
  result.payload = payload;
  result.payload_time = cfg.payload_time;
  result.payload_mass = cfg.payload_mass;
  result.payload_com = cfg.payload_com;

  std::vector<ControllerConfig> ccfgs;
  for (const std::string& name : cfg.controllers) {
    // The paper's defaults, then the robot's own gains (sidecar `controller`), then --config.
    ControllerConfig c = ControllerConfig::paperDefaults(ctrl_model, N);
    if (!robot.controller_yaml.empty())
      c = parseControllerConfig(robot.controller_yaml, ctrl_model, N, robot.name + " sidecar: controller", &c);
    if (!cfg.config_path.empty()) c = loadControllerConfig(cfg.config_path, ctrl_model, N, &c);
    c.kind = controllerKindFromString(name);
    if (c.kind == ControllerKind::ComputedTorque || c.kind == ControllerKind::Pd)
      throw std::invalid_argument("reproduce: controller '" + name + "' is not adaptive (rclrc, clrc, slotine_li, carc)");
    ccfgs.push_back(c);
    result.dt = c.dt;
  }
  result.controllers.resize(ccfgs.size());
  Shared shared;
  std::vector<std::thread> threads;
  std::vector<std::exception_ptr> errors(ccfgs.size());
  for (std::size_t i = 0; i < ccfgs.size(); ++i) {
    result.controllers[i].name = cfg.controllers[i];
    threads.emplace_back([&, i] {
      try {
        runOne(plant, plant_after, ctrl_model, schedule, cfg, ccfgs[i],
               out_dir + "/" + cfg.controllers[i] + ".csv.tmp", result.controllers[i], shared);
      } catch (...) {
        errors[i] = std::current_exception();
      }
      shared.finished.fetch_add(1);
    });
  }
  if (cfg.progress) {
    const double total = cfg.duration / result.dt * static_cast<double>(ccfgs.size());
    while (shared.finished.load() < static_cast<int>(ccfgs.size())) {
      const double f = std::min(1.0, static_cast<double>(shared.done.load()) / total);
      const int w = 40, filled = static_cast<int>(f * w);
      std::fprintf(stderr, "\r  [%s%s] %3d%%  %.1f s", std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(w - filled), '.').c_str(), static_cast<int>(100 * f),
                   seconds(wall0, Clock::now()));
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    std::fprintf(stderr, "\r%60s\r", "");
  }
  for (auto& t : threads) t.join();
  std::vector<std::string> outputs{"task2_path.csv"};
  for (const std::string& name : cfg.controllers) outputs.push_back(name + ".csv");
  for (auto& e : errors)
    if (e) {
      for (const std::string& o : outputs) std::filesystem::remove(out_dir + "/" + o + ".tmp");
      std::rethrow_exception(e);
    }
  result.wall_s = seconds(wall0, Clock::now());
  writeSummary(result, out_dir + "/summary.json.tmp");
  // Complete files replace the old ones only now, summary.json last: an interrupted run leaves the previous
  // run's set intact (and *.tmp files), never a truncated CSV under the real name.
  outputs.push_back("summary.json");
  for (const std::string& o : outputs) renameInto(out_dir + "/" + o + ".tmp", out_dir + "/" + o);
  return result;
}

}  // namespace rclrc
