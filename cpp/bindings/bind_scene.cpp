#include <pybind11/stl.h>

#include "arrays.h"
#include "simpnet/scene.h"

namespace simpnet::bindings {

namespace {
std::string name_or_empty(const py::object& name) { return to_name(name, "name"); }
}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Scene>(m, "Scene", R"doc(
The obstacles of a workspace in the world frame: boxes (full extents), cylinders (axis = local z)
and spheres. A value: copying it copies the obstacles.)doc")
      .def(py::init<>())
      .def(
          "add_box",
          [](Scene& s, const py::object& center, const py::object& size, const py::object& quat,
             const py::object& name) {
            return s.add_box(to_vec3(center, "center"), to_vec3(size, "size"),
                             to_quat_xyzw(quat, "quat_xyzw"), name_or_empty(name));
          },
          py::arg("center"), py::arg("size"), py::arg("quat_xyzw") = py::none(),
          py::arg("name") = py::none(),
          "Add a box; size = full extents (L, W, H) > 0; quat_xyzw None = axis-aligned. Returns its index.")
      .def(
          "add_cylinder",
          [](Scene& s, const py::object& center, const py::object& radius, const py::object& length,
             const py::object& quat, const py::object& name) {
            return s.add_cylinder(to_vec3(center, "center"), to_double(radius, "radius"),
                                  to_double(length, "length"),
                                  to_quat_xyzw(quat, "quat_xyzw"), name_or_empty(name));
          },
          py::arg("center"), py::arg("radius"), py::arg("length"), py::arg("quat_xyzw") = py::none(),
          py::arg("name") = py::none(), "Add a cylinder whose axis is its local z. Returns its index.")
      .def(
          "add_sphere",
          [](Scene& s, const py::object& center, const py::object& radius, const py::object& name) {
            return s.add_sphere(to_vec3(center, "center"), to_double(radius, "radius"),
                                name_or_empty(name));
          },
          py::arg("center"), py::arg("radius"), py::arg("name") = py::none(),
          "Add a sphere. Returns its index.")
      .def("clear", &Scene::clear, "Remove every obstacle.")
      .def_property_readonly("boxes", [](const Scene& s) { return to_numpy(s.boxes()); },
                             "(n_boxes, 6) rows [cx, cy, cz, L, W, H] of the box obstacles.")
      .def_property_readonly(
          "obstacles",
          [](const Scene& s) {
            py::list out;
            for (const auto& o : s.obstacles()) {
              py::dict d;
              d["type"] = type_name(o.type);
              d["name"] = o.name;
              d["center"] = std::vector<double>{o.center.x(), o.center.y(), o.center.z()};
              if (o.type == Obstacle::Type::Box)
                d["size"] = std::vector<double>{o.size.x(), o.size.y(), o.size.z()};
              else
                d["radius"] = o.radius;
              if (o.type == Obstacle::Type::Cylinder) d["length"] = o.length;
              if (o.type != Obstacle::Type::Sphere)
                d["quat_xyzw"] = std::vector<double>{o.orientation.x(), o.orientation.y(),
                                                     o.orientation.z(), o.orientation.w()};
              out.append(d);
            }
            return out;
          },
          "The obstacles as a list of dicts (type, name, center, size | radius [, length], quat_xyzw).")
      .def("__len__", &Scene::size)
      .def("__copy__", [](const Scene& s) { return Scene(s); })
      .def("__deepcopy__", [](const Scene& s, const py::dict&) { return Scene(s); }, py::arg("memo"));
}

}  // namespace simpnet::bindings
