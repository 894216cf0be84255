#pragma once
// The articulated-body forward dynamics with AVX2 + FMA (issue #12: the plant's 40 passes per control period
// are most of the study's time). Free of Eigen, like the learning kernels (learning/kernels.hpp): it is
// compiled with -mavx2 -mfma in a translation unit of its own and reads the workspace through plain arrays.
// forwardDynamicsAba (dynamics.cpp) calls it when cpu::avx2(). Internal header (not installed).
namespace rclrc::aba {

/// Doubles of scratch per body: the articulated inertia and bias force, c, Xᵀ U, the joint transform's vectors
/// and two scalars, each 3-vector padded to 4 doubles.
constexpr int kScratchPerBody = 128;

/// The inputs, as the workspace holds them: per body i, X + 12 i is the joint transform X_up[i] (E column-major,
/// then r), S + 6 i the motion axis s_i with S_unit[i] = k when s_i = e_k (else −1), W + 10 i the inertial
/// parameters (inertia.hpp's order), and armature[i] (null: none); qd, tau, friction are n-vectors and gravity
/// is the model's 3-vector.
struct Inputs {
  int n;
  const double* X;
  const double* S;
  const int* S_unit;
  const double* W;
  const double* armature;
  const double* qd;
  const double* tau;
  const double* friction;
  const double* gravity;
};

/// q̈ of the articulated-body algorithm: the three passes of forwardDynamicsAbaGeneric, each 6-vector as two
/// 3-vectors in 4-double registers and each 6 × 6 product by columns, the parent's inertia as Xᵀ IA X − Ut Utᵀ/D
/// (Ut = Xᵀ U) instead of Xᵀ (IA − U Uᵀ/D) X; one rounding per fused multiply-add, so the result differs from
/// the portable pass in the last bits. scratch: kScratchPerBody · n doubles, 32-byte aligned. Only call when
/// cpu::avx2() is true.
void forwardDynamicsAvx2(const Inputs& in, double* scratch, double* qdd) noexcept;

/// s[i] = sin(q[i]), c[i] = cos(q[i]) for i < n, four at a time by glibc's vector math library (libmvec's AVX2
/// variants, within 4 ulp of the correctly rounded values, where std::sin and std::cos are within 1). Only call
/// when cpu::avx2() is true.
void sinCosAvx2(int n, const double* q, double* s, double* c) noexcept;
/// y[i] = tanh(x[i]) for i < n, four at a time (libmvec, within 4 ulp). x and y may be the same array. Only call
/// when cpu::avx2() is true.
void tanhAvx2(int n, const double* x, double* y) noexcept;

}  // namespace rclrc::aba
