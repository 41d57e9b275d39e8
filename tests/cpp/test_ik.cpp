// Inverse kinematics: KDL's LMA solver with restarts, verified by the core's FK.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/ik.h>
#include <simpnet/robot.h>

#include <random>

#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

PoseTarget pose_of(const Robot& robot, const Config& q, bool orientation = true) {
  const Eigen::Isometry3d pose = robot.ee_pose(q);
  PoseTarget t;
  t.position = pose.translation();
  if (orientation) t.orientation = Eigen::Quaterniond(pose.linear());
  return t;
}

double position_error(const Robot& robot, const Config& q, const PoseTarget& t) {
  return (robot.ee_pose(q).translation() - t.position).norm();
}

double orientation_error(const Robot& robot, const Config& q, const PoseTarget& t) {
  return rotation_angle(Eigen::Quaterniond(robot.ee_pose(q).linear()), *t.orientation);
}

TEST(Ik, ReachesFkPosesOfRandomValidStates) {
  const Robot& robot = ur5e();
  const CollisionChecker checker(robot, Scene());
  std::mt19937 rng(3);
  int solved = 0, tried = 0;
  IkOptions options;
  while (tried < 60) {
    const Config q = random_config(rng, robot);
    if (!checker.is_valid(q)) continue;
    ++tried;
    const PoseTarget target = pose_of(robot, q);
    options.seed = static_cast<unsigned>(tried);
    const auto found = inverse_kinematics(robot, target, &checker, options);
    if (found.empty()) continue;
    ++solved;
    ASSERT_EQ(found.size(), 1u);
    EXPECT_LE(position_error(robot, found[0], target), options.position_tolerance);
    EXPECT_LE(orientation_error(robot, found[0], target), options.orientation_tolerance);
    EXPECT_TRUE(robot.in_bounds(found[0]));
    EXPECT_TRUE(checker.is_valid(found[0]));
  }
  EXPECT_GE(solved, 59) << "of " << tried;
}

TEST(Ik, PositionOnlyAndSevenJoints) {
  const Robot seven = Robot::from_urdf_string(seven_dof_urdf());
  std::mt19937 rng(5);
  for (int i = 0; i < 10; ++i) {
    const Config q = random_config(rng, seven);
    const PoseTarget full = pose_of(seven, q), position = pose_of(seven, q, false);
    IkOptions options;
    options.seed = static_cast<unsigned>(i);
    const auto a = inverse_kinematics(seven, full, nullptr, options);
    ASSERT_FALSE(a.empty()) << i;
    EXPECT_LE(orientation_error(seven, a[0], full), options.orientation_tolerance);
    const auto b = inverse_kinematics(seven, position, nullptr, options);
    ASSERT_FALSE(b.empty()) << i;
    EXPECT_LE(position_error(seven, b[0], position), options.position_tolerance);
  }
}

TEST(Ik, SeveralDistinctSolutionsAndInitialGuess) {
  const Robot& robot = ur5e();
  const Config q = arm(0.4);
  const PoseTarget target = pose_of(robot, q);
  IkOptions options;
  options.max_solutions = 6;
  options.min_distance = 0.5;
  const auto found = inverse_kinematics(robot, target, nullptr, options);
  ASSERT_GE(found.size(), 2u);  // a UR arm has up to 8 per pose (elbow, shoulder, wrist flips)
  EXPECT_LE(found.size(), 6u);
  for (std::size_t i = 0; i < found.size(); ++i) {
    EXPECT_LE(position_error(robot, found[i], target), options.position_tolerance);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE((found[i] - found[j]).norm(), 0.5);
  }
  // From the answer itself one run is enough, and it stays there.
  IkOptions once;
  once.attempts = 1;
  const auto near = inverse_kinematics(robot, target, nullptr, once, &q);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_LT((near[0] - q).norm(), 1e-6);
}

TEST(Ik, CollisionFreeOnlyWithAChecker) {
  const Robot& robot = ur5e();
  const Config q = arm(0.0);
  const PoseTarget target = pose_of(robot, q, false);
  Scene scene;  // a box around the target: every solution puts the tip inside it
  scene.add_box(target.position, Eigen::Vector3d::Constant(0.1));
  const CollisionChecker checker(robot, scene);
  IkOptions options;
  options.attempts = 30;
  EXPECT_FALSE(inverse_kinematics(robot, target, nullptr, options).empty());
  EXPECT_TRUE(inverse_kinematics(robot, target, &checker, options).empty());
  // Out of reach: nothing, no throw.
  PoseTarget far;
  far.position = Eigen::Vector3d(5, 0, 0);
  EXPECT_TRUE(inverse_kinematics(robot, far, nullptr, options).empty());
}

TEST(Ik, BadInputIsInvalidArgument) {
  const Robot& robot = ur5e();
  PoseTarget t;
  t.position = Eigen::Vector3d(0.3, 0.2, 0.4);
  IkOptions bad;
  bad.attempts = 0;
  EXPECT_THROW(inverse_kinematics(robot, t, nullptr, bad), std::invalid_argument);
  bad = IkOptions();
  bad.position_tolerance = 0;
  EXPECT_THROW(inverse_kinematics(robot, t, nullptr, bad), std::invalid_argument);
  PoseTarget nan = t;
  nan.position.x() = std::nan("");
  EXPECT_THROW(inverse_kinematics(robot, nan, nullptr), std::invalid_argument);
  PoseTarget zero = t;
  zero.orientation = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_THROW(inverse_kinematics(robot, zero, nullptr), std::invalid_argument);
  const Robot seven = Robot::from_urdf_string(seven_dof_urdf());
  const CollisionChecker other(seven, Scene());
  EXPECT_THROW(inverse_kinematics(robot, t, &other), std::invalid_argument);
  const Config short_q = Config::Zero(3);
  EXPECT_THROW(inverse_kinematics(robot, t, nullptr, {}, &short_q), std::invalid_argument);
}

}  // namespace
}  // namespace simpnet
