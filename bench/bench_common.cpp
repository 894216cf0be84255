#include "bench_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>

#include "rclrc/dynamics/dynamics.hpp"
#include "test_helpers.hpp"

namespace rclrc::bench {
namespace {

Model makeModel(std::string_view robot) {
  if (robot == "panda") return Model::panda();
  // "chainN": the random modified-DH chain of tests/test_helpers with N revolute joints (seed N).
  if (robot.starts_with("chain")) {
    const std::string digits(robot.substr(5));
    char* end = nullptr;
    const long n = std::strtol(digits.c_str(), &end, 10);
    if (!digits.empty() && *end == '\0' && n > 0 && n <= 1000)
      return test::randomChain(static_cast<int>(n), static_cast<unsigned>(n));
  }
  std::fprintf(stderr, "rclrc_bench: unknown robot '%.*s'\n", static_cast<int>(robot.size()), robot.data());
  std::abort();
}

States makeStates(const Model& model) {
  const int n = model.dof();
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](const VectorX& lo, const VectorX& hi) {
    VectorX x(n);
    for (int j = 0; j < n; ++j) x[j] = lo[j] + (hi[j] - lo[j]) * unit(rng);
    return x;
  };
  const VectorX pi = VectorX::Constant(n, M_PI);
  const VectorX q_lo = model.limits.hasPosition() ? model.limits.q_min : VectorX(-pi);
  const VectorX q_hi = model.limits.hasPosition() ? model.limits.q_max : pi;
  Data data(model);
  States s;
  for (int k = 0; k < kNumStates; ++k) {
    s.q.push_back(uniform(q_lo, q_hi));
    s.qd.push_back(uniform(VectorX::Constant(n, -2.0), VectorX::Constant(n, 2.0)));
    s.qdd.push_back(uniform(VectorX::Constant(n, -5.0), VectorX::Constant(n, 5.0)));
    s.tau.push_back(inverseDynamics(model, data, s.q.back(), s.qd.back(), s.qdd.back()));
  }
  // Reference velocities of a tracking law, drawn after the rest so the states above stay as they were.
  std::mt19937_64 rng_r(20240612);
  std::uniform_real_distribution<double> dev(-0.5, 0.5);
  for (int k = 0; k < kNumStates; ++k) {
    VectorX qd_r = s.qd[static_cast<std::size_t>(k)];
    for (int j = 0; j < n; ++j) qd_r[j] += dev(rng_r);
    s.qd_r.push_back(qd_r);
  }
  return s;
}

double quantile(const std::vector<double>& sorted, double p) {
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

const Model& benchModel(std::string_view robot) {
  static std::map<std::string, Model, std::less<>> models;
  auto it = models.find(robot);
  if (it == models.end()) it = models.emplace(std::string(robot), makeModel(robot)).first;
  return it->second;
}

const States& benchStates(std::string_view robot) {
  static std::map<std::string, States, std::less<>> states;
  auto it = states.find(robot);
  if (it == states.end()) it = states.emplace(std::string(robot), makeStates(benchModel(robot))).first;
  return it->second;
}

double clockOverheadNs() {
  static const double overhead = [] {
    using Clock = std::chrono::steady_clock;
    std::vector<double> d(2001);
    for (double& x : d) {
      const auto t0 = Clock::now();
      const auto t1 = Clock::now();
      x = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
    std::nth_element(d.begin(), d.begin() + 1000, d.end());
    return d[1000];
  }();
  return overhead;
}

void setTailCounters(benchmark::State& state, std::vector<double>& samples) {
  if (samples.empty()) return;
  const double overhead = clockOverheadNs();
  for (double& x : samples) x = std::max(0.0, x - overhead);
  std::sort(samples.begin(), samples.end());
  state.counters["p50_ns"] = quantile(samples, 0.50);
  state.counters["p90_ns"] = quantile(samples, 0.90);
  state.counters["p99_ns"] = quantile(samples, 0.99);
}

}  // namespace rclrc::bench
