#pragma once
// Rigid-body algorithms as free functions over (const Model&, Data&), results in Data (and returned by
// reference). Inputs are checked by assert only: validate at the boundary (control/, python/).
// Dynamics: M(q) ζ̇ + C(q,q̇) ζ + G(q) with the Christoffel-consistent C (NOTES §3), friction F(q̇).
#include "rclrc/dynamics/data.hpp"

namespace rclrc {

/// X_{i-1}^i(q_i) = X_J(q_i) X_tree_i for every joint into X_up (size n, preallocated).
void computeJointTransforms(const Model& model, const VecIn& q, std::vector<Transform>& X_up);

/// Joint transforms X_up, frame poses X_0i and the flange pose X_0f.
void forwardKinematics(const Model& model, Data& data, const VecIn& q);

/// Generalized recursive Newton–Euler: data.tau = M(q) zetad + C(q, qd) zeta + G(q) (no friction).
/// With zeta = qd and zetad = qdd this is the usual inverse dynamics.
const VectorX& rnea(const Model& model, Data& data, const VecIn& q, const VecIn& qd, const VecIn& zeta,
                    const VecIn& zetad);

/// data.friction = F(q̇) = f_v q̇ + f_c s(q̇) + f_o.
const VectorX& frictionTorque(const Model& model, Data& data, const VecIn& qd);

/// data.tau = M q̈ + C q̇ + G + F(q̇).
const VectorX& inverseDynamics(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                               const VecIn& qdd);

/// data.g = G(q).
const VectorX& gravityTorque(const Model& model, Data& data, const VecIn& q);

/// data.M = M(q) by the composite rigid body algorithm (both triangles filled).
const MatrixX& crba(const Model& model, Data& data, const VecIn& q);

/// data.C = C(q, q̇), the Christoffel-consistent factorization (Ṁ = C + Cᵀ).
const MatrixX& coriolisMatrix(const Model& model, Data& data, const VecIn& q, const VecIn& qd);

/// data.qdd = M(q)^{-1} (tau - C q̇ - G - F(q̇)). Uses data.M, data.M_llt.
const VectorX& forwardDynamics(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                               const VecIn& tau);

/// The same q̈ by the articulated-body algorithm (Featherstone, RBDA §7.3) in O(n), without forming or factoring
/// M: the plant's integrator calls it 40 times per control period (issue #12). Agrees with forwardDynamics to
/// rounding (tests/test_dynamics.cpp); armature enters as I_a,j added to each joint's sᵀ IA s. Uses data.X_up,
/// data.friction and the ABA fields; not data.M. Where the CPU has AVX2 + FMA (and RCLRC_SIMD is not "generic")
/// the passes run in 4-double registers with fused multiply-adds (src/dynamics/aba_avx2.cpp, in
/// data.aba_scratch), else as forwardDynamicsAbaGeneric: the two agree to rounding, not bit for bit.
const VectorX& forwardDynamicsAba(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                                  const VecIn& tau);
/// The portable articulated-body pass (Eigen's fixed-size products; data.v, data.IA … data.uu), on every CPU.
const VectorX& forwardDynamicsAbaGeneric(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                                         const VecIn& tau);

/// Kinetic energy ½ q̇ᵀ M q̇ and potential energy -Σ m_i gᵀ p_com,i (for energy tests).
double kineticEnergy(const Model& model, Data& data, const VecIn& q, const VecIn& qd);
double potentialEnergy(const Model& model, Data& data, const VecIn& q);

/// Flange geometric Jacobian data.J (6 x n, angular rows first, frame 0) and data.Jdot_qd.
/// Calls forwardKinematics.
void flangeJacobian(const Model& model, Data& data, const VecIn& q, const VecIn& qd);

/// Pose of the flange in frame 0 as a 4x4 homogeneous matrix (after forwardKinematics).
Eigen::Matrix4d flangePose(const Data& data);
/// Pose of frame i (1..n) in frame 0 as a 4x4 homogeneous matrix (after forwardKinematics).
Eigen::Matrix4d framePose(const Data& data, int i);

}  // namespace rclrc
