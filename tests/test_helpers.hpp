#pragma once
// Shared test utilities: random chains with fixed seeds and special geometry, relative errors, the smooth
// Panda and the controller-input sequence of the controller tests.
#include <cstring>
#include <initializer_list>
#include <random>
#include <vector>

#include "rclrc/model/model.hpp"

namespace rclrc::test {

/// Relative error ‖a - b‖∞ / max(1, ‖b‖∞).
template <class A, class B>
double relErr(const A& a, const B& b) {
  return (a - b).template lpNorm<Eigen::Infinity>() / std::max(1.0, b.template lpNorm<Eigen::Infinity>());
}

/// A random modified-DH chain with n joints: mixes parallel (alpha = 0) and perpendicular (alpha = ±pi/2)
/// axes, zero and nonzero a, d and offsets, and optionally prismatic joints; physically valid random links.
Model randomChain(int n, unsigned seed, bool allow_prismatic = false);

/// The Panda, then randomChain(n, seed, prismatic(n)) for each n in sizes, with seeds first_seed, first_seed
/// + 1, ...
std::vector<Model> pandaAndChains(std::initializer_list<int> sizes, unsigned first_seed,
                                  bool (*prismatic)(int));

/// Random vector with entries uniform in [-scale, scale].
VectorX randomVector(int n, std::mt19937& rng, double scale = 1.0);

/// Same size and the same bits (a template, so that no vector is copied into a matrix: the allocation guard
/// counts copies).
template <class A, class B>
bool bitEqual(const A& a, const B& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

/// The Panda with the controller's smooth Coulomb shape f_c tanh(q̇/0.01).
Model smoothPanda();

/// Smooth multi-sine reference q_d, q̇_d, q̈_d around the home posture (no allocation).
void reference(const Model& model, double t, VectorX& q, VectorX& qd, VectorX& qdd, double amp = 0.5);

/// Controller-input sequence without a plant: the reference plus a smooth lag (measured state ≈ reference).
struct Replay {
  explicit Replay(const Model& m)
      : model(m), q(m.dof()), qd(m.dof()), q_d(m.dof()), qd_d(m.dof()), qdd_d(m.dof()) {}
  void at(int k);  // the sample of period k (t = k ms)
  const Model& model;
  VectorX q, qd, q_d, qd_d, qdd_d;
};

}  // namespace rclrc::test
