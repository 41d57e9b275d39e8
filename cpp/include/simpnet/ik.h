#pragma once
// Inverse kinematics of the tip link: Newton-Raphson over KDL's solvers (ChainFkSolverPos_recursive,
// the damped least-squares ChainIkSolverVel_wdls) with seeded random restarts inside the planning
// bounds, each answer verified by the core's own forward kinematics (and a collision checker when
// one is given).
#include <optional>
#include <vector>

#include "simpnet/collision_checker.h"
#include "simpnet/robot.h"

namespace simpnet {

struct IkOptions {
  int attempts = 200;                  ///< solver runs (restarts), >= 1
  unsigned int seed = 0;               ///< seeds the restart configurations
  double position_tolerance = 1e-4;    ///< m, accepted distance of the tip to the target
  double orientation_tolerance = 1e-3; ///< rad, accepted rotation angle off the target
  int max_solutions = 1;               ///< stop after this many distinct solutions, >= 1
  double min_distance = 0.1;           ///< rad (joint-space L2): closer solutions count as one
  int max_iterations = 200;            ///< Newton steps per solver run
  void validate() const;               ///< std::invalid_argument naming the field
};

/// A target frame for the tip link, in the robot's base frame. Without an orientation only the
/// position is solved for (the rotation rows get zero weight).
struct PoseTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<Eigen::Quaterniond> orientation;
};

/// Up to options.max_solutions distinct joint solutions that put the tip at `target` within
/// the tolerances, inside robot's planning bounds (revolute joints wrapped by whole turns into
/// them) and, with a `checker`, valid for it (it must be built for the same robot). The first
/// run starts from `initial` when given, the others from uniform random configurations in the
/// bounds. Empty when none is found in options.attempts runs. Thread-safe (the solvers are
/// built per call: KDL's keep mutable state).
std::vector<Config> inverse_kinematics(const Robot& robot, const PoseTarget& target,
                                       const CollisionChecker* checker = nullptr,
                                       const IkOptions& options = {},
                                       const Config* initial = nullptr);

/// Angle (rad) of the rotation taking `a` to `b`.
double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace simpnet
