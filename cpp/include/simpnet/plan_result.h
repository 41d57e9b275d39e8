#pragma once
// What every planner returns, and the pieces of a plan call every planner shares.
#include <chrono>
#include <map>
#include <optional>
#include <string>

#include "simpnet/collision_checker.h"
#include "simpnet/interrupt.h"
#include "simpnet/types.h"

namespace simpnet {

/// Outcomes are values; misuse (wrong shapes, NaN, bad options) throws std::invalid_argument.
enum class PlanStatus { Solved, Timeout, InvalidStart, InvalidGoal, Failed };

/// "solved", "timeout", "invalid_start", "invalid_goal", "failed".
const char* to_string(PlanStatus status);

struct PlanResult {
  PlanStatus status = PlanStatus::Failed;
  Path path;                   ///< (N, dof), start first, goal last; empty unless solved
  double planning_time = 0.0;  ///< wall seconds of the whole call, failures included
  double cost = 0.0;           ///< path_cost(path); 0 unless solved
  /// Planner statistics. Always present: "collision_checks" (states checked),
  /// "motion_checks". Planners add their own ("samples", "network_calls", "replans", ...).
  std::map<std::string, double> stats;
  /// Why the planner gave this status, when it has more to say than the status (e.g. what the
  /// sampler did wrong: then stats["sampler_error"] holds the SamplerError kind); else empty.
  std::string message;
  /// The planned robot's URDF joint velocity limits (NaN where it gives none): the default
  /// limits of a time parameterization of `path` (Python: PlanResult.trajectory()).
  Config max_velocity;

  bool success() const { return status == PlanStatus::Solved; }
};

/// A wall-clock budget started at construction.
class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  /// `seconds` is capped at kMaxSeconds (a larger budget would overflow the clock's ticks).
  explicit Deadline(double seconds)
      : start_(Clock::now()),
        end_(start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                          seconds < kMaxSeconds ? seconds : kMaxSeconds))) {}
  static constexpr double kMaxSeconds = 1e9;  ///< about 31 years
  bool expired() const { return Clock::now() >= end_; }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double remaining() const { return std::chrono::duration<double>(end_ - Clock::now()).count(); }

 private:
  Clock::time_point start_, end_;
};

/// Bookkeeping every plan call does the same way: argument checks, the start/goal validity
/// verdict, collision-check counts of this call, timing and the final result.
class PlanCall {
 public:
  /// Validates shapes/finiteness (start, goal), time_limit > 0 and that the goal is inside the
  /// robot's bounds (std::invalid_argument otherwise), and starts the clock.
  PlanCall(const CollisionChecker& checker, const Config& start, const Config& goal,
           double time_limit);

  /// InvalidStart / InvalidGoal when an end is in collision or out of bounds, else nothing.
  std::optional<PlanStatus> endpoint_status() const;
  const Deadline& deadline() const { return deadline_; }

  /// The result: cost, time and the collision-check statistics of this call filled in. A
  /// solved path must start at `start` and end at `goal` (the ends are pinned exactly).
  PlanResult finish(PlanStatus status, Path path = Path(),
                    std::map<std::string, double> stats = {}) const;

 private:
  const CollisionChecker& checker_;
  Config start_, goal_;
  Deadline deadline_;
  DeadlineScope deadline_scope_{&deadline_};  ///< this thread's motion checks stop at deadline_
  CheckCounters before_;
};

}  // namespace simpnet
