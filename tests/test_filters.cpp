// Zero-order-hold filters (NOTES §5): exactness against continuous-time closed forms, DDF frequency response.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <vector>

#include "alloc_guard.hpp"
#include "rclrc/learning/filters.hpp"
#include "test_helpers.hpp"

using namespace rclrc;

TEST(LowPassFilter, ConstantsForPaperSettings) {
  const LowPassFilter f(5.0, 1e-3);
  EXPECT_NEAR(f.beta(), std::exp(-5e-3), 1e-16);
  EXPECT_NEAR(f.alphaDiscrete(), 4.98752, 5e-6);  // NOTES §5
  EXPECT_NEAR(f.alphaDiscrete(), (1.0 - std::exp(-5e-3)) / 1e-3, 1e-12);
  EXPECT_NEAR(f.gain() + f.beta(), 1.0, 1e-16);
  EXPECT_THROW(LowPassFilter(0.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(LowPassFilter(5.0, -1.0), std::invalid_argument);
  EXPECT_THROW(DirtyDerivativeFilter(50.0, 1e-3, 0), std::invalid_argument);
}

// Piecewise-constant input u_j on [jT, (j+1)T): the continuous solution of ẋ = α(u - x) at t_k = kT is the
// superposition of steps, x(t_k) = x0 e^{-α t_k} + Σ_{j<k} (u_j - u_{j-1}) (1 - e^{-α (t_k - t_j)}), u_{-1} =
// 0.
TEST(LowPassFilter, StepAndStaircaseRampMatchContinuousClosedForm) {
  for (const double alpha : {5.0, 50.0}) {
    const double T = 1e-3;
    const LowPassFilter f(alpha, T);
    // Step from x0.
    {
      const double x0 = -0.7, u = 2.3;
      Eigen::Matrix<double, 1, 1> x{x0}, in{u};
      double max_err = 0.0;
      for (int k = 1; k <= 3000; ++k) {
        f.update(x, in);
        const double t = k * T;
        const double exact = u + (x0 - u) * std::exp(-alpha * t);
        max_err = std::max(max_err, std::abs(x[0] - exact));
      }
      EXPECT_LE(max_err, 1e-14) << "alpha = " << alpha;
    }
    // Staircase ramp u_j = c j T: steps of height cT at t_j = jT, j ≥ 1; closed geometric sum with exp.
    {
      const double c = 1.7;
      Eigen::Matrix<double, 1, 1> x{0.0}, in;
      double max_rel = 0.0;
      for (int k = 1; k <= 3000; ++k) {
        in[0] = c * (k - 1) * T;  // input held over [(k-1)T, kT)
        f.update(x, in);
        // x(t_k) = cT Σ_{j=1}^{k-1} (1 - e^{-α(k-j)T}) = cT [(k-1) - Σ_{m=1}^{k-1} e^{-α m T}].
        double geo = 0.0;
        for (int m = 1; m <= k - 1; ++m) geo += std::exp(-alpha * m * T);
        const double exact = c * T * ((k - 1) - geo);
        max_rel = std::max(max_rel, std::abs(x[0] - exact) / std::max(1.0, std::abs(exact)));
      }
      EXPECT_LE(max_rel, 1e-14) << "alpha = " << alpha;
    }
  }
}

TEST(LowPassFilter, RandomPiecewiseConstantInputMatchesSuperposition) {
  const double alpha = 5.0, T = 1e-3;
  const LowPassFilter f(alpha, T);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> u;
  Eigen::Matrix<double, 1, 1> x{0.4}, in;
  const double x0 = x[0];
  double max_err = 0.0;
  for (int k = 0; k < 800; ++k) {
    u.push_back(k % 37 == 0 ? U(rng) : (k == 0 ? 0.0 : u.back()));  // held for stretches of 37 samples
    in[0] = u.back();
    f.update(x, in);
    const double tk = (k + 1) * T;
    double exact = x0 * std::exp(-alpha * tk);
    for (int j = 0; j <= k; ++j) {
      const double du = u[j] - (j == 0 ? 0.0 : u[j - 1]);
      if (du != 0.0) exact += du * -std::expm1(-alpha * (tk - j * T));
    }
    max_err = std::max(max_err, std::abs(x[0] - exact));
  }
  EXPECT_LE(max_err, 1e-14);
}

TEST(LowPassFilter, MatrixVectorAndBlockUpdatesAgreeExactly) {
  const LowPassFilter f(5.0, 1e-3);
  std::mt19937 rng(9);
  MatrixX X = MatrixX::Random(7, 64), In = MatrixX::Random(7, 64);
  MatrixX X_cols = X, X_big = MatrixX::Zero(9, 70);
  X_big.block(1, 2, 7, 64) = X;
  for (int k = 0; k < 10; ++k) {
    f.update(X, In);
    for (int j = 0; j < 64; ++j) {
      VectorX col = X_cols.col(j);
      f.update(col, In.col(j));
      X_cols.col(j) = col;
    }
    f.update(X_big.block(1, 2, 7, 64), In);  // a temporary block expression
    In = MatrixX::Random(7, 64);
  }
  EXPECT_EQ((X - X_cols).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((X - X_big.block(1, 2, 7, 64)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(X_big.col(0).cwiseAbs().maxCoeff(), 0.0);  // outside the block untouched
}

// DDF on q̇ = A sin(ω t) sampled at t_k: the steady state is the discrete frequency response
// H_d(e^{jωT}) = λ (z-1)/(z-β) (exact for the recursion), which tends to the continuous λ jω/(jω+λ): the
// estimate is the true derivative A ω cos(ω t) scaled by λ/√(λ²+ω²) and lagged by atan(ω/λ).
TEST(DirtyDerivativeFilter, SinusoidFrequencyResponseAndPhaseLag) {
  const double T = 1e-3, A = 0.8;
  for (const double lambda : {8.0, 50.0}) {
    for (const double w : {1.0, 3.0}) {
      DirtyDerivativeFilter ddf(lambda, T, 1);
      VectorX qd(1), est(1);
      qd[0] = 0.0;
      ddf.reset(qd);
      const std::complex<double> z = std::polar(1.0, w * T);
      const std::complex<double> Hd = lambda * (z - 1.0) / (z - ddf.beta());
      const std::complex<double> Hc = lambda * std::complex<double>(0.0, w) / std::complex<double>(lambda, w);
      double max_err_d = 0.0, max_err_c = 0.0, max_err_true = 0.0;
      const int settle = static_cast<int>(40.0 / lambda / T);  // e^{-40}: transient gone
      for (int k = 0; k < settle + 10000; ++k) {
        const double t = k * T;
        qd[0] = A * std::sin(w * t);
        ddf.estimate(qd, est);
        ddf.update(qd);
        if (k < settle) continue;
        const double yd = A * std::abs(Hd) * std::sin(w * t + std::arg(Hd));
        const double yc = A * std::abs(Hc) * std::sin(w * t + std::arg(Hc));
        const double lag = std::atan(w / lambda);
        const double y_lagged = A * w * lambda / std::hypot(lambda, w) * std::cos(w * t - lag);
        max_err_d = std::max(max_err_d, std::abs(est[0] - yd));
        max_err_c = std::max(max_err_c, std::abs(est[0] - yc));
        max_err_true = std::max(max_err_true, std::abs(est[0] - A * w * std::cos(w * t)));
        EXPECT_NEAR(yc, y_lagged, 1e-12);
      }
      EXPECT_LE(max_err_d, 1e-11 * A * w) << lambda << " " << w;
      // The held input lags q̇ by half a sample, so z lags by T/2: the estimate differs from the continuous
      // response by ≈ (λT/2 + ωT/2) relative.
      const double tol_c = (0.6 * lambda * T + w * T) * A * w;
      EXPECT_LE(max_err_c, tol_c) << lambda << " " << w;
      // The lag is what makes the DDF inexact (the paper's point): error ≈ A ω |1 - H_c/(jω)|.
      const double expected = A * w * std::abs(1.0 - Hc / std::complex<double>(0.0, w));
      EXPECT_NEAR(max_err_true, expected, tol_c) << lambda << " " << w;
    }
  }
}

TEST(DirtyDerivativeFilter, ConstantAccelerationSettlesToTrueValue) {
  // q̇ = a t sampled (constant acceleration a): the continuous DDF output a(1 - e^{-λt}) tends to a; the
  // sampled one tends to its discrete steady state a λT/(1-β) = a λ/λ_d, within O(λT) of a.
  const double T = 1e-3, lambda = 50.0, a = 2.0;
  DirtyDerivativeFilter ddf(lambda, T, 3);
  VectorX qd = VectorX::Zero(3), est(3);
  for (int k = 0; k < 2000; ++k) {
    qd.setConstant(a * k * T);
    ddf.estimate(qd, est);
    ddf.update(qd);
  }
  // Discrete steady state: z_k = q̇_k - aT/(1-β)  ⇒  λ(q̇_k - z_k) = a λT/(1-β) = a λ/λ_d.
  const double ss = a * lambda * T / (1.0 - ddf.beta());
  EXPECT_NEAR(est[0], ss, 1e-9);
  EXPECT_NEAR(ss, a, a * lambda * T);  // → a as T → 0
  EXPECT_EQ(est[1], est[0]);
}

TEST(DirtyDerivativeFilter, StateSnapshotRestoreAndNoAlloc) {
  DirtyDerivativeFilter ddf(8.0, 1e-3, 7);
  std::mt19937 rng(2);
  VectorX qd = test::randomVector(7, rng), est(7), est2(7);
  ddf.reset(qd);
  ddf.estimate(qd, est);
  EXPECT_EQ(est.cwiseAbs().maxCoeff(), 0.0);
  for (int k = 0; k < 5; ++k) ddf.update(test::randomVector(7, rng));
  const VectorX snap = ddf.state();
  ddf.estimate(qd, est);
  ddf.update(qd);
  ddf.setState(snap);
  ddf.estimate(qd, est2);
  EXPECT_EQ((est - est2).cwiseAbs().maxCoeff(), 0.0);
  const LowPassFilter f(5.0, 1e-3);
  MatrixX X = MatrixX::Random(7, 64), In = MatrixX::Random(7, 64);
  test::AllocGuard guard;
  for (int k = 0; k < 100; ++k) {
    ddf.estimate(qd, est);
    ddf.update(qd);
    f.update(X, In);
    f.update(X.block(0, 0, 7, 43), In.block(0, 0, 7, 43));
  }
  EXPECT_EQ(guard.count(), 0);
}
