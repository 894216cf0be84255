#pragma once
// Link inertial parameters. Notation (docs/notation.md), per link i, in link frame i:
//   W_i = [m, m c_x, m c_y, m c_z, J_xx, J_yy, J_zz, J_xy, J_xz, J_yz]
// with J the inertia matrix about the frame-i ORIGIN (matrix entries, J_xy = -∫xy dm),
// J_o = J_c + m (c^T c I - c c^T).
#include <string>

#include "rclrc/spatial/spatial.hpp"

namespace rclrc {

/// Index of each standard parameter inside W_i.
enum ParamIndex : int { kM = 0, kMCx, kMCy, kMCz, kJxx, kJyy, kJzz, kJxy, kJxz, kJyz, kParamsPerLink };

/// Mass, centre of mass and inertia about the CoM of one rigid body, all in the body frame.
struct RigidBodyInertia {
  double mass = 0.0;
  Vec3 com = Vec3::Zero();          ///< c [m], from frame origin to CoM
  Mat3 inertia_com = Mat3::Zero();  ///< J_c, about the CoM, frame axes [kg m^2]

  /// J_c from the six matrix entries [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (URDF order).
  static Mat3 inertiaFromEntries(const Eigen::Matrix<double, 6, 1>& e);
  /// The paper's W_i of this body.
  Vec10 toParameters() const;
  /// Inverse of toParameters (requires W(0) > 0).
  static RigidBodyInertia fromParameters(const Vec10& W);
  /// Inertia about the frame origin, J_o.
  Mat3 inertiaOrigin() const;
  /// This body seen from another frame: pose of the body frame B in frame A, returns the inertia in A.
  RigidBodyInertia transformedTo(const Mat3& R_AB, const Vec3& p_AB) const;
  /// Sum of two bodies expressed in the same frame.
  RigidBodyInertia operator+(const RigidBodyInertia& o) const;
  /// Physical validity: m > 0, J_c positive definite, triangle inequality of principal moments.
  /// Returns true if valid; otherwise false and the reason in *why.
  bool isPhysicallyValid(std::string* why = nullptr, double tol = 0.0) const;
};

/// Spatial inertia as a 6x6 matrix from W_i: [J_o, h^; -h^, m I], h = m c, written into I (inline and in place:
/// the ABA builds one per link per call).
inline void spatialInertia(const Vec10& W, Mat6& I) {
  const double m = W[kM], hx = W[kMCx], hy = W[kMCy], hz = W[kMCz];
  I << W[kJxx], W[kJxy], W[kJxz], 0, -hz, hy,  //
      W[kJxy], W[kJyy], W[kJyz], hz, 0, -hx,   //
      W[kJxz], W[kJyz], W[kJzz], -hy, hx, 0,   //
      0, hz, -hy, m, 0, 0,                     //
      -hz, 0, hx, 0, m, 0,                     //
      hy, -hx, 0, 0, 0, m;
}
/// The same, returned.
inline Mat6 spatialInertia(const Vec10& W) {
  Mat6 I;
  spatialInertia(W, I);
  return I;
}

/// I(W) x for x = [w; v] without forming the 6x6 matrix: [J_o w + h x v; m v - h x w].
/// Inline: it sits in the innermost loop of RNEA (an out-of-line call cost ~20% of RNEA time).
inline Vec6 inertiaTimes(const Vec10& W, const Vec6& x) {
  const Vec3 w = x.head<3>(), v = x.tail<3>();
  const Vec3 h = W.segment<3>(kMCx);
  Vec6 out;
  out[0] = W[kJxx] * w[0] + W[kJxy] * w[1] + W[kJxz] * w[2];
  out[1] = W[kJxy] * w[0] + W[kJyy] * w[1] + W[kJyz] * w[2];
  out[2] = W[kJxz] * w[0] + W[kJyz] * w[1] + W[kJzz] * w[2];
  out.head<3>() += h.cross(v);
  out.tail<3>() = W[kM] * v - h.cross(w);
  return out;
}

/// The inertia X^T I(W) X seen from the parent frame A of a Transform X (A -> B), as a 10-vector. Linear in W
/// (the transfer map A_X of NOTES §4).
inline Vec10 inertiaToParent(const Transform& X, const Vec10& W) {
  const double m = W[kM];
  const Vec3 h = W.segment<3>(kMCx);
  Mat3 J;
  J << W[kJxx], W[kJxy], W[kJxz], W[kJxy], W[kJyy], W[kJyz], W[kJxz], W[kJyz], W[kJzz];
  const Vec3 y = X.E.transpose() * h;  // first moment in parent axes, about the child origin
  const Vec3 hp = y + m * X.r;         // first moment about the parent origin
  const Mat3 rx = skew(X.r);
  const Mat3 Jp = X.E.transpose() * J * X.E - rx * skew(y) - skew(hp) * rx;
  Vec10 out;
  out << m, hp, Jp(0, 0), Jp(1, 1), Jp(2, 2), Jp(0, 1), Jp(0, 2), Jp(1, 2);
  return out;
}

/// K(x) with I(W) x = K(x) W (NOTES §3), columns in the order of W_i.
Mat6x10 inertiaRegressor(const Vec6& x);

}  // namespace rclrc
