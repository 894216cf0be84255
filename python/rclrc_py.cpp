// Python module `rclrc`: a Robot holding one Model (const after loading) and its Data workspace.
// Conventions are those of docs/notation.md: parameters [W_1; ...; W_n], W_i = [m, mc, J_xx, J_yy, J_zz,
// J_xy, J_xz, J_yz] about the frame-i origin; friction [f_v; f_c; f_o]; Jacobians [angular; linear] in frame
// 0.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>

#include "arg_check.hpp"
#include "controller_bindings.hpp"
#include "identification_bindings.hpp"
#include "rclrc/dynamics/dynamics.hpp"
#include "rclrc/model/loaders.hpp"
#include "rclrc/regressors/base_parameters.hpp"
#include "rclrc/regressors/regressors.hpp"

namespace py = pybind11;
using rclrc::py_util::ArrayD;
using rclrc::py_util::copyVector;

namespace {

class Robot {
 public:
  explicit Robot(rclrc::Model m) : model_(std::move(m)), data_(model_), rd_(model_) {}

  const rclrc::Model& model() const { return model_; }
  int dof() const { return model_.dof(); }

  rclrc::VectorX rnea(const ArrayD& q, const ArrayD& qd, const ArrayD& zeta, const ArrayD& zetad) {
    setQ(q);
    setQd(qd);
    copyVector(zeta, "zeta", dof(), zeta_);
    copyVector(zetad, "zetad", dof(), zetad_);
    return rclrc::rnea(model_, data_, q_, qd_, zeta_, zetad_);
  }
  rclrc::VectorX inverseDynamics(const ArrayD& q, const ArrayD& qd, const ArrayD& qdd) {
    setQ(q);
    setQd(qd);
    copyVector(qdd, "qdd", dof(), zetad_);
    return rclrc::inverseDynamics(model_, data_, q_, qd_, zetad_);
  }
  rclrc::MatrixX massMatrix(const ArrayD& q) {
    setQ(q);
    return rclrc::crba(model_, data_, q_);
  }
  rclrc::MatrixX coriolisMatrix(const ArrayD& q, const ArrayD& qd) {
    setQ(q);
    setQd(qd);
    return rclrc::coriolisMatrix(model_, data_, q_, qd_);
  }
  rclrc::VectorX gravityTorque(const ArrayD& q) {
    setQ(q);
    return rclrc::gravityTorque(model_, data_, q_);
  }
  rclrc::VectorX frictionTorque(const ArrayD& qd) {
    setQd(qd);
    return rclrc::frictionTorque(model_, data_, qd_);
  }
  rclrc::VectorX forwardDynamics(const ArrayD& q, const ArrayD& qd, const ArrayD& tau) {
    setQ(q);
    setQd(qd);
    copyVector(tau, "tau", dof(), zeta_);
    return rclrc::forwardDynamics(model_, data_, q_, qd_, zeta_);
  }
  Eigen::Matrix4d forwardKinematics(const ArrayD& q) {
    setQ(q);
    rclrc::forwardKinematics(model_, data_, q_);
    return rclrc::flangePose(data_);
  }
  Eigen::Matrix4d framePose(const ArrayD& q, int i) {
    setQ(q);
    rclrc::py_util::checkIndex(i, "i", 0, dof());
    if (i == 0) return Eigen::Matrix4d::Identity();
    rclrc::forwardKinematics(model_, data_, q_);
    return rclrc::framePose(data_, i);
  }
  rclrc::MatrixX jacobian(const ArrayD& q) {
    setQ(q);
    qd_.setZero(dof());  // J does not depend on q̇; only J̇ q̇ does
    rclrc::flangeJacobian(model_, data_, q_, qd_);
    return data_.J;
  }

