// Resampling and Savitzky–Golay smoothing (identification/smoothing.hpp).
#include "rclrc/identification/smoothing.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rclrc {

SavitzkyGolay::SavitzkyGolay(int window, int order) : h_(window / 2) {
  if (order < 1 || window % 2 == 0 || window <= order)
    throw std::invalid_argument("Savitzky-Golay: need an odd window > order >= 1, got window " +
                                std::to_string(window) + ", order " + std::to_string(order));
  const int w = window, p = order + 1;
  // Offsets scaled to [-1, 1] for conditioning: x_r = (r − h)/h.
  MatrixX V(w, p);
  for (int r = 0; r < w; ++r)
    for (int c = 0; c < p; ++c) V(r, c) = std::pow(static_cast<double>(r - h_) / h_, c);
  const MatrixX pinv = (V.transpose() * V).ldlt().solve(V.transpose());  // p × w: fit coefficients
  value_.resize(w, w);
  slope_.resize(w, w);
  for (int r = 0; r < w; ++r) {
    const double x = static_cast<double>(r - h_) / h_;
    Eigen::RowVectorXd ev(p), ed = Eigen::RowVectorXd::Zero(p);
    for (int c = 0; c < p; ++c) {
      ev[c] = std::pow(x, c);
      if (c > 0) ed[c] = c * std::pow(x, c - 1) / h_;  // d/d(sample) of x^c, x = offset / h
    }
    value_.row(r) = ev * pinv;
    slope_.row(r) = ed * pinv;
  }
}

void SavitzkyGolay::apply(const MatrixX& x, int derivative, double step, MatrixX& out) const {
  const int K = static_cast<int>(x.rows()), w = window();
  if (K < w)
    throw std::invalid_argument("Savitzky-Golay: " + std::to_string(K) + " samples, fewer than the window " +
                                std::to_string(w));
  const MatrixX& Wt = derivative ? slope_ : value_;
  const double scale = derivative ? 1.0 / step : 1.0;
  out.resize(K, x.cols());
  for (int i = 0; i < K; ++i) {
    const int s = std::clamp(i - h_, 0, K - w);  // window start; the sample sits at offset i − s − h
    out.row(i) = scale * (Wt.row(i - s) * x.middleRows(s, w));
  }
}

UniformLog resampleJointLog(const JointLog& log, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("resample: grid step must be positive");
  UniformLog u;
  u.t0 = log.t[0];
  u.dt = dt;
  const int K = static_cast<int>(std::floor(log.duration() / dt * (1.0 + 1e-12))) + 1;
  const int n = log.dof();
  u.q.resize(K, n);
  u.qd.resize(K, n);
  u.tau.resize(K, n);
  Eigen::Index k = 0;  // log.t[k] <= t < log.t[k+1]
  for (int i = 0; i < K; ++i) {
    const double t = u.time(i);
    while (k + 2 < log.t.size() && log.t[k + 1] <= t) ++k;
    const double a = std::clamp((t - log.t[k]) / (log.t[k + 1] - log.t[k]), 0.0, 1.0);
    u.q.row(i) = (1.0 - a) * log.q.row(k) + a * log.q.row(k + 1);
    u.qd.row(i) = (1.0 - a) * log.qd.row(k) + a * log.qd.row(k + 1);
    u.tau.row(i) = (1.0 - a) * log.tau.row(k) + a * log.tau.row(k + 1);
  }
  return u;
}

UniformLog smoothJointLog(const JointLog& log, double dt, int window, int order) {
  UniformLog u = resampleJointLog(log, dt);
  const SavitzkyGolay sg(window, order);
  MatrixX tmp;
  sg.apply(u.qd, 1, dt, u.qdd);
  sg.apply(u.qd, 0, dt, tmp);
  u.qd.swap(tmp);
  sg.apply(u.tau, 0, dt, tmp);
  u.tau.swap(tmp);
  return u;
}

VectorX estimateQdNoise(const JointLog& log) {
  const int K = log.samples(), n = log.dof();
  if (K < 3) throw std::invalid_argument("estimateQdNoise: needs at least 3 samples, got " + std::to_string(K));
  VectorX sigma(n), d(K - 2);
  for (int j = 0; j < n; ++j) {
    for (int k = 1; k + 1 < K; ++k) {
      // h2 x_k-1 − (h1 + h2) x_k + h1 x_k+1 vanishes on any straight line; divided by its noise gain it has
      // variance σ² (uniform steps: (x_k+1 − 2x_k + x_k-1)/√6).
      const double h1 = log.t[k] - log.t[k - 1], h2 = log.t[k + 1] - log.t[k];
      const double c = h2 * log.qd(k - 1, j) - (h1 + h2) * log.qd(k, j) + h1 * log.qd(k + 1, j);
      d[k - 1] = std::abs(c) / std::sqrt(h1 * h1 + h2 * h2 + (h1 + h2) * (h1 + h2));
    }
    auto mid = d.begin() + (K - 2) / 2;
    std::nth_element(d.begin(), mid, d.end());
    sigma[j] = 1.4826 * *mid;  // the MAD of a Gaussian is 0.6745 σ
  }
  return sigma;
}

}  // namespace rclrc

