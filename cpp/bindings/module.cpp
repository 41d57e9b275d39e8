#include <pybind11/pybind11.h>

#include "simpnet/resources.h"
#include "simpnet/types.h"

namespace py = pybind11;

namespace simpnet::bindings {
void bind_robot(py::module_& m);
void bind_scene(py::module_& m);
void bind_checker(py::module_& m);
void bind_motion(py::module_& m);
void bind_plan_result(py::module_& m);
void bind_ompl(py::module_& m);
void bind_neural(py::module_& m);
void bind_native(py::module_& m);
void bind_ik(py::module_& m);
}  // namespace simpnet::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "libsimpnet_core: kinematics, collision checking and planning (private module; "
            "use the `simpnet` package)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const simpnet::FileNotFoundError& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    }
  });
  simpnet::bindings::bind_robot(m);
  simpnet::bindings::bind_scene(m);
  simpnet::bindings::bind_checker(m);
  simpnet::bindings::bind_motion(m);
  simpnet::bindings::bind_plan_result(m);
  simpnet::bindings::bind_ompl(m);
  simpnet::bindings::bind_neural(m);
  simpnet::bindings::bind_native(m);
  simpnet::bindings::bind_ik(m);
  m.def("data_dirs", &simpnet::data_dirs, "Directories searched for shipped data (robots/*.urdf).");
  m.attr("__version__") = simpnet::version();
}
