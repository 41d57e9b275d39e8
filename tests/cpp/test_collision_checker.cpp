// CollisionChecker on cases whose geometry is known: boxes placed against the forearm tube, a
// folded arm, a thin wall swept through, bounds, misuse, counters and concurrent use.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/robot.h>

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include "complex_workspace.h"
#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;



/// World pose of the forearm tube (forearm_link's radius-0.055 cylinder, axis = local z).
Eigen::Isometry3d forearm_tube_pose(const Robot& robot, const Config& q) {
  std::vector<Eigen::Isometry3d> frames(robot.links().size());
  robot.link_frames(q.data(), frames.data());
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    if (robot.links()[l].name != "forearm_link") continue;
    for (const auto& shape : robot.links()[l].shapes)
      if (shape.type == Shape::Type::Cylinder && shape.radius == 0.055)
        return frames[l] * shape.pose();
  }
  ADD_FAILURE() << "no forearm tube in the UR5e URDF";
  return Eigen::Isometry3d::Identity();
}

// Upper arm straight up, forearm straight on, wrist 2 turned outwards: the middle of the
// forearm tube has nothing of the robot within 0.2 m of it but the tube itself.
const Config kReach = config({0.4, -kPi / 2, 0.0, -kPi / 2, 0.7, 0.3});
constexpr double kTubeRadius = 0.055;
constexpr double kHalf = 0.065;  // half the box's cross-section: the box encloses the tube

/// A box of cross-section 2 kHalf x 2 kHalf and 0.1 m along the tube, posed like the tube and
/// shifted `offset` along the tube-local radial direction `direction` (unit, in the xy plane).
Scene box_by_the_tube(const Eigen::Vector3d& direction, double offset) {
  const Eigen::Isometry3d tube = forearm_tube_pose(ur5e(), kReach);
  const Eigen::Vector3d center = tube * (offset * direction);
  Scene scene;
  scene.add_box(center, {2 * kHalf, 2 * kHalf, 0.1}, Eigen::Quaterniond(tube.linear()));
  return scene;
}

TEST(CollisionChecker, ReachPoseIsFreeWithoutObstacles) {
  const CollisionChecker checker(ur5e(), Scene());
  EXPECT_TRUE(checker.is_valid(kReach));
  EXPECT_TRUE(checker.is_self_collision_free(kReach));
}

TEST(CollisionChecker, BoxAroundTheForearmTubeCollides) {
  const CollisionChecker checker(ur5e(), box_by_the_tube(Eigen::Vector3d::UnitX(), 0.0));
  EXPECT_FALSE(checker.is_valid(kReach));
  EXPECT_FALSE(checker.is_collision_free_with_scene(kReach));
  EXPECT_TRUE(checker.is_self_collision_free(kReach));  // obstacles play no part in that
}

TEST(CollisionChecker, BoxFiveMillimetresFromTheTubeIsFree) {
  // The box face nearest the tube axis is parallel to a tangent plane of the cylinder, 5 mm out.
  const Eigen::Vector3d directions[] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                        Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY()};
  for (const auto& direction : directions) {
    const CollisionChecker clear(ur5e(), box_by_the_tube(direction, kTubeRadius + 0.005 + kHalf));
    EXPECT_TRUE(clear.is_valid(kReach)) << direction.transpose();
    // 1 mm into the tube collides: the 5 mm case is not free by a coarse margin only.
    const CollisionChecker touching(ur5e(), box_by_the_tube(direction, kTubeRadius - 0.001 + kHalf));
    EXPECT_FALSE(touching.is_valid(kReach)) << direction.transpose();
  }
}

TEST(CollisionChecker, FoldedArmSelfCollides) {
  const CollisionChecker checker(ur5e(), Scene());
  for (double elbow : {3.0, -3.0}) {
    const Config folded = config({0.0, -1.0, elbow, 0.0, 0.0, 0.0});
    EXPECT_FALSE(checker.is_self_collision_free(folded)) << elbow;
    EXPECT_FALSE(checker.is_valid(folded)) << elbow;
    EXPECT_TRUE(checker.is_collision_free_with_scene(folded));  // empty scene
  }
  const Config bent = config({0.0, -1.0, 1.2, 0.0, 0.0, 0.0});
  EXPECT_TRUE(checker.is_self_collision_free(bent));
}

// The arm lies horizontally along -x (q2 = q3 = 0) and pans from -0.8 to 0.8 rad through a 5 mm
// wall in the plane y = 0 that starts 0.45 m from the base axis.
Scene thin_wall() {
  Scene scene;
  scene.add_box({-0.8, 0.0, 0.2}, {0.7, 0.005, 0.4});
  return scene;
}

