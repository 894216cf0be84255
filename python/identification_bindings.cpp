// Logs and batch identification for Python (identification/identify.hpp). Errors are ValueError.
#include "identification_bindings.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>

#include "rclrc/identification/identify.hpp"
#include "rclrc/identification/smoothing.hpp"

namespace py = pybind11;

namespace {

const rclrc::Model& (*g_model_of)(py::handle) = nullptr;

rclrc::JointLog loadLog(const std::string& path) {
  try {
    return rclrc::loadJointLog(path);
  } catch (const rclrc::LoadError& e) {
    throw py::value_error(e.what());
  }
}

std::pair<double, double> checkedRange(const py::object& r, const char* name) {
  try {
    auto p = r.cast<std::pair<double, double>>();
    return p;
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(name) + ": expected a pair (a, b) of fractions");
  }
}

py::dict identify(py::handle robot, const py::object& log_arg, const std::string& method, double alpha,
                  const py::object& train, const py::object& validate, double skip, double ridge,
                  const std::string& tau_hold, const py::object& coulomb_smoothing, const py::object& qd_noise) {
  rclrc::Model model = g_model_of(robot);
  rclrc::JointLog log =
      py::isinstance<py::str>(log_arg) ? loadLog(log_arg.cast<std::string>()) : log_arg.cast<rclrc::JointLog>();
  try {
    if (!coulomb_smoothing.is_none()) {
      const double eps = coulomb_smoothing.cast<double>();
      if (!(eps >= 0.0) || !std::isfinite(eps)) throw std::invalid_argument("coulomb_smoothing: must be >= 0 and finite");
      model.friction.smoothing.setConstant(eps);
    }
    rclrc::IdentificationOptions o;
    o.alpha = alpha;
    o.skip = skip;
    o.ridge = ridge;
    const auto tr = checkedRange(train, "train"), va = checkedRange(validate, "validate");
    o.train[0] = tr.first, o.train[1] = tr.second, o.validate[0] = va.first, o.validate[1] = va.second;
    o.tau_hold = rclrc::torqueHoldFromString(tau_hold);
    if (py::isinstance<py::str>(qd_noise)) {  // "auto": the log's own estimate
      if (qd_noise.cast<std::string>() != "auto") throw std::invalid_argument("qd_noise: expected 'auto', a number or n numbers");
      o.qd_noise = rclrc::estimateQdNoise(log);
    } else if (!qd_noise.is_none()) {
      try {
        o.qd_noise = py::isinstance<py::float_>(qd_noise) || py::isinstance<py::int_>(qd_noise)
                         ? rclrc::VectorX::Constant(model.dof(), qd_noise.cast<double>())
                         : qd_noise.cast<rclrc::VectorX>();
      } catch (const py::cast_error&) {
        throw std::invalid_argument("qd_noise: expected 'auto', a number or n numbers");
      }
    }
    o.check();
    const auto kind = rclrc::identificationMethodFromString(method);
    const rclrc::BaseParameters bp = rclrc::computeBaseParameters(model);
    const int n = model.dof();
    rclrc::VectorX prior(bp.m + 3 * n);
    prior << bp.P_p * model.linkParameters(), model.frictionParameters();
    const rclrc::IdentificationResult r = rclrc::identify(model, bp, log, kind, o, prior);
    const rclrc::LogSplit split = rclrc::splitLog(log, o);
    const rclrc::UniformLog u = rclrc::smoothJointLog(log, o.grid_dt, o.smooth_window, o.smooth_order);
    const rclrc::TorqueScorer scorer(model, bp, u, split.validate);
    const auto s = scorer.score(r.W), sp = scorer.score(prior);
    std::vector<std::string> names = bp.names;
    for (const char* k : {"fv", "fc", "fo"})
      for (int j = 1; j <= n; ++j) names.push_back(std::string(k) + std::to_string(j));
    py::dict d;
    d["method"] = method;
    d["estimate"] = r.W;
    d["names"] = names;
    d["validation_rel_rms"] = s.rel_rms;
    d["validation_rms"] = s.rms;
    d["prior_validation_rel_rms"] = sp.rel_rms;
    d["train_lambda_min"] = r.lambda_min;
    d["train_condition"] = r.condition;
    d["train_s"] = py::make_tuple(split.train.begin, split.train.end);
    d["validate_s"] = py::make_tuple(split.validate.begin, split.validate.end);
    return d;
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace

void bindIdentification(py::module_& m, const rclrc::Model& (*model_of)(py::handle)) {
  g_model_of = model_of;
  py::class_<rclrc::JointLog>(m, "Log",
                              "A joint log: t (K), q, qd, tau (K x n), read by rclrc.load_log (docs/identification.md).")
      .def_readonly("source", &rclrc::JointLog::source, "The file it was read from.")
      .def_readonly("t", &rclrc::JointLog::t, "Sample times [s] (K).")
      .def_readonly("q", &rclrc::JointLog::q, "Joint positions (K x n).")
      .def_readonly("qd", &rclrc::JointLog::qd, "Joint velocities (K x n).")
      .def_readonly("tau", &rclrc::JointLog::tau, "Joint torques (K x n).")
      .def_property_readonly("samples", &rclrc::JointLog::samples)
      .def_property_readonly("dof", &rclrc::JointLog::dof)
      .def("__repr__", [](const rclrc::JointLog& l) {
        return "<rclrc.Log " + l.source + ": " + std::to_string(l.samples()) + " samples, " +
               std::to_string(l.dof()) + " joints>";
      });
  m.def("load_log", &loadLog, py::arg("path"),
        "Read a CSV log (header t, q1..qn, qd1..qn, tau1..taun). Raises ValueError naming the file, line,\n"
        "column and reason.");
  m.def("identify", &identify, py::arg("robot"), py::arg("log"), py::arg("method") = "af", py::arg("alpha") = 50.0,
        py::arg("train") = py::make_tuple(0.0, 0.7), py::arg("validate") = py::make_tuple(0.7, 1.0),
        py::arg("skip") = 2.0, py::arg("ridge") = 0.0, py::arg("tau_hold") = "trapezoid",
        py::arg("coulomb_smoothing") = py::none(), py::arg("qd_noise") = py::none(),
        "Batch identification of `robot` from `log` (a path or an rclrc.Log) by 'af', 'ddf' or 'idim', scored on\n"
        "the validation range as `rclrc identify` scores. Returns a dict: estimate (N), names (N: base\n"
        "parameters, then fv1.., fc1.., fo1..), validation_rel_rms, validation_rms (n),\n"
        "prior_validation_rel_rms (the robot's own parameters), train_lambda_min, train_condition, train_s,\n"
        "validate_s. qd_noise: compensate Theta for white qd noise (af, ddf): 'auto' (estimate_qd_noise(log)), a\n"
        "number or n numbers [rad/s]. Raises ValueError for bad arguments or logs.");
  m.def(
      "estimate_qd_noise", [](const rclrc::JointLog& log) { return rclrc::estimateQdNoise(log); }, py::arg("log"),
      "Standard deviation of white qd noise per joint (n) from the log's second differences "
      "(docs/robustness.md).");
}
