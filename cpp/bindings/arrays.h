#pragma once
// numpy <-> Eigen at the binding seam, with errors that name the argument (ValueError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "simpnet/types.h"

namespace simpnet::bindings {

namespace py = pybind11;

/// A float64 C-contiguous view of `obj`; ValueError naming `name` if it is not numeric.
py::array_t<double, py::array::c_style | py::array::forcecast> as_array(const py::handle& obj,
                                                                        const char* name);
/// A (dof,) configuration of finite values.
Config to_config(const py::handle& obj, int dof, const char* name);
/// A (rows, cols) matrix of finite values; rows >= min_rows; cols < 0 accepts any.
RowMatrix to_matrix(const py::handle& obj, int cols, const char* name, int min_rows = 0);
/// A 3-vector of finite values.
Eigen::Vector3d to_vec3(const py::handle& obj, const char* name);
/// A real number (int, float or numpy scalar; not bool, str or an array) as a double: ValueError
/// naming `name` otherwise. Range checks (finite, > 0) stay with the C++ function it feeds.
double to_double(const py::handle& obj, const char* name);
/// A str, or None (""): ValueError naming `name` otherwise.
std::string to_name(const py::handle& obj, const char* name);
/// An (x, y, z, w) quaternion or None (identity).
Eigen::Quaterniond to_quat_xyzw(const py::handle& obj, const char* name);

py::array_t<double> to_numpy(const Config& v);
py::array_t<double> to_numpy(const RowMatrix& m);

}  // namespace simpnet::bindings
