// Clearance certificates of the spheres backend's motion checks (CollisionBackend::certify): a
// motion check agrees with testing each of its states alone, also where a motion just touches
// an obstacle or itself in one to three states (the case a certificate that reaches too far
// gets wrong); certificates decide most states of long free motions; the counters count every
// state of a free motion once.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/interrupt.h>
#include <simpnet/motion.h>

#include <random>

#include "complex_workspace.h"
#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

struct Tally {
  int narrow = 0;  ///< motions colliding in 1 to 3 interior states only
  int free = 0;    ///< free motions
  std::uint64_t free_states = 0, certified = 0;  ///< over the free motions
};

/// The states k = 0..n of a -> b, as check_motion interpolates them.
Config state(const Config& a, const Config& b, int k, int n) { return a + (static_cast<double>(k) / n) * (b - a); }

/// How many of the states k = 0..n of a -> b the checker's one-state test (is_valid: no
/// certificate) finds invalid, -1 when an end is.
int invalid_states(const CollisionChecker& c, const Config& a, const Config& b, int n) {
  if (!c.is_valid(a) || !c.is_valid(b)) return -1;
  int invalid = 0;
  for (int k = 1; k < n; ++k) invalid += !c.is_valid(state(a, b, k, n));
  return invalid;
}

/// Free random motions of 0.2 to 1.5 rad, each then shifted in joint space (a + s e -> b + s e,
/// e random) by the least s, to 1e-7, at which a state starts to collide: a first contact,
/// usually of one or two interior states, with the scene or between links (fold_joint >= 0: shifted
/// mostly along that joint). The reference is the
/// checker's one-state test of every state; check_motion must agree on the free motion, on the
/// motion shifted just short of contact and on the one shifted just into it, so a certificate
/// that decided a colliding state valid fails the test.
Tally compare_motions(const Robot& robot, const Scene& scene, unsigned seed, int motions, int fold_joint = -1,
                      const std::string& backend = "spheres") {
  const CollisionChecker c(robot, scene, backend);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> length(0.2, 1.5);
  const auto direction = [&] {
    Config d(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) d[j] = normal(rng);
    return Config(d.normalized());
  };
  Tally tally;
  for (int tries = 0; tally.free < motions && tries < 50 * motions; ++tries) {
    const Config a = random_config(rng, robot);
    const double l = length(rng);
    const Config b = a + l * direction();
    const int n = segment_steps(l, 0.01);
    if (!robot.in_bounds(b) || segment_steps((b - a).norm(), 0.01) != n || invalid_states(c, a, b, n) != 0) continue;
    const CheckCounters before = c.counters();
    EXPECT_TRUE(c.check_motion(a, b, 0.01)) << a.transpose() << " -> " << b.transpose();
    const CheckCounters after = c.counters();
    ++tally.free;
    EXPECT_EQ(after.state_checks - before.state_checks, static_cast<std::uint64_t>(n + 1));
    tally.free_states += n + 1;
    tally.certified += after.certified_states - before.certified_states;
    // Shift into a first contact; with fold_joint, mostly along that joint, away from zero (an
    // elbow folding onto its arm: contacts between links).
    Config e = direction();
    if (fold_joint >= 0) {
      e *= 0.2;
      e[fold_joint] += a[fold_joint] < 0 ? -1 : 1;
      e.normalize();
    }
    const auto shifted = [&](double s) { return invalid_states(c, a + s * e, b + s * e, n); };
    double lo = 0, hi = 0.05;
    while (hi < 2 && shifted(hi) == 0) hi *= 2;  // an end out of bounds counts as a contact
    if (shifted(hi) == 0) continue;  // no contact within the shifts tried
    while (hi - lo > 1e-7) {
      const double mid = (lo + hi) / 2;
      (shifted(mid) == 0 ? lo : hi) = mid;
    }
    const int invalid = shifted(hi);
    if (invalid < 1 || invalid > 3) continue;  // an end, or not a narrow contact
    ++tally.narrow;
    EXPECT_TRUE(c.check_motion(a + lo * e, b + lo * e, 0.01)) << "just short of contact";
    EXPECT_FALSE(c.check_motion(a + hi * e, b + hi * e, 0.01))
        << invalid << " colliding states: " << (a + hi * e).transpose() << " -> " << (b + hi * e).transpose();
  }
  return tally;
}

