#pragma once
// The control law's regressor products (controlProducts, issue #12) with AVX2 + FMA: free of Eigen, compiled with
// -mavx2 -mfma in a translation unit of its own (products_avx2.cpp) and chosen by cpu::avx2(), as the plant's
// pass (dynamics/aba_kernel.hpp). Internal header (not installed).
namespace rclrc::sl {

/// Doubles of scratch per body (32-byte aligned): the transform's four blocks and the body force.
constexpr int kScratchPerBody = 56;
/// Doubles of output per body for the row sums: [r_0, ·, ·, ·, r_1..3, ·, r_4..6, ·, r_7..9, ·] (padded vectors).
constexpr int kRowStride = 16;
/// Where parameter l (0…9) of a body's row sum sits in its kRowStride doubles.
constexpr int rowSlot(int l) { return l == 0 ? 0 : l < 4 ? 3 + l : l < 7 ? 4 + l : 5 + l; }

/// The inputs, as RegressorData holds them: per body i, X + 12 i the joint transform X_up[i] (Transform's E
/// column-major, then r), S + 6 i the motion axis, v + 6 i the velocity v_i of the forward sweep, pi + 10 i the
/// body's parameters π_i (inertia.hpp's order); zeta, zetad, y n-vectors; a0 the base's u̇ (−gravity, 6).
struct Inputs {
  int n;
  const double* X;
  const double* S;
  const double* v;
  const double* pi;
  const double* zeta;
  const double* zetad;
  const double* y;
  const double* a0;
};

/// The Slotine–Li sweep of u (the velocities of ζ, q̇_r in the step) and u̇, the carried sum z_i = X_i z_{i−1} + y_i s_i, the body forces
/// F_i π_i = I(u̇ − ½ v × u) + ½[v ×* (I u) + u ×* (I v)] summed from the tip (tau_body[i] = s_iᵀ of the subtree's
/// force, without rotor or friction), and the row sums Row(z, u̇ − ½ v × u) − ½[Row(v × z, u) + Row(u × z, v)]
/// into rows (kRowStride per body). The portable pass's expressions (regressors.cpp) in fused multiply-adds: the
/// last bits differ. Only call when cpu::avx2() is true.
void productsAvx2(const Inputs& in, double* scratch, double* tau_body, double* rows) noexcept;

/// regressors.cpp's momentumSweep with AVX2 registers, unfused (sweep_avx2.cpp): v + 6 i = X_i v_{i−1} + q̇_i s_i
/// (v_{−1} = 0) and, when ag is not null, ag + 6 i = X_i a^g_{i−1} (a^g_{−1} = ag0, 6 doubles): bit for bit the
/// Eigen sweep of the portable build. X, S as in Inputs. Only call when cpu::avx2() is true.
void momentumSweepAvx2(int n, const double* X, const double* S, const double* qd, const double* ag0, double* v,
                       double* ag) noexcept;

}  // namespace rclrc::sl
