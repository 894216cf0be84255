// Python binding of the adaptive controllers (rclrc, clrc, slotine_li, carc): rclrc.Controller.
// The controller owns a copy of the robot's model (AdaptiveController keeps a reference to its model).
// Inputs are checked at the boundary (ValueError naming the argument) before the controller sees them, so a
// rejected step leaves every controller state unchanged.
#include "controller_bindings.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>

#include "arg_check.hpp"
#include "rclrc/control/controller.hpp"

namespace py = pybind11;
using rclrc::py_util::ArrayD;
using rclrc::py_util::copyVector;

namespace {

using ModelGetter = const rclrc::Model& (*)(py::handle);
ModelGetter g_model_of = nullptr;

const rclrc::Model& modelOf(py::handle robot) {
  if (!g_model_of) throw std::runtime_error("rclrc.Controller: module not initialized");
  return g_model_of(robot);
}

int numParameters(const rclrc::Model& model) {
  return rclrc::computeBaseParameters(model).m + 3 * model.dof();
}

double toDouble(py::handle h, const std::string& name) {
  try {
    return h.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error(name + ": expected a number");
  }
}

// A scalar (broadcast) or a 1-D array of n entries.
rclrc::VectorX scalarOrVector(py::handle h, const std::string& name, int n) {
  const ArrayD a = ArrayD::ensure(h);
  if (!a)
    throw py::value_error(name + ": expected a number or a sequence of " + std::to_string(n) + " numbers");
  if (a.ndim() == 0) return rclrc::VectorX::Constant(n, a.data()[0]);
  rclrc::VectorX v;
  copyVector(a, name.c_str(), n, v);
  return v;
}

// Γ: a scalar (times I), a vector of N (diagonal) or an N × N matrix.
rclrc::MatrixX gammaFrom(py::handle h, int N) {
  const ArrayD a = ArrayD::ensure(h);
  if (!a) throw py::value_error("Gamma: expected a number, N numbers or an N x N array");
  if (a.ndim() == 2) {
    rclrc::MatrixX G;
    rclrc::py_util::copyMatrix(a, "Gamma", N, N, G);
    return G;
  }
  return scalarOrVector(h, "Gamma", N).asDiagonal();
}

// True or False only: a string such as "yes" would otherwise be pybind11's bare "Unable to cast".
bool toBool(py::handle h, const std::string& name) {
  if (!py::isinstance<py::bool_>(h))
    throw py::value_error(name + ": expected True or False, got " + std::string(py::repr(h)));
  return h.cast<bool>();
}

int toInt(py::handle h, const std::string& name, int lo = 1) {
  const double x = toDouble(h, name);
  // Range and integrality before any cast: casting NaN, Inf or 1e20 to an integer is undefined behaviour.
  if (!(x >= lo && x <= 1e9) || x != std::floor(x))
    throw py::value_error(name + ": expected an integer >= " + std::to_string(lo));
  return static_cast<int>(x);
}

class PyController {
 public:
  PyController(const rclrc::Model& model, const rclrc::ControllerConfig& cfg)
      : model_(std::make_unique<const rclrc::Model>(model)),
        ctrl_(std::make_unique<rclrc::AdaptiveController>(*model_, cfg)),
        cmd_(model_->dof()) {
    const int n = model_->dof();
    q_ = qd_ = q_d_ = qd_d_ = qdd_d_ = rclrc::VectorX::Zero(n);
  }

