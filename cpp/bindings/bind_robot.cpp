#include <pybind11/stl.h>

#include <cstdint>

#include "arrays.h"
#include "simpnet/robot.h"
#include "simpnet/sphere_model.h"

namespace simpnet::bindings {
namespace {

/// A shape as a dict: type, `pose_key` (4x4 in its parent frame), size (box), radius
/// [, length] (sphere, cylinder) or the mesh's file, scale, vertices (V, 3), triangles (T, 3)
/// and their counts.
py::dict shape_dict(const Shape& s, const char* pose_key) {
  py::dict d;
  d["type"] = type_name(s.type);
  RowMatrix pose = s.pose().matrix();
  d[pose_key] = to_numpy(pose);
  switch (s.type) {
    case Shape::Type::Box:
      d["size"] = std::vector<double>{s.size.x(), s.size.y(), s.size.z()};
      break;
    case Shape::Type::Cylinder:
      d["radius"] = s.radius;
      d["length"] = s.length;
      break;
    case Shape::Type::Sphere:
      d["radius"] = s.radius;
      break;
    case Shape::Type::Mesh: {
      const TriangleMesh& mesh = *s.mesh;
      d["file"] = mesh.file;
      d["scale"] = std::vector<double>{mesh.scale.x(), mesh.scale.y(), mesh.scale.z()};
      d["n_vertices"] = mesh.vertices.size();
      d["n_triangles"] = mesh.triangles.size();
      py::array_t<double> vertices({static_cast<py::ssize_t>(mesh.vertices.size()), py::ssize_t{3}});
      auto v = vertices.mutable_unchecked<2>();
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) v(i, k) = mesh.vertices[i][k];
      py::array_t<std::int64_t> triangles({static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t{3}});
      auto t = triangles.mutable_unchecked<2>();
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) t(i, k) = mesh.triangles[i][k];
      d["vertices"] = vertices;
      d["triangles"] = triangles;
      break;
    }
  }
  return d;
}

/// The srdf argument: None (""), a path (str or os.PathLike) or SRDF text (a str starting
/// with '<'); the core tells text from a path.
std::string to_srdf(const py::object& srdf) {
  if (srdf.is_none()) return "";
  if (!py::isinstance<py::str>(srdf) && !py::hasattr(srdf, "__fspath__"))
    throw std::invalid_argument("srdf: expected None, a path or SRDF text, got " + type_name(srdf));
  const std::string s = py::str(py::module_::import("os").attr("fspath")(srdf));
  if (s.empty()) throw std::invalid_argument("srdf: expected a path or SRDF text, got ''");
  return s;
}

}  // namespace

