#pragma once
// Argument checks at the Python boundary (the C++ algorithms only assert). Every failure raises ValueError
// naming the argument: "q: expected 7 entries, got 6", "qd: non-finite entry at 3".
// Shared by all binding files (dynamics now; regressors and controllers later).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>

#include "rclrc/spatial/spatial.hpp"

namespace rclrc::py_util {

namespace py = pybind11;

/// Any array-like of numbers (lists, tuples, arrays of any dtype) converted to C-ordered doubles.
using ArrayD = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Copies a 1-D array of exactly n finite entries into out (resized to n if needed).
inline void copyVector(const ArrayD& a, const char* name, Eigen::Index n, VectorX& out) {
  if (a.ndim() != 1)
    throw py::value_error(std::string(name) + ": expected a 1-D array of " + std::to_string(n) +
                          " entries, got " + std::to_string(a.ndim()) + " dimensions");
  if (a.shape(0) != n)
    throw py::value_error(std::string(name) + ": expected " + std::to_string(n) + " entries, got " +
                          std::to_string(a.shape(0)));
  const double* p = a.data();
  for (Eigen::Index k = 0; k < n; ++k)
    if (!std::isfinite(p[k]))
      throw py::value_error(std::string(name) + ": non-finite entry at " + std::to_string(k));
  out.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) out[k] = p[k];
}

/// Value-returning form of copyVector.
inline VectorX toVector(const ArrayD& a, const char* name, Eigen::Index n) {
  VectorX out(n);
  copyVector(a, name, n, out);
  return out;
}

/// Copies a 2-D array of exactly rows x cols finite entries into out (row-major input, any Eigen layout out).
inline void copyMatrix(const ArrayD& a, const char* name, Eigen::Index rows, Eigen::Index cols,
                       MatrixX& out) {
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  if (a.ndim() != 2)
    throw py::value_error(std::string(name) + ": expected a " + shape + " array, got " +
                          std::to_string(a.ndim()) + " dimensions");
  if (a.shape(0) != rows || a.shape(1) != cols)
    throw py::value_error(std::string(name) + ": expected " + shape + ", got " + std::to_string(a.shape(0)) +
                          "x" + std::to_string(a.shape(1)));
  const double* p = a.data();
  out.resize(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) {
      const double x = p[r * cols + c];
      if (!std::isfinite(x))
        throw py::value_error(std::string(name) + ": non-finite entry at (" + std::to_string(r) + ", " +
                              std::to_string(c) + ")");
      out(r, c) = x;
    }
}

/// Checks lo <= i <= hi for an integer argument.
inline int checkIndex(int i, const char* name, int lo, int hi) {
  if (i < lo || i > hi)
    throw py::value_error(std::string(name) + ": expected " + std::to_string(lo) + ".." + std::to_string(hi) +
                          ", got " + std::to_string(i));
  return i;
}

/// Checks a scalar is finite (and, if positive_only, > 0).
inline double checkScalar(double x, const char* name, bool positive_only = false) {
  if (!std::isfinite(x)) throw py::value_error(std::string(name) + ": non-finite value");
  if (positive_only && !(x > 0.0))
    throw py::value_error(std::string(name) + ": expected a positive value, got " + std::to_string(x));
  return x;
}

}  // namespace rclrc::py_util