  static std::unique_ptr<PyController> make(py::handle robot, const std::string& kind, double dt,
                                            const py::kwargs& gains) {
    const rclrc::Model& model = modelOf(robot);
    const int n = model.dof(), N = numParameters(model);
    rclrc::ControllerKind k;
    try {
      k = rclrc::controllerKindFromString(kind);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("kind: ") + e.what());
    }
    if (k == rclrc::ControllerKind::ComputedTorque || k == rclrc::ControllerKind::Pd)
      throw py::value_error("kind: rclrc.Controller supports rclrc, clrc, slotine_li and carc");
    rclrc::ControllerConfig c = rclrc::ControllerConfig::paperDefaults(model, N, k);
    c.dt = dt;
    for (const auto& [key_h, value] : gains) {
      const std::string key = key_h.cast<std::string>();
      if (key == "alpha")
        c.alpha = toDouble(value, key);
      else if (key == "tau_d")
        c.tau_d = toDouble(value, key);
      else if (key == "kappa")
        c.kappa = toDouble(value, key);
      else if (key == "lambda_d")
        c.lambda_d = toDouble(value, key);
      else if (key == "sigma")
        c.sigma = toDouble(value, key);
      else if (key == "accept_min_speed")
        c.accept_min_speed = toDouble(value, key);
      else if (key == "Lambda")
        c.Lambda = scalarOrVector(value, key, n);
      else if (key == "K_c")
        c.K_c = scalarOrVector(value, key, n);
      else if (key == "W0")
        c.W0 = scalarOrVector(value, key, N);
      else if (key == "Gamma")
        c.Gamma = gammaFrom(value, N);
      else if (key == "check_every")
        c.check_every = toInt(value, key);
      else if (key == "block_steps")
        c.block_steps = toInt(value, key);
      else if (key == "selection_margin")
        c.selection_margin = toDouble(value, key);
      else if (key == "spread_steps")
        c.spread_steps = toInt(value, key);
      else if (key == "iterations_per_step")
        c.iterations_per_step = toInt(value, key, 0);
      else if (key == "max_iterations")
        c.max_iterations = toInt(value, key);
      else if (key == "filter_order")
        c.filter_order = toInt(value, key);
      else if (key == "saturate")
        c.saturate = value.cast<bool>();
      else if (key == "torque_rate_limit")
        c.torque_rate_limit = scalarOrVector(value, key, n);
      else if (key == "qd_bound")
        c.qd_bound = scalarOrVector(value, key, n);
      else if (key == "qd_noise")  // q̇-noise compensation of Θ (docs/robustness.md)
        c.qd_noise = scalarOrVector(value, key, n);
      else if (key == "tracking_qd_noise") {  // q̇-noise mean of the tracking term (docs/robustness.md)
        c.tracking_qd_noise_auto = py::isinstance<py::str>(value) && value.cast<std::string>() == "auto";
        c.tracking_qd_noise = c.tracking_qd_noise_auto ? rclrc::VectorX() : scalarOrVector(value, key, n);
      }
      else if (key == "reversal_weight_speed") {  // row weights near reversals (docs/robustness.md)
        c.reversal_weight_speed_auto = py::isinstance<py::str>(value) && value.cast<std::string>() == "auto";
        c.reversal_weight_speed = c.reversal_weight_speed_auto ? 0.0 : toDouble(value, key);
      }
      else if (key == "joint_weights") {  // per-joint row weights (docs/robustness.md): 'auto', 'none' or n
        const bool word = py::isinstance<py::str>(value);
        const std::string w = word ? value.cast<std::string>() : std::string();
        if (word && w != "auto" && w != "none")
          throw py::value_error("joint_weights: expected 'auto', 'none' or a number per joint, got '" + w +
                                "'");
        c.joint_weights_auto = w == "auto";
        c.joint_weights = word ? rclrc::VectorX() : scalarOrVector(value, key, n);
      }
      else if (key == "reversal_weight_noise_factor")
        c.reversal_weight_noise_factor = toDouble(value, key);
      else if (key == "reversal_weight_power")
        c.reversal_weight_power = toDouble(value, key);
      else if (key == "projection_scale")
        c.projection_scale = toDouble(value, key);
      else if (key == "expiry_rate")
        c.expiry_rate = toDouble(value, key);
      else if (key == "restart_settle")
        c.restart_settle = toDouble(value, key);
      else if (key == "restart_threshold")
        c.restart_threshold = toDouble(value, key);
      else if (key == "explicit_update")
        c.explicit_update = toBool(value, key);
      else if (key == "base_parameters") {
        const std::string b = py::str(value);
        if (b != "rpna" && b != "qr")
          throw py::value_error("base_parameters: expected rpna or qr, got '" + b + "'");
        c.base_method = b == "qr" ? rclrc::BaseParameterMethod::Qr : rclrc::BaseParameterMethod::Rpna;
      } else
        throw py::value_error(key + ": unknown gain");
    }
    // Before the controller allocates its excitation memory (tau_d = 1e5 was a bare MemoryError).
    c.validate(n, N);
    return std::make_unique<PyController>(model, c);  // std::invalid_argument (bad gains) -> ValueError
  }

