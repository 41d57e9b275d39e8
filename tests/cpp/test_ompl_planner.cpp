// Classical planners (OMPL 1.5) over the CollisionChecker: statuses, paths, seeds, time limits.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/motion.h>
#include <simpnet/ompl_planner.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

/// SPEC section 2's complex family with the authors' unseen table layout.
Scene complex_scene() {
  Scene s;
  s.add_box({0, 0.6, -0.075}, {2.0, 1.2, 0.1});
  s.add_box({0, -0.6, -0.075}, {2.0, 1.2, 0.1});
  s.add_box({0.6, 0.6, 0.05}, {0.30, 0.17, 0.10});
  s.add_box({0.25, -0.7, 0.09}, {0.28, 0.28, 0.18});
  s.add_box({0.25, 0.6, 0.12}, {0.28, 0.17, 0.24});
  s.add_box({0.4, 0.0, 0.05}, {0.30, 0.17, 0.10});
  s.add_box({0.15, -0.45, 0.55}, {0.28, 0.28, 0.18});
  s.add_box({0.15, 0.55, 0.55}, {0.28, 0.28, 0.18});
  s.add_box({0, 0, 0.8}, {0.30, 0.17, 0.10});
  s.add_box({-0.8, 0, 0.4}, {0.5, 2.4, 1.0});
  return s;
}


class OmplPlanner : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = std::make_unique<Robot>(Robot::ur5e());
    checker_ = std::make_unique<CollisionChecker>(*robot_, complex_scene());
  }
  static void TearDownTestSuite() {
    checker_.reset();
    robot_.reset();
  }
  static std::unique_ptr<Robot> robot_;
  static std::unique_ptr<CollisionChecker> checker_;
  // Both ends valid, the straight segment between them collides.
  const Config start_ = config({2.841, -1.839, 1.988, -1.531, 0.553, 2.519});
  const Config goal_ = config({-0.324, -1.759, -1.194, 1.547, 1.065, 0.797});
  /// RRTConnect's path start_ -> goal_ as found (seed 5, 0.01 rad), before any simplification.
  PlanResult raw_plan() const {
    ClassicalPlannerOptions options;
    options.seed = 5;
    options.simplify = false;
    options.resolution = 0.01;
    return plan_classical(*checker_, start_, goal_, options);
  }
};
std::unique_ptr<Robot> OmplPlanner::robot_;
std::unique_ptr<CollisionChecker> OmplPlanner::checker_;