  // Regressors (n × 10n, docs/notation.md): results copied out of rd_.
  rclrc::MatrixX regressor(const ArrayD& q, const ArrayD& qd, const ArrayD& zeta, const ArrayD& zetad) {
    setQ(q);
    setQd(qd);
    copyVector(zeta, "zeta", dof(), zeta_);
    copyVector(zetad, "zetad", dof(), zetad_);
    return rclrc::regressor(model_, rd_, q_, qd_, zeta_, zetad_);
  }
  rclrc::MatrixX momentumRegressor(const ArrayD& q, const ArrayD& qd) {
    setQ(q);
    setQd(qd);
    rclrc::momentumRegressors(model_, rd_, q_, qd_);
    return rd_.Y1;
  }
  rclrc::MatrixX coriolisTransposeRegressor(const ArrayD& q, const ArrayD& qd) {
    setQ(q);
    setQd(qd);
    rclrc::momentumRegressors(model_, rd_, q_, qd_);
    return rd_.Y2;
  }
  rclrc::MatrixX gravityRegressor(const ArrayD& q) {
    setQ(q);
    return rclrc::gravityRegressor(model_, rd_, q_);
  }
  rclrc::MatrixX frictionRegressor(const ArrayD& qd) {
    setQd(qd);
    return rclrc::frictionRegressor(model_, rd_, qd_);
  }
  rclrc::BaseParameters baseParameters(const std::string& method) const {
    rclrc::BaseParameterMethod m;
    if (method == "rpna")
      m = rclrc::BaseParameterMethod::Rpna;
    else if (method == "qr")
      m = rclrc::BaseParameterMethod::Qr;
    else
      throw py::value_error("method: expected 'rpna' or 'qr', got '" + method + "'");
    return rclrc::computeBaseParameters(model_, m);
  }

 private:
  void setQ(const ArrayD& q) { copyVector(q, "q", dof(), q_); }
  void setQd(const ArrayD& qd) { copyVector(qd, "qd", dof(), qd_); }

  rclrc::Model model_;
  rclrc::Data data_;  // sized from model_, so declared after it
  rclrc::RegressorData rd_;
  rclrc::VectorX q_, qd_, zeta_, zetad_;
};

py::object limitsDict(const rclrc::JointLimits& lim) {
  py::dict d;
  const std::pair<const char*, const rclrc::VectorX*> items[] = {{"q_min", &lim.q_min},
                                                                 {"q_max", &lim.q_max},
                                                                 {"qd_max", &lim.qd_max},
                                                                 {"qdd_max", &lim.qdd_max},
                                                                 {"tau_max", &lim.tau_max}};
  for (const auto& [key, v] : items)
    if (v->size() > 0) d[key] = py::cast(*v);
  if (d.empty()) return py::none();
  return d;
}

}  // namespace

