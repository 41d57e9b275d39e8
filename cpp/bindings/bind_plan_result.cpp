#include <pybind11/stl.h>

#include "arrays.h"
#include "simpnet/plan_result.h"

namespace simpnet::bindings {

void bind_plan_result(py::module_& m) {
  py::class_<PlanResult>(m, "PlanResult", R"doc(
The outcome of one plan call. `status` is "solved", "timeout", "invalid_start", "invalid_goal"
or "failed"; `path` is (N, dof), start first and goal last (empty unless solved);
`planning_time` is the wall time of the whole call; `cost` the joint-space path cost;
`stats` a dict of counters (collision_checks, motion_checks, and planner-specific ones).)doc")
      .def(py::init<>())
      .def_property_readonly("success", &PlanResult::success)
      .def_property_readonly("status", [](const PlanResult& r) { return std::string(to_string(r.status)); })
      .def_property_readonly("path", [](const PlanResult& r) { return to_numpy(r.path); })
      .def_readonly("planning_time", &PlanResult::planning_time)
      .def_readonly("cost", &PlanResult::cost)
      .def_readonly("message", &PlanResult::message,
                    "Why the planner gave this status when it says more than the status (e.g. what "
                    "the sampler did wrong); '' otherwise.")
      .def_property_readonly("stats", [](const PlanResult& r) {
        py::dict d;
        for (const auto& [k, v] : r.stats) {
          if (v == static_cast<double>(static_cast<long long>(v)))
            d[py::str(k)] = static_cast<long long>(v);
          else
            d[py::str(k)] = v;
        }
        return d;
      })
      .def("__repr__", [](const PlanResult& r) {
        return "<PlanResult " + std::string(to_string(r.status)) + " waypoints=" +
               std::to_string(r.path.rows()) + " time=" + std::to_string(r.planning_time) +
               "s cost=" + std::to_string(r.cost) + ">";
      });
}

}  // namespace simpnet::bindings
