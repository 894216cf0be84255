#include "rclrc/control/config.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <set>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/learning/noise_compensation.hpp"
#include "rclrc/model/loaders.hpp"
#include "../yaml_document.hpp"

namespace rclrc {

const char* toString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::Rclrc:
      return "rclrc";
    case ControllerKind::Clrc:
      return "clrc";
    case ControllerKind::SlotineLi:
      return "slotine_li";
    case ControllerKind::Carc:
      return "carc";
    case ControllerKind::ComputedTorque:
      return "computed_torque";
    case ControllerKind::Pd:
      return "pd";
  }
  return "?";
}

ControllerKind controllerKindFromString(const std::string& name) {
  for (ControllerKind k : {ControllerKind::Rclrc, ControllerKind::Clrc, ControllerKind::SlotineLi,
                           ControllerKind::Carc, ControllerKind::ComputedTorque, ControllerKind::Pd})
    if (name == toString(k)) return k;
  throw std::invalid_argument("unknown controller '" + name +
                              "' (expected one of: rclrc, clrc, slotine_li, carc, computed_torque, pd)");
}

ControllerConfig ControllerConfig::paperDefaults(const Model& model, int N, ControllerKind kind) {
  ControllerConfig c;
  const int n = model.dof();
  c.kind = kind;
  c.Lambda = VectorX::Constant(n, 10.0);
  c.Gamma = 0.2 * MatrixX::Identity(N, N);
  c.K_c = VectorX::Constant(n, 20.0);
  if (n == 7) c.K_c << 20, 20, 20, 20, 8, 8, 5;
  c.W0 = VectorX::Zero(N);
  return c;
}

namespace {
constexpr double kMaxJointWeight = 1e6;  // joint_weights: the largest weight, given or auto
}  // namespace

VectorX autoJointWeights(const Model& model) {
  Data data(model);
  const VectorX rows = crba(model, data, model.home).rowwise().norm();
  const double heaviest = rows.maxCoeff();
  VectorX w(rows.size());
  for (Eigen::Index j = 0; j < rows.size(); ++j) {
    const double r = heaviest / rows[j];
    w[j] = std::isfinite(r) ? std::min(kMaxJointWeight, r * r) : kMaxJointWeight;
  }
  return w;
}