PYBIND11_MODULE(rclrc, m) {
  m.doc() =
      "rclrc: rigid-body dynamics (spatial recursive Newton-Euler) of serial manipulators.\n\n"
      "Conventions (docs/notation.md): frame 0 is the base; parameters per link W_i = [m, m c_x, m c_y, m "
      "c_z,\n"
      "J_xx, J_yy, J_zz, J_xy, J_xz, J_yz] about the frame-i origin; friction [f_v; f_c; f_o]; Jacobians\n"
      "[angular; linear] in frame 0. Array arguments accept any sequence of numbers; wrong sizes or "
      "non-finite\n"
      "entries raise ValueError naming the argument.";
  m.attr("__version__") = RCLRC_VERSION;

  static py::exception<rclrc::LoadError> load_error(m, "LoadError", PyExc_RuntimeError);
  // The message quotes the file, which need not be UTF-8: decode with backslash escapes (pybind11's default
  // translation gave an empty message).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const rclrc::LoadError& e) {
      const std::string what = e.what();
      PyObject* msg = PyUnicode_DecodeUTF8(what.data(), static_cast<Py_ssize_t>(what.size()), "backslashreplace");
      PyErr_SetObject(load_error.ptr(), msg);
      Py_XDECREF(msg);
    }
  });
  m.attr("LoadError").attr("__doc__") =
      "Raised when a model file cannot be loaded; the message names the file, the field and the reason.";

  py::class_<rclrc::BaseParameters>(
      m, "BaseParameters",
      "Base (identifiable) link parameters: W_base = P_p W, Phi_base = Phi P_m (docs/notation.md).")
      .def_readonly("m", &rclrc::BaseParameters::m, "Number of base parameters.")
      .def_readonly("selected", &rclrc::BaseParameters::selected,
                    "The m standard-parameter columns kept, ascending (P_m = I[:, selected]).")
      .def_readonly("P_m", &rclrc::BaseParameters::P_m, "Column selection (10n x m).")
      .def_readonly("P_p", &rclrc::BaseParameters::P_p, "Projection (m x 10n): P_p P_m = I, P_p Z = 0.")
      .def_readonly("Z", &rclrc::BaseParameters::Z, "Nullspace basis (10n x (10n - m)): Phi Z = 0.")
      .def_readonly("names", &rclrc::BaseParameters::names,
                    "The m base parameters as combinations of standard ones, e.g. 'J1zz + J2yy'.")
      .def_property_readonly(
          "method",
          [](const rclrc::BaseParameters& bp) {
            return bp.method == rclrc::BaseParameterMethod::Rpna ? "rpna" : "qr";
          },
          "'rpna' or 'qr'.")
      .def(
          "project",
          [](const rclrc::BaseParameters& bp, const ArrayD& W) {
            return bp.project(rclrc::py_util::toVector(W, "W", bp.P_p.cols()));
          },
          py::arg("W"), "W_base = P_p W for link parameters W (10n).")
      .def("__repr__", [](const rclrc::BaseParameters& bp) {
        return "<rclrc.BaseParameters m=" + std::to_string(bp.m) + ">";
      });

  py::class_<Robot>(m, "Robot",
                    "A serial manipulator: one model (fixed after loading) and its preallocated workspace.\n"
                    "Methods are not thread-safe on one Robot (they share the workspace).")
      .def_static(
          "panda", [] { return Robot(rclrc::Model::panda()); },
          "The built-in Franka Emika Panda (same content as models/panda.yaml).")
      .def_static(
          "from_yaml", [](const std::string& path) { return Robot(rclrc::loadDhYaml(path)); },
          py::arg("path"),
          "Load a modified-DH (Craig) YAML model file. Raises rclrc.LoadError naming the file and field.")
      .def_static(
          "from_urdf",
          [](const std::string& path, const std::string& root, const std::string& tip) {
            return Robot(rclrc::loadUrdf(path, root, tip));
          },
          py::arg("path"), py::arg("root") = "", py::arg("tip") = "",
          "Load the chain from link `root` down to link `tip` of a URDF file (fixed joints merged).\n"
          "Empty root/tip: the tree's root and its only leaf. Raises rclrc.LoadError naming the file, element\n"
          "and reason.")
      .def_static(
          "from_name", [](const std::string& name) { return Robot(rclrc::loadRobot(name)); }, py::arg("name"),
          "A built-in robot (panda, ur5e, iiwa14, gen3) or a file: FILE.urdf (FILE.yaml beside it is its\n"
          "sidecar), a sidecar YAML (with a `urdf` key) or a modified-DH YAML.")
      .def_property_readonly(
          "armature", [](const Robot& r) { return rclrc::VectorX(r.model().armature); },
          "Reflected rotor inertia per joint (n), zeros when none: a diagonal term of M.")
      .def_property_readonly("dof", &Robot::dof, "Number of joints n.")
      .def_property_readonly(
          "name", [](const Robot& r) { return r.model().name; }, "Model name.")
      .def_property_readonly(
          "home", [](const Robot& r) { return rclrc::VectorX(r.model().home); },
          "Nominal posture (n), zeros when the model file gives none.")
      .def_property_readonly(
          "limits", [](const Robot& r) { return limitsDict(r.model().limits); },
          "Joint limits as a dict with the keys among q_min, q_max, qd_max, qdd_max, tau_max that the model\n"
          "gives (each an array of n), or None when it gives no limits.")
      .def(
          "parameters", [](const Robot& r) { return r.model().linkParameters(); },
          "Link parameters [W_1; ...; W_n] (10n), W_i = [m, m c_x, m c_y, m c_z, J_xx, J_yy, J_zz, J_xy, "
          "J_xz,\n"
          "J_yz] in frame i about its origin.")
      .def(
          "inertial_parameters", [](const Robot& r) { return r.model().inertialParameters(); },
          "The link regressors' parameters: [W_1; ...; W_n] then, when the model has armature, I_a (n).")
      .def(
          "friction_parameters", [](const Robot& r) { return r.model().frictionParameters(); },
          "Friction parameters [f_v; f_c; f_o] (3n): all viscous, then all Coulomb, then all offsets.")
      .def("rnea", &Robot::rnea, py::arg("q"), py::arg("qd"), py::arg("zeta"), py::arg("zetad"),
           "Generalized RNEA: M(q) zetad + C(q, qd) zeta + G(q) (n), without friction.\n"
           "With zeta = qd, zetad = qdd it is the rigid-body inverse dynamics.")
      .def("inverse_dynamics", &Robot::inverseDynamics, py::arg("q"), py::arg("qd"), py::arg("qdd"),
           "Joint torques M(q) qdd + C(q, qd) qd + G(q) + F(qd) (n), friction included.")
      .def("mass_matrix", &Robot::massMatrix, py::arg("q"),
           "Joint-space inertia matrix M(q) (n x n), by CRBA.")
      .def("coriolis_matrix", &Robot::coriolisMatrix, py::arg("q"), py::arg("qd"),
           "Christoffel-consistent Coriolis matrix C(q, qd) (n x n), with dM/dt = C + C^T.")
      .def("gravity_torque", &Robot::gravityTorque, py::arg("q"), "Gravity torque G(q) (n).")
      .def("friction_torque", &Robot::frictionTorque, py::arg("qd"),
           "Friction torque F(qd) = f_v qd + f_c s(qd) + f_o (n).")
      .def("forward_dynamics", &Robot::forwardDynamics, py::arg("q"), py::arg("qd"), py::arg("tau"),
           "Joint accelerations M(q)^-1 (tau - C(q, qd) qd - G(q) - F(qd)) (n).")
      .def("forward_kinematics", &Robot::forwardKinematics, py::arg("q"),
           "Flange pose in frame 0 as a 4x4 homogeneous matrix.")
      .def("frame_pose", &Robot::framePose, py::arg("q"), py::arg("i"),
           "Pose of frame i (0..n; 0 is the base, identity) in frame 0 as a 4x4 homogeneous matrix.")
      .def("jacobian", &Robot::jacobian, py::arg("q"),
           "Flange geometric Jacobian (6 x n) in frame 0, angular rows first; the linear rows give the\n"
           "velocity of the flange origin.")
      .def("regressor", &Robot::regressor, py::arg("q"), py::arg("qd"), py::arg("zeta"), py::arg("zetad"),
           "Slotine-Li regressor Phi(q, qd, zeta, zetad) (n x 10n): Phi W = M(q) zetad + C(q, qd) zeta + "
           "G(q).")
      .def("momentum_regressor", &Robot::momentumRegressor, py::arg("q"), py::arg("qd"),
           "Momentum regressor Phi1(q, qd) (n x 10n): Phi1 W = M(q) qd.")
      .def("coriolis_transpose_regressor", &Robot::coriolisTransposeRegressor, py::arg("q"), py::arg("qd"),
           "Phi2(q, qd) (n x 10n): Phi2 W = C(q, qd)^T qd.")
      .def("gravity_regressor", &Robot::gravityRegressor, py::arg("q"),
           "Gravity regressor Phi_G(q) (n x 10n): Phi_G W = G(q).")
      .def("friction_regressor", &Robot::frictionRegressor, py::arg("qd"),
           "Friction regressor [diag(qd), diag(s(qd)), I] (n x 3n): times [f_v; f_c; f_o] = F(qd).")
      .def("base_parameters", &Robot::baseParameters, py::arg("method") = "rpna",
           "Base parameters of the model by 'rpna' (recursive parameter nullspace algorithm, default) or "
           "'qr'\n"
           "(Gautier's column-pivoted QR over random samples). Raises ValueError for an unknown method.")
      .def(
          "to_mjcf", [](const Robot& r) { return rclrc::toMjcf(r.model()); },
          "MJCF (MuJoCo XML) text of the model: bodies, joints and inertias; friction is not exported.")
      .def("__repr__", [](const Robot& r) {
        return "<rclrc.Robot '" + r.model().name + "' with " + std::to_string(r.dof()) + " joints>";
      });
  bindController(m, [](py::handle h) -> const rclrc::Model& { return h.cast<const Robot&>().model(); });
  bindIdentification(m, [](py::handle h) -> const rclrc::Model& { return h.cast<const Robot&>().model(); });
}
