#pragma once
// rclrc.load_log, rclrc.Log and rclrc.identify (python/identification_bindings.cpp).
#include <pybind11/pybind11.h>

#include "rclrc/model/model.hpp"

void bindIdentification(pybind11::module_& m, const rclrc::Model& (*model_of)(pybind11::handle));