namespace {
std::string num(double x) {  // %g: 1e+09, not std::to_string's 1000000000.000000
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
}  // namespace

void ControllerConfig::validate(int n, int N) const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument(field + ": " + why);
  };
  auto positive = [&](double x, const char* field) {
    if (!std::isfinite(x) || !(x > 0.0)) bad(field, "must be a finite number > 0, got " + std::to_string(x));
  };
  positive(dt, "dt");
  positive(alpha, "alpha");
  positive(tau_d, "tau_d");
  positive(kappa, "kappa");
  positive(lambda_d, "lambda_d");
  if (!std::isfinite(sigma) || sigma < 0.0) bad("sigma", "must be a finite number >= 0");
  if (!std::isfinite(accept_min_speed) || accept_min_speed < 0.0) bad("accept_min_speed", "must be >= 0");
  if (block_steps < 1) bad("block_steps", "must be >= 1");
  if (!std::isfinite(selection_margin) || selection_margin < 0.0)
    bad("selection_margin", "must be a finite number >= 0");
  if (!std::isfinite(expiry_rate) || expiry_rate < 0.0)
    bad("expiry_rate", "must be a finite number >= 0 [1/s]");
  if (!std::isfinite(restart_threshold) || restart_threshold < 0.0)
    bad("restart_threshold", "must be a finite number >= 0 (0: off)");
  if (!std::isfinite(restart_settle) || restart_settle < 0.0 || restart_settle > 1e6)
    bad("restart_settle", "must be a finite number in [0, 1e6] [s]");
  if (check_every < 1) bad("check_every", "must be >= 1");
  if (spread_steps < 1) bad("spread_steps", "must be >= 1");
  if (iterations_per_step < 0) bad("iterations_per_step", "must be >= 0");
  if (max_iterations < 1) bad("max_iterations", "must be >= 1");
  if (filter_order != 1 && filter_order != 2) bad("filter_order", "must be 1 or 2");

  if (tau_d < dt * block_steps) bad("tau_d", "must cover at least one block (block_steps * dt)");
  // The excitation memory stores one packed N x N block per block_steps * dt of the window: check its size
  // before it is allocated (dt: 1e-7 or tau_d: 1e5 gave a bare std::bad_alloc).
  const double blocks = tau_d / (dt * block_steps);
  const double bytes = blocks * (0.5 * N * (N + 1.0) + N) * sizeof(double);
  constexpr double kMaxMemoryBytes = 1 << 30;
  if (!(bytes <= kMaxMemoryBytes))
    bad("tau_d", "the excitation window tau_d / (block_steps * dt) = " + std::to_string(blocks) +
                     " blocks would need " + std::to_string(bytes / (1 << 30)) + " GiB (the limit is 1 GiB): raise block_steps or dt, or shorten tau_d");
  auto vec = [&](const VectorX& v, const char* field, int size) {
    if (v.size() != size)
      bad(field, "expected " + std::to_string(size) + " entries, got " + std::to_string(v.size()));
    for (int i = 0; i < size; ++i)
      if (!std::isfinite(v[i]) || !(v[i] > 0.0))
        bad(std::string(field) + "[" + std::to_string(i) + "]", "must be a finite number > 0");
  };
  vec(Lambda, "Lambda", n);
  vec(K_c, "K_c", n);
  if (torque_rate_limit.size() != 0) vec(torque_rate_limit, "torque_rate_limit", n);
  if (Gamma.rows() != N || Gamma.cols() != N)
    bad("Gamma", "expected " + std::to_string(N) + " x " + std::to_string(N) + ", got " +
                     std::to_string(Gamma.rows()) + " x " + std::to_string(Gamma.cols()));
  if (!Gamma.allFinite()) bad("Gamma", "non-finite entry");
  if ((Gamma - Gamma.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, Gamma.cwiseAbs().maxCoeff()))
    bad("Gamma", "must be symmetric");
  Eigen::LLT<MatrixX> llt(Gamma);
  if (llt.info() != Eigen::Success) bad("Gamma", "must be positive definite");
  if (W0.size() != N)
    bad("W0", "expected " + std::to_string(N) + " entries, got " + std::to_string(W0.size()));
  if (!W0.allFinite()) bad("W0", "non-finite entry");
  if (qd_bound.size() != 0) vec(qd_bound, "qd_bound", n);
  if (qd_noise.size() != 0) checkQdNoise(qd_noise, n);
  if (tracking_qd_noise.size() != 0) checkQdNoise(tracking_qd_noise, n, "tracking_qd_noise");
  if (!std::isfinite(reversal_weight_speed) || reversal_weight_speed < 0.0)
    bad("reversal_weight_speed", "must be a finite number >= 0 [rad/s] (0: off)");
  if (!std::isfinite(reversal_weight_power) || !(reversal_weight_power > 0.0) || reversal_weight_power > 16.0)
    bad("reversal_weight_power", "must be a number in (0, 16]");
  if (reversal_weight_speed > 0.0 && qdNoiseOn())
    bad("reversal_weight_speed", "cannot be combined with qd_noise (its bias correction assumes unweighted rows)");
  if (!std::isfinite(reversal_weight_noise_factor) || !(reversal_weight_noise_factor > 0.0))
    bad("reversal_weight_noise_factor", "must be a finite number > 0");
  if (joint_weights.size() != 0) {
    vec(joint_weights, "joint_weights", n);
    if (joint_weights.maxCoeff() > kMaxJointWeight) bad("joint_weights", "each weight must be at most 1e6");
    if (qdNoiseOn())
      bad("joint_weights", "cannot be combined with qd_noise (its bias correction assumes unweighted rows)");
  }
  if (!std::isfinite(projection_scale) || projection_scale < 0.0)
    bad("projection_scale", "must be a finite number >= 0 (0: no projection)");

  // Numerical ranges (issue #13): beyond them the step's arithmetic can overflow or lose Γ⁻¹ to rounding, so
  // the step would have to reject every sample; they are far outside any tuning that works.
  auto most = [&](double x, double hi, const std::string& field, const std::string& what) {
    if (!(x <= hi)) bad(field, what + " must be <= " + num(hi) + ", got " + num(x));
  };
  for (int j = 0; j < n; ++j) {
    // The sliding surface e_s = ė + Λe asks for error dynamics at rate Λ: above the sampling rate 1/T no
    // sampled loop can follow it.
    most(Lambda[j] * dt, 1.0, "Lambda[" + std::to_string(j) + "]", "Lambda * dt");
    most(K_c[j], 1e6, "K_c[" + std::to_string(j) + "]", "K_c");
  }
  most(kappa, 1e6, "kappa", "kappa");
  const Eigen::SelfAdjointEigenSolver<MatrixX> eig(Gamma, Eigen::EigenvaluesOnly);
  most(eig.eigenvalues().maxCoeff(), 1e6, "Gamma", "the largest eigenvalue of Gamma");
  if (!(eig.eigenvalues().minCoeff() >= 1e-9))
    bad("Gamma", "the smallest eigenvalue of Gamma must be >= 1e-9, got " + num(eig.eigenvalues().minCoeff()));
  most(W0.cwiseAbs().maxCoeff(), 1e12, "W0", "|W0|");
}

