#pragma once
// Classical sampling-based planners from OMPL 1.5 (RRTConnect, RRT*, InformedRRT*, BIT*) over
// the same CollisionChecker and the same motion-check resolution as every other planner.
#include <optional>
#include <string>
#include <vector>

#include "simpnet/collision_checker.h"
#include "simpnet/plan_result.h"
#include "simpnet/types.h"

namespace simpnet {

/// Settings of one classical plan call. Planning happens in the robot's joint bounds
/// (RealVectorStateSpace with Robot::lower()/upper()); the optimising planners minimise the
/// joint-space L2 path length.
struct ClassicalPlannerOptions {
  /// "rrt-connect" (the paper's Bi-RRT), "rrt-star", "informed-rrt-star" or "bit-star".
  std::string planner = "rrt-connect";
  /// Wall-clock budget of the whole call in seconds (> 0), simplification included.
  /// rrt-connect stops at its first solution; the asymptotically optimal planners (rrt-star,
  /// informed-rrt-star, bit-star) keep improving until the budget is spent.
  double time_limit = 5.0;
  /// Seeds every sampler the call creates (uniform and informed) and the planner's and the
  /// simplifier's own generators, per call: other plans, in this thread or others, do not
  /// disturb it. With a seed, rrt-connect is reproducible (the same problem gives the same
  /// path, bit for bit); the optimising planners stop on the wall clock, so their path depends
  /// on how far they got, unless max_iterations ends them first (then they are reproducible
  /// too). Unset: OMPL's process-wide seeding.
  std::optional<unsigned> seed;
  /// Motion-check step in radians (joint-space L2 between tested states), as
  /// CollisionChecker::check_motion. Every edge the planner and the simplifier accept is
  /// checked this way; OMPL's longest-valid-segment discretisation is not used.
  double resolution = 0.05;
  /// Shorten the solution with OMPL's PathSimplifier::simplify (shortcuts, B-spline smoothing,
  /// vertex reduction, repeated while they help; every edit checked by the same motion
  /// validator) in the time left of the budget. At least one pass runs even when the budget is
  /// spent (the optimising planners use all of it), so a simplified call may overrun time_limit
  /// by that one bounded pass (typically a few tens of ms on the UR5e).
  bool simplify = true;
  /// Longest edge added to a tree in radians (joint-space L2); 0 = OMPL's default (20 % of
  /// the space's extent). rrt-connect, rrt-star and informed-rrt-star; must be 0 for bit-star.
  double range = 0.0;
  /// Stop after this many planner iterations (0 = no limit; the time limit always applies).
  /// An iteration is one sampled state for rrt-connect, one loop of the planner otherwise.
  /// Ending on this limit without a solution gives status Failed, not Timeout.
  unsigned max_iterations = 0;
  /// Stop once this many iterations ran and an exact solution exists (0 = off). With
  /// max_iterations as the cap, this is an iteration budget that stretches for hard queries:
  /// the oracle's setting (reproducible with a seed, unlike a wall-clock budget).
  unsigned min_iterations = 0;
  /// OMPL console output for this call: "none", "error", "warn", "info", "debug" or "" (the
  /// environment variable SIMPNET_OMPL_LOG if set, else "warn"). OMPL's level is process-wide:
  /// concurrent calls asking for different levels race for it.
  std::string log_level;
};

/// The planner names plan_classical accepts, in the order listed above.
const std::vector<std::string>& classical_planner_names();

/// Throws std::invalid_argument naming the field unless every option is in range: a known
/// planner, time_limit > 0, resolution >= kMinResolution, range finite >= 0 (0 for planners
/// without one), a known log level. plan_classical calls it; bindings need not check again.
void validate(const ClassicalPlannerOptions& options);

/// Plans from `start` to `goal` with an OMPL planner. Misuse throws std::invalid_argument:
/// wrong shapes or non-finite values, a goal outside the bounds, time_limit or resolution not
/// > 0, an unknown planner (the message lists the valid names), an option the planner does not
/// use, an unknown log level. Outcomes are statuses: InvalidStart / InvalidGoal for an end in
/// collision or out of bounds; Solved when OMPL found an exact solution (approximate solutions
/// do not count); Timeout when the time limit ended the search without one; Failed otherwise
/// (e.g. max_iterations reached). A solved path starts at `start`, ends at `goal` exactly and
/// passes CollisionChecker::check_path at `resolution`.
///
/// Stats, besides PlanCall's collision_checks and motion_checks: "samples" (states drawn from
/// the uniform samplers this call created; informed samplers' ellipsoid draws are not
/// included), "iterations", the planner's own progress counters where OMPL has them (e.g.
/// "motions" for rrt-star, "vertices", "batches" for bit-star), "simplified" (0/1) and
/// "simplify_time" (s). Thread-safe: concurrent calls share nothing but the checker.
PlanResult plan_classical(const CollisionChecker& checker, const Config& start, const Config& goal,
                          const ClassicalPlannerOptions& options = {});

/// OMPL's PathSimplifier on any path: what plan_classical runs on its solutions (shortcuts,
/// B-spline smoothing, vertex reduction, repeated while they help), every edit checked by
/// `checker` at `resolution`, for at most `time_limit` seconds (one pass at least). Returns the
/// simplified path when it passes CollisionChecker::check_path at `resolution` and its
/// path_cost is not larger, else `path` unchanged; the ends stay exactly where they were.
/// A path that is not valid to begin with comes back unchanged or valid. `seed` makes it
/// reproducible (unset: OMPL's process-wide seeding). `stats`, when given, receives
/// "simplified" (1 when the simplified path is returned, else 0) and "simplify_time" (s), as in
/// plan_classical's stats. Throws std::invalid_argument (naming the argument) for fewer than 2
/// rows, a column count other than the robot's dof, non-finite values, time_limit not > 0 or
/// resolution below kMinResolution. Thread-safe like plan_classical.
Path simplify_path(const CollisionChecker& checker, const Path& path, double resolution = 0.05,
                   double time_limit = 1.0, std::optional<unsigned> seed = std::nullopt,
                   std::map<std::string, double>* stats = nullptr);

/// The most rounds shortcut_path (and NeuralPlannerOptions::shortcut_rounds) accepts.
inline constexpr int kMaxShortcutRounds = 64;

/// OMPL's shortcutting on the sphere cover: up to `rounds` rounds of PathSimplifier::shortcutPath
/// (each as many tries as the path has states, joining random points anywhere on the path; a
/// round that shortens nothing ends them), then one reduceVertices and collapseCloseVertices:
/// simplify_path's routine without its B-spline smoothing, whose many new states cost most of its
/// time. Every edit must pass CollisionChecker::check_motion_conservative at `resolution` and, where
/// finer, at `verify_resolution` (0: off): clear of the sphere cover itself, so no shortcut grazes
/// an obstacle and the path keeps the cover's margin, which also makes its later checks cheap. The
/// other segments of the result lie on the input's but interpolate other states: each is
/// re-checked with check_motion at both resolutions. Returns the shortened path when every
/// waypoint is valid, every segment passes so and its path_cost is smaller, else `path`
/// unchanged; the ends stay exactly where they were. `seed` as in simplify_path. `stats`, when
/// given, receives "shortcut" (1 when the shortened path is returned) and "shortcut_time" (s).
/// `input_checked`: the caller vouches that `path` passes check_path at both resolutions (the
/// neural planner's verified path), so the input's own segments that survive are not re-checked
/// (most of the routine's cost otherwise); false checks them like the rest.
/// Throws std::invalid_argument naming the argument for a bad path (as simplify_path), `rounds`
/// outside [1, kMaxShortcutRounds] or a bad resolution. Thread-safe like plan_classical.
Path shortcut_path(const CollisionChecker& checker, const Path& path, double resolution, int rounds,
                   double verify_resolution = 0, std::optional<unsigned> seed = std::nullopt,
                   std::map<std::string, double>* stats = nullptr, bool input_checked = false);

}  // namespace simpnet
