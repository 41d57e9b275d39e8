#include "arrays.h"
#include "simpnet/motion.h"

namespace simpnet::bindings {

void bind_motion(py::module_& m) {
  m.def(
      "path_cost",
      [](const py::object& path) { return path_cost(to_matrix(path, -1, "path", 1)); },
      py::arg("path"),
      "Path cost (SPEC.md 5.6): sum over segments of the unwrapped joint-space L2 norm ||q[i+1] - q[i]||, "
      "the segments the checker interpolated; equal to path_length.");
  m.def(
      "path_length",
      [](const py::object& path) { return path_length(to_matrix(path, -1, "path", 1)); },
      py::arg("path"), "Sum of the straight joint-space segment lengths (no wrapping).");
  m.def(
      "interpolate_path",
      [](const py::object& path, const py::object& resolution) {
        return to_numpy(interpolate_path(to_matrix(path, -1, "path", 1), to_double(resolution, "resolution")));
      },
      py::arg("path"), py::arg("resolution") = 0.05,
      "The path with each segment split into equal steps no longer than `resolution`.");
  m.def("segment_steps", &segment_steps, py::arg("length"), py::arg("resolution"),
        "Steps a segment of `length` is checked in: max(1, ceil(length / resolution)).");
  m.def("wrap_angle", &wrap_angle, py::arg("delta"), "An angle difference wrapped into [-pi, pi) (costs and distances do not wrap).");
}

}  // namespace simpnet::bindings
