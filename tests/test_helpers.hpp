#pragma once
// Shared test utilities: random chains with fixed seeds and special geometry, relative errors.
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

}  // namespace rclrc::test
