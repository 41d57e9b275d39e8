#include <pybind11/stl.h>

#include <random>

#include "arrays.h"
#include "simpnet/ik.h"

namespace simpnet::bindings {
namespace {

/// Runs inverse_kinematics from the Python arguments (the GIL released while it solves).
std::vector<Config> solve(const Robot& robot, const py::object& position, const py::object& quat_xyzw,
                          const CollisionChecker* checker, const py::object& seed,
                          const py::object& initial, IkOptions options) {
  PoseTarget target;
  target.position = to_vec3(position, "position");
  if (!quat_xyzw.is_none()) target.orientation = to_quat_xyzw(quat_xyzw, "quat_xyzw");
  options.seed = seed.is_none() ? std::random_device{}() : to_uint32(seed, "seed");
  std::optional<Config> start;
  if (!initial.is_none()) start = to_config(initial, robot.dof(), "initial");
  py::gil_scoped_release release;
  return inverse_kinematics(robot, target, checker, options, start ? &*start : nullptr);
}

IkOptions options_from(int attempts, double position_tolerance, double orientation_tolerance,
                       int max_solutions, double min_distance) {
  IkOptions o;
  o.attempts = attempts;
  o.position_tolerance = position_tolerance;
  o.orientation_tolerance = orientation_tolerance;
  o.max_solutions = max_solutions;
  o.min_distance = min_distance;
  return o;
}

}  // namespace

void bind_ik(py::module_& m) {
  m.def(
      "ik",
      [](const Robot& robot, const py::object& position, const py::object& quat_xyzw,
         const CollisionChecker* checker, const py::object& seed, const py::object& initial,
         int attempts, double position_tolerance, double orientation_tolerance) -> py::object {
        const auto found = solve(robot, position, quat_xyzw, checker, seed, initial,
                                 options_from(attempts, position_tolerance, orientation_tolerance, 1, 0.0));
        if (found.empty()) return py::none();
        return to_numpy(found.front());
      },
      py::arg("robot"), py::arg("position"), py::arg("quat_xyzw") = py::none(),
      py::arg("checker") = nullptr, py::arg("seed") = py::none(), py::kw_only(),
      py::arg("initial") = py::none(), py::arg("attempts") = IkOptions{}.attempts,
      py::arg("position_tolerance") = IkOptions{}.position_tolerance,
      py::arg("orientation_tolerance") = IkOptions{}.orientation_tolerance,
      R"doc(A (dof,) joint solution that puts the robot's tip link at `position` (m, base frame)
with orientation `quat_xyzw` (None: position only), or None when `attempts` solver runs find
none. A solution lies inside the robot's planning bounds (revolute joints wrapped by whole turns),
reaches the target within position_tolerance (m) and orientation_tolerance (rad), checked with
the core's own forward kinematics, and with a `checker` (built for this robot) is collision-free.
KDL's Levenberg-Marquardt solver (ChainIkSolverPos_LMA), the first run from `initial` when given,
the others from random configurations drawn with `seed` (None: a fresh random seed).
ValueError for bad shapes, NaN, a zero quaternion, a checker of another robot.)doc");
  m.def(
      "ik_solutions",
      [](const Robot& robot, const py::object& position, const py::object& quat_xyzw,
         const CollisionChecker* checker, const py::object& seed, const py::object& initial,
         int max_solutions, double min_distance, int attempts, double position_tolerance,
         double orientation_tolerance) {
        const auto found = solve(robot, position, quat_xyzw, checker, seed, initial,
                                 options_from(attempts, position_tolerance, orientation_tolerance,
                                              max_solutions, min_distance));
        RowMatrix out(static_cast<Eigen::Index>(found.size()), robot.dof());
        for (std::size_t i = 0; i < found.size(); ++i)
          out.row(static_cast<Eigen::Index>(i)) = found[i].transpose();
        return to_numpy(out);
      },
      py::arg("robot"), py::arg("position"), py::arg("quat_xyzw") = py::none(),
      py::arg("checker") = nullptr, py::arg("seed") = py::none(), py::kw_only(),
      py::arg("initial") = py::none(), py::arg("max_solutions") = 8,
      py::arg("min_distance") = IkOptions{}.min_distance, py::arg("attempts") = IkOptions{}.attempts,
      py::arg("position_tolerance") = IkOptions{}.position_tolerance,
      py::arg("orientation_tolerance") = IkOptions{}.orientation_tolerance,
      R"doc((n, dof) distinct IK solutions (n <= max_solutions, possibly 0), in the order found:
the same solver and checks as simpnet.ik, runs continuing until max_solutions solutions at least
min_distance (rad, joint-space L2) apart are found or `attempts` runs are spent.)doc");
}

}  // namespace simpnet::bindings
