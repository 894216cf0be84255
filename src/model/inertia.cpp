#include "rclrc/model/inertia.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace rclrc {

Mat3 RigidBodyInertia::inertiaFromEntries(const Eigen::Matrix<double, 6, 1>& e) {
  Mat3 J;
  J << e[0], e[3], e[4], e[3], e[1], e[5], e[4], e[5], e[2];
  return J;
}

Mat3 RigidBodyInertia::inertiaOrigin() const {
  return inertia_com + mass * (com.squaredNorm() * Mat3::Identity() - com * com.transpose());
}

Vec10 RigidBodyInertia::toParameters() const {
  const Mat3 J = inertiaOrigin();
  Vec10 W;
  W << mass, mass * com.x(), mass * com.y(), mass * com.z(), J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2),
      J(1, 2);
  return W;
}

RigidBodyInertia RigidBodyInertia::fromParameters(const Vec10& W) {
  RigidBodyInertia b;
  b.mass = W[kM];
  b.com = W.segment<3>(kMCx) / W[kM];
  Mat3 J;
  J << W[kJxx], W[kJxy], W[kJxz], W[kJxy], W[kJyy], W[kJyz], W[kJxz], W[kJyz], W[kJzz];
  b.inertia_com = J - b.mass * (b.com.squaredNorm() * Mat3::Identity() - b.com * b.com.transpose());
  return b;
}

RigidBodyInertia RigidBodyInertia::transformedTo(const Mat3& R_AB, const Vec3& p_AB) const {
  RigidBodyInertia out;
  out.mass = mass;
  out.com = R_AB * com + p_AB;
  out.inertia_com = R_AB * inertia_com * R_AB.transpose();
  return out;
}

RigidBodyInertia RigidBodyInertia::operator+(const RigidBodyInertia& o) const {
  RigidBodyInertia s;
  s.mass = mass + o.mass;
  if (s.mass <= 0.0) return s;
  s.com = (mass * com + o.mass * o.com) / s.mass;
  auto shift = [](double m, const Vec3& d) {
    return m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  };
  s.inertia_com = inertia_com + shift(mass, com - s.com) + o.inertia_com + shift(o.mass, o.com - s.com);
  return s;
}

bool RigidBodyInertia::isPhysicallyValid(std::string* why, double tol) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (!std::isfinite(mass) || !com.allFinite() || !inertia_com.allFinite()) return fail("non-finite value");
  if (!(mass > 0.0)) return fail("mass must be > 0 (got " + std::to_string(mass) + ")");
  if ((inertia_com - inertia_com.transpose()).cwiseAbs().maxCoeff() > 1e-12)
    return fail("inertia not symmetric");
  Eigen::SelfAdjointEigenSolver<Mat3> es(inertia_com, Eigen::EigenvaluesOnly);
  const Vec3 d = es.eigenvalues();
  if (!(d.minCoeff() > 0.0)) {
    std::ostringstream s;
    s << "inertia about the CoM is not positive definite (principal moments " << d.transpose() << ")";
    return fail(s.str());
  }
  const double slack = tol + 1e-12 * d.sum();
  if (d[0] + d[1] < d[2] - slack || d[0] + d[2] < d[1] - slack || d[1] + d[2] < d[0] - slack) {
    std::ostringstream s;
    s << "principal moments violate the triangle inequality (" << d.transpose() << ")";
    return fail(s.str());
  }
  return true;
}

Mat6x10 inertiaRegressor(const Vec6& x) {
  const double wx = x[0], wy = x[1], wz = x[2], vx = x[3], vy = x[4], vz = x[5];
  Mat6x10 K;
  // columns: m | h_x h_y h_z | Jxx Jyy Jzz Jxy Jxz Jyz
  K << 0, 0, vz, -vy, wx, 0, 0, wy, wz, 0,  //
      0, -vz, 0, vx, 0, wy, 0, wx, 0, wz,   //
      0, vy, -vx, 0, 0, 0, wz, 0, wx, wy,   //
      vx, 0, -wz, wy, 0, 0, 0, 0, 0, 0,     //
      vy, wz, 0, -wx, 0, 0, 0, 0, 0, 0,     //
      vz, -wy, wx, 0, 0, 0, 0, 0, 0, 0;
  return K;
}

}  // namespace rclrc