TEST(CollisionChecker, MotionThroughThinWallFails) {
  const CollisionChecker checker(ur5e(), thin_wall());
  const Config a = config({-0.8, 0, 0, 0, 0, 0});
  const Config b = config({0.8, 0, 0, 0, 0, 0});
  ASSERT_TRUE(checker.is_valid(a));
  ASSERT_TRUE(checker.is_valid(b));
  ASSERT_FALSE(checker.is_valid(config({0.0, 0, 0, 0, 0, 0})));
  EXPECT_FALSE(checker.check_motion(a, b, 0.01));
  EXPECT_FALSE(checker.check_motion(b, a, 0.01));
  // Checking is discrete: a resolution longer than the segment tests the two ends only.
  EXPECT_TRUE(checker.check_motion(a, b, 10.0));
  // The same pan away from the wall is free.
  EXPECT_TRUE(checker.check_motion(b, config({2.0, 0, 0, 0, 0, 0}), 0.01));
}

TEST(CollisionChecker, PathChecks) {
  const CollisionChecker checker(ur5e(), thin_wall());
  Path path(3, 6);
  path.setZero();
  path(0, 0) = 2.0;
  path(1, 0) = 0.8;
  path(2, 0) = -0.8;
  EXPECT_EQ(checker.first_invalid_segment(path, 0.05), 1);
  EXPECT_FALSE(checker.check_path(path, 0.05));
  EXPECT_TRUE(checker.check_path(path.topRows(2), 0.05));
  EXPECT_TRUE(checker.check_path(path.topRows(1), 0.05));
  Path blocked = Path::Zero(1, 6);  // q = 0 touches the wall
  EXPECT_EQ(checker.first_invalid_segment(blocked), 0);
  EXPECT_THROW(checker.check_path(Path::Zero(2, 5)), std::invalid_argument);
  EXPECT_THROW(checker.check_path(path, 0.0), std::invalid_argument);

  RowMatrix qs(3, 6);
  qs << path.row(0), blocked.row(0), path.row(2);
  EXPECT_EQ(checker.is_valid_batch(qs), (std::vector<bool>{true, false, true}));
}

TEST(CollisionChecker, OutOfBoundsIsInvalid) {
  const CollisionChecker checker(ur5e(), Scene());
  Config q = kReach;
  ASSERT_TRUE(checker.is_valid(q));
  q[0] = 3.5;  // outside the default planning bounds [-pi, pi]
  EXPECT_FALSE(checker.is_valid(q));
  EXPECT_FALSE(checker.check_motion(kReach, q));

  Robot narrow = ur5e();
  narrow.set_bounds(Config::Constant(6, -1.0), Config::Constant(6, 1.0));
  const CollisionChecker narrow_checker(narrow, Scene());
  EXPECT_FALSE(narrow_checker.is_valid(kReach));  // kReach has |q2| = pi / 2 > 1
}

TEST(CollisionChecker, MisuseThrows) {
  const CollisionChecker checker(ur5e(), Scene());
  Config nan = kReach;
  nan[3] = std::nan("");
  EXPECT_THROW(checker.is_valid(nan), std::invalid_argument);
  EXPECT_THROW(checker.is_valid(Config::Zero(5)), std::invalid_argument);
  EXPECT_THROW(checker.check_motion(nan, kReach), std::invalid_argument);
  EXPECT_THROW(checker.check_motion(kReach, nan), std::invalid_argument);
  EXPECT_THROW(checker.is_self_collision_free(nan), std::invalid_argument);
  EXPECT_THROW(checker.is_collision_free_with_scene(nan), std::invalid_argument);
  for (double resolution : {0.0, -0.05, std::nan(""), static_cast<double>(INFINITY)})
    EXPECT_THROW(checker.check_motion(kReach, kReach, resolution), std::invalid_argument)
        << resolution;
  RowMatrix qs = RowMatrix::Zero(2, 6);
  qs(1, 1) = std::nan("");
  EXPECT_THROW(checker.is_valid_batch(qs), std::invalid_argument);
}

TEST(CollisionChecker, CountersCountStatesAndMotions) {
  CollisionChecker checker(ur5e(), Scene());
  checker.reset_counters();
  EXPECT_EQ(checker.counters().state_checks, 0u);
  EXPECT_EQ(checker.counters().motion_checks, 0u);
  checker.is_valid(kReach);
  checker.is_valid(kReach);
  EXPECT_EQ(checker.counters().state_checks, 2u);
  EXPECT_EQ(checker.counters().motion_checks, 0u);

  Config b = kReach;
  b[5] += 0.3;  // a free motion of 0.3 rad: 6 steps at 0.05, 7 states with both ends
  ASSERT_TRUE(checker.check_motion(kReach, b, 0.05));
  EXPECT_EQ(checker.counters().state_checks, 9u);
  EXPECT_EQ(checker.counters().motion_checks, 1u);

  RowMatrix qs(4, 6);
  for (int i = 0; i < 4; ++i) qs.row(i) = kReach.transpose();
  checker.is_valid_batch(qs);
  EXPECT_EQ(checker.counters().state_checks, 13u);

  checker.reset_counters();
  EXPECT_EQ(checker.counters().state_checks, 0u);
  EXPECT_EQ(checker.counters().motion_checks, 0u);
}

