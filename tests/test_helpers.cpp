#include "test_helpers.hpp"

#include <cmath>

#include <numbers>

namespace rclrc::test {

VectorX randomVector(int n, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> U(-scale, scale);
  VectorX v(n);
  for (int i = 0; i < n; ++i) v[i] = U(rng);
  return v;
}

std::vector<Model> pandaAndChains(std::initializer_list<int> sizes, unsigned first_seed,
                                  bool (*prismatic)(int)) {
  std::vector<Model> ms{Model::panda()};
  unsigned seed = first_seed;
  for (const int n : sizes) ms.push_back(randomChain(n, seed++, prismatic(n)));
  return ms;
}

Model randomChain(int n, unsigned seed, bool allow_prismatic) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0), P(0.0, 1.0);
  const double half_pi = std::numbers::pi / 2;
  Model m;
  m.name = "chain" + std::to_string(n);
  for (int i = 0; i < n; ++i) {
    Joint j;
    const double r = P(rng);
    const double alpha = r < 0.3 ? 0.0 : (r < 0.6 ? half_pi : (r < 0.8 ? -half_pi : U(rng) * 3.0));
    const double a = P(rng) < 0.4 ? 0.0 : 0.4 * U(rng);
    const double d = P(rng) < 0.4 ? 0.0 : 0.4 * U(rng);
    const double offset = P(rng) < 0.5 ? 0.0 : U(rng) * 3.0;
    const Mat3 R = rotX(alpha) * rotZ(offset);
    j.X_tree = Transform::fromPose(R, Vec3(a, 0, 0) + rotX(alpha) * Vec3(0, 0, d));
    j.type = (allow_prismatic && P(rng) < 0.25) ? JointType::Prismatic : JointType::Revolute;
    RigidBodyInertia b;
    b.mass = 0.5 + 3.0 * P(rng);
    b.com = Vec3(U(rng), U(rng), U(rng)) * 0.15;
    // Random principal moments that satisfy the triangle inequality, random orientation.
    const Vec3 d3(0.01 + 0.1 * P(rng), 0.01 + 0.1 * P(rng), 0.01 + 0.1 * P(rng));
    Vec3 pm = d3;
    const double s = d3.sum() / 2.0;
    pm = Vec3(s - d3[0] / 2, s - d3[1] / 2, s - d3[2] / 2);  // a+b>c holds for these
    const Mat3 Q = rotAxis(Vec3(U(rng), U(rng), U(rng)).normalized(), 3.0 * U(rng));
    b.inertia_com = Q * pm.asDiagonal() * Q.transpose();
    j.W = b.toParameters();
    m.joints.push_back(j);
  }
  m.X_flange = Transform::fromPose(Mat3::Identity(), Vec3(0, 0, 0.1));
  m.gravity = Vec3(0, 0, -9.81);
  m.finalize();
  std::uniform_real_distribution<double> F(0.0, 0.5);
  for (int i = 0; i < n; ++i) {
    m.friction.viscous[i] = F(rng);
    m.friction.coulomb[i] = F(rng);
    m.friction.offset[i] = F(rng) - 0.25;
  }
  return m;
}

Model smoothPanda() {
  Model m = Model::panda();
  m.friction.smoothing = VectorX::Constant(m.dof(), 0.01);
  m.finalize();
  return m;
}

void reference(const Model& model, double t, VectorX& q, VectorX& qd, VectorX& qdd, double amp) {
  for (int j = 0; j < model.dof(); ++j) {
    const double w1 = 0.9 + 0.31 * j, w2 = 2.3 + 0.17 * j, a1 = amp, a2 = 0.4 * amp;
    const double p1 = w1 * t + 0.4 * j, p2 = w2 * t + 1.1 * j;
    q[j] = model.home[j] + a1 * std::sin(p1) + a2 * std::sin(p2);
    qd[j] = a1 * w1 * std::cos(p1) + a2 * w2 * std::cos(p2);
    qdd[j] = -a1 * w1 * w1 * std::sin(p1) - a2 * w2 * w2 * std::sin(p2);
  }
}

void Replay::at(int k) {
  const double t = 1e-3 * k;
  reference(model, t, q_d, qd_d, qdd_d);
  for (int j = 0; j < model.dof(); ++j) {
    q[j] = q_d[j] - 0.01 * std::sin(1.3 * t + j);
    qd[j] = qd_d[j] - 0.013 * std::cos(1.3 * t + j);
  }
}

}  // namespace rclrc::test
