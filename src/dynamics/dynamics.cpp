#include "rclrc/dynamics/dynamics.hpp"

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "../spatial/cpu.hpp"
#include "aba_kernel.hpp"
#include "rclrc/model/inertia.hpp"

namespace rclrc {
namespace {

/// X_{i-1}^i(q_i) = X_J(q_i) X_tree_i, given c = cos q_i and s = sin q_i (read for revolute joints only).
inline void jointTransform(const Joint& joint, double q, double c, double s, Transform& X) {
  const Transform& T = joint.X_tree;
  if (joint.type == JointType::Revolute) {
    if (joint.axis.x() == 0.0 && joint.axis.y() == 0.0 && joint.axis.z() == 1.0) {
      // RotZ(q)^T E_tree, written out (the common modified-DH case).
      X.E.row(0) = c * T.E.row(0) + s * T.E.row(1);
      X.E.row(1) = -s * T.E.row(0) + c * T.E.row(1);
      X.E.row(2) = T.E.row(2);
    } else {
      const Mat3 K = skew(joint.axis);  // Rodrigues, as rotAxis
      const Mat3 R = Mat3::Identity() + s * K + (1.0 - c) * K * K;
      X.E.noalias() = R.transpose() * T.E;
    }
    X.r = T.r;
  } else {
    X.E = T.E;
    X.r = T.r + T.E.transpose() * (joint.axis * q);
  }
}
// Out of line, as GCC kept it before the (c, s) variant above existed: inlined into rnea it cost BM_RNEA/panda
// 7 % (side by side, 3 rounds).
[[gnu::noinline]] void jointTransform(const Joint& joint, double q, Transform& X) {
  if (joint.type == JointType::Revolute) {
    const double c = std::cos(q), s = std::sin(q);  // one sincos call
    jointTransform(joint, q, c, s, X);
  } else {
    jointTransform(joint, q, 1.0, 0.0, X);
  }
}

/// Shared generalized RNEA. gravity_on = false drops G (used for C(q, q̇) columns).
void rneaImpl(const Model& model, Data& data, const VecIn& qd, const VecIn& zeta, const VecIn& zetad,
              bool gravity_on) {
  const int n = data.n;
  const bool same = (zeta.data() == qd.data()) || zeta == qd;
  Vec6 a0 = Vec6::Zero();
  if (gravity_on) a0.tail<3>() = -model.gravity;  // base "accelerates up" (NOTES E5)
  for (int i = 0; i < n; ++i) {
    const Transform& X = data.X_up[i];
    const Vec6& s = data.S[i];
    const Vec10& W = model.joints[i].W;
    if (i == 0) {
      data.v[i] = qd[i] * s;
      data.ud[i] = X.apply(a0) + zetad[i] * s;
    } else {
      data.v[i] = X.apply(data.v[i - 1]) + qd[i] * s;
      data.ud[i] = X.apply(data.ud[i - 1]) + zetad[i] * s;
    }
    if (same) {
      data.ud[i] += crossMotion(data.v[i], qd[i] * s);
      data.f[i] = inertiaTimes(W, data.ud[i]) + crossForce(data.v[i], inertiaTimes(W, data.v[i]));
    } else {
      data.u[i] = (i == 0 ? Vec6::Zero() : X.apply(data.u[i - 1])) + zeta[i] * s;
      data.ud[i] += crossMotion(data.v[i], zeta[i] * s);
      // Christoffel-consistent body force: I u̇ + ½[v×* I u + u×* I v − I (v × u)] (NOTES §3).
      const Vec6 Iu = inertiaTimes(W, data.u[i]), Iv = inertiaTimes(W, data.v[i]);
      data.f[i] = inertiaTimes(W, data.ud[i]) +
                  0.5 * (crossForce(data.v[i], Iu) + crossForce(data.u[i], Iv) -
                         inertiaTimes(W, crossMotion(data.v[i], data.u[i])));
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    data.tau[i] = data.S[i].dot(data.f[i]);
    if (i > 0) data.f[i - 1] += data.X_up[i].applyTranspose(data.f[i]);
  }
  if (model.hasArmature()) data.tau += model.armature.cwiseProduct(zetad);  // rotor: I_a,j ζ̇_j
}

void updateJointTransforms(const Model& model, Data& data, const VecIn& q) {
  for (int i = 0; i < data.n; ++i) jointTransform(model.joints[i], q[i], data.X_up[i]);
}

}  // namespace

void computeJointTransforms(const Model& model, const VecIn& q, std::vector<Transform>& X_up) {
  assert(q.size() == model.dof() && static_cast<int>(X_up.size()) == model.dof());
  for (int i = 0; i < model.dof(); ++i) jointTransform(model.joints[i], q[i], X_up[i]);
}


void forwardKinematics(const Model& model, Data& data, const VecIn& q) {
  assert(q.size() == data.n);
  updateJointTransforms(model, data, q);
  for (int i = 0; i < data.n; ++i) data.X_0i[i] = i == 0 ? data.X_up[0] : data.X_up[i] * data.X_0i[i - 1];
  data.X_0f = model.X_flange * data.X_0i[data.n - 1];
}

const VectorX& rnea(const Model& model, Data& data, const VecIn& q, const VecIn& qd, const VecIn& zeta,
                    const VecIn& zetad) {
  assert(q.size() == data.n && qd.size() == data.n && zeta.size() == data.n && zetad.size() == data.n);
  updateJointTransforms(model, data, q);
  rneaImpl(model, data, qd, zeta, zetad, true);
  return data.tau;
}

const VectorX& frictionTorque(const Model& model, Data& data, const VecIn& qd) {
  assert(qd.size() == data.n);
  for (int j = 0; j < data.n; ++j) data.friction[j] = model.jointFriction(j, qd[j]);
  return data.friction;
}

const VectorX& inverseDynamics(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                               const VecIn& qdd) {
  rnea(model, data, q, qd, qd, qdd);
  data.tau += frictionTorque(model, data, qd);
  return data.tau;
}

const VectorX& gravityTorque(const Model& model, Data& data, const VecIn& q) {
  assert(q.size() == data.n);
  updateJointTransforms(model, data, q);
  data.tmp_n.setZero();
  rneaImpl(model, data, data.tmp_n, data.tmp_n, data.tmp_n, true);
  data.g = data.tau;
  return data.g;
}

const MatrixX& crba(const Model& model, Data& data, const VecIn& q) {
  assert(q.size() == data.n);
  const int n = data.n;
  updateJointTransforms(model, data, q);
  for (int i = 0; i < n; ++i) data.I_c[i] = model.joints[i].W;
  for (int i = n - 1; i > 0; --i) data.I_c[i - 1] += inertiaToParent(data.X_up[i], data.I_c[i]);
  for (int i = 0; i < n; ++i) {
    Vec6 F = inertiaTimes(data.I_c[i], data.S[i]);
    data.M(i, i) = data.S[i].dot(F);
    for (int j = i; j > 0; --j) {
      F = data.X_up[j].applyTranspose(F);
      data.M(i, j - 1) = data.M(j - 1, i) = data.S[j - 1].dot(F);
    }
  }
  if (model.hasArmature()) data.M.diagonal() += model.armature;
  return data.M;
}

const MatrixX& coriolisMatrix(const Model& model, Data& data, const VecIn& q, const VecIn& qd) {
  assert(q.size() == data.n && qd.size() == data.n);
  updateJointTransforms(model, data, q);
  // Column j of C is the generalized RNEA with ζ = e_j, ζ̇ = 0 and no gravity.
  data.tmp_n.setZero();
  VectorX& e = data.unit_n;
  e.setZero();
  for (int j = 0; j < data.n; ++j) {
    e[j] = 1.0;
    rneaImpl(model, data, qd, e, data.tmp_n, false);
    data.C.col(j) = data.tau;
    e[j] = 0.0;
  }
  return data.C;
}

const VectorX& forwardDynamics(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                               const VecIn& tau) {
  assert(tau.size() == data.n);
  crba(model, data, q);  // also updates X_up
  data.tmp_n.setZero();
  rneaImpl(model, data, qd, qd, data.tmp_n, true);  // C q̇ + G
  data.qdd = tau - data.tau - frictionTorque(model, data, qd);
  data.M_llt.compute(data.M);
  data.M_llt.solveInPlace(data.qdd);
  return data.qdd;
}

namespace {
/// frictionTorque with each tanh(q̇/ε) four at a time (libmvec; in data.friction, then replaced by the torque).
void frictionTorqueVectorTanh(const Model& model, Data& data, const VecIn& qd) {
  const VectorX& eps = model.friction.smoothing;
  for (int j = 0; j < data.n; ++j) data.friction[j] = eps[j] > 0.0 ? qd[j] / eps[j] : 0.0;
  aba::tanhAvx2(data.n, data.friction.data(), data.friction.data());
  for (int j = 0; j < data.n; ++j)
    data.friction[j] = model.jointFriction(j, qd[j], eps[j] > 0.0 ? data.friction[j] : model.coulombShape(j, qd[j]));
}
}  // namespace

// The AVX2 pass reads the workspace's transforms and axes as plain arrays.
static_assert(std::is_standard_layout_v<Transform> && sizeof(Transform) == 12 * sizeof(double) &&
              offsetof(Transform, r) == 9 * sizeof(double));
static_assert(sizeof(Vec6) == 6 * sizeof(double) && sizeof(Vec10) == 10 * sizeof(double));

const VectorX& forwardDynamicsAba(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                                  const VecIn& tau) {
  if (!cpu::avx2() || data.n == 0) return forwardDynamicsAbaGeneric(model, data, q, qd, tau);
  assert(q.size() == data.n && qd.size() == data.n && tau.size() == data.n);
  const int n = data.n;
  double* sin_q = data.aba_in.data() + 10 * n;  // the angles' sines and cosines after the parameters
  double* cos_q = sin_q + n;
  aba::sinCosAvx2(n, q.data(), sin_q, cos_q);
  for (int i = 0; i < n; ++i) jointTransform(model.joints[i], q[i], cos_q[i], sin_q[i], data.X_up[i]);
  frictionTorqueVectorTanh(model, data, qd);
  for (int i = 0; i < n; ++i) data.aba_in.segment<10>(10 * i) = model.joints[i].W;
  const aba::Inputs in{n,
                       data.X_up[0].E.data(),
                       data.S[0].data(),
                       data.S_unit.data(),
                       data.aba_in.data(),
                       model.hasArmature() ? model.armature.data() : nullptr,
                       qd.data(),
                       tau.data(),
                       data.friction.data(),
                       model.gravity.data()};
  const auto p = reinterpret_cast<std::uintptr_t>(data.aba_scratch.data());
  aba::forwardDynamicsAvx2(in, reinterpret_cast<double*>((p + 31) & ~std::uintptr_t{31}), data.qdd.data());
  return data.qdd;
}

const VectorX& forwardDynamicsAbaGeneric(const Model& model, Data& data, const VecIn& q, const VecIn& qd,
                                         const VecIn& tau) {
  assert(q.size() == data.n && qd.size() == data.n && tau.size() == data.n);
  const int n = data.n;
  updateJointTransforms(model, data, q);
  frictionTorque(model, data, qd);
  // Pass 1 (base to tip): velocities, velocity-product accelerations c_i = v_i × s_i q̇_i, rigid-body inertias
  // and bias forces v_i ×* I_i v_i.
  for (int i = 0; i < n; ++i) {
    const Vec10& W = model.joints[i].W;
    const Vec6 vJ = qd[i] * data.S[i];
    data.v[i] = i == 0 ? vJ : Vec6(data.X_up[i].apply(data.v[i - 1]) + vJ);
    data.c[i] = crossMotion(data.v[i], vJ);
    spatialInertia(W, data.IA[i]);
    data.pA[i] = crossForce(data.v[i], inertiaTimes(W, data.v[i]));
  }
  // Pass 2 (tip to base): articulated inertias and bias forces, each passed to the parent through the joint.
  // A joint axis s_i = e_k (every modified-DH joint: k = 2 revolute, 5 prismatic) picks a column: U = IA e_k,
  // sᵀ p = p_k, the same numbers as the products with s. 1/D is kept for pass 3 (no division in its chain).
  for (int i = n - 1; i >= 0; --i) {
    const Mat6& IA = data.IA[i];
    const int k = data.S_unit[i];
    double sp;  // sᵀ pA
    if (k >= 0) {
      data.U[i] = IA.col(k);
      data.D[i] = IA(k, k);
      sp = data.pA[i][k];
    } else {
      data.U[i].noalias() = IA * data.S[i];
      data.D[i] = data.S[i].dot(data.U[i]);
      sp = data.S[i].dot(data.pA[i]);
    }
    if (model.hasArmature()) data.D[i] += model.armature[i];
    data.uu[i] = tau[i] - data.friction[i] - sp;
    data.D_inv[i] = 1.0 / data.D[i];
    if (i == 0) break;
    const Mat6 Ia = IA - (data.D_inv[i] * data.U[i]) * data.U[i].transpose();
    const Vec6 pa = data.pA[i] + Ia * data.c[i] + (data.uu[i] * data.D_inv[i]) * data.U[i];
    data.IA[i - 1] += data.X_up[i].congruence(Ia);  // Xᵀ Ia X
    data.pA[i - 1] += data.X_up[i].applyTranspose(pa);
  }
  // Pass 3 (base to tip): accelerations; the base "accelerates up" against gravity (NOTES E5).
  Vec6 a = Vec6::Zero();
  a.tail<3>() = -model.gravity;
  for (int i = 0; i < n; ++i) {
    const Vec6 ap = data.X_up[i].apply(a) + data.c[i];
    data.qdd[i] = (data.uu[i] - data.U[i].dot(ap)) * data.D_inv[i];
    const int k = data.S_unit[i];
    if (k >= 0) {
      a = ap;
      a[k] += data.qdd[i];
    } else {
      a = ap + data.qdd[i] * data.S[i];
    }
  }
  return data.qdd;
}

#if !defined(RCLRC_AVX2_KERNELS)
// Never called: cpu::avx2() is false.
void aba::forwardDynamicsAvx2(const Inputs&, double*, double*) noexcept {}
void aba::sinCosAvx2(int, const double*, double*, double*) noexcept {}
void aba::tanhAvx2(int, const double*, double*) noexcept {}
#endif

double kineticEnergy(const Model& model, Data& data, const VecIn& q, const VecIn& qd) {
  crba(model, data, q);
  return 0.5 * qd.dot(data.M * qd);
}

double potentialEnergy(const Model& model, Data& data, const VecIn& q) {
  forwardKinematics(model, data, q);
  double U = 0.0;
  for (int i = 0; i < data.n; ++i) {
    const Vec10& W = model.joints[i].W;
    const Vec3 h0 = data.X_0i[i].rotation() * W.segment<3>(kMCx) + W[kM] * data.X_0i[i].translation();
    U -= model.gravity.dot(h0);
  }
  return U;
}

void flangeJacobian(const Model& model, Data& data, const VecIn& q, const VecIn& qd) {
  forwardKinematics(model, data, q);
  const Vec3 p_f = data.X_0f.translation();
  for (int i = 0; i < data.n; ++i) {
    const Vec3 z = data.X_0i[i].rotation() * model.joints[i].axis;
    if (model.joints[i].type == JointType::Revolute) {
      data.J.col(i) << z, z.cross(p_f - data.X_0i[i].translation());
    } else {
      data.J.col(i) << Vec3::Zero(), z;
    }
  }
  // J̇ q̇: flange acceleration with q̈ = 0 and no gravity, as classical acceleration of the flange origin.
  Vec6 v = Vec6::Zero(), a = Vec6::Zero();
  for (int i = 0; i < data.n; ++i) {
    v = data.X_up[i].apply(v);
    a = data.X_up[i].apply(a);
    const Vec6 vJ = qd[i] * data.S[i];
    v += vJ;
    a += crossMotion(v, vJ);
  }
  v = model.X_flange.apply(v);
  a = model.X_flange.apply(a);
  const Mat3 R = data.X_0f.rotation();
  data.Jdot_qd.head<3>() = R * a.head<3>();
  data.Jdot_qd.tail<3>() = R * (a.tail<3>() + v.head<3>().cross(v.tail<3>()));
}

Eigen::Matrix4d flangePose(const Data& data) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = data.X_0f.rotation();
  T.topRightCorner<3, 1>() = data.X_0f.translation();
  return T;
}

Eigen::Matrix4d framePose(const Data& data, int i) {
  assert(i >= 1 && i <= data.n);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = data.X_0i[i - 1].rotation();
  T.topRightCorner<3, 1>() = data.X_0i[i - 1].translation();
  return T;
}

}  // namespace rclrc
