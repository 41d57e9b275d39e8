#pragma once
// A uniform random configuration, shared by the tests and the micro-benchmarks: the same draws in
// the same order wherever a workload is built from it.
#include <simpnet/robot.h>
#include <simpnet/types.h>

#include <random>

namespace simpnet::bench {

/// A uniform random configuration inside the robot's planning bounds (one draw per joint, in
/// joint order).
inline Config random_config(std::mt19937& rng, const Robot& robot) {
  Config q(robot.dof());
  for (int j = 0; j < robot.dof(); ++j)
    q[j] = std::uniform_real_distribution<double>(robot.lower()[j], robot.upper()[j])(rng);
  return q;
}

}  // namespace simpnet::bench
