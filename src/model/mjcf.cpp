// MJCF export (MuJoCo 2.2): one nested <body> per link, body frame = pre-joint frame of link i, so that after
// the joint the body frame is frame i and the <inertial> is given in frame-i coordinates.
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <sstream>

#include "rclrc/model/loaders.hpp"

namespace rclrc {
namespace {

/// Shortest round-tripping decimal (%.17g): MuJoCo parses doubles, so the model keeps full precision.
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0.0 ? 0.0 : x);  // no "-0"
  return buf;
}

std::string vec(const Vec3& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

/// MuJoCo quaternion order is (w, x, y, z); rotation R = pose of the child axes in the parent.
std::string quat(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // canonical sign, same rotation
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

std::string toMjcf(const Model& model) {
  std::ostringstream s;
  s << "<mujoco model=\"" << xmlEscape(model.name) << "\">\n";
  // No geoms: the inertials are authoritative; armature from the model; no damping, limits or contacts.
  s << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\"/>\n";
  s << "  <option gravity=\"" << vec(model.gravity) << "\">\n";
  s << "    <flag contact=\"disable\"/>\n";
  s << "  </option>\n";
  s << "  <worldbody>\n";
  const int n = model.dof();
  std::string indent = "    ";
  for (int i = 0; i < n; ++i) {
    const Joint& j = model.joints[i];
    const std::string body_name =
        i < static_cast<int>(model.link_names.size()) ? model.link_names[i] : "link" + std::to_string(i + 1);
    s << indent << "<body name=\"" << xmlEscape(body_name) << "\" pos=\"" << vec(j.X_tree.translation())
      << "\" quat=\"" << quat(j.X_tree.rotation()) << "\">\n";
    const std::string in = indent + "  ";
    s << in << "<joint name=\"" << xmlEscape(j.name) << "\" type=\""
      << (j.type == JointType::Revolute ? "hinge" : "slide") << "\" pos=\"0 0 0\" axis=\"" << vec(j.axis)
      << "\" limited=\"false\" armature=\""
      << num(model.armature.size() > i ? model.armature[i] : 0.0)
      << "\" damping=\"0\" frictionloss=\"0\" stiffness=\"0\"/>\n";
    // Pre-diagonalized CoM inertia (NOTES §9): J_c = V diag(d) V^T with V a rotation (det +1).
    const RigidBodyInertia b = RigidBodyInertia::fromParameters(j.W);
    const Mat3 Jc = 0.5 * (b.inertia_com + b.inertia_com.transpose());
    const Eigen::SelfAdjointEigenSolver<Mat3> es(Jc);
    Mat3 V = es.eigenvectors();
    if (V.determinant() < 0.0) V.col(2) = -V.col(2);
    s << in << "<inertial pos=\"" << vec(b.com) << "\" quat=\"" << quat(V) << "\" mass=\"" << num(b.mass)
      << "\" diaginertia=\"" << vec(es.eigenvalues()) << "\"/>\n";
    if (i == n - 1)
      s << in << "<site name=\"flange\" pos=\"" << vec(model.X_flange.translation()) << "\" quat=\""
        << quat(model.X_flange.rotation()) << "\"/>\n";
    indent = in;
  }
  for (int i = n - 1; i >= 0; --i) {
    indent.resize(indent.size() - 2);
    s << indent << "</body>\n";
  }
  s << "  </worldbody>\n";
  s << "</mujoco>\n";
  return s.str();
}

}  // namespace rclrc