TEST(Certificates, NarrowCollisionsInsideMotionsAreFound) {
  std::mt19937 rng(3);
  // Scene(): the first contacts are between links.
  const std::vector<Scene> scenes{bench::complex_workspace(), random_scene(rng, 12), random_scene(rng, 18), Scene()};
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const bool self = scenes[s].obstacles().empty();
    const Tally tally = compare_motions(ur5e(), scenes[s], 40 + static_cast<unsigned>(s), self ? 600 : 200, self ? 2 : -1);
    EXPECT_GE(tally.narrow, 10) << "scene " << s << ": too few narrow collisions to test";
    EXPECT_GE(tally.free, 30) << "scene " << s;
    // Certificates do engage: most states of the free motions are decided by them.
    EXPECT_GT(tally.certified, tally.free_states / 2) << "scene " << s;
  }
}

TEST(Certificates, HoldOnTheCoverWithItsFloatKinematics) {
  // The cover backend poses in float: its motions must agree with its own one-state test at
  // first contacts as the exact backend's do.
  std::mt19937 rng(4);
  const std::vector<Scene> scenes{random_scene(rng, 12), Scene()};
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const bool self = scenes[s].obstacles().empty();
    const Tally tally = compare_motions(ur5e(), scenes[s], 60 + static_cast<unsigned>(s), self ? 300 : 150,
                                        self ? 2 : -1, "cover");
    EXPECT_GE(tally.narrow, 10) << "scene " << s;
    EXPECT_GT(tally.certified, tally.free_states / 2) << "scene " << s;
  }
}

TEST(Certificates, HoldOnAnotherArmWithAFixedHand) {
  // Other kinematics (alternating yaw and pitch joints, a hand on a fixed joint, no free tables
  // of the UR5e's shape): its speed bounds and pairs are its own.
  const Robot seven = Robot::from_urdf_string(seven_dof_urdf());
  std::mt19937 rng(9);
  Scene scene = random_scene(rng, 15);
  scene.add_box({0, 0, -0.07}, {2, 2, 0.1});  // below the base
  const Tally tally = compare_motions(seven, scene, 13, 200);
  EXPECT_GE(tally.narrow, 10);
  EXPECT_GE(tally.free, 30);
  EXPECT_GT(tally.certified, 0u);
}

TEST(Certificates, AreNotUsedForSingleStatesOrShortMotions) {
  const CollisionChecker c(ur5e(), Scene(), "spheres");
  c.is_valid(arm(0.0));
  Config b = arm(0.0);
  b[5] += 0.05;  // 6 states: one batch tests them all
  ASSERT_TRUE(c.check_motion(arm(0.0), b, 0.01));
  EXPECT_EQ(c.counters().certified_states, 0u);
  EXPECT_EQ(c.counters().state_checks, 1u + 6u);
  ASSERT_TRUE(c.check_motion(arm(0.0), arm(1.0), 0.01));  // 1 rad, 101 states, nothing near
  EXPECT_GT(c.counters().certified_states, 50u);
  EXPECT_EQ(c.counters().state_checks, 1u + 6u + 101u);
}


TEST(Certificates, LongMotionsAreDecidedInWindowsAndStopOnRequest) {
  // A 900 rad pan at 1e-4 rad: 9,000,000 states, decided window by window (the bit set of
  // decided states stays small), every state counted once; an interrupt ends it as not valid.
  Robot robot = ur5e();
  robot.set_bounds(Config::Constant(6, -1000.0), Config::Constant(6, 1000.0));
  const CollisionChecker c(robot, Scene(), "spheres");
  const Config a = arm(0.0);
  Config b = a;
  b[0] += 900;
  const int n = segment_steps(900, 1e-4);
  ASSERT_TRUE(c.check_motion(a, b, 1e-4));
  EXPECT_EQ(c.counters().state_checks, static_cast<std::uint64_t>(n) + 1);
  EXPECT_GT(c.counters().certified_states, static_cast<std::uint64_t>(n) / 2);
  InterruptScope stop([] { return true; });
  EXPECT_FALSE(c.check_motion(a, b, 1e-4));
}

}  // namespace
}  // namespace simpnet
