#pragma once
// numpy <-> Eigen at the binding seam, with errors that name the argument (ValueError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "simpnet/interrupt.h"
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
/// An integer (int or numpy integer; not bool, float or str) in [lo, hi]: ValueError naming
/// `name` otherwise.
long long to_integer(const py::handle& obj, const char* name, long long lo, long long hi);
inline int to_int(const py::handle& obj, const char* name) {
  return static_cast<int>(to_integer(obj, name, -2147483647LL - 1, 2147483647LL));
}
/// An integer in [0, 2**32) (seeds, iteration counts).
inline unsigned to_uint32(const py::handle& obj, const char* name) {
  return static_cast<unsigned>(to_integer(obj, name, 0, 4294967295LL));
}
/// True or False (Python or numpy bool); ValueError naming `name` otherwise.
bool to_bool(const py::handle& obj, const char* name);
/// A sequence of numbers (a list, tuple or 1-D array; not a str): ValueError naming `name`.
std::vector<double> to_double_list(const py::handle& obj, const char* name);
/// "(2, 3)", "(4,)": an array's shape as Python writes it, for messages.
std::string shape_of(const py::array& a);
/// The Python type name of `obj`, for messages.
std::string type_name(const py::handle& obj);
/// A str, or None (""): ValueError naming `name` otherwise.
std::string to_name(const py::handle& obj, const char* name);
/// An (N, cols) array of integers (int or numpy integer dtype; floats refused, never rounded)
/// as int64: ValueError naming `name` otherwise. Range checks stay with the C++ function.
Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> to_index_matrix(
    const py::handle& obj, int cols, const char* name);
/// The package_dirs argument: None or a mapping {package name: folder (str or os.PathLike)}.
std::map<std::string, std::string> to_package_dirs(const py::object& package_dirs);
/// An (x, y, z, w) quaternion or None (identity).
Eigen::Quaterniond to_quat_xyzw(const py::handle& obj, const char* name);

/// The bindings' InterruptScope check: takes the GIL and runs Python's signal handlers
/// (PyErr_CheckSignals); true when one raised (Ctrl-C: KeyboardInterrupt, left as the pending
/// Python error). Off the main thread Python runs no handlers: always false there.
bool python_signal_pending();
/// Raises the pending Python error (the one a signal handler set), else KeyboardInterrupt:
/// what a call that ended with PlanInterrupted or a fired InterruptScope raises. GIL held.
[[noreturn]] void raise_interrupt();

/// Runs `work` with the GIL released under an InterruptScope asking python_signal_pending: a
/// Ctrl-C ends it within kInterruptPollSeconds and `raise_error()` (which must throw; default
/// raise_interrupt: KeyboardInterrupt) runs here with the GIL held, whether the work stopped
/// with PlanInterrupted or returned early, as a stopped motion check does.
template <class Work, class Raise = void (*)()>
auto interruptible(Work&& work, Raise raise_error = &raise_interrupt) -> decltype(work()) {
  const InterruptScope scope(python_signal_pending);
  try {
    auto result = [&] {
      py::gil_scoped_release release;
      return work();
    }();
    if (!scope.fired()) return result;
  } catch (const PlanInterrupted&) {
  }
  raise_error();  // the GIL is back: release's scope has ended
  throw py::error_already_set();  // not reached: raise_error throws
}

py::array_t<double> to_numpy(const Config& v);
py::array_t<double> to_numpy(const RowMatrix& m);

}  // namespace simpnet::bindings
