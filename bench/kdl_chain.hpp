#pragma once
// Orocos KDL peer of an rclrc Model, for benchmarks that compare against KDL.
//
// Layout: a leading fixed segment carries X_tree of joint 1; segment i then holds joint i at its root (the
// frame-i axes at q_i = 0), link i's inertia, and as tip the constant X_tree of joint i+1 (X_flange for the
// last), so the chain has n + 1 segments, its tip is the flange and z-axis joints use KDL's RotZ/TransZ
// fast paths. KDL expresses a segment's inertia in its tip frame, hence the re-expression of W_i.
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>
#include <vector>

#include "rclrc/model/model.hpp"

namespace rclrc::bench {

inline KDL::Vector toKdl(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

/// Pose of frame B in frame A for the Plücker transform X from A to B.
inline KDL::Frame toKdlFrame(const Transform& X) {
  const Mat3 R = X.rotation();
  return {KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
          toKdl(X.translation())};
}

/// Link inertia W_i (frame i, about its origin) as a KDL inertia in frame i.
inline KDL::RigidBodyInertia toKdlInertia(const Vec10& W) {
  const rclrc::RigidBodyInertia b = rclrc::RigidBodyInertia::fromParameters(W);
  const Mat3& J = b.inertia_com;
  return KDL::RigidBodyInertia(b.mass, toKdl(b.com),
                               KDL::RotationalInertia(J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2), J(1, 2)));
}

inline KDL::Joint toKdlJoint(const rclrc::Joint& j) {
  const bool z = j.axis.x() == 0.0 && j.axis.y() == 0.0 && j.axis.z() == 1.0;
  if (j.type == JointType::Revolute)
    return z ? KDL::Joint(j.name, KDL::Joint::RotZ)
             : KDL::Joint(j.name, KDL::Vector::Zero(), toKdl(j.axis), KDL::Joint::RotAxis);
  return z ? KDL::Joint(j.name, KDL::Joint::TransZ)
           : KDL::Joint(j.name, KDL::Vector::Zero(), toKdl(j.axis), KDL::Joint::TransAxis);
}

/// The KDL chain of `model` (see file comment); tip = flange.
inline KDL::Chain toKdlChain(const Model& model) {
  KDL::Chain chain;
  const int n = model.dof();
  chain.addSegment(KDL::Segment("base", KDL::Joint(KDL::Joint::Fixed), toKdlFrame(model.joints[0].X_tree)));
  for (int i = 0; i < n; ++i) {
    const Transform& X_tip = i + 1 < n ? model.joints[i + 1].X_tree : model.X_flange;
    const KDL::Frame tip = toKdlFrame(X_tip);
    // Inertia given in frame i, needed in the tip frame: T_tip_i = tip^{-1}.
    chain.addSegment(KDL::Segment(model.link_names[i], toKdlJoint(model.joints[i]), tip,
                                  tip.Inverse() * toKdlInertia(model.joints[i].W)));
  }
  return chain;
}

inline KDL::JntArray toKdl(const VectorX& x) {
  KDL::JntArray a(static_cast<unsigned int>(x.size()));
  a.data = x;
  return a;
}

inline std::vector<KDL::JntArray> toKdl(const std::vector<VectorX>& xs) {
  std::vector<KDL::JntArray> out;
  out.reserve(xs.size());
  for (const VectorX& x : xs) out.push_back(toKdl(x));
  return out;
}

}  // namespace rclrc::bench