TEST(CollisionChecker, KeepsItsOwnCopies) {
  Scene scene = thin_wall();
  const CollisionChecker checker(ur5e(), scene);
  scene.clear();  // the checker copied the scene
  EXPECT_EQ(checker.scene().size(), 1);
  EXPECT_FALSE(checker.is_valid(Config::Zero(6)));
  EXPECT_EQ(checker.robot().dof(), 6);
}

TEST(CollisionChecker, ComplexWorkspaceHasValidAndInvalidStates) {
  const CollisionChecker checker(ur5e(), bench::complex_workspace());
  std::mt19937 rng(3);
  int valid = 0;
  for (int i = 0; i < 300; ++i) valid += checker.is_valid(random_config(rng, ur5e()));
  EXPECT_GT(valid, 10);
  EXPECT_LT(valid, 290);
}

TEST(CollisionChecker, ConcurrentQueriesAgreeWithSingleThreaded) {
  const CollisionChecker checker(ur5e(), bench::complex_workspace());
  std::mt19937 rng(11);
  constexpr int kStates = 400;
  std::vector<Config> states;
  for (int i = 0; i < kStates; ++i) states.push_back(random_config(rng, ur5e()));
  std::vector<char> expected(kStates), expected_motion(kStates - 1);
  for (int i = 0; i < kStates; ++i) expected[i] = checker.is_valid(states[i]);
  for (int i = 0; i + 1 < kStates; ++i)
    expected_motion[i] = checker.check_motion(states[i], states[i + 1], 0.1);

  checker.is_valid(states[0]);
  const auto before = checker.counters();
  constexpr int kThreads = 8;
  std::vector<std::vector<char>> got(kThreads, std::vector<char>(kStates));
  std::vector<std::vector<char>> got_motion(kThreads, std::vector<char>(kStates - 1));
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      // Each thread walks the states from a different start, so different queries overlap.
      for (int k = 0; k < kStates; ++k) {
        const int i = (k + 50 * t) % kStates;
        got[t][i] = checker.is_valid(states[i]);
        if (i + 1 < kStates) got_motion[t][i] = checker.check_motion(states[i], states[i + 1], 0.1);
      }
    });
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(got[t], expected) << "thread " << t;
    EXPECT_EQ(got_motion[t], expected_motion) << "thread " << t;
  }
  // No count is lost under concurrency.
  const auto after = checker.counters();
  EXPECT_EQ(after.motion_checks - before.motion_checks,
            static_cast<std::uint64_t>(kThreads * (kStates - 1)));
  EXPECT_GE(after.state_checks - before.state_checks, static_cast<std::uint64_t>(kThreads * kStates));
}

TEST(CollisionChecker, WorksForASevenDofArm) {
  std::string xml = "<robot name=\"arm7\"><link name=\"base\"/>";
  std::string parent = "base";
  for (int i = 1; i <= 7; ++i) {
    const std::string link = "l" + std::to_string(i);
    xml += "<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"" + parent +
           "\"/><child link=\"" + link + "\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"" +
           (i % 2 ? "0 0 1" : "0 1 0") + "\"/><limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/>"
           "</joint><link name=\"" + link + "\"><collision><origin xyz=\"0 0 0.1\"/><geometry>"
           "<cylinder radius=\"0.03\" length=\"0.12\"/></geometry></collision></link>";
    parent = link;
  }
  xml += "</robot>";
  const Robot arm = Robot::from_urdf_string(xml);
  ASSERT_EQ(arm.dof(), 7);
  Scene scene;
  scene.add_sphere({0, 0, 0.9}, 0.05);  // on the straight-up arm
  const CollisionChecker checker(arm, scene);
  EXPECT_FALSE(checker.is_valid(Config::Zero(7)));
  Config bent = Config::Zero(7);
  bent[1] = 1.2;  // tips the arm sideways, away from the sphere
  EXPECT_TRUE(checker.is_valid(bent));
  EXPECT_THROW(checker.is_valid(Config::Zero(6)), std::invalid_argument);
}