  static std::unique_ptr<PyController> fromYaml(py::handle robot, const std::string& path) {
    const rclrc::Model& model = modelOf(robot);
    const rclrc::ControllerConfig c = rclrc::loadControllerConfig(path, model, numParameters(model));
    if (c.kind == rclrc::ControllerKind::ComputedTorque || c.kind == rclrc::ControllerKind::Pd)
      throw py::value_error(path +
                            ": controller: rclrc.Controller supports rclrc, clrc, slotine_li and carc");
    return std::make_unique<PyController>(model, c);
  }

  rclrc::VectorX step(const ArrayD& q, const ArrayD& qd, const ArrayD& q_d, const ArrayD& qd_d,
                      const ArrayD& qdd_d) {
    const int n = model_->dof();
    // All checks before anything is copied into the buffers the controller reads.
    check(q, "q", n);
    check(qd, "qd", n);
    check(q_d, "q_d", n);
    check(qd_d, "qd_d", n);
    check(qdd_d, "qdd_d", n);
    copyVector(q, "q", n, q_);
    copyVector(qd, "qd", n, qd_);
    copyVector(q_d, "q_d", n, q_d_);
    copyVector(qd_d, "qd_d", n, qd_d_);
    copyVector(qdd_d, "qdd_d", n, qdd_d_);
    const rclrc::Status st =
        ctrl_->step(rclrc::Measurement{q_, qd_}, rclrc::Reference{q_d_, qd_d_, qdd_d_}, cmd_);
    if (st != rclrc::Status::Ok) throw py::value_error(rclrc::toString(st));
    return cmd_.tau;
  }

  const rclrc::AdaptiveController& c() const { return *ctrl_; }
  const rclrc::Command& command() const { return cmd_; }
  void reset() { ctrl_->reset(); }
  rclrc::VectorX leastSquares() const {
    rclrc::VectorX out(ctrl_->numParameters());
    ctrl_->memory().leastSquaresEstimate(out);
    return out;
  }

 private:
  static void check(const ArrayD& a, const char* name, int n) {
    rclrc::VectorX tmp;
    copyVector(a, name, n, tmp);  // raises ValueError on wrong size or non-finite entries
  }
  std::unique_ptr<const rclrc::Model> model_;
  std::unique_ptr<rclrc::AdaptiveController> ctrl_;
  rclrc::Command cmd_;
  rclrc::VectorX q_, qd_, q_d_, qd_d_, qdd_d_;
};

}  // namespace

