#include <pybind11/stl.h>

#include "arrays.h"
#include "options.h"
#include "simpnet/ompl_planner.h"

namespace simpnet::bindings {

void bind_ompl(py::module_& m) {
  OptionsClass<ClassicalPlannerOptions>(m, "ClassicalPlannerOptions", R"doc(
Settings of a classical (OMPL) plan call, as fields (defaults and ranges: the C++ struct; see
plan_classical for what each one means). ClassicalPlannerOptions(planner="rrt-star", seed=3).)doc")
      .field("planner", &ClassicalPlannerOptions::planner, "One of classical_planner_names().")
      .field("time_limit", &ClassicalPlannerOptions::time_limit, "Wall-clock seconds of the whole call (> 0).")
      .field("seed", &ClassicalPlannerOptions::seed, "None or an integer in [0, 2**32).")
      .field("resolution", &ClassicalPlannerOptions::resolution, "Motion-check step, rad (>= 1e-4).")
      .field("simplify", &ClassicalPlannerOptions::simplify, "Shorten the solution with OMPL's PathSimplifier.")
      .field("range", &ClassicalPlannerOptions::range, "Longest tree edge, rad (0 = OMPL's default).")
      .field("max_iterations", &ClassicalPlannerOptions::max_iterations, "Iteration cap (0 = none).")
      .field("min_iterations", &ClassicalPlannerOptions::min_iterations,
             "Stop once solved after this many iterations (0 = off).")
      .field("log_level", &ClassicalPlannerOptions::log_level, "OMPL output: none, error, warn, info, debug or ''.")
      .finish()
      .def("validate", [](const ClassicalPlannerOptions& o) { validate(o); },
           "Raises ValueError naming the first field out of range.");

  m.def("classical_planner_names", &classical_planner_names,
        "Names plan_classical accepts: rrt-connect, rrt-star, informed-rrt-star, bit-star.");

  m.def(
      "plan_classical",
      [](const CollisionChecker& checker, const py::object& start, const py::object& goal,
         const py::object& options, const py::kwargs& kwargs) {
        const int dof = checker.robot().dof();
        const Config s = to_config(start, dof, "start");
        const Config g = to_config(goal, dof, "goal");
        const ClassicalPlannerOptions o = planner_options<ClassicalPlannerOptions>(options, kwargs);
        return interruptible([&] { return plan_classical(checker, s, g, o); });
      },
      py::arg("checker"), py::arg("start"), py::arg("goal"), py::arg("options") = py::none(),
      R"doc(
plan_classical(checker, start, goal, options=None, **fields): options is a
ClassicalPlannerOptions, or its fields are given as keywords (not both).

Plan from `start` to `goal` (each (dof,)) with an OMPL 1.5 planner in the robot's joint bounds,
checking states with `checker` and edges with checker.check_motion at `resolution`. The GIL is
released while OMPL plans, so several threads can plan at once.

planner: "rrt-connect" (the paper's Bi-RRT; stops at its first solution), "rrt-star",
    "informed-rrt-star", "bit-star" (asymptotically optimal: they keep shortening the path,
    joint-space L2 length, until `time_limit` is spent).
time_limit: wall-clock seconds for the whole call (> 0), simplification included.
seed: seeds the call's samplers, planner and simplifier (None: OMPL's own seeding). The same
    seed gives the same path for "rrt-connect"; the optimising planners stop on the wall
    clock, so they repeat a path only when max_iterations ends them first.
resolution: motion-check step in radians (joint-space L2), as check_motion.
simplify: shorten the solution with OMPL's PathSimplifier in the remaining time (at least one
    round, even after the optimising planners spent the budget).
range: longest tree edge in radians (0 = OMPL's default); must be 0 for "bit-star".
max_iterations: stop after this many iterations (0 = no limit); ending on it without a solution
    gives status "failed".
min_iterations: stop once this many iterations ran and a solution exists (0 = off): with
    max_iterations as the cap, a reproducible budget that stretches for hard queries.
log_level: OMPL console output, "none", "error", "warn", "info", "debug" or "" (the environment
    variable SIMPNET_OMPL_LOG, else "warn").

Returns a PlanResult: "solved" (an exact solution; the path passes check_path at `resolution`,
its ends are exactly start and goal), "timeout" (none within the time limit; approximate
solutions do not count), "invalid_start"/"invalid_goal" (an end in collision or out of bounds)
or "failed". stats: collision_checks, motion_checks, samples, iterations, simplified (0/1),
simplify_time and the planner's own progress counters. ValueError for wrong shapes or NaN
(naming the argument), a goal outside the bounds, an unknown planner or a bad option.)doc");

  m.def(
      "simplify_path",
      [](const CollisionChecker& checker, const py::object& path, double resolution, double time_limit,
         std::optional<unsigned> seed) {
        const RowMatrix p = to_matrix(path, checker.robot().dof(), "path", 2);
        return to_numpy(interruptible([&] { return simplify_path(checker, p, resolution, time_limit, seed); }));
      },
      py::arg("checker"), py::arg("path"), py::arg("resolution") = 0.05, py::arg("time_limit") = 1.0,
      py::arg("seed") = py::none(),
      R"doc(
simplify_path(checker, path, resolution=0.05, time_limit=1.0, seed=None) -> (n, dof) array

Shorten `path` ((n >= 2, dof)) with OMPL's PathSimplifier, the routine plan_classical runs on
its solutions (shortcuts, B-spline smoothing, vertex reduction, repeated while they help), each
edit checked with `checker` at `resolution`, for at most `time_limit` seconds (one pass at
least; the GIL is released). Returns the simplified path when it passes check_path at
`resolution` and its cost (simpnet.path_cost) is not larger, else the input; the ends stay
exactly. `seed` makes it reproducible. ValueError naming the argument for a bad shape, NaN,
time_limit <= 0 or a resolution below 1e-4.)doc");

  m.def(
      "shortcut_path",
      [](const CollisionChecker& checker, const py::object& path, const py::object& resolution,
         const py::object& rounds, const py::object& verify_resolution, const py::object& seed) {
        const RowMatrix p = to_matrix(path, checker.robot().dof(), "path", 2);
        const double r = to_double(resolution, "resolution");
        const int k = to_int(rounds, "rounds");
        const double v = to_double(verify_resolution, "verify_resolution");
        std::optional<unsigned> s;
        if (!seed.is_none()) s = to_uint32(seed, "seed");
        return to_numpy(interruptible([&] { return shortcut_path(checker, p, r, k, v, s); }));
      },
      py::arg("checker"), py::arg("path"), py::arg("resolution") = 0.05, py::arg("rounds") = 5,
      py::arg("verify_resolution") = 0.0, py::arg("seed") = py::none(),
      R"doc(
shortcut_path(checker, path, resolution=0.05, rounds=5, verify_resolution=0.0, seed=None) -> (n, dof) array

OMPL's shortcutting on the robot's sphere cover: up to `rounds` rounds of
PathSimplifier.shortcutPath (random points anywhere on the path joined; a round that shortens
nothing ends them), then one reduceVertices and collapseCloseVertices: simplify_path without its
B-spline smoothing. Every edit passes checker.check_motion_conservative at `resolution` (and at
`verify_resolution` where finer; 0 = off), the rest of the result check_motion at both. Returns
the shortened path when all of it passes and it is shorter, else the input; the ends stay
exactly; the GIL is released. ValueError naming the argument for a bad shape, NaN, `rounds`
outside [1, 64] or a bad resolution. The neural planners' `shortcut_rounds` runs it.)doc");
}

}  // namespace simpnet::bindings
