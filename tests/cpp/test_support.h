#pragma once
// Helpers the C++ tests share (kPi comes from simpnet/types.h): the UR5e loaded once, configurations from values, the folded arm.
#include <simpnet/robot.h>
#include <simpnet/types.h>

#include <initializer_list>
#include <random>

namespace simpnet::test {

/// The shipped UR5e, loaded once per test binary.
inline const Robot& ur5e() {
  static const Robot robot = Robot::ur5e();
  return robot;
}

/// A configuration from its joint values.
inline Config config(std::initializer_list<double> values) {
  Config q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index j = 0;
  for (double v : values) q[j++] = v;
  return q;
}

/// A uniform random configuration inside the robot's planning bounds.
inline Config random_config(std::mt19937& rng, const Robot& robot) {
  Config q(robot.dof());
  for (int j = 0; j < robot.dof(); ++j)
    q[j] = std::uniform_real_distribution<double>(robot.lower()[j], robot.upper()[j])(rng);
  return q;
}

/// The UR5e folded above the table, panned to `pan` (shoulder lift `lift`).
inline Config arm(double pan, double lift = -1.2) { return config({pan, lift, 1.2, -1.57, -1.57, 0.0}); }

}  // namespace simpnet::test