void bindController(py::module_& m, ModelGetter model_of) {
  g_model_of = model_of;
  py::class_<PyController>(
      m, "Controller",
      "Adaptive controller (rclrc, clrc, slotine_li or carc) of one robot: the paper's gains (tau_d = 30 s,\n"
      "Lambda = 10, Gamma = 0.2, kappa = 1, lambda_d = 50) with the noise-robust learning filter L^2 at\n"
      "alpha = 10 (filter_order=1, alpha=5 give the paper's L at alpha = 5), and reversal_weight_speed and\n"
      "tracking_qd_noise on 'auto' (from the online q-dot noise estimate; a given value wins), and\n"
      "joint_weights on 'auto' (per-joint row weights from the mass matrix at home; 'none': off).\n"
      "Gains: alpha, tau_d, kappa, lambda_d, sigma, accept_min_speed, selection_margin (numbers);\n"
      "Lambda, K_c (number or n); Gamma (number, N or N x N); W0 (N); check_every, block_steps,\n"
      "spread_steps, iterations_per_step, max_iterations, filter_order (int); explicit_update, saturate (bool);\n"
      "torque_rate_limit, qd_bound, qd_noise (number or n), tracking_qd_noise (number, n or 'auto');\n"
      "projection_scale, expiry_rate, restart_threshold (numbers, 0: off), restart_settle (s),\n"
      "reversal_weight_speed (number, 0: off, or 'auto'), reversal_weight_power,\n"
      "reversal_weight_noise_factor (numbers); joint_weights ('auto', the default, 'none' or n);\n"
      "base_parameters ('rpna' or 'qr'). Bad gains raise ValueError naming the field.")
      .def(py::init(&PyController::make), py::arg("robot"), py::arg("kind") = "rclrc", py::arg("dt") = 1e-3)
      .def_static(
          "from_yaml", &PyController::fromYaml, py::arg("robot"), py::arg("path"),
          "Controller from a YAML config (README 'Controller configuration'); raises rclrc.LoadError.")
      .def("step", &PyController::step, py::arg("q"), py::arg("qd"), py::arg("q_d"), py::arg("qd_d"),
           py::arg("qdd_d"),
           "One control period: returns tau (n). Bad input raises ValueError and leaves the state unchanged.")
      .def("reset", &PyController::reset, "Back to the initial state (estimate W0, empty memory).")
      .def_property_readonly("kind",
                             [](const PyController& p) { return std::string(rclrc::toString(p.c().kind())); })
      .def_property_readonly("dof", [](const PyController& p) { return p.c().dof(); })
      .def_property_readonly(
          "N", [](const PyController& p) { return p.c().numParameters(); },
          "Number of estimated parameters, m + 3n.")
      .def_property_readonly(
          "m", [](const PyController& p) { return p.c().baseParameters().m; }, "Number of base parameters.")
      .def_property_readonly("base_parameter_names",
                             [](const PyController& p) { return p.c().baseParameters().names; })
      .def_property_readonly(
          "saturated", [](const PyController& p) { return p.command().saturated; },
          "Joints whose last command was clamped to +-tau_max (the applied torque is the clamped one).")
      .def_property_readonly(
          "rate_limited", [](const PyController& p) { return p.command().rate_limited; },
          "Joints whose last command change was cut by torque_rate_limit.")
      .def_property_readonly(
          "estimate", [](const PyController& p) { return rclrc::VectorX(p.c().estimate()); },
          "Estimate [P_p W_link; f_v; f_c; f_o] (N).")
      .def_property_readonly(
          "projection_center", [](const PyController& p) { return rclrc::VectorX(p.c().projectionCenter()); },
          "Center W_nom of the projection ball (the model's own parameters, N).")
      .def_property_readonly(
          "projection_radius", [](const PyController& p) { return p.c().projectionRadius(); },
          "Radius of the projection ball in the Gamma^-1 metric (0: projection off).")
      .def_property_readonly(
          "projection_distance", [](const PyController& p) { return p.c().projectionDistance(); },
          "||estimate - W_nom|| in the Gamma^-1 metric.")
      .def_property_readonly(
          "projections", [](const PyController& p) { return p.c().projections(); },
          "Updates whose result was projected back onto the ball.")
      .def_property_readonly(
          "filtered_regressor",
          [](const PyController& p) { return rclrc::MatrixX(p.c().filteredRegressor()); },
          "Filtered regressor Phi_f of the last step (n x N).")
      .def_property_readonly(
          "filtered_torque", [](const PyController& p) { return rclrc::VectorX(p.c().filteredTorque()); },
          "Filtered torque tau_f of the last step (n).")
      .def_property_readonly(
          "joint_weights",
          [](const PyController& p) { return rclrc::VectorX(p.c().jointRootWeights().cwiseAbs2()); },
          "The per-joint row weights omega in use (n; empty when joint_weights is off).")
      .def_property_readonly(
          "excitation_min_eig", [](const PyController& p) { return p.c().memory().sigmaE(); },
          "sigma_e = lambda_min(Theta_e).")
      .def_property_readonly(
          "excitation_matrix", [](const PyController& p) { return rclrc::MatrixX(p.c().memory().thetaE()); },
          "Theta_e (N x N).")
      .def_property_readonly("least_squares_estimate", &PyController::leastSquares,
                             "Theta_e^-1 N_e, the least-squares fit of the stored data (N).")
      .def(
          "true_parameters",
          [](const PyController& p, py::handle robot) { return p.c().trueParameters(modelOf(robot)); },
          py::arg("robot"), "The true [P_p W_link; W_fric] of a robot in this controller's ordering (N).");
}
