#include <pybind11/stl.h>

#include "arrays.h"
#include "simpnet/scene.h"

namespace simpnet::bindings {

namespace {
std::string name_or_empty(const py::object& name) { return to_name(name, "name"); }
}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Scene>(m, "Scene", R"doc(
The obstacles of a workspace in the world frame: boxes (full extents), cylinders (axis = local z),
spheres and triangle meshes. A value: copying it copies the obstacles.)doc")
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
      .def(
          "add_mesh",
          [](Scene& s, const py::object& vertices, const py::object& triangles, const py::object& center,
             const py::object& quat, const py::object& name) {
            return s.add_mesh(to_matrix(vertices, -1, "vertices"), to_index_matrix(triangles, 3, "triangles"),
                              center.is_none() ? Eigen::Vector3d::Zero() : to_vec3(center, "center"),
                              to_quat_xyzw(quat, "quat_xyzw"), name_or_empty(name));
          },
          py::arg("vertices"), py::arg("triangles"), py::arg("center") = py::none(),
          py::arg("quat_xyzw") = py::none(), py::arg("name") = py::none(),
          "Add a triangle mesh: vertices (n, 3) metres in the mesh frame, triangles (m, 3) integer "
          "indices into them; the mesh frame at center (None = origin) and quat_xyzw (None = "
          "identity). Both backends collide with the triangles, not their bounding box (a shape "
          "wholly inside a closed mesh touches none and is free, as in FCL and MoveIt). Bad input "
          "(shapes, non-finite or > 1e6 m values, an index outside [0, n), no triangle of non-zero "
          "area) is a ValueError naming the argument. Returns its index.")
      .def(
          "add_mesh_file",
          [](Scene& s, const py::object& filename, const py::object& center, const py::object& quat,
             const py::object& scale, const py::object& name, const py::object& package_dirs) {
            if (!py::isinstance<py::str>(filename) && !py::hasattr(filename, "__fspath__"))
              throw std::invalid_argument("filename: expected a path, got " + type_name(filename));
            return s.add_mesh_file(py::str(py::module_::import("os").attr("fspath")(filename)),
                                   center.is_none() ? Eigen::Vector3d::Zero() : to_vec3(center, "center"),
                                   to_quat_xyzw(quat, "quat_xyzw"),
                                   scale.is_none() ? Eigen::Vector3d::Ones() : to_vec3(scale, "scale"),
                                   name_or_empty(name), to_package_dirs(package_dirs));
          },
          py::arg("filename"), py::arg("center") = py::none(), py::arg("quat_xyzw") = py::none(),
          py::arg("scale") = py::none(), py::arg("name") = py::none(), py::arg("package_dirs") = py::none(),
          "Add the triangles of a mesh file (STL, OBJ, DAE, read as robot meshes are) as a mesh "
          "obstacle, vertices multiplied by scale (None = 1). filename: a path (relative to the "
          "working directory), file:///ABS, or package://NAME/PATH resolved through package_dirs "
          "{name: folder}. The scene keeps the triangles, not the file (obstacles and to_dict "
          "hold them inline). A missing or unreadable file is a ValueError naming it. Returns its "
          "index.")
      .def("clear", &Scene::clear, "Remove every obstacle.")
      .def_property_readonly("boxes", [](const Scene& s) { return to_numpy(s.boxes()); },
                             "(n_boxes, 6) rows [cx, cy, cz, L, W, H] of the box obstacles (only "
                             "boxes: cylinders, spheres and meshes are not in it).")
      .def_property_readonly(
          "obstacles",
          [](const Scene& s) {
            py::list out;
            for (const auto& o : s.obstacles()) {
              py::dict d;
              d["type"] = type_name(o.type);
              d["name"] = o.name;
              d["center"] = std::vector<double>{o.center.x(), o.center.y(), o.center.z()};
              if (o.type == Obstacle::Type::Box) {
                d["size"] = std::vector<double>{o.size.x(), o.size.y(), o.size.z()};
              } else if (o.type == Obstacle::Type::Mesh) {
                // Plain lists: the dict is the scene's JSON form (to_dict).
                py::list vertices, triangles;
                for (const auto& v : o.mesh->vertices) vertices.append(std::vector<double>{v.x(), v.y(), v.z()});
                for (const auto& t : o.mesh->triangles) triangles.append(std::vector<int>{t[0], t[1], t[2]});
                d["vertices"] = vertices;
                d["triangles"] = triangles;
              } else {
                d["radius"] = o.radius;
              }
              if (o.type == Obstacle::Type::Cylinder) d["length"] = o.length;
              if (o.type != Obstacle::Type::Sphere)
                d["quat_xyzw"] = std::vector<double>{o.orientation.x(), o.orientation.y(),
                                                     o.orientation.z(), o.orientation.w()};
              out.append(d);
            }
            return out;
          },
          "The obstacles as a list of dicts (type, name, center, size | radius [, length] | "
          "vertices, triangles (mesh: lists [[x, y, z], ...], [[i, j, k], ...]), quat_xyzw).")
      .def("__len__", &Scene::size)
      .def("__copy__", [](const Scene& s) { return Scene(s); })
      .def("__deepcopy__", [](const Scene& s, const py::dict&) { return Scene(s); }, py::arg("memo"));
}

}  // namespace simpnet::bindings