void bind_robot(py::module_& m) {
  py::class_<Robot>(m, "Robot", R"doc(
A robot loaded from a URDF tree: the chain of moving joints from base_link to tip_link, every
link on a fixed joint riding on its nearest moving ancestor (a gripper on fixed joints moves and
is checked with the wrist), planning bounds and the collision primitives (box, cylinder, sphere)
(or meshes) of every link. Immutable except for its planning bounds; safe to share between threads.)doc")
      .def_static(
          "from_urdf",
          [](const py::object& path, const py::object& base_link, const py::object& tip_link,
             const py::object& srdf, int self_collision_samples, unsigned int self_collision_seed,
             const py::object& package_dirs) {
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            const std::string base = to_name(base_link, "base_link");
            const std::string tip = to_name(tip_link, "tip_link");
            const std::string srdf_arg = to_srdf(srdf);
            const PackageDirs packages = to_package_dirs(package_dirs);
            py::gil_scoped_release release;
            return Robot::from_urdf(p, base, tip, {self_collision_samples, self_collision_seed},
                                    srdf_arg, packages);
          },
          py::arg("path"), py::arg("base_link") = py::none(), py::arg("tip_link") = py::none(),
          py::arg("srdf") = py::none(), py::arg("self_collision_samples") = 10000,
          py::arg("self_collision_seed") = 42, py::arg("package_dirs") = py::none(),
          R"doc(Load the robot below base_link (default: the root link) of a URDF file: the chain
of revolute, continuous and prismatic joints from base_link to tip_link, links on fixed joints
riding on their nearest moving ancestor. The default tip_link ends the one chain the moving
joints form (below the last one, down any unbranched fixed joints). Self-collision skips
exactly the pairs a MoveIt SRDF disables when `srdf` is given (a path, or SRDF text starting
with '<': disable_collisions, disable_default_collisions, less enable_collisions; links merged
onto a moving link count as it; a link the URDF lacks is a ValueError naming it). Mesh collision geometry (STL, OBJ, DAE, with its
<mesh scale>) is read from a filename relative to the URDF's folder, an absolute one, or
package://NAME/PATH from package_dirs, a mapping {NAME: folder} (PATH may not lead outside the
folder); the checkers test the exact triangles. Without one it
skips adjacent links and the link pairs that touch in all or none of `self_collision_samples`
seeded random configurations, and caches them on disk by a hash of the URDF text and these
options ($SIMPNET_CACHE_DIR, else $XDG_CACHE_HOME/simpnet, else ~/.cache/simpnet; written
atomically; a file that does not check out is recomputed and rewritten). Shapes moving with one
link are never checked against each other.
Raises FileNotFoundError for a missing file; ValueError for a malformed URDF, an unknown link, a
link graph that is not a tree (loops, two parents, dangling joints, duplicate names), a floating
or planar joint, a moving joint off the chain, an ambiguous default tip (pass tip_link), a bad
package_dirs, or a mesh (naming its link and file) whose package is not in package_dirs, whose file
is missing, unreadable or malformed, or that has no triangles or non-finite vertices.)doc")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const py::object& base_link, const py::object& tip_link,
             const py::object& srdf, int self_collision_samples, unsigned int self_collision_seed,
             const py::object& package_dirs, const py::object& base_dir) {
            const std::string base = to_name(base_link, "base_link");
            const std::string tip = to_name(tip_link, "tip_link");
            const std::string srdf_arg = to_srdf(srdf);
            const PackageDirs packages = to_package_dirs(package_dirs);
            std::string dir;
            if (!base_dir.is_none()) {
              if (!py::isinstance<py::str>(base_dir) && !py::hasattr(base_dir, "__fspath__"))
                throw std::invalid_argument("base_dir: expected None or a folder path, got " +
                                            type_name(base_dir));
              dir = py::str(py::module_::import("os").attr("fspath")(base_dir));
              if (dir.empty()) throw std::invalid_argument("base_dir: expected a folder path, got ''");
            }
            py::gil_scoped_release release;
            return Robot::from_urdf_string(xml, base, tip,
                                           {self_collision_samples, self_collision_seed},
                                           "<string>", srdf_arg, packages, dir);
          },
          py::arg("xml"), py::arg("base_link") = py::none(), py::arg("tip_link") = py::none(),
          py::arg("srdf") = py::none(), py::arg("self_collision_samples") = 10000,
          py::arg("self_collision_seed") = 42, py::arg("package_dirs") = py::none(),
          py::arg("base_dir") = py::none(),
          "Same as from_urdf, from URDF text. Text reads no mesh file unless told where: file "
          "paths (relative ones read from base_dir) need base_dir, package:// paths package_dirs; "
          "without them a <mesh> is a ValueError naming it.")
      .def_static("ur5e", &Robot::ur5e, py::call_guard<py::gil_scoped_release>(),
                  "The shipped UR5e (simpnet/robots/ur5e.urdf), built from UR's DH parameters.")
      .def_property_readonly("name", &Robot::name, "The URDF's robot name.")
      .def_property_readonly("dof", &Robot::dof, "Number of movable joints.")
      .def_property_readonly("joint_names", &Robot::joint_names, "Movable joints, base first.")
      .def_property_readonly("base_link", &Robot::base_link)
      .def_property_readonly("tip_link", &Robot::tip_link)
      .def_property_readonly("urdf_path", &Robot::urdf_path,
                             "Path of the URDF it was loaded from ('' for a string).")
      .def_property_readonly("link_names",
                             [](const Robot& r) {
                               std::vector<std::string> names;
                               for (const auto& l : r.links()) names.push_back(l.name);
                               return names;
                             },
                             "The base and one link per moving joint, base first (links on fixed "
                             "joints ride on these).")
      .def_property_readonly(
          "collision_spheres",
          [](const Robot& r) {
            const auto model = collision_spheres(r);
            py::list out;
            for (std::size_t l = 0; l < model->size(); ++l) {
              const auto& link = (*model)[l];
              RowMatrix centers(static_cast<Eigen::Index>(link.spheres.size()), 3);
              Config radii(static_cast<Eigen::Index>(link.spheres.size()));
              for (std::size_t s = 0; s < link.spheres.size(); ++s) {
                centers.row(static_cast<Eigen::Index>(s)) = link.spheres[s].center.transpose();
                radii[static_cast<Eigen::Index>(s)] = link.spheres[s].radius;
              }
              py::dict d;
              d["link"] = r.links()[l].name;
              d["centers"] = to_numpy(centers);
              d["radii"] = to_numpy(radii);
              d["bound_center"] = to_numpy(Config(link.bound.center));
              d["bound_radius"] = link.bound.radius;
              d["mesh_overshoot"] = link.mesh_overshoot;
              out.append(d);
            }
            return out;
          },
          "The spheres backend's robot model, one dict per link (link_names order): 'link', "
          "'centers' (n, 3) in the link frame, 'radii' (n,), and the link's bounding sphere "
          "'bound_center', 'bound_radius', and 'mesh_overshoot' (how far the spheres of the link's "
          "meshes may reach beyond their triangles, 0 without a mesh). Sphere primitives as they "
          "are; boxes and cylinders get a conservative cover (the union contains the primitive, "
          "about 1 cm overshoot on the sides); meshes one sphere per voxel cell their triangles "
          "touch (about 1 cm overshoot, coarser cells beyond 1024 spheres per mesh: then "
          "mesh_overshoot is larger). Built once per distinct link geometry.")
      .def_property_readonly("self_collision_skip", &Robot::self_collision_skip,
                             "Link index pairs (into link_names) the self-collision check skips.")
      .def_property_readonly("self_collision_source", &Robot::self_collision_source,
                             "Where self_collision_skip came from: 'srdf', 'computed' (sampled "
                             "at this load) or 'cache' (read from the disk cache).")
      .def_property_readonly("lower", [](const Robot& r) { return to_numpy(r.lower()); },
                             "(dof,) lower planning bounds.")
      .def_property_readonly("upper", [](const Robot& r) { return to_numpy(r.upper()); },
                             "(dof,) upper planning bounds.")
      .def_property_readonly("max_velocity", [](const Robot& r) { return to_numpy(r.max_velocity()); },
                             "(dof,) the URDF's joint velocity limits (rad/s or m/s), NaN where "
                             "it gives none.")
      .def(
          "set_bounds",
          [](Robot& r, const py::object& lower, const py::object& upper) {
            r.set_bounds(to_config(lower, r.dof(), "lower"), to_config(upper, r.dof(), "upper"));
          },
          py::arg("lower"), py::arg("upper"),
          "Replace the planning bounds ((dof,) each, lower < upper, within +-1000 rad or m).")
      .def(
          "in_bounds",
          [](const Robot& r, const py::object& q) { return r.in_bounds(to_config(q, r.dof(), "q")); },
          py::arg("q"), "True when q lies inside the planning bounds.")
      .def(
          "joint_positions",
          [](const Robot& r, const py::object& q) {
            return to_numpy(r.joint_positions(to_config(q, r.dof(), "q")));
          },
          py::arg("q"), "(dof, 3) world positions of the movable joints' origins, base first.")
      .def(
          "joint_positions_batch",
          [](const Robot& r, const py::object& q) {
            const RowMatrix qs = to_matrix(q, r.dof(), "q");
            RowMatrix flat;
            {
              py::gil_scoped_release release;
              flat = r.joint_positions_batch(qs);
            }
            py::array_t<double> out({static_cast<py::ssize_t>(qs.rows()),
                                     static_cast<py::ssize_t>(r.dof()), py::ssize_t{3}});
            std::copy(flat.data(), flat.data() + flat.size(), out.mutable_data());
            return out;
          },
          py::arg("q"), "(N, dof, 3) joint-origin positions for (N, dof) configurations.")
      .def(
          "ee_position",
          [](const Robot& r, const py::object& q) {
            return to_numpy(Config(r.ee_position(to_config(q, r.dof(), "q"))));
          },
          py::arg("q"), "(3,) world position of the tip link's origin.")
      .def(
          "ee_pose",
          [](const Robot& r, const py::object& q) {
            const Eigen::Isometry3d pose = r.ee_pose(to_config(q, r.dof(), "q"));
            const Eigen::Quaterniond quat(pose.linear());
            return py::make_tuple(to_numpy(Config(pose.translation())),
                                  to_numpy(Config(Eigen::Vector4d(quat.x(), quat.y(), quat.z(), quat.w()))));
          },
          py::arg("q"),
          "(position (3,), quat_xyzw (4,)): the tip link's world frame, as simpnet.ik and "
          "simpnet.Pose take it.")
      .def(
          "link_frames",
          [](const Robot& r, const py::object& q) {
            const Config cq = to_config(q, r.dof(), "q");
            std::vector<Eigen::Isometry3d> frames(r.links().size());
            r.link_frames(cq.data(), frames.data());
            py::array_t<double> out({static_cast<py::ssize_t>(frames.size()), py::ssize_t{4}, py::ssize_t{4}});
            auto view = out.mutable_unchecked<3>();
            for (std::size_t l = 0; l < frames.size(); ++l)
              for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j) view(l, i, j) = frames[l].matrix()(i, j);
            return out;
          },
          py::arg("q"), "(n_links, 4, 4) world transforms of the links in link_names order.")
      .def_property_readonly(
          "link_shapes",
          [](const Robot& r) {
            py::list out;
            for (const auto& link : r.links()) {
              py::list shapes;
              for (const auto& shape : link.shapes) shapes.append(shape_dict(shape, "origin"));
              out.append(shapes);
            }
            return out;
          },
          "Per link (link_names order), its collision shapes: dicts with type, origin (4x4 in "
          "the link frame), size (box), radius [, length] (sphere; cylinder, along local z) or, "
          "for type 'mesh', file, scale, vertices (V, 3, scale applied, in the shape frame), "
          "triangles (T, 3) and n_vertices, n_triangles. A link's list includes the shapes of "
          "the links riding on it through fixed joints.")
      .def_property_readonly(
          "collision_shapes",
          [](const Robot& r) {
            py::list out;
            for (const auto& c : r.collision_shapes()) {
              py::dict d = shape_dict(c.shape, "pose");
              d["link"] = c.source_link;
              d["frame"] = r.links()[c.link].name;
              d["frame_index"] = c.link;
              out.append(d);
            }
            return out;
          },
          "Every collision shape the checker tests, as dicts: link (the URDF link it belongs to), "
          "frame and frame_index (the moving link it is posed in and moves with, a link_names "
          "entry), type, pose (4x4 in that frame), and the fields of link_shapes: size (box), radius "
          "[, length] (sphere, cylinder), or file, scale, vertices, triangles, n_vertices, "
          "n_triangles (mesh).")
      .def("__repr__", [](const Robot& r) {
        return "<simpnet.Robot '" + r.name() + "' dof=" + std::to_string(r.dof()) + " " +
               r.base_link() + " -> " + r.tip_link() + ">";
      });
}

}  // namespace simpnet::bindings