namespace {

double number(const YAML::Node& node, const std::string& src, const std::string& field) {
  if (!node.IsScalar()) throw LoadError(src + ": " + field + ": expected a number");
  double x = 0;
  try {
    x = node.as<double>();
  } catch (const YAML::Exception&) {
    throw LoadError(src + ": " + field + ": expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(x)) throw LoadError(src + ": " + field + ": must be finite");
  return x;
}

std::string scalarText(const YAML::Node& node, const std::string& src, const std::string& field) {
  if (!node.IsScalar()) throw LoadError(src + ": " + field + ": expected a string");
  return node.Scalar();
}

VectorX perJoint(const YAML::Node& node, int size, const std::string& src, const std::string& field) {
  if (node.IsScalar()) return VectorX::Constant(size, number(node, src, field));
  if (!node.IsSequence() || static_cast<int>(node.size()) != size)
    throw LoadError(src + ": " + field + ": expected a number or a list of " + std::to_string(size) +
                    " numbers");
  VectorX v(size);
  for (int i = 0; i < size; ++i) v[i] = number(node[i], src, field + "[" + std::to_string(i) + "]");
  return v;
}

}  // namespace

namespace {

ControllerConfig parseImpl(const std::string& text, const Model& model, int N, const std::string& src,
                           const ControllerConfig* base) {
  const YAML::Node root = detail::loadSingleYamlDocument(text, src);
  ControllerConfig c = base ? *base : ControllerConfig::paperDefaults(model, N);
  if (!root || root.IsNull()) return c;
  if (!root.IsMap()) throw LoadError(src + ": document: expected a mapping");
  const std::set<std::string> keys{"controller",
                                   "dt",
                                   "alpha",
                                   "tau_d",
                                   "Lambda",
                                   "Gamma",
                                   "kappa",
                                   "K_c",
                                   "lambda_d",
                                   "sigma",
                                   "accept_min_speed",
                                   "block_steps",
                                   "check_every",
                                   "update",
                                   "W0",
                                   "base_parameters",
                                   "selection_margin",
                                   "expiry_rate",
                                   "restart_settle",
                                   "restart_threshold",
                                   "spread_steps",
                                   "iterations_per_step",
                                   "max_iterations",
                                   "filter_order",
                                   "saturate",
                                   "torque_rate_limit",
                                   "qd_bound",
                                   "qd_noise",
                                   "tracking_qd_noise",
                                   "reversal_weight_speed",
                                   "reversal_weight_power",
                                   "reversal_weight_noise_factor",
                                   "joint_weights",
                                   "projection_scale"};
  std::set<std::string> seen;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw LoadError(src + ": document: keys must be plain names");
    const std::string key = kv.first.Scalar();
    if (!keys.count(key)) throw LoadError(src + ": " + key + ": unknown key");
    // yaml-cpp keeps the first of repeated keys; the model loader already refuses them.
    if (!seen.insert(key).second) throw LoadError(src + ": " + key + ": duplicate key");
  }
  const int n = model.dof();
  try {
    if (root["controller"]) c.kind = controllerKindFromString(scalarText(root["controller"], src, "controller"));
  } catch (const std::invalid_argument& e) {
    throw LoadError(src + ": controller: " + e.what());
  }
  for (auto [key, dst] : {std::pair{"dt", &c.dt},
                          {"alpha", &c.alpha},
                          {"tau_d", &c.tau_d},
                          {"kappa", &c.kappa},
                          {"lambda_d", &c.lambda_d},
                          {"sigma", &c.sigma},
                          {"accept_min_speed", &c.accept_min_speed},
                          {"selection_margin", &c.selection_margin},
                          {"reversal_weight_power", &c.reversal_weight_power},
                          {"reversal_weight_noise_factor", &c.reversal_weight_noise_factor},
                          {"projection_scale", &c.projection_scale}})
    if (root[key]) *dst = number(root[key], src, key);
  for (auto [key, dst] :
       {std::pair{"expiry_rate", &c.expiry_rate}, {"restart_threshold", &c.restart_threshold},
        {"restart_settle", &c.restart_settle}})
    if (root[key]) *dst = number(root[key], src, key);  // expiry of the stored data; ranges: validate()
  for (auto [key, dst, lo] : {std::tuple{"block_steps", &c.block_steps, 1},
                              {"check_every", &c.check_every, 1},
                              {"spread_steps", &c.spread_steps, 1},
                              {"iterations_per_step", &c.iterations_per_step, 0},
                              {"max_iterations", &c.max_iterations, 1},
                              {"filter_order", &c.filter_order, 1}})
    if (root[key]) {
      const double x = number(root[key], src, key);
      if (x != std::floor(x) || x < lo || x > 1e9)
        throw LoadError(src + ": " + key + ": expected an integer >= " + std::to_string(lo));
      *dst = static_cast<int>(x);
    }
  if (root["Lambda"]) c.Lambda = perJoint(root["Lambda"], n, src, "Lambda");
  if (root["K_c"]) c.K_c = perJoint(root["K_c"], n, src, "K_c");
  if (root["W0"]) c.W0 = perJoint(root["W0"], N, src, "W0");
  if (root["torque_rate_limit"]) c.torque_rate_limit = perJoint(root["torque_rate_limit"], n, src, "torque_rate_limit");
  if (root["qd_bound"]) c.qd_bound = perJoint(root["qd_bound"], n, src, "qd_bound");
  if (root["qd_noise"]) c.qd_noise = perJoint(root["qd_noise"], n, src, "qd_noise");
  if (const YAML::Node rv = root["reversal_weight_speed"]) {  // auto: k σ̂; a speed [rad/s]; 0: off
    c.reversal_weight_speed_auto = rv.IsScalar() && rv.Scalar() == "auto";
    c.reversal_weight_speed = c.reversal_weight_speed_auto ? 0.0 : number(rv, src, "reversal_weight_speed");
  }
  if (const YAML::Node jw = root["joint_weights"]) {  // auto: from M(home); none; given weights
    const bool word = jw.IsScalar() && (jw.Scalar() == "auto" || jw.Scalar() == "none");
    c.joint_weights_auto = word && jw.Scalar() == "auto";
    c.joint_weights = word ? VectorX() : perJoint(jw, n, src, "joint_weights");
  }
  if (const YAML::Node tn = root["tracking_qd_noise"]) {  // auto: σ̂; given σ (0: off)
    c.tracking_qd_noise_auto = tn.IsScalar() && tn.Scalar() == "auto";
    c.tracking_qd_noise = c.tracking_qd_noise_auto ? VectorX() : perJoint(tn, n, src, "tracking_qd_noise");
  }
  if (const YAML::Node sat = root["saturate"]) {
    if (!sat.IsScalar() || (sat.Scalar() != "true" && sat.Scalar() != "false"))
      throw LoadError(src + ": saturate: expected true or false");
    c.saturate = sat.Scalar() == "true";
  }
  if (const YAML::Node g = root["Gamma"]) {
    if (g.IsScalar()) {
      c.Gamma = number(g, src, "Gamma") * MatrixX::Identity(N, N);
    } else if (g.IsSequence() && static_cast<int>(g.size()) == N && g[0].IsScalar()) {
      c.Gamma = perJoint(g, N, src, "Gamma").asDiagonal();
    } else if (g.IsSequence() && static_cast<int>(g.size()) == N) {
      c.Gamma.resize(N, N);
      for (int i = 0; i < N; ++i) c.Gamma.row(i) = perJoint(g[i], N, src, "Gamma[" + std::to_string(i) + "]");
    } else {
      throw LoadError(src + ": Gamma: expected a number, a list of " + std::to_string(N) + " numbers or an " +
                      std::to_string(N) + " x " + std::to_string(N) + " list of lists");
    }
  }
  if (root["update"]) {
    const std::string u = scalarText(root["update"], src, "update");
    if (u != "semi_implicit" && u != "explicit")
      throw LoadError(src + ": update: expected semi_implicit or explicit, got '" + u + "'");
    c.explicit_update = u == "explicit";
  }
  if (root["base_parameters"]) {
    const std::string b = scalarText(root["base_parameters"], src, "base_parameters");
    if (b != "rpna" && b != "qr")
      throw LoadError(src + ": base_parameters: expected rpna or qr, got '" + b + "'");
    c.base_method = b == "qr" ? BaseParameterMethod::Qr : BaseParameterMethod::Rpna;
  }
  try {
    c.validate(n, N);
  } catch (const std::invalid_argument& e) {
    throw LoadError(src + ": " + e.what());
  }
  return c;
}

}  // namespace

ControllerConfig parseControllerConfig(const std::string& text, const Model& model, int N,
                                       const std::string& src, const ControllerConfig* base) {
  try {
    return parseImpl(text, model, N, src, base);
  } catch (const YAML::Exception& e) {
    // Safety net: no yaml-cpp exception ("bad conversion") leaves without the file's name.
    throw LoadError(src + ": " + e.what());
  }
}

ControllerConfig loadControllerConfig(const std::string& path, const Model& model, int N,
                                      const ControllerConfig* base) {
  return parseControllerConfig(readTextFile(path), model, N, path, base);
}

}  // namespace rclrc
