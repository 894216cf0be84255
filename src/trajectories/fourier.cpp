#include "rclrc/trajectories/fourier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "rclrc/trajectories/common.hpp"

namespace rclrc {

namespace {

// Envelope e(t) of the class comment and its derivatives.
Smoothstep envelope(double t, double T, double Tr) noexcept {
  if (t <= 0.0 || t >= T) return {0.0, 0.0, 0.0};
  if (Tr <= 0.0) return {1.0, 0.0, 0.0};
  if (t < Tr) {
    const Smoothstep s = smoothstep5(t / Tr);
    return {s.s, s.ds / Tr, s.dds / (Tr * Tr)};
  }
  if (t > T - Tr) {
    const Smoothstep s = smoothstep5((T - t) / Tr);
    return {s.s, -s.ds / Tr, s.dds / (Tr * Tr)};
  }
  return {1.0, 0.0, 0.0};
}

}  // namespace

FourierTrajectory::FourierTrajectory(VectorX rest, VectorX offset, MatrixX a, MatrixX b, double omega_f,
                                     double duration, double ramp)
    : rest_(std::move(rest)),
      offset_(std::move(offset)),
      a_(std::move(a)),
      b_(std::move(b)),
      omega_(omega_f),
      duration_(duration),
      ramp_(ramp) {
  const auto n = rest_.size();
  if (offset_.size() != n || a_.rows() != n || b_.rows() != n || b_.cols() != a_.cols())
    throw std::invalid_argument("FourierTrajectory: expected offset (" + std::to_string(n) + "), a and b (" +
                                std::to_string(n) + " x H) of equal sizes");
  if (!(omega_ > 0.0) || !(duration_ > 0.0) || ramp_ < 0.0 || 2.0 * ramp_ > duration_)
    throw std::invalid_argument("FourierTrajectory: need omega_f > 0, duration > 0, 0 <= ramp <= duration/2");
}

void FourierTrajectory::evaluate(double t, VectorX& q, VectorX& qd, VectorX& qdd) const noexcept {
  const Smoothstep e = envelope(t, duration_, ramp_);
  q = rest_;
  qd.setZero();
  qdd.setZero();
  if (e.s == 0.0 && e.ds == 0.0 && e.dds == 0.0) return;
  // qd, qdd first hold Δ̇, Δ̈; q - rest holds c + Δ.
  VectorX& x = q;
  x = offset_;
  for (Eigen::Index l = 0; l < a_.cols(); ++l) {
    const double wl = omega_ * static_cast<double>(l + 1);
    const double s = std::sin(wl * t), c = std::cos(wl * t);
    x += (s / wl) * a_.col(l) - (c / wl) * b_.col(l);
    qd += c * a_.col(l) + s * b_.col(l);
    qdd += (-wl * s) * a_.col(l) + (wl * c) * b_.col(l);
  }
  // q = r + e x, q̇ = ė x + e ẋ, q̈ = ë x + 2 ė ẋ + e ẍ.
  qdd = e.dds * x + 2.0 * e.ds * qd + e.s * qdd;
  qd = e.ds * x + e.s * qd;
  q = rest_ + e.s * x;
}

void FourierTrajectory::scaleJoint(int j, double k) {
  offset_[j] *= k;
  a_.row(j) *= k;
  b_.row(j) *= k;
}

double minRmsVelocityScore(const FourierTrajectory& trajectory) {
  const int n = trajectory.dof();
  VectorX q(n), qd(n), qdd(n), sum = VectorX::Zero(n);
  const long K = std::lround(trajectory.duration() / 0.01);
  for (long k = 0; k <= K; ++k) {
    trajectory.evaluate(0.01 * static_cast<double>(k), q, qd, qdd);
    sum += qd.cwiseAbs2();
  }
  return std::sqrt(sum.minCoeff() / static_cast<double>(K + 1));
}

ExcitationDesign designExcitingTrajectory(const Model& model, const ExcitationOptions& o,
                                          const ExcitationScorer& scorer) {
  const int n = model.dof();
  const JointLimits& L = model.limits;
  if (!L.hasPosition() || !L.hasVelocity() || !L.hasAcceleration())
    throw std::invalid_argument("designExcitingTrajectory: model '" + model.name +
                                "' needs position, velocity and acceleration limits");
  if (o.candidates < 1 || o.harmonics < 1 || !(o.check_dt > 0.0) || !(o.velocity_fraction > 0.0) ||
      !(o.acceleration_fraction > 0.0) || o.position_margin < 0.0 || o.position_margin >= 0.5)
    throw std::invalid_argument(
        "designExcitingTrajectory: need candidates >= 1, harmonics >= 1, check_dt > 0, positive fractions "
        "and position_margin in [0, 0.5)");
  const VectorX& home = model.home;
  VectorX lo(n), hi(n);
  for (int j = 0; j < n; ++j) {
    // An unlimited (continuous) joint has an infinite range: no position bound, no margin.
    const double range = L.q_max[j] - L.q_min[j];
    const double margin = std::isfinite(range) ? o.position_margin * range : 0.0;
    lo[j] = L.q_min[j] + margin - home[j];  // allowed excursion below home (< 0)
    hi[j] = L.q_max[j] - margin - home[j];
    if (!(lo[j] < 0.0 && hi[j] > 0.0))
      throw std::invalid_argument("designExcitingTrajectory: home of joint " + std::to_string(j + 1) +
                                  " is not inside its limits shrunk by the position margin");
  }
  // Sine/cosine tables on the grid, shared by all candidates: X = c + S A - C B (scaled per harmonic).
  const int H = o.harmonics;
  const long K = std::lround(o.duration / o.check_dt) + 1;
  MatrixX Sn(K, H), Cn(K, H);
  VectorX e(K), de(K), dde(K);
  for (long k = 0; k < K; ++k) {
    const double t = std::min(static_cast<double>(k) * o.check_dt, o.duration);
    for (int l = 0; l < H; ++l) {
      Sn(k, l) = std::sin(o.omega_f * (l + 1) * t);
      Cn(k, l) = std::cos(o.omega_f * (l + 1) * t);
    }
    const Smoothstep s = envelope(t, o.duration, o.ramp);
    e[k] = s.s;
    de[k] = s.ds;
    dde[k] = s.dds;
  }
  VectorX wl(H);
  for (int l = 0; l < H; ++l) wl[l] = o.omega_f * (l + 1);

  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  if (o.threads < 1) throw std::invalid_argument("designExcitingTrajectory: need threads >= 1");
  // The draws, in order from one RNG stream (a, b, then the offsets' uniforms, per candidate); everything
  // after them is independent per candidate and runs on the threads.
  struct Draw {
    MatrixX a, b;
    VectorX u;
  };
  std::vector<Draw> draws(static_cast<std::size_t>(o.candidates));
  for (Draw& d : draws) {
    d.a.resize(n, H);
    d.b.resize(n, H);
    d.u.resize(n);
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < H; ++l) {
        d.a(j, l) = N01(rng);
        d.b(j, l) = N01(rng);
      }
    for (int j = 0; j < n; ++j) d.u[j] = U(rng);
  }
  // Candidate i on thread i mod threads; the best is the first maximum in draw order, whatever the thread count.
  std::vector<FourierTrajectory> trajs(draws.size());
  std::vector<char> feasible(draws.size(), 0);
  std::vector<double> score(draws.size(), 0.0);
  auto runEvery = [&](int first, int stride) {
    MatrixX D(K, n), Dd(K, n), Ddd(K, n);  // Δ, Δ̇, Δ̈ on the grid (K x n), one set per thread
    VectorX c(n);
    for (int cand = first; cand < o.candidates; cand += stride) {
      const Draw& dr = draws[static_cast<std::size_t>(cand)];
      D.noalias() = Sn * (dr.a.array().rowwise() / wl.transpose().array()).matrix().transpose();
      D.noalias() -= Cn * (dr.b.array().rowwise() / wl.transpose().array()).matrix().transpose();
      Dd.noalias() = Cn * dr.a.transpose();
      Dd.noalias() += Sn * dr.b.transpose();
      Ddd.noalias() = -Sn * (dr.a.array().rowwise() * wl.transpose().array()).matrix().transpose();
      Ddd.noalias() += Cn * (dr.b.array().rowwise() * wl.transpose().array()).matrix().transpose();
      for (int j = 0; j < n; ++j) {
        const double rms = std::sqrt(D.col(j).squaredNorm() / static_cast<double>(K));
        c[j] = o.offset_fraction * rms * dr.u[j];
      }
      FourierTrajectory cand_traj(home, c, dr.a, dr.b, o.omega_f, o.duration, o.ramp);
      bool ok = true;
      for (int j = 0; j < n && ok; ++j) {
        // Everything is linear in the joint's scale k: the largest k that satisfies every grid constraint.
        double k_max = std::numeric_limits<double>::infinity();
        const double vmax = o.velocity_fraction * L.qd_max[j], amax = o.acceleration_fraction * L.qdd_max[j];
        for (long k = 0; k < K; ++k) {
          const double x = c[j] + D(k, j);
          const double p = e[k] * x;
          const double v = de[k] * x + e[k] * Dd(k, j);
          const double acc = dde[k] * x + 2.0 * de[k] * Dd(k, j) + e[k] * Ddd(k, j);
          if (p > 0.0) k_max = std::min(k_max, hi[j] / p);
          if (p < 0.0) k_max = std::min(k_max, lo[j] / p);
          if (v != 0.0) k_max = std::min(k_max, vmax / std::abs(v));
          if (acc != 0.0) k_max = std::min(k_max, amax / std::abs(acc));
        }
        if (!std::isfinite(k_max) || !(k_max > 0.0))
          ok = false;
        else
          cand_traj.scaleJoint(j, o.scale_safety * k_max);
      }
      if (!ok) continue;
      const auto i = static_cast<std::size_t>(cand);
      score[i] = scorer(cand_traj);
      trajs[i] = std::move(cand_traj);
      feasible[i] = 1;
    }
  };
  const int T = std::max(1, std::min(o.threads, o.candidates));
  if (T == 1) {
    runEvery(0, 1);
  } else {
    std::vector<std::thread> pool;
    std::exception_ptr error;
    std::mutex error_mutex;
    for (int t = 0; t < T; ++t)
      pool.emplace_back([&, t] {
        try {
          runEvery(t, T);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      });
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
  }
  ExcitationDesign best;
  best.score = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < o.candidates; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (feasible[k] && score[k] > best.score) {
      best.score = score[k];
      best.best_index = i;
    }
  }
  if (best.best_index >= 0) best.trajectory = std::move(trajs[static_cast<std::size_t>(best.best_index)]);
  if (best.best_index < 0)
    throw std::runtime_error("designExcitingTrajectory: model '" + model.name + "': none of the " +
                             std::to_string(o.candidates) +
                             " candidates fits the model's joint limits around its home posture (check q_min/q_max, "
                             "qd_max, qdd_max and home in the model file)");
  return best;
}

}  // namespace rclrc