bool same_bytes(const Path& a, const Path& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

TEST_F(OmplPlanner, FixedQueryIsHard) {
  EXPECT_TRUE(checker_->is_valid(start_));
  EXPECT_TRUE(checker_->is_valid(goal_));
  EXPECT_FALSE(checker_->check_motion(start_, goal_, 0.05));
}

TEST_F(OmplPlanner, EveryPlannerReturnsAValidPath) {
  for (const std::string& name : classical_planner_names()) {
    SCOPED_TRACE(name);
    ClassicalPlannerOptions options;
    options.planner = name;
    // Ended by iterations, not the clock, so a slow build (sanitizers) plans the same.
    options.time_limit = 120.0;
    if (name != "rrt-connect") options.max_iterations = 1500;
    options.seed = 5;
    options.resolution = 0.01;
    const PlanResult r = plan_classical(*checker_, start_, goal_, options);
    ASSERT_EQ(r.status, PlanStatus::Solved);
    ASSERT_GE(r.path.rows(), 3);
    EXPECT_TRUE(r.path.row(0).transpose() == start_);
    EXPECT_TRUE(r.path.row(r.path.rows() - 1).transpose() == goal_);
    EXPECT_TRUE(checker_->check_path(r.path, 0.01));
    EXPECT_NEAR(r.cost, path_cost(r.path), 1e-12);
    for (const char* key : {"collision_checks", "motion_checks", "samples", "iterations", "simplified"})
      EXPECT_EQ(r.stats.count(key), 1u) << key;
    EXPECT_EQ(r.stats.at("simplified"), 1.0);
  }
}

TEST_F(OmplPlanner, SameSeedSamePathInOneProcess) {
  ClassicalPlannerOptions options;
  options.seed = 21;
  const PlanResult first = plan_classical(*checker_, start_, goal_, options);
  ClassicalPlannerOptions other = options;
  other.seed = 22;
  plan_classical(*checker_, start_, goal_, other);
  other.seed.reset();
  other.planner = "rrt-star";
  other.time_limit = 0.1;
  plan_classical(*checker_, start_, goal_, other);
  const PlanResult again = plan_classical(*checker_, start_, goal_, options);
  ASSERT_TRUE(first.success());
  EXPECT_TRUE(same_bytes(first.path, again.path));
}

TEST_F(OmplPlanner, SimplifyPathShortensAndKeepsTheEndsAndValidity) {
  const PlanResult raw = raw_plan();
  ASSERT_TRUE(raw.success());
  const Path a = simplify_path(*checker_, raw.path, 0.01, 1.0, 9u);
  EXPECT_LT(path_cost(a), raw.cost);
  EXPECT_TRUE(checker_->check_path(a, 0.01));
  EXPECT_TRUE(a.row(0) == raw.path.row(0));
  EXPECT_TRUE(a.row(a.rows() - 1) == raw.path.row(raw.path.rows() - 1));
  EXPECT_TRUE(same_bytes(a, simplify_path(*checker_, raw.path, 0.01, 1.0, 9u)));
  EXPECT_THROW(simplify_path(*checker_, raw.path.topRows(1)), std::invalid_argument);
  EXPECT_THROW(simplify_path(*checker_, raw.path, 0.01, 0.0), std::invalid_argument);
  EXPECT_THROW(simplify_path(*checker_, raw.path, 0.0, 1.0), std::invalid_argument);
}

TEST_F(OmplPlanner, ShortcutPathShortensOnTheCoverAndPassesBothChecks) {
  const PlanResult raw = raw_plan();
  ASSERT_TRUE(raw.success());
  ASSERT_GT(raw.path.rows(), 2);
  std::map<std::string, double> stats;
  const Path a = shortcut_path(*checker_, raw.path, 0.01, 5, 0.005, 9u, &stats);
  EXPECT_EQ(stats.at("shortcut"), 1);
  EXPECT_GT(stats.at("shortcut_time"), 0);
  EXPECT_LT(path_cost(a), raw.cost);
  EXPECT_TRUE(checker_->check_path(a, 0.01));
  EXPECT_TRUE(checker_->check_path(a, 0.005));
  EXPECT_TRUE(a.row(0) == raw.path.row(0));
  EXPECT_TRUE(a.row(a.rows() - 1) == raw.path.row(raw.path.rows() - 1));
  // Seeded: the same path again. Never longer than its input (a straight path comes back as is).
  EXPECT_TRUE(same_bytes(a, shortcut_path(*checker_, raw.path, 0.01, 5, 0.005, 9u)));
  Path line(3, raw.path.cols());
  line.row(0) = raw.path.row(0);
  line.row(2) = raw.path.row(0) + 0.1 * (raw.path.row(1) - raw.path.row(0));
  line.row(1) = 0.5 * (line.row(0) + line.row(2));
  stats.clear();
  const Path kept = shortcut_path(*checker_, line, 0.01, 1, 0, 3u, &stats);
  EXPECT_LE(path_cost(kept), path_cost(line) + 1e-12);
  EXPECT_TRUE(checker_->check_path(kept, 0.01));
  // A path that collides comes back unchanged or valid, never as a collision it did not have.
  Path through(3, raw.path.cols());
  through.row(0) = start_.transpose();
  through.row(1) = 0.5 * (start_ + goal_).transpose();
  through.row(2) = goal_.transpose();
  const Path out = shortcut_path(*checker_, through, 0.01, 5, 0, 1u);
  EXPECT_TRUE(same_bytes(out, through) || checker_->check_path(out, 0.01));
  for (int bad : {0, kMaxShortcutRounds + 1}) {
    try {
      shortcut_path(*checker_, raw.path, 0.01, bad);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("rounds: expected an integer in [1, 64]"), std::string::npos);
    }
  }
  EXPECT_THROW(shortcut_path(*checker_, raw.path.topRows(1), 0.01, 1), std::invalid_argument);
  EXPECT_THROW(shortcut_path(*checker_, raw.path, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(shortcut_path(*checker_, raw.path, 0.01, 1, -1.0), std::invalid_argument);
}

TEST_F(OmplPlanner, ConcurrentCallsMatchSequentialOnes) {
  std::vector<PlanResult> sequential, parallel(4);
  ClassicalPlannerOptions options;
  for (unsigned i = 0; i < 4; ++i) {
    options.seed = 100 + i;
    sequential.push_back(plan_classical(*checker_, start_, goal_, options));
  }
  std::vector<std::thread> threads;
  for (unsigned i = 0; i < 4; ++i)
    threads.emplace_back([&, i] {
      ClassicalPlannerOptions o;
      o.seed = 100 + i;
      parallel[i] = plan_classical(*checker_, start_, goal_, o);
    });
  for (auto& t : threads) t.join();
  for (unsigned i = 0; i < 4; ++i) {
    ASSERT_TRUE(parallel[i].success());
    EXPECT_TRUE(same_bytes(sequential[i].path, parallel[i].path));
  }
}

TEST(OmplPlannerLimits, TimeLimitHonouredOnAnUnsolvableQuery) {
  // Only the pan joint moves; a pillar blocks the sweep and the bounds the way round.
  Robot robot = Robot::ur5e();
  Config lower = Config::Constant(6, -0.05), upper = Config::Constant(6, 0.05);
  lower[0] = -kPi;
  upper[0] = kPi;
  robot.set_bounds(lower, upper);
  Scene scene;
  scene.add_box({-0.5, 0, 0.5}, {0.1, 0.1, 1.0});
  const CollisionChecker checker(robot, scene);
  Config start = Config::Zero(6), goal = Config::Zero(6);
  start[0] = -1.0;
  goal[0] = 1.0;
  ASSERT_TRUE(checker.is_valid(start) && checker.is_valid(goal));
  for (const std::string& name : classical_planner_names()) {
    SCOPED_TRACE(name);
    ClassicalPlannerOptions options;
    options.planner = name;
    options.time_limit = 0.2;
    const auto began = std::chrono::steady_clock::now();
    const PlanResult r = plan_classical(checker, start, goal, options);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    EXPECT_EQ(r.status, PlanStatus::Timeout);
    EXPECT_EQ(r.path.rows(), 0);
    EXPECT_GE(r.planning_time, 0.2);
    EXPECT_LT(wall, 1.0);
  }
  ClassicalPlannerOptions limited;
  limited.max_iterations = 100;
  const PlanResult r = plan_classical(checker, start, goal, limited);
  EXPECT_EQ(r.status, PlanStatus::Failed);
  EXPECT_EQ(r.stats.at("iterations"), 100.0);
}

TEST_F(OmplPlanner, InvalidEndsAreStatuses) {
  const Config in_wall = Config::Zero(6);  // stretched out along -x, into the wall
  ASSERT_FALSE(checker_->is_valid(in_wall));
  EXPECT_EQ(plan_classical(*checker_, in_wall, goal_).status, PlanStatus::InvalidStart);
  EXPECT_EQ(plan_classical(*checker_, start_, in_wall).status, PlanStatus::InvalidGoal);
  Config outside = start_;
  outside[0] = 4.0;
  EXPECT_EQ(plan_classical(*checker_, outside, goal_).status, PlanStatus::InvalidStart);
}

TEST_F(OmplPlanner, MisuseThrows) {
  Config outside = goal_;
  outside[1] = -4.0;
  EXPECT_THROW(plan_classical(*checker_, start_, outside), std::invalid_argument);
  EXPECT_THROW(plan_classical(*checker_, start_.head(5), goal_), std::invalid_argument);
  Config nan = goal_;
  nan[2] = std::nan("");
  EXPECT_THROW(plan_classical(*checker_, start_, nan), std::invalid_argument);
  ClassicalPlannerOptions options;
  options.planner = "prm";
  try {
    plan_classical(*checker_, start_, goal_, options);
    FAIL() << "an unknown planner must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"rrt-connect\", \"rrt-star\", \"informed-rrt-star\", \"bit-star\""),
              std::string::npos)
        << e.what();
  }
  options = {};
  options.resolution = 0;
  EXPECT_THROW(plan_classical(*checker_, start_, goal_, options), std::invalid_argument);
  options = {};
  options.time_limit = -1;
  EXPECT_THROW(plan_classical(*checker_, start_, goal_, options), std::invalid_argument);
  options = {};
  options.planner = "bit-star";
  options.range = 1.0;
  EXPECT_THROW(plan_classical(*checker_, start_, goal_, options), std::invalid_argument);
  options = {};
  options.log_level = "verbose";
  EXPECT_THROW(plan_classical(*checker_, start_, goal_, options), std::invalid_argument);
}

}  // namespace
}  // namespace simpnet
