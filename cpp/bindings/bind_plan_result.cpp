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
      .def(py::init([](const std::string& status, const py::object& path, double planning_time,
                       double cost, const std::string& message, const py::object& stats,
                       const py::object& max_velocity) {
             PlanResult r;
             bool known = false;
             for (PlanStatus s : {PlanStatus::Solved, PlanStatus::Timeout, PlanStatus::InvalidStart,
                                  PlanStatus::InvalidGoal, PlanStatus::Failed})
               if (status == to_string(s)) r.status = s, known = true;
             if (!known)
               throw std::invalid_argument("status: expected 'solved', 'timeout', 'invalid_start', "
                                           "'invalid_goal' or 'failed', got '" + status + "'");
             if (!path.is_none()) r.path = to_matrix(path, -1, "path");
             if (r.success() && r.path.rows() < 2)
               throw std::invalid_argument("path: a solved result needs at least 2 waypoints");
             r.planning_time = planning_time;
             r.cost = cost;
             r.message = message;
             if (!stats.is_none()) r.stats = stats.cast<std::map<std::string, double>>();
             if (!max_velocity.is_none()) {
               const auto v = as_array(max_velocity, "max_velocity");
               r.max_velocity = Eigen::Map<const Config>(v.data(), v.size());
             }
             return r;
           }),
           py::kw_only(), py::arg("status"), py::arg("path") = py::none(),
           py::arg("planning_time") = 0.0, py::arg("cost") = 0.0, py::arg("message") = "",
           py::arg("stats") = py::none(), py::arg("max_velocity") = py::none(),
           "A result built from its parts (for planners composed in Python, e.g. pose goals).")
      .def_property_readonly("success", &PlanResult::success)
      .def_property_readonly("status", [](const PlanResult& r) { return std::string(to_string(r.status)); })
      .def_property_readonly("path", [](const PlanResult& r) { return to_numpy(r.path); })
      .def_readonly("planning_time", &PlanResult::planning_time)
      .def_readonly("cost", &PlanResult::cost)
      .def_readonly("message", &PlanResult::message,
                    "Why the planner gave this status when it says more than the status (e.g. what "
                    "the sampler did wrong); '' otherwise.")
      .def_property_readonly("max_velocity", [](const PlanResult& r) { return to_numpy(r.max_velocity); },
                             "(dof,) the planned robot's URDF velocity limits (NaN where it gives "
                             "none): trajectory()'s default.")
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