// --- the checker against a brute-force reference -------------------------------------------
// Every primitive pair tested with FCL directly, no broadphase and no filters: the checker's
// shortcuts must never change a verdict.
namespace reference {

std::shared_ptr<fcl::CollisionGeometryd> geometry(const Shape& s) {
  switch (s.type) {
    case Shape::Type::Box: return std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
    case Shape::Type::Cylinder: return std::make_shared<fcl::Cylinderd>(s.radius, s.length);
    case Shape::Type::Sphere: return std::make_shared<fcl::Sphered>(s.radius);
    case Shape::Type::Mesh: break;  // the reference robots here are primitives
  }
  return nullptr;
}

bool touch(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::CollisionRequestd request(1, false);
  request.gjk_solver_type = fcl::GST_INDEP;
  fcl::CollisionResultd result;
  return fcl::collide(&a, &b, request, result) > 0;
}

/// (scene-free, self-free) of q.
std::pair<bool, bool> verdict(const Robot& robot, const Scene& scene, const Config& q) {
  std::vector<Eigen::Isometry3d> frames(robot.links().size());
  robot.link_frames(q.data(), frames.data());
  std::vector<std::pair<int, fcl::CollisionObjectd>> parts;  // (link, posed primitive)
  for (std::size_t l = 0; l < robot.links().size(); ++l)
    for (const auto& shape : robot.links()[l].shapes) {
      const Eigen::Isometry3d pose = frames[l] * shape.pose();
      parts.emplace_back(static_cast<int>(l), fcl::CollisionObjectd(geometry(shape), pose.linear(),
                                                                     pose.translation()));
    }
  bool scene_free = true, self_free = true;
  for (const auto& o : scene.obstacles()) {
    const fcl::CollisionObjectd obstacle(geometry(o), o.orientation.toRotationMatrix(), o.center);
    for (const auto& part : parts) scene_free = scene_free && !touch(part.second, obstacle);
  }
  const auto& skip = robot.self_collision_skip();
  for (std::size_t i = 0; i < parts.size(); ++i)
    for (std::size_t j = i + 1; j < parts.size(); ++j) {
      const std::pair<int, int> links(parts[i].first, parts[j].first);
      if (links.first == links.second || std::binary_search(skip.begin(), skip.end(), links))
        continue;
      self_free = self_free && !touch(parts[i].second, parts[j].second);
    }
  return {scene_free, self_free};
}

}  // namespace reference

void expect_matches_reference(const Scene& scene, int samples, unsigned seed) {
  const CollisionChecker checker(ur5e(), scene);
  std::mt19937 rng(seed);
  int scene_hits = 0, self_hits = 0;
  for (int i = 0; i < samples; ++i) {
    const Config q = random_config(rng, ur5e());
    const auto [scene_free, self_free] = reference::verdict(ur5e(), scene, q);
    ASSERT_EQ(checker.is_collision_free_with_scene(q), scene_free) << q.transpose();
    ASSERT_EQ(checker.is_self_collision_free(q), self_free) << q.transpose();
    ASSERT_EQ(checker.is_valid(q), scene_free && self_free) << q.transpose();
    scene_hits += !scene_free, self_hits += !self_free;
  }
  // The sample exercises both verdicts of both checks.
  EXPECT_GT(scene_hits, 0);
  EXPECT_LT(scene_hits, samples);
  EXPECT_GT(self_hits, 0);
  EXPECT_LT(self_hits, samples);
}

TEST(CollisionChecker, MatchesBruteForceFclOnComplexWorkspace) {
  expect_matches_reference(bench::complex_workspace(), 2000, 21);
}

TEST(CollisionChecker, MatchesBruteForceFclOnMixedShapes) {
  Scene scene;
  const Eigen::Quaterniond tilted(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  scene.add_box({0.45, 0.1, 0.4}, {0.3, 0.05, 0.5}, tilted);
  scene.add_sphere({-0.3, 0.4, 0.5}, 0.12);
  scene.add_cylinder({0.0, -0.5, 0.3}, 0.06, 0.6, tilted);
  scene.add_box({0.0, 0.0, -0.06}, {2.0, 2.0, 0.1});  // floor, 1 cm below the base
  expect_matches_reference(scene, 2000, 22);
}

// Near contact, where a filter that is not conservative would show: states densely sampled
// along motions that graze obstacles.
TEST(CollisionChecker, MatchesBruteForceFclNearContact) {
  const Scene scene = bench::complex_workspace();
  const CollisionChecker checker(ur5e(), scene);
  std::mt19937 rng(23);
  int flips = 0;
  for (int segment = 0; segment < 40; ++segment) {
    const Config a = random_config(rng, ur5e());
    const Config b = random_config(rng, ur5e());
    bool previous = checker.is_valid(a);
    for (int k = 0; k <= 200; ++k) {
      const Config q = a + (b - a) * (k / 200.0);
      const auto [scene_free, self_free] = reference::verdict(ur5e(), scene, q);
      const bool valid = checker.is_valid(q);
      ASSERT_EQ(valid, scene_free && self_free) << q.transpose();
      flips += valid != previous;
      previous = valid;
    }
  }
  EXPECT_GT(flips, 20);  // many valid/invalid boundaries crossed
}

}  // namespace
}  // namespace simpnet
