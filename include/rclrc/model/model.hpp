#pragma once
// A serial kinematic chain with a fixed base (frame 0) and n joints. Built once, then const.
//
// Frames: frame 0 is the base; frame i is attached to link i, after joint i. Frame i's pose in frame i-1 is
//   T_{i-1,i}(q_i) = T_tree_i * T_joint(q_i)
// where T_tree_i is constant (for modified DH: RotX(alpha_{i-1}) TransX(a_{i-1}) TransZ(d_i) RotZ(offset_i))
// and T_joint rotates about (revolute) or translates along (prismatic) the unit axis of joint i, expressed in
// frame i (for DH: z). The spatial axis s_i is [axis; 0] (revolute) or [0; axis] (prismatic).
// Link parameters W_i are about the frame-i origin in frame-i axes (inertia.hpp).
#include <string>
#include <vector>

#include "rclrc/model/inertia.hpp"

namespace rclrc {

enum class JointType { Revolute, Prismatic };

/// Optional joint limits (each vector empty when the model file gives none).
struct JointLimits {
  VectorX q_min, q_max, qd_max, qdd_max, tau_max;
  bool hasPosition() const { return q_min.size() > 0; }
  bool hasVelocity() const { return qd_max.size() > 0; }
  bool hasAcceleration() const { return qdd_max.size() > 0; }
  bool hasTorque() const { return tau_max.size() > 0; }
};

/// Per-joint friction F_j = f_v q̇_j + f_c s(q̇_j) + f_o with s = sign, or s = tanh(q̇/eps) when eps > 0.
struct FrictionModel {
  VectorX viscous, coulomb, offset;  ///< f_v, f_c, f_o, each n (zeros when absent)
  VectorX smoothing;                 ///< eps [rad/s] per joint; 0 means exact sign
  /// Optional Stribeck term for plants (not linear in parameters, so no regressor has it): the Coulomb
  /// amplitude becomes f_c + Δ_s e^{−(q̇/v_s)²} with Δ_s = f_s − f_c per joint (empty: none).
  VectorX stribeck;
  double stribeck_velocity = 0.05;  ///< v_s [rad/s]
};

/// One joint and the link after it.
struct Joint {
  std::string name;
  JointType type = JointType::Revolute;
  Transform X_tree;              ///< frame i-1 -> pre-joint frame of i (constant)
  Vec3 axis = Vec3::UnitZ();     ///< unit axis in frame i
  Vec10 W = Vec10::Zero();       ///< link inertial parameters W_i (inertia.hpp)
  /// Spatial joint axis s_i in frame i.
  Vec6 motionAxis() const {
    Vec6 s = Vec6::Zero();
    if (type == JointType::Revolute) s.head<3>() = axis; else s.tail<3>() = axis;
    return s;
  }
};

class Model {
 public:
  std::string name = "robot";
  std::vector<Joint> joints;              ///< base to tip
  Vec3 gravity{0.0, 0.0, -9.81};          ///< gravity acceleration in frame 0 [m/s^2]
  Transform X_flange;                     ///< frame n -> flange frame (identity when none)
  JointLimits limits;
  FrictionModel friction;
  VectorX home;                           ///< nominal posture (zeros when none)
  /// Reflected rotor inertia I_a,j per joint [kg m^2 or kg] (zeros when none): τ_j gains I_a,j ζ̇_j, M gains
  /// diag(I_a) (docs/notation.md).
  VectorX armature;
  /// Controller gains for this robot (YAML text in the schema of loadControllerConfig, from a sidecar's
  /// `controller` key), empty when none: the study reads them over the paper's defaults.
  std::string controller_yaml;
  std::vector<std::string> link_names;    ///< n names (for messages and exports)

  int dof() const { return static_cast<int>(joints.size()); }
  /// True when some joint has nonzero armature.
  bool hasArmature() const { return armature.size() > 0 && !armature.isZero(0.0); }
  /// n when the model has armature (one regressor column per joint), else 0: models without armature keep
  /// their parameter count.
  int numArmatureParameters() const { return hasArmature() ? dof() : 0; }
  /// Columns of the link regressors: 10n link parameters, then the armature ones.
  int numInertialParameters() const { return numLinkParameters() + numArmatureParameters(); }
  /// [W_link; I_a] (I_a only when the model has armature), the parameters of the link regressors.
  VectorX inertialParameters() const;
  int numLinkParameters() const { return kParamsPerLink * dof(); }
  /// All link parameters stacked [W_1; ...; W_n] (10n).
  VectorX linkParameters() const;
  void setLinkParameters(const VectorX& W);
  /// [f_v; f_c; f_o] (3n).
  VectorX frictionParameters() const;
  void setFrictionParameters(const VectorX& W_fric);
  /// Coulomb shape s(qd_j) of joint j (sign or tanh, see FrictionModel).
  double coulombShape(int j, double qd) const {
    const double eps = friction.smoothing[j];
    return eps > 0.0 ? std::tanh(qd / eps) : (qd > 0.0 ? 1.0 : (qd < 0.0 ? -1.0 : 0.0));
  }
  /// ds/dq̇ of joint j: sech²(q̇/eps)/eps for tanh; 0 for sign (its derivative is a Dirac delta at 0).
  double coulombSlope(int j, double qd) const {
    const double eps = friction.smoothing[j];
    if (!(eps > 0.0)) return 0.0;
    const double x = qd / eps;
    if (std::abs(x) >= 22.0) return 0.0;  // tanh(x) rounds to ±1 there (1 − tanh ≤ 2e-19): the same 0
    const double t = std::tanh(x);
    return (1.0 - t * t) / eps;
  }
  /// Friction torque of joint j: f_v q̇ + (f_c [+ Δ_s e^{−(q̇/v_s)²}]) s(q̇) + f_o.
  double jointFriction(int j, double qd) const { return jointFriction(j, qd, coulombShape(j, qd)); }
  /// The same with the Coulomb shape s(q̇) given (the AVX2 plant computes the tanh four joints at a time).
  double jointFriction(int j, double qd, double shape) const {
    double fc = friction.coulomb[j];
    if (friction.stribeck.size() != 0) {
      const double r = qd / friction.stribeck_velocity;
      fc += friction.stribeck[j] * std::exp(-r * r);
    }
    return friction.viscous[j] * qd + fc * shape + friction.offset[j];
  }
  /// Fills defaults (friction zeros, home zeros, names) and checks consistency; throws std::invalid_argument.
  void finalize();

  /// The built-in Franka Emika Panda (same content as models/panda.yaml).
  static Model panda();
  /// A built-in robot by name: panda, ur5e, iiwa14, gen3 (models/<name>.urdf with its sidecar
  /// models/<name>.yaml, compiled in). Throws LoadError listing the names for any other.
  static Model fromName(const std::string& name);
};

}  // namespace rclrc
