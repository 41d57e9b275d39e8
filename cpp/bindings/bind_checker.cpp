#include <pybind11/stl.h>

#include "arrays.h"
#include "simpnet/collision_checker.h"

namespace simpnet::bindings {

namespace {

/// A motion check's binding: q0, q1 and resolution converted and named in errors, the check run
/// without the GIL and interruptible.
auto motion_check(bool (CollisionChecker::*check)(const Config&, const Config&, double) const) {
  return [check](const CollisionChecker& c, const py::object& q0, const py::object& q1, const py::object& resolution) {
    const Config a = to_config(q0, c.robot().dof(), "q0");
    const Config b = to_config(q1, c.robot().dof(), "q1");
    const double r = to_double(resolution, "resolution");
    return interruptible([&] { return (c.*check)(a, b, r); });
  };
}

}  // namespace

void bind_checker(py::module_& m) {
  m.def("sphere_kernels", &sphere_kernels,
        "The copy of the spheres/cover backends' SIMD kernels this process runs: 'native' (built with "
        "-march=native), 'x86-64-v3' (a portable build, such as a wheel, on a CPU with AVX2, FMA and BMI2) or "
        "'baseline' (a portable build elsewhere, or SIMPNET_SPHERE_KERNELS=baseline set before the first check). "
        "Every copy gives the same verdicts.");
  py::class_<CollisionChecker>(m, "CollisionChecker", R"doc(
Collision checking of a robot against a scene and against itself. A state is valid when it lies
in the planning bounds and touches no obstacle and no non-skipped link. Motions are checked by
joint-space interpolation: no step longer than `resolution` (rad, joint-space L2), both ends
included. Backends: "spheres" (the default: the robot's collision spheres,
Robot.collision_spheres, in float32 SIMD kernels, motions screened 8 states at a time in rake
order; a contact of the cover counts only when the URDF primitives really touch, decided by
separation filters and FCL, so its verdicts are FCL's), "fcl" (FCL on the URDF primitives for
every state) and "cover" (the spheres alone decide, VAMP's model: faster still, never valid where
FCL finds a contact, and rejects some states FCL calls valid, those within about the cover's
overshoot of a contact). Safe to call from several threads; the GIL is released while it
checks.)doc")
      .def(py::init([](const Robot& robot, const Scene& scene, const py::object& backend) {
             if (!py::isinstance<py::str>(backend))
               throw py::value_error("backend: expected 'spheres', 'cover' or 'fcl', got " +
                                     std::string(py::str(py::repr(backend))));
             return std::make_unique<CollisionChecker>(robot, scene, backend.cast<std::string>());
           }),
           py::arg("robot"), py::arg("scene"), py::arg("backend") = "spheres",
           "Copies the robot and the scene: later changes to `scene` do not affect the checker. "
           "`backend`: 'spheres', 'cover' or 'fcl' (ValueError otherwise).")
      .def_property_readonly("backend", &CollisionChecker::backend, "'spheres', 'cover' or 'fcl'.")
      // Copies: a reference would let checker.robot.set_bounds() or checker.scene.add_box()
      // change a checker that other threads may be using without the GIL (and leave the scene
      // out of step with the collision objects built from it).
      .def_property_readonly("robot", [](const CollisionChecker& c) { return c.robot(); },
                             "A copy of the checker's robot (changing it does not change the checker).")
      .def_property_readonly("scene", [](const CollisionChecker& c) { return c.scene(); },
                             "A copy of the checker's scene (changing it does not change the checker).")
      .def(
          "is_valid",
          [](const CollisionChecker& c, const py::object& q) {
            const Config cq = to_config(q, c.robot().dof(), "q");
            py::gil_scoped_release release;
            return c.is_valid(cq);
          },
          py::arg("q"), "True when q is in bounds and free of obstacle and self collision.")
      .def(
          "is_valid_batch",
          [](const CollisionChecker& c, const py::object& q) {
            const RowMatrix qs = to_matrix(q, c.robot().dof(), "q");
            std::vector<bool> valid;
            {
              py::gil_scoped_release release;
              valid = c.is_valid_batch(qs);
            }
            py::array_t<bool> out(static_cast<py::ssize_t>(valid.size()));
            for (std::size_t i = 0; i < valid.size(); ++i) out.mutable_data()[i] = valid[i];
            return out;
          },
          py::arg("q"), "(N,) bool validity of (N, dof) configurations.")
      .def(
          "is_collision_free_with_scene",
          [](const CollisionChecker& c, const py::object& q) {
            const Config cq = to_config(q, c.robot().dof(), "q");
            py::gil_scoped_release release;
            return c.is_collision_free_with_scene(cq);
          },
          py::arg("q"), "True when no link touches an obstacle (bounds and self collision ignored).")
      .def(
          "is_self_collision_free",
          [](const CollisionChecker& c, const py::object& q) {
            const Config cq = to_config(q, c.robot().dof(), "q");
            py::gil_scoped_release release;
            return c.is_self_collision_free(cq);
          },
          py::arg("q"), "True when no non-skipped pair of links touches (bounds and obstacles ignored).")
      .def("check_motion", motion_check(&CollisionChecker::check_motion), py::arg("q0"), py::arg("q1"),
           py::arg("resolution") = 0.05,
           "True when every interpolated state of the straight segment q0 -> q1 is valid.")
      .def("check_motion_conservative", motion_check(&CollisionChecker::check_motion_conservative), py::arg("q0"),
           py::arg("q1"), py::arg("resolution") = 0.05,
           "check_motion with no exact confirmation: on 'spheres' every contact of the sphere cover counts "
           "(as on 'cover'), so it is True only where check_motion is True, and may be False where it is "
           "True. Cheaper near obstacles. On 'cover' and 'fcl' it is check_motion.")
      .def(
          "check_path",
          [](const CollisionChecker& c, const py::object& path, const py::object& resolution) {
            const RowMatrix p = to_matrix(path, c.robot().dof(), "path", 1);
            const double r = to_double(resolution, "resolution");
            return interruptible([&] { return c.check_path(p, r); });
          },
          py::arg("path"), py::arg("resolution") = 0.05,
          "True when every waypoint and every segment of (N, dof) `path` is valid.")
      .def(
          "first_invalid_segment",
          [](const CollisionChecker& c, const py::object& path, const py::object& resolution) {
            const RowMatrix p = to_matrix(path, c.robot().dof(), "path", 1);
            const double r = to_double(resolution, "resolution");
            return interruptible([&] { return c.first_invalid_segment(p, r); });
          },
          py::arg("path"), py::arg("resolution") = 0.05,
          "Index of the first invalid segment of `path` (-1 when the whole path is valid).")
      .def_property_readonly(
          "counters",
          [](const CollisionChecker& c) {
            const CheckCounters k = c.counters();
            py::dict d;
            d["state_checks"] = k.state_checks;
            d["motion_checks"] = k.motion_checks;
            d["certified_states"] = k.certified_states;
            return d;
          },
          "Checks done since construction or reset_counters(): {'state_checks', 'motion_checks', "
          "'certified_states'} (certified_states: of state_checks, the motion states a clearance "
          "certificate decided without a test of their own).")
      .def("reset_counters", &CollisionChecker::reset_counters);
}

}  // namespace simpnet::bindings
