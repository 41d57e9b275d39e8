#include "simpnet/plan_result.h"

#include <string>

#include "simpnet/motion.h"

namespace simpnet {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::Solved: return "solved";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::InvalidGoal: return "invalid_goal";
    case PlanStatus::Failed: return "failed";
  }
  return "failed";
}

namespace {
double checked_time_limit(double time_limit) {
  check_positive(time_limit, "time_limit");
  return time_limit;
}
}  // namespace

PlanCall::PlanCall(const CollisionChecker& checker, const Config& start, const Config& goal,
                   double time_limit)
    : checker_(checker), start_(start), goal_(goal), deadline_(checked_time_limit(time_limit)),
      before_(checker.counters()) {
  const Robot& robot = checker.robot();
  robot.check_config(start, "start");
  robot.check_config(goal, "goal");
  if (!robot.in_bounds(goal))
    throw std::invalid_argument("goal: expected a configuration inside the robot's planning "
                                "bounds (lower <= goal <= upper)");
}

std::optional<PlanStatus> PlanCall::endpoint_status() const {
  if (!checker_.is_valid(start_)) return PlanStatus::InvalidStart;
  if (!checker_.is_valid(goal_)) return PlanStatus::InvalidGoal;
  return std::nullopt;
}

PlanResult PlanCall::finish(PlanStatus status, Path path, std::map<std::string, double> stats) const {
  PlanResult result;
  result.status = status;
  if (status == PlanStatus::Solved) {
    if (path.rows() < 2 || path.cols() != start_.size())
      throw std::logic_error("PlanCall::finish: a solved path needs >= 2 waypoints");
    path.row(0) = start_.transpose();
    path.row(path.rows() - 1) = goal_.transpose();
    result.cost = path_cost(path);
    result.path = std::move(path);
  } else {
    result.path = Path(0, start_.size());
  }
  const CheckCounters now = checker_.counters();
  result.stats = std::move(stats);
  result.stats["collision_checks"] = static_cast<double>(now.state_checks - before_.state_checks);
  result.stats["motion_checks"] = static_cast<double>(now.motion_checks - before_.motion_checks);
  result.max_velocity = checker_.robot().max_velocity();
  result.planning_time = deadline_.elapsed();
  return result;
}

}  // namespace simpnet
