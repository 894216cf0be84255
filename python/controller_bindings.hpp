#pragma once
// rclrc.Controller (python/controller_bindings.cpp). model_of returns the rclrc::Model held by a Python
// rclrc.Robot (the Robot class lives in rclrc_py.cpp); the controller copies it.
#include <pybind11/pybind11.h>

#include "rclrc/model/model.hpp"

void bindController(pybind11::module_& m, const rclrc::Model& (*model_of)(pybind11::handle));
