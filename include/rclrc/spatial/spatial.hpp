#pragma once
// Spatial vector algebra (Featherstone). Motion vectors m = [w; v], force vectors f = [n; f].
// A Transform X_AB maps motion coordinates from frame A to frame B: X = [E 0; -E r^ E], where E rotates
// A coordinates into B coordinates and r is the origin of B expressed in A. Forces go back with X^T.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace rclrc {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec10 = Eigen::Matrix<double, 10, 1>;
using Mat6x10 = Eigen::Matrix<double, 6, 10>;
using VectorX = Eigen::VectorXd;
using MatrixX = Eigen::MatrixXd;
/// Read-only view of a vector argument: binds to a VectorX (or a block of one) without copying.
using VecIn = Eigen::Ref<const VectorX>;

/// a^ : the 3x3 cross-product matrix, a^ b = a x b.
inline Mat3 skew(const Vec3& a) {
  Mat3 S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

/// Spatial motion cross product m1 x m2 = crm(m1) m2.
inline Vec6 crossMotion(const Vec6& m1, const Vec6& m2) {
  const Vec3 w = m1.head<3>(), v = m1.tail<3>();
  Vec6 out;
  out.head<3>() = w.cross(m2.head<3>());
  out.tail<3>() = w.cross(m2.tail<3>()) + v.cross(m2.head<3>());
  return out;
}

/// Spatial force cross product m x* f = crf(m) f = -crm(m)^T f.
inline Vec6 crossForce(const Vec6& m, const Vec6& f) {
  const Vec3 w = m.head<3>(), v = m.tail<3>();
  Vec6 out;
  out.head<3>() = w.cross(f.head<3>()) + v.cross(f.tail<3>());
  out.tail<3>() = w.cross(f.tail<3>());
  return out;
}

/// crm(m) as a 6x6 matrix (for tests and small set-up code; hot loops use crossMotion).
inline Mat6 crm(const Vec6& m) {
  Mat6 X = Mat6::Zero();
  X.topLeftCorner<3, 3>() = skew(m.head<3>());
  X.bottomLeftCorner<3, 3>() = skew(m.tail<3>());
  X.bottomRightCorner<3, 3>() = skew(m.head<3>());
  return X;
}

/// crf(m) = -crm(m)^T.
inline Mat6 crf(const Vec6& m) { return -crm(m).transpose(); }

/// Plücker transform from frame A to frame B (see file comment). Stored as (E, r), never as 6x6.
struct Transform {
  Mat3 E = Mat3::Identity();  ///< rotation: B coordinates of A-coordinate vectors (= R_AB^T)
  Vec3 r = Vec3::Zero();      ///< origin of B expressed in A [m]

  static Transform identity() { return {}; }
  /// From a homogeneous pose of B in A: rotation R_AB (columns = B axes in A) and position p_AB.
  static Transform fromPose(const Mat3& R_AB, const Vec3& p_AB) { return {R_AB.transpose(), p_AB}; }

  /// X m (motion, A -> B).
  Vec6 apply(const Vec6& m) const {
    Vec6 out;
    out.head<3>() = E * m.head<3>();
    out.tail<3>() = E * (m.tail<3>() - r.cross(m.head<3>()));
    return out;
  }
  /// X^T f (force, B -> A).
  Vec6 applyTranspose(const Vec6& f) const {
    Vec6 out;
    const Vec3 n = E.transpose() * f.head<3>();
    const Vec3 fl = E.transpose() * f.tail<3>();
    out.head<3>() = n + r.cross(fl);
    out.tail<3>() = fl;
    return out;
  }
  /// X^{-1} m (motion, B -> A).
  Vec6 applyInverse(const Vec6& m) const {
    Vec6 out;
    out.head<3>() = E.transpose() * m.head<3>();
    out.tail<3>() = E.transpose() * m.tail<3>() + r.cross(out.head<3>());
    return out;
  }
  /// Composition: (this * other) maps C -> B when other maps C -> A... i.e. X_CB = X_AB * X_CA.
  Transform operator*(const Transform& X_CA) const { return {E * X_CA.E, X_CA.r + X_CA.E.transpose() * r}; }
  Transform inverse() const { return {E.transpose(), -(E * r)}; }
  /// Rotation of B in A and position of B in A (homogeneous pose).
  Mat3 rotation() const { return E.transpose(); }
  const Vec3& translation() const { return r; }
  Mat6 matrix() const {
    Mat6 X = Mat6::Zero();
    X.topLeftCorner<3, 3>() = E;
    X.bottomRightCorner<3, 3>() = E;
    X.bottomLeftCorner<3, 3>() = -E * skew(r);
    return X;
  }
  /// Xᵀ I X for a symmetric spatial inertia I in B coordinates (the inertia seen from A), by blocks: with
  /// X = diag(E, E) [1 0; −r× 1] and Eᵀ I E = [A B; Bᵀ C], N = C r×, Q = B r×, P = Bᵀ − N, it is
  /// [A − Q − Qᵀ − r× N, Pᵀ; P, C]. Reads only the upper blocks of I (its lower-left is Bᵀ by symmetry), fills
  /// the symmetric blocks from their lower triangles, and writes the 3 × 3 products out: about 190
  /// multiplications, and no out-of-line Eigen product (which cost a third of the ABA, issue #12).
  Mat6 congruence(const Mat6& I) const {
    Mat6 out;
    Mat3 T;  // a block of I times E
    // A = Eᵀ I_tl E and C = Eᵀ I_br E (symmetric: lower triangles, then mirrored); B = Eᵀ I_tr E.
    T.noalias() = I.topLeftCorner<3, 3>().lazyProduct(E);
    for (int j = 0; j < 3; ++j)
      for (int i = j; i < 3; ++i) out(i, j) = E.col(i).dot(T.col(j));
    T.noalias() = I.bottomRightCorner<3, 3>().lazyProduct(E);
    for (int j = 0; j < 3; ++j)
      for (int i = j; i < 3; ++i) out(3 + i, 3 + j) = out(3 + j, 3 + i) = E.col(i).dot(T.col(j));
    T.noalias() = I.topRightCorner<3, 3>().lazyProduct(E);
    Mat3 B;
    B.noalias() = E.transpose().lazyProduct(T);
    // Row j of M r× is (row j of M) × r. C is symmetric, so its row j is its column j.
    Mat3 N, Q;
    for (int j = 0; j < 3; ++j) {
      N.row(j) = out.block<3, 1>(3, 3 + j).cross(r).transpose();
      Q.row(j) = B.row(j).transpose().cross(r).transpose();
    }
    out.bottomLeftCorner<3, 3>() = B.transpose() - N;  // P
    out.topRightCorner<3, 3>() = out.bottomLeftCorner<3, 3>().transpose();
    // The top-left block: A − Q − Qᵀ − r× N (symmetric; column j of r× N is r × N.col(j)).
    for (int j = 0; j < 3; ++j) {
      const Vec3 rN = r.cross(N.col(j));
      for (int i = j; i < 3; ++i) out(i, j) -= Q(i, j) + Q(j, i) + rN[i];
    }
    out(0, 1) = out(1, 0);
    out(0, 2) = out(2, 0);
    out(1, 2) = out(2, 1);
    return out;
  }
};

/// Elementary rotations (coordinate transforms of a frame rotated by angle about an axis).
inline Mat3 rotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
inline Mat3 rotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
inline Mat3 rotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
/// Rotation by angle about a unit axis (Rodrigues).
inline Mat3 rotAxis(const Vec3& u, double a) {
  const double c = std::cos(a), s = std::sin(a);
  const Mat3 K = skew(u);
  return Mat3::Identity() + s * K + (1.0 - c) * K * K;
}

}  // namespace rclrc
