// Concurrency (issue 8): 8 threads loading robots, building checkers, checking and planning at
// once give what one thread gives. Written to be run under ThreadSanitizer too
// (scripts/sanitizers.sh), so every shared object is touched from several threads.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/motion.h>
#include <simpnet/neural_planner.h>
#include <simpnet/ompl_planner.h>
#include <simpnet/path_ops.h>
#include <simpnet/resources.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "complex_workspace.h"
#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

constexpr int kThreads = 8;

void run_threads(const std::function<void(int)>& body) {
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) threads.emplace_back(body, t);
  for (auto& thread : threads) thread.join();
}

bool same_bytes(const Path& a, const Path& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

std::string ur5e_urdf() {
  std::ifstream in(find_data_file("robots/ur5e.urdf"));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Steps half way to the target with noise drawn from the call's seed: deterministic per seed,
/// and thread-safe (no state).
class SeededStep : public Sampler {
 public:
  FeatureKind feature_kind() const override { return FeatureKind::Full; }
  void propose(const SamplerQuery& query, float* out) override {
    std::mt19937_64 rng(query.seed);
    std::normal_distribution<float> noise(0.0f, 0.2f);
    for (int i = 0; i < query.batch * query.dof; ++i)
      out[i] = query.q[i] + 0.5f * (query.q_target[i] - query.q[i]) + noise(rng);
  }
};

TEST(Concurrency, RobotsLoadedFromEightThreadsAreEqual) {
  const std::string xml = ur5e_urdf();
  std::vector<int> dof(kThreads);
  std::vector<RowMatrix> fk(kThreads);
  // Different self-collision sample counts per thread: cache misses and hits at the same time.
  run_threads([&](int t) {
    const Robot robot = Robot::from_urdf_string(xml, "", "", {200 + 100 * (t % 2), 42});
    dof[t] = robot.dof();
    fk[t] = robot.joint_positions(arm(0.1 * t));
  });
  const Robot reference = Robot::from_urdf_string(xml, "", "", {200, 42});
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(dof[t], 6);
    EXPECT_TRUE(same_bytes(fk[t], reference.joint_positions(arm(0.1 * t)))) << "thread " << t;
  }
}

TEST(Concurrency, CheckersBuiltAndUsedFromEightThreadsAgree) {
  const Robot robot = Robot::ur5e();
  const Scene scene = bench::complex_workspace();
  const CollisionChecker shared(robot, scene);
  std::mt19937 rng(3);
  RowMatrix states(500, 6);
  for (Eigen::Index i = 0; i < states.rows(); ++i)
    for (int j = 0; j < 6; ++j)
      states(i, j) = std::uniform_real_distribution<double>(robot.lower()[j], robot.upper()[j])(rng);
  const std::vector<bool> expected = shared.is_valid_batch(states);
  std::vector<bool> expected_motion;
  for (Eigen::Index i = 0; i + 1 < 100; ++i)
    expected_motion.push_back(shared.check_motion(states.row(i).transpose(), states.row(i + 1).transpose(), 0.05));
  const CheckCounters before = shared.counters();

  std::vector<std::vector<bool>> own(kThreads), borrowed(kThreads), motions(kThreads);
  run_threads([&](int t) {
    const CollisionChecker mine(robot, scene);  // built concurrently from shared inputs
    own[t] = mine.is_valid_batch(states);
    for (Eigen::Index i = 0; i < states.rows(); ++i) borrowed[t].push_back(shared.is_valid(states.row(i).transpose()));
    for (Eigen::Index i = 0; i + 1 < 100; ++i)
      motions[t].push_back(shared.check_motion(states.row(i).transpose(), states.row(i + 1).transpose(), 0.05));
  });
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(own[t], expected) << "thread " << t;
    EXPECT_EQ(borrowed[t], expected) << "thread " << t;
    EXPECT_EQ(motions[t], expected_motion) << "thread " << t;
  }
  // The atomic counters lose no update: each thread did 500 state and 99 motion checks at least.
  const CheckCounters after = shared.counters();
  EXPECT_GE(after.state_checks - before.state_checks, static_cast<std::uint64_t>(kThreads) * 500);
  EXPECT_EQ(after.motion_checks - before.motion_checks, static_cast<std::uint64_t>(kThreads) * 99);
}

TEST(Concurrency, SeededPlansFromEightThreadsEqualOneThread) {
  const Robot robot = Robot::ur5e();
  Scene pillar;
  pillar.add_box({-0.62, -0.13, 0.25}, {0.12, 0.12, 0.5});
  const CollisionChecker pillar_checker(robot, pillar);
  const Config start = arm(-1.0), goal = arm(1.0);

  auto classical = [&](int t) {
    ClassicalPlannerOptions options;
    options.seed = 500 + t;
    options.time_limit = 30.0;
    return plan_classical(pillar_checker, start, goal, options);
  };
  auto neural = [&](int t) {
    SeededStep sampler;
    NeuralPlannerOptions options;
    options.seed = 700 + t;
    options.try_direct = false;
    options.time_limit = 30.0;
    options.max_steps = 60;
    options.fallback = t % 2 == 1;  // the fallback runs OMPL inside the neural planner
    return plan_neural(pillar_checker, start, goal, sampler, options);
  };
  std::vector<PlanResult> serial_classical, serial_neural;
  for (int t = 0; t < kThreads; ++t) {
    serial_classical.push_back(classical(t));
    serial_neural.push_back(neural(t));
  }
  std::vector<PlanResult> threaded_classical(kThreads), threaded_neural(kThreads);
  run_threads([&](int t) {
    threaded_classical[t] = classical(t);
    threaded_neural[t] = neural(t);
  });
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_TRUE(serial_classical[t].success()) << "thread " << t;
    EXPECT_EQ(threaded_classical[t].status, serial_classical[t].status) << "thread " << t;
    EXPECT_TRUE(same_bytes(threaded_classical[t].path, serial_classical[t].path)) << "thread " << t;
    EXPECT_EQ(threaded_neural[t].status, serial_neural[t].status) << "thread " << t;
    EXPECT_TRUE(same_bytes(threaded_neural[t].path, serial_neural[t].path)) << "thread " << t;
    if (threaded_neural[t].success()) {
      EXPECT_TRUE(pillar_checker.check_path(threaded_neural[t].path, 0.05)) << "thread " << t;
    }
  }
}

TEST(Concurrency, PathOperationsFromEightThreadsEqualOneThread) {
  const Robot robot = Robot::ur5e();
  const CollisionChecker checker(robot, bench::complex_workspace());
  Path path(5, 6);
  path << arm(-1.0).transpose(), arm(-0.5).transpose(), arm(0.0).transpose(),
      arm(0.5).transpose(), arm(1.0).transpose();
  const Path dense = interpolate_path(path, 0.2);
  const Path contracted = contract_path(checker, dense, 0.05);
  const Path kept = drop_invalid_states(checker, dense);
  std::atomic<int> mismatches{0};
  run_threads([&](int) {
    for (int k = 0; k < 5; ++k) {
      if (!same_bytes(contract_path(checker, dense, 0.05), contracted)) ++mismatches;
      if (!same_bytes(drop_invalid_states(checker, dense), kept)) ++mismatches;
      if (!same_bytes(interpolate_path(path, 0.2), dense)) ++mismatches;
    }
  });
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace simpnet
