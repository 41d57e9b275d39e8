#include "arrays.h"

namespace simpnet::bindings {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

namespace {

/// numpy.asarray(obj); ValueError "`name`: expected an array of `what`" for None or what numpy
/// cannot read.
py::array numpy_array(const py::handle& obj, const char* name, const char* what) {
  if (obj.is_none())
    throw py::value_error(std::string(name) + ": expected an array of " + what + ", got None");
  try {
    return py::module_::import("numpy").attr("asarray")(obj);
  } catch (py::error_already_set&) {
    throw py::value_error(std::string(name) + ": expected an array of " + what);
  }
}

}  // namespace

py::array_t<double, py::array::c_style | py::array::forcecast> as_array(const py::handle& obj,
                                                                        const char* name) {
  const py::array raw = numpy_array(obj, name, "numbers");
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::value_error(std::string(name) + ": expected an array of numbers, got dtype " +
                          std::string(py::str(raw.dtype())));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
}

Config to_config(const py::handle& obj, int dof, const char* name) {
  auto a = as_array(obj, name);
  if (a.ndim() != 1 || a.shape(0) != dof)
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(dof) +
                          ",), got " + shape_of(a));
  Config q = Eigen::Map<const Config>(a.data(), dof);
  if (!q.allFinite())
    throw py::value_error(std::string(name) + ": expected finite values (NaN or inf given)");
  return q;
}

RowMatrix to_matrix(const py::handle& obj, int cols, const char* name, int min_rows) {
  auto a = as_array(obj, name);
  const std::string want = "(N" + std::string(min_rows > 0 ? " >= " + std::to_string(min_rows) : "") +
                           ", " + (cols < 0 ? std::string("M") : std::to_string(cols)) + ")";
  if (a.ndim() != 2 || (cols >= 0 && a.shape(1) != cols) || a.shape(0) < min_rows)
    throw py::value_error(std::string(name) + ": expected shape " + want + ", got " + shape_of(a));
  RowMatrix m = Eigen::Map<const RowMatrix>(a.data(), a.shape(0), a.shape(1));
  if (!m.allFinite())
    throw py::value_error(std::string(name) + ": expected finite values (NaN or inf given)");
  return m;
}

Eigen::Vector3d to_vec3(const py::handle& obj, const char* name) { return to_config(obj, 3, name); }

double to_double(const py::handle& obj, const char* name) {
  const bool array = py::isinstance<py::array>(obj) && py::reinterpret_borrow<py::array>(obj).ndim() != 0;
  if (obj.is_none() || PyBool_Check(obj.ptr()) || PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()) ||
      array || !PyNumber_Check(obj.ptr()))
    throw py::value_error(std::string(name) + ": expected a number, got " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  const double value = PyFloat_AsDouble(obj.ptr());
  if (value == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();  // e.g. an int beyond float range
    throw py::value_error(std::string(name) + ": expected a number in float range");
  }
  return value;
}

std::string type_name(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__"));
}

long long to_integer(const py::handle& obj, const char* name, long long lo, long long hi) {
  const auto range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const bool array = py::isinstance<py::array>(obj) && py::reinterpret_borrow<py::array>(obj).ndim() != 0;
  if (obj.is_none() || PyBool_Check(obj.ptr()) || array || !PyIndex_Check(obj.ptr()) ||
      py::isinstance(obj, py::module_::import("numpy").attr("bool_")))
    throw py::value_error(std::string(name) + ": expected an integer in " + range + ", got " + type_name(obj));
  py::int_ value = py::reinterpret_steal<py::int_>(PyNumber_Index(obj.ptr()));
  if (!value) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  if (overflow != 0 || v < lo || v > hi)
    throw py::value_error(std::string(name) + ": expected an integer in " + range + ", got " +
                          std::string(py::str(value)));
  return v;
}

bool to_bool(const py::handle& obj, const char* name) {
  if (PyBool_Check(obj.ptr())) return obj.ptr() == Py_True;
  if (py::isinstance(obj, py::module_::import("numpy").attr("bool_"))) return obj.cast<bool>();
  throw py::value_error(std::string(name) + ": expected True or False, got " + type_name(obj));
}

std::vector<double> to_double_list(const py::handle& obj, const char* name) {
  if (PyUnicode_Check(obj.ptr()) || PyBytes_Check(obj.ptr()) || !PySequence_Check(obj.ptr()))
    throw py::value_error(std::string(name) + ": expected a sequence of numbers, got " + type_name(obj));
  std::vector<double> out;
  for (const auto& item : py::reinterpret_borrow<py::sequence>(obj)) out.push_back(to_double(item, name));
  return out;
}

std::string to_name(const py::handle& obj, const char* name) {
  if (obj.is_none()) return std::string();
  if (!PyUnicode_Check(obj.ptr()))
    throw py::value_error(std::string(name) + ": expected a string or None, got " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  return obj.cast<std::string>();
}

Eigen::Quaterniond to_quat_xyzw(const py::handle& obj, const char* name) {
  if (obj.is_none()) return Eigen::Quaterniond::Identity();
  const Config q = to_config(obj, 4, name);
  return Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
}

bool python_signal_pending() {
  py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

void raise_interrupt() {
  if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
  throw py::error_already_set();
}

py::array_t<double> to_numpy(const Config& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

py::array_t<double> to_numpy(const RowMatrix& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  std::copy(m.data(), m.data() + m.size(), out.mutable_data());
  return out;
}

std::map<std::string, std::string> to_package_dirs(const py::object& package_dirs) {
  std::map<std::string, std::string> out;
  if (package_dirs.is_none()) return out;
  if (!py::isinstance<py::dict>(package_dirs) &&
      !py::isinstance(package_dirs, py::module_::import("collections.abc").attr("Mapping")))
    throw std::invalid_argument("package_dirs: expected a mapping {package name: folder}, got " +
                                type_name(package_dirs));
  const py::object fspath = py::module_::import("os").attr("fspath");
  for (const auto& item : package_dirs.attr("items")()) {
    const auto pair = item.cast<py::tuple>();
    if (!py::isinstance<py::str>(pair[0]))
      throw std::invalid_argument("package_dirs: expected str package names, got " +
                                  type_name(pair[0]));
    if (!py::isinstance<py::str>(pair[1]) && !py::hasattr(pair[1], "__fspath__"))
      throw std::invalid_argument("package_dirs: package '" + pair[0].cast<std::string>() +
                                  "': expected a folder path, got " + type_name(pair[1]));
    out[pair[0].cast<std::string>()] = py::str(fspath(pair[1])).cast<std::string>();
  }
  return out;
}

Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> to_index_matrix(
    const py::handle& obj, int cols, const char* name) {
  const py::array raw = numpy_array(obj, name, "integers");
  if (raw.ndim() != 2 || raw.shape(1) != cols)
    throw py::value_error(std::string(name) + ": expected shape (M, " + std::to_string(cols) + "), got " +
                          shape_of(raw));
  const char kind = raw.dtype().kind();
  if (raw.size() > 0 && kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + ": expected integers, got dtype " + std::string(py::str(raw.dtype())));
  if (kind == 'u' && raw.size() > 0 &&
      raw.attr("max")().cast<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
    throw py::value_error(std::string(name) + ": an index is beyond int64 range");
  const auto a = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(raw);
  using Indices = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const Indices>(a.data(), a.shape(0), a.shape(1));
}

}  // namespace simpnet::bindings
