#pragma once
// Workspace for every algorithm of a Model: sized once by Data(model); no algorithm allocates afterwards.
#include <Eigen/Cholesky>
#include <vector>

#include "rclrc/model/model.hpp"

namespace rclrc {

struct Data {
  explicit Data(const Model& model);

  int n = 0;
  // Kinematics (forwardKinematics).
  std::vector<Transform> X_up;    ///< X_{i-1}^i(q): motion coords, frame i-1 -> frame i (n)
  std::vector<Transform> X_0i;    ///< frame 0 -> frame i (n); its pose(): frame i in frame 0
  Transform X_0f;                 ///< frame 0 -> flange
  std::vector<Vec6> S;            ///< joint motion axes s_i in frame i (n)
  std::vector<int> S_unit;        ///< k if S[i] is exactly the unit vector e_k, else -1 (general axis) (n)
  // Recursions.
  std::vector<Vec6> v, u, ud, f;  ///< body velocity, auxiliary velocity, its rate, body force (n)
  std::vector<Vec10> I_c;         ///< composite inertias for CRBA (n), as 10-vectors
  VectorX tau;                    ///< output of rnea / inverseDynamics (n)
  VectorX friction;               ///< output of frictionTorque (n)
  VectorX g;                      ///< output of gravityTorque (n)
  VectorX qdd;                    ///< output of forwardDynamics (n)
  MatrixX M;                      ///< output of crba (n x n, both triangles)
  MatrixX C;                      ///< output of coriolisMatrix (n x n)
  Eigen::LLT<MatrixX> M_llt;      ///< factor of M used by forwardDynamics
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;  ///< flange geometric Jacobian (6 x n), [angular; linear], frame 0
  Vec6 Jdot_qd = Vec6::Zero();    ///< flange J̇ q̇, [angular; linear], frame 0
  // Articulated-body algorithm (forwardDynamicsAba): the portable pass's fields, then the AVX2 pass's.
  std::vector<Mat6> IA;           ///< articulated inertias (n)
  std::vector<Vec6> pA, U, c;     ///< bias forces, IA s, velocity-product accelerations (n)
  VectorX D, D_inv, uu;           ///< sᵀ IA s (+ armature), 1 / D, τ − F − sᵀ pA (n)
  VectorX aba_scratch;            ///< the AVX2 pass's workspace (its own layout, in place of IA … uu)
  VectorX aba_in;                  ///< the AVX2 pass's inputs: the inertial parameters (10 n), sin q, cos q (n each)
  VectorX tmp_n;                  ///< scratch (n)
  VectorX unit_n;                 ///< scratch for unit vectors e_j (n), used by coriolisMatrix
};

}  // namespace rclrc
